#!/usr/bin/env python3
"""rostest node: the perception nodes on the built-in simulator, against its ground truth.

The car stands still (no drive commands). Params:
  ~mode        "cone": /relative_cone vs /tesse_sim/ground_truth/cone (base_link_gt);
               "lane": /relative_cone (the lookahead point) vs the lane centre line
               (/tesse_sim/ground_truth/lane, world) seen from /tesse_sim/ground_truth/pose
  ~tolerance   [m] max error of every checked message
  ~rel_tolerance  [-] (cone) max error / range as well
  ~lookahead   [m] (lane) the homography node's lookahead_distance
  ~count       messages to check
"""
import math
import os
import sys
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Path
from sensor_msgs.msg import Image

from visual_servoing_tesse.msg import LaneLine, cone_location

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import Collector, wait_until  # noqa: E402


def yaw_of(q) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def distance_to_polyline(p, pts) -> float:
    a, b = pts[:-1], pts[1:]
    ab = b - a
    t = np.clip(np.einsum("ij,ij->i", p - a, ab) / np.maximum(np.einsum("ij,ij->i", ab, ab),
                                                              1e-12), 0.0, 1.0)
    return float(np.min(np.hypot(*(a + t[:, None] * ab - p).T)))


class PerceptionSimTest(unittest.TestCase):
    def setUp(self):
        self.mode = rospy.get_param("~mode", "cone")
        self.tol = float(rospy.get_param("~tolerance", 0.1))
        self.count = int(rospy.get_param("~count", 5))
        self.c = Collector()
        c = self.c
        rospy.Subscriber("/relative_cone", cone_location, c.callback("cone"), queue_size=50)
        rospy.Subscriber("/tesse/seg_cam/rgb/image_raw", Image, c.callback("image"),
                         queue_size=5, buff_size=2 ** 24)
        rospy.Subscriber("/relative_cone_px", PointStamped, c.callback("px"), queue_size=50)
        rospy.Subscriber("/lane_line", LaneLine, c.callback("lane"), queue_size=50)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, c.callback("gt_cone"),
                         queue_size=5)
        rospy.Subscriber("/tesse_sim/ground_truth/pose", PoseStamped, c.callback("gt_pose"),
                         queue_size=5)
        rospy.Subscriber("/tesse_sim/ground_truth/lane", Path, c.callback("gt_lane"),
                         queue_size=1)

    def test_against_ground_truth(self):
        c = self.c
        self.assertTrue(wait_until(lambda: c.count("cone") >= self.count, 60.0, sim=True),
                        f"only {c.count('cone')} /relative_cone messages in 60 s")
        with c.lock:
            outputs = list(c.msgs["cone"][-self.count:])
        if self.mode == "cone":
            self.check_cone(outputs)
        else:
            self.check_lane(outputs)

    def check_cone(self, outputs):
        c = self.c
        self.assertTrue(wait_until(lambda: c.last("gt_cone") is not None, 10.0, sim=True),
                        "no ground truth")
        gt = c.last("gt_cone")
        self.assertEqual(gt.header.frame_id, "base_link_gt")
        rel = float(rospy.get_param("~rel_tolerance", 0.05))
        rng = math.hypot(gt.point.x, gt.point.y)
        for out in outputs:
            err = math.hypot(out.x_pos - gt.point.x, out.y_pos - gt.point.y)
            rospy.loginfo("cone at (%.3f, %.3f), measured (%.3f, %.3f): error %.3f m",
                          gt.point.x, gt.point.y, out.x_pos, out.y_pos, err)
            self.assertLessEqual(err, self.tol)
            self.assertLessEqual(err, rel * rng)
        # /relative_cone_px carries the image's header; with the base under the hood
        # (~expect_px false) there is no ground contact to publish: none at all.
        px = c.last("px")
        if not rospy.get_param("~expect_px", True):
            self.assertIsNone(px, "a cone pixel with the cone's base under the hood")
            return
        self.assertIsNotNone(px)

        def image_stamps():
            with c.lock:
                return {m.header.stamp for m in c.msgs["image"]}
        # The pixel (small, from cone_detector) may reach this node before this node's own
        # copy of its image (large, another connection): wait for that image a moment.
        wait_until(lambda: px.header.stamp in image_stamps(), 5.0, sim=True)
        self.assertEqual(px.header.frame_id, c.last("image").header.frame_id)
        self.assertIn(px.header.stamp, image_stamps())

    def check_lane(self, outputs):
        c = self.c
        self.assertTrue(wait_until(lambda: c.last("gt_lane") is not None
                                   and c.last("gt_pose") is not None, 10.0, sim=True),
                        "no ground truth")
        lane = np.array([[p.pose.position.x, p.pose.position.y] for p in c.last("gt_lane").poses])
        pose = c.last("gt_pose").pose
        yaw = yaw_of(pose.orientation)
        look = float(rospy.get_param("~lookahead", 6.0))
        line = c.last("lane")
        self.assertIsNotNone(line)
        for out in outputs:
            self.assertAlmostEqual(math.hypot(out.x_pos, out.y_pos), look, delta=0.01)
            wx = pose.position.x + math.cos(yaw) * out.x_pos - math.sin(yaw) * out.y_pos
            wy = pose.position.y + math.sin(yaw) * out.x_pos + math.cos(yaw) * out.y_pos
            err = distance_to_polyline(np.array([wx, wy]), lane)
            rospy.loginfo("lookahead (%.3f, %.3f): %.3f m from the centre line",
                          out.x_pos, out.y_pos, err)
            self.assertLessEqual(err, self.tol)


if __name__ == "__main__":
    rospy.init_node("perception_sim_test")
    rostest.rosrun("visual_servoing_tesse", "perception_sim_test", PerceptionSimTest)
