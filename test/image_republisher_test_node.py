#!/usr/bin/env python3
"""rostest node: publishes rgb8 images (with row padding) and checks the bgr8 republish."""
import threading
import unittest

import numpy as np
import rospy
import rostest
from sensor_msgs.msg import Image

from visual_servoing_tesse.ros.image import image_to_numpy, numpy_to_image


class ImageRepublisherTest(unittest.TestCase):
    def test_round_trip_through_node(self):
        got = []
        done = threading.Event()

        def callback(msg):
            got.append(msg)
            done.set()

        rospy.Subscriber("/test/image_bgr", Image, callback, queue_size=5)
        pub = rospy.Publisher("/test/image_rgb", Image, queue_size=5)
        rng = np.random.default_rng(3)
        rgb = rng.integers(0, 256, size=(37, 53, 3), dtype=np.uint8)
        msg = numpy_to_image(rgb, "rgb8")
        # pad every row by 7 bytes, as some drivers do
        padded = np.zeros((37, 53 * 3 + 7), np.uint8)
        padded[:, :53 * 3] = rgb.reshape(37, -1)
        msg.step, msg.data = 53 * 3 + 7, padded.tobytes()
        msg.header.frame_id = "left_cam"
        deadline = rospy.Time.now() + rospy.Duration(30.0)
        while not done.is_set() and rospy.Time.now() < deadline and not rospy.is_shutdown():
            msg.header.stamp = rospy.Time.now()
            pub.publish(msg)
            done.wait(0.2)
        self.assertTrue(got, "no image came back from image_republisher within 30 s")
        out = got[-1]
        self.assertEqual(out.encoding, "bgr8")
        self.assertEqual(out.header.frame_id, "left_cam")
        self.assertEqual((out.height, out.width), (37, 53))
        np.testing.assert_array_equal(image_to_numpy(out, "rgb8"), rgb)
        np.testing.assert_array_equal(image_to_numpy(out)[:, :, ::-1], rgb)


if __name__ == "__main__":
    rospy.init_node("image_republisher_test")
    rostest.rosrun("visual_servoing_tesse", "image_republisher", ImageRepublisherTest)
