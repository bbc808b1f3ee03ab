#!/usr/bin/env python3
"""rostest (wiring): parking_controller alone, fed fake odometry, cone and camera images.

1. cone 8 m ahead, images at 20 Hz: the car is told to drive (speed > 0) and
   /parking_error says x_error = 8 - 2.73 m;
2. images stop: within image_timeout (0.5 s) + a tick the speed is zero and stays zero;
3. images return: it drives again. Every command is finite.
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import Image

from visual_servoing_tesse.msg import cone_location, parking_error


class WatchdogTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.images_on = True
        self.drives = []          # (wall time, speed)
        self.last_error = None
        self.nonfinite = 0
        self.pub_odom = rospy.Publisher("/tesse/odom", Odometry, queue_size=5)
        self.pub_cone = rospy.Publisher("/relative_cone", cone_location, queue_size=5)
        self.pub_image = rospy.Publisher("/tesse/seg_cam/rgb/image_raw", Image, queue_size=5)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=20)
        rospy.Subscriber("/parking_error", parking_error, self.on_error, queue_size=5)
        self.stop = False
        self.thread = threading.Thread(target=self.feed, daemon=True)
        self.thread.start()

    def tearDown(self):
        self.stop = True
        self.thread.join(2.0)

    def feed(self):
        odom = Odometry()
        odom.header.frame_id = "world"
        odom.pose.pose.orientation.w = 1.0
        img = Image(height=4, width=4, encoding="rgb8", step=12, data=bytes(48))
        while not self.stop and not rospy.is_shutdown():
            odom.header.stamp = rospy.Time.now()
            self.pub_odom.publish(odom)
            self.pub_cone.publish(cone_location(8.0, 0.0))
            with self.lock:
                on = self.images_on
            if on:
                img.header.stamp = rospy.Time.now()
                self.pub_image.publish(img)
            time.sleep(0.05)

    def on_drive(self, msg):
        with self.lock:
            if not (math.isfinite(msg.drive.speed) and math.isfinite(msg.drive.steering_angle)):
                self.nonfinite += 1
            self.drives.append((time.time(), msg.drive.speed))

    def on_error(self, msg):
        with self.lock:
            self.last_error = msg

    def speeds_since(self, t0):
        with self.lock:
            return [v for t, v in self.drives if t >= t0]

    def wait_for(self, predicate, timeout):
        t0 = time.time()
        while time.time() - t0 < timeout:
            if predicate():
                return True
            time.sleep(0.05)
        return False

    def test_watchdog(self):
        t0 = time.time()
        self.assertTrue(self.wait_for(lambda: any(v > 0 for v in self.speeds_since(t0)), 20.0),
                        "never drove with a cone and images")
        with self.lock:
            err = self.last_error
        self.assertIsNotNone(err)
        self.assertAlmostEqual(err.x_error, 8.0 - 2.73, places=3)
        self.assertAlmostEqual(err.y_error, 0.0, places=3)
        with self.lock:
            self.images_on = False
        time.sleep(0.8)                     # > image_timeout 0.5 s + one tick
        t_check = time.time()
        time.sleep(1.0)
        late = self.speeds_since(t_check)
        self.assertTrue(late, "no drive commands while images were missing")
        self.assertTrue(all(v == 0.0 for v in late), f"still driving without images: {late}")
        with self.lock:
            self.images_on = True
        t_on = time.time()
        self.assertTrue(self.wait_for(lambda: any(v > 0 for v in self.speeds_since(t_on)), 3.0),
                        "did not drive again when images returned")
        with self.lock:
            self.assertEqual(self.nonfinite, 0)


if __name__ == "__main__":
    rospy.init_node("control_watchdog_test")
    rostest.rosrun("visual_servoing_tesse", "control_watchdog", WatchdogTest, sys.argv)
