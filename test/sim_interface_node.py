#!/usr/bin/env python3
"""rostest node: the built-in simulator speaks TESSE's interface (sim_interface*.test).

Checks, for the track in ~track (~expect: cone | lane): rgb8 seg images in frame
left_cam at >= 18 Hz of sim time (by their stamps) with the expected label visible and
the hood on the bottom rows;
camera_info with the images' stamps and a sane K; odometry and tf world -> base_link_gt
plus the static camera frame; the ground-truth topics; that 3 s of
/tesse/drive at 1.5 m/s moves the car more than 1 m; and the RGB camera (subscribed
last, so the seg rate is measured without it): rgb8 left_cam images and camera_info with
the seg images' stamps.
"""
import math
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
import tf2_ros
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import CameraInfo, Image

from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.ros.image import image_to_numpy

WAIT = 30.0   # [s] wall, for the simulator to come up


class Recorder:
    def __init__(self, topic, kind, keep=400):
        self.msgs, self.wall, self.keep = [], [], keep
        self.lock = threading.Lock()
        rospy.Subscriber(topic, kind, self.callback, queue_size=50, buff_size=2 ** 25)

    def callback(self, msg):
        with self.lock:
            self.msgs.append(msg)
            self.wall.append(time.monotonic())
            del self.msgs[:-self.keep], self.wall[:-self.keep]

    def wait(self, n=1, timeout=WAIT):
        deadline = time.monotonic() + timeout
        while len(self.msgs) < n and time.monotonic() < deadline and not rospy.is_shutdown():
            time.sleep(0.05)
        return len(self.msgs) >= n

    def last(self):
        with self.lock:
            return self.msgs[-1]


class SimInterfaceTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("sim_interface_test")
        cls.track = rospy.get_param("~track")
        cls.expect = rospy.get_param("~expect")
        cls.labels = load_labels()
        cls.images = Recorder("/tesse/seg_cam/rgb/image_raw", Image, keep=200)
        cls.infos = Recorder("/tesse/seg_cam/camera_info", CameraInfo, keep=200)
        cls.odom = Recorder("/tesse/odom", Odometry)
        cls.gt_pose = Recorder("/tesse_sim/ground_truth/pose", PoseStamped)
        cls.gt_cone = Recorder("/tesse_sim/ground_truth/cone", PointStamped)
        cls.gt_lane = Recorder("/tesse_sim/ground_truth/lane", Path)
        cls.tf_buffer = tf2_ros.Buffer()
        cls.tf_listener = tf2_ros.TransformListener(cls.tf_buffer)
        assert cls.images.wait(1), "no image on /tesse/seg_cam/rgb/image_raw within 30 s"

    def test_1_images_rate_encoding_content(self):
        # The rate is judged in sim time (the stamps): a loaded machine slows the simulator's
        # clock and its images alike, so a wall-clock rate says nothing about the simulator.
        n0 = len(self.images.msgs)
        self.assertTrue(self.images.wait(n0 + 60, timeout=60.0), "fewer than 60 images in 60 s")
        stamps = [m.header.stamp.to_sec() for m in self.images.msgs[-60:]]
        stamp_rate = (len(stamps) - 1) / (stamps[-1] - stamps[0])
        self.assertGreaterEqual(stamp_rate, 18.0, f"images at {stamp_rate:.1f} Hz (stamps)")
        msg = self.images.last()
        self.assertEqual(msg.encoding, "rgb8")
        self.assertEqual(msg.header.frame_id, "left_cam")
        self.assertEqual((msg.width, msg.height), (720, 480))
        img = image_to_numpy(msg)
        label = "model" if self.expect == "cone" else "Decal_Road_Border_left(Clone)"
        hits = np.all(img == self.labels.rgb(label), axis=2)
        self.assertGreater(int(hits.sum()), 20, f"{label} not visible on {self.track}")
        body = np.all(img == self.labels.rgb("body"), axis=2)
        self.assertTrue(body[-1].all(), "bottom row is not all hood (body)")
        centre = body[:, msg.width // 2]
        frac = (msg.height - int(np.argmax(centre))) / msg.height
        self.assertTrue(0.17 <= frac <= 0.21, f"hood covers {frac:.1%} of the centre column")

    def test_2_camera_info_matches(self):
        self.assertTrue(self.infos.wait(10))
        info = self.infos.last()
        k = np.array(info.K).reshape(3, 3)
        self.assertEqual((info.width, info.height), (720, 480))
        self.assertEqual(info.header.frame_id, "left_cam")
        self.assertAlmostEqual(k[0, 0], 240.0 / math.tan(math.radians(30)), delta=0.5)
        self.assertAlmostEqual(k[1, 1], k[0, 0], delta=1e-6)
        self.assertAlmostEqual(k[0, 2], 359.5, delta=1.0)
        self.assertAlmostEqual(k[1, 2], 239.5, delta=1.0)
        self.assertEqual(k[2].tolist(), [0.0, 0.0, 1.0])
        image_stamps = {m.header.stamp for m in self.images.msgs}
        info_stamps = {m.header.stamp for m in self.infos.msgs}
        self.assertGreater(len(image_stamps & info_stamps), 5, "camera_info stamps != image's")

    def test_3_tf_and_odometry(self):
        self.assertTrue(self.odom.wait(5))
        odom = self.odom.last()
        self.assertEqual((odom.header.frame_id, odom.child_frame_id), ("world", "base_link_gt"))
        tf = self.tf_buffer.lookup_transform("world", "base_link_gt", rospy.Time(0),
                                             rospy.Duration(10.0))
        self.assertTrue(math.isfinite(tf.transform.translation.x))
        cam = self.tf_buffer.lookup_transform("base_link_gt", "left_cam", rospy.Time(0),
                                              rospy.Duration(10.0))
        t = cam.transform.translation
        np.testing.assert_allclose([t.x, t.y, t.z], [1.50, 0.05, 1.03], atol=1e-6)
        q = cam.transform.rotation
        # The optical z axis (forward) must be base x: rotate (0, 0, 1) by q.
        x, y, z, w = q.x, q.y, q.z, q.w
        fwd = [2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)]
        np.testing.assert_allclose(fwd, [1.0, 0.0, 0.0], atol=1e-6)

    def test_4_ground_truth_topics(self):
        self.assertTrue(self.gt_pose.wait(5), "no /tesse_sim/ground_truth/pose")
        self.assertEqual(self.gt_pose.last().header.frame_id, "world")
        if self.expect == "cone":
            self.assertTrue(self.gt_cone.wait(5), "no /tesse_sim/ground_truth/cone")
            cone = self.gt_cone.last()
            self.assertEqual(cone.header.frame_id, "base_link_gt")
            self.assertTrue(0.0 < cone.point.x < 20.0)
        else:
            self.assertTrue(self.gt_lane.wait(1), "no latched /tesse_sim/ground_truth/lane")
            lane = self.gt_lane.last()
            self.assertEqual(lane.header.frame_id, "world")
            xy = np.array([[p.pose.position.x, p.pose.position.y] for p in lane.poses])
            self.assertGreater(np.hypot(*np.diff(xy, axis=0).T).sum(), 200.0)

    def test_5_drive_moves_the_car(self):
        self.assertTrue(self.odom.wait(1))
        p0 = self.odom.last().pose.pose.position
        pub = rospy.Publisher("/tesse/drive", AckermannDriveStamped, queue_size=10)
        deadline = time.monotonic() + 10.0
        while pub.get_num_connections() == 0 and time.monotonic() < deadline:
            time.sleep(0.05)
        self.assertGreater(pub.get_num_connections(), 0, "nobody subscribes to /tesse/drive")
        cmd = AckermannDriveStamped()
        cmd.drive.speed = 1.5
        rate = rospy.Rate(20)     # sim time (use_sim_time)
        start = rospy.Time.now()
        while rospy.Time.now() - start < rospy.Duration(3.0) and not rospy.is_shutdown():
            cmd.header.stamp = rospy.Time.now()
            pub.publish(cmd)
            rate.sleep()
        time.sleep(0.2)
        p1 = self.odom.last().pose.pose.position
        moved = math.hypot(p1.x - p0.x, p1.y - p0.y)
        self.assertGreater(moved, 1.0, f"car moved only {moved:.2f} m in 3 s at 1.5 m/s")

    def test_6_rgb_camera(self):
        images = Recorder("/tesse/left_cam/rgb/image_raw", Image, keep=50)
        infos = Recorder("/tesse/left_cam/camera_info", CameraInfo, keep=50)
        self.assertTrue(images.wait(10), "fewer than 10 images on /tesse/left_cam/rgb/image_raw")
        self.assertTrue(infos.wait(10), "fewer than 10 on /tesse/left_cam/camera_info")
        size = tuple(int(v) for v in rospy.get_param("~rgb_size", "720x480").split("x"))
        msg = images.last()
        self.assertEqual((msg.encoding, msg.header.frame_id), ("rgb8", "left_cam"))
        self.assertEqual((msg.width, msg.height), size)
        img = image_to_numpy(msg)
        # A photo, not a label image: many distinct colours.
        colours = np.unique(img.reshape(-1, 3)[::7], axis=0)
        self.assertGreater(len(colours), 500, "the RGB image has few colours")
        info = infos.last()
        self.assertEqual(info.header.frame_id, "left_cam")
        self.assertEqual((info.width, info.height), size)
        k = np.array(info.K).reshape(3, 3)
        seg_k = np.array(self.infos.last().K).reshape(3, 3)      # same FOV, maybe scaled
        self.assertAlmostEqual(k[0, 0], seg_k[0, 0] * size[1] / 480.0, delta=1e-6)
        self.assertAlmostEqual(k[0, 2], (size[0] - 1) / 2.0, delta=1e-6)
        self.assertAlmostEqual(k[1, 2], (size[1] - 1) / 2.0, delta=1e-6)
        with self.images.lock:
            seg_stamps = {m.header.stamp for m in self.images.msgs}
        rgb_stamps = {m.header.stamp for m in images.msgs}
        self.assertGreater(len(rgb_stamps & seg_stamps), 5, "RGB stamps are not the seg images'")
        self.assertGreater(len(rgb_stamps & {m.header.stamp for m in infos.msgs}), 5,
                           "RGB camera_info stamps != the RGB images'")


if __name__ == "__main__":
    rostest.rosrun("visual_servoing_tesse", "sim_interface", SimInterfaceTest)
