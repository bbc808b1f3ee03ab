#!/usr/bin/env python3
"""rostest node: bad input never kills the perception nodes; good input after it still works.

Publishes (no simulator): images in an unsupported encoding, with a short buffer, of
zero size and with a too small step, NaN and above-horizon cone pixels, a NaN lane
line (before any usable camera_info), camera_info with a broken K,
then real frames rendered by the simulator's renderer -- bgr8 at 640x360 / 60 deg --
and expects /relative_cone_px, /lane_line and /relative_cone to come out, the cone
within 5 % of its true range; frames of another size than camera_info's give no lane
line, and the right size works again after them.
"""
import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo, Image

from visual_servoing_tesse.msg import LaneLine, cone_location
from visual_servoing_tesse.ros.image import numpy_to_image
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.geometry.pose import Pose2D

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import Collector  # noqa: E402

CONE_SPOT = (8.0, -0.8)   # [m] in base_link_gt
LOOKAHEAD = 6.0           # [m] homography_node's lookahead_distance: the lane points' range


class RobustnessTest(unittest.TestCase):
    def setUp(self):
        self.got = Collector()
        for topic, typ in (("/relative_cone_px", PointStamped), ("/lane_line", LaneLine),
                           ("/relative_cone", cone_location)):
            rospy.Subscriber(topic, typ, self.got.callback(topic), queue_size=20)
        self.pub_image = rospy.Publisher("/tesse/seg_cam/rgb/image_raw", Image, queue_size=2)
        self.pub_info = rospy.Publisher("/tesse/seg_cam/camera_info", CameraInfo, queue_size=2)
        self.pub_px = rospy.Publisher("/relative_cone_px", PointStamped, queue_size=2)
        self.pub_line = rospy.Publisher("/lane_line", LaneLine, queue_size=2)

    def count(self, topic):
        return self.got.count(topic)

    def spin_publish(self, fn, seconds):
        end = rospy.get_time() + seconds
        while not rospy.is_shutdown() and rospy.get_time() < end:
            fn()
            rospy.sleep(0.1)

    def test_bad_then_good(self):
        deadline = rospy.get_time() + 20.0
        while self.pub_image.get_num_connections() < 2 and rospy.get_time() < deadline:
            rospy.sleep(0.1)
        stamp = rospy.Time.now

        def bad():
            odd = Image(height=4, width=4, encoding="32FC1", step=16, data=bytes(64))
            odd.header.stamp = stamp()
            short = numpy_to_image(np.zeros((8, 8, 3), np.uint8), "rgb8")
            short.data = short.data[:50]
            empty = Image(height=0, width=0, encoding="rgb8", step=0, data=b"")
            narrow = Image(height=8, width=8, encoding="bgr8", step=12, data=bytes(96))
            for img in (odd, short, empty, narrow):
                img.header.stamp = stamp()
                self.pub_image.publish(img)
            info = CameraInfo(width=640, height=360, K=[0.0] * 9)
            self.pub_info.publish(info)
            for u, v in ((float("nan"), 300.0), (320.0, 10.0)):
                px = PointStamped()
                px.header.stamp = stamp()
                px.point.x, px.point.y = u, v
                self.pub_px.publish(px)
            line = LaneLine(m=float("nan"), b=0.0)
            line.header.stamp = stamp()
            self.pub_line.publish(line)

        self.spin_publish(bad, 2.0)
        self.assertEqual(self.count("/relative_cone"), 0, "bad input gave an output")

        cam = CameraParams(width=640, height=360, vfov=math.radians(60), encoding="bgr8")
        cone_sim = Simulator("big_cone_parking", camera=cam)
        cone = np.array(cone_sim.track.cone_xy) - np.array(CONE_SPOT)
        cone_sim.reset(Pose2D(float(cone[0]), float(cone[1]), 0.0))
        truth = cone_sim.cone_in_base()
        cone_img = cone_sim.render()
        lane_img = Simulator("line_dashed", camera=cam).render()
        k = cone_sim.camera.k
        info = CameraInfo(width=640, height=360, K=[float(v) for v in k.ravel()])

        def good(image):
            def fn():
                info.header.stamp = stamp()
                self.pub_info.publish(info)
                msg = numpy_to_image(image, "bgr8")
                msg.header.stamp, msg.header.frame_id = stamp(), "left_cam"
                self.pub_image.publish(msg)
            return fn

        self.spin_publish(good(cone_img), 3.0)
        self.assertGreater(self.count("/relative_cone_px"), 0, "no cone pixel after bad input")
        self.assertGreater(self.count("/relative_cone"), 0, "no /relative_cone after bad input")
        # The parking lot has lane paint too: line_finder's lookahead points share
        # /relative_cone (as in the course); they lie at the lookahead range.
        outs = self.got.all("/relative_cone")
        cones = [m for m in outs if abs(math.hypot(m.x_pos, m.y_pos) - LOOKAHEAD) > 0.05]
        self.assertTrue(cones, "only lookahead points on /relative_cone")
        for m in cones:
            err = math.hypot(m.x_pos - truth[0], m.y_pos - truth[1])
            self.assertLessEqual(err, 0.05 * math.hypot(*truth))
        self.spin_publish(good(lane_img), 3.0)
        self.assertGreater(self.count("/lane_line"), 0, "no lane line after bad input")
        # Frames of another size than camera_info's (a lane image cut to 320x180) are dropped.
        n_lines = self.count("/lane_line")
        self.spin_publish(good(np.ascontiguousarray(lane_img[::2, ::2])), 2.0)
        self.assertEqual(self.count("/lane_line"), n_lines, "a 320x180 frame gave a lane line")
        self.spin_publish(good(lane_img), 2.0)
        self.assertGreater(self.count("/lane_line"), n_lines, "no lane line after that")


if __name__ == "__main__":
    rospy.init_node("perception_robustness_test")
    rostest.rosrun("visual_servoing_tesse", "perception_robustness", RobustnessTest)
