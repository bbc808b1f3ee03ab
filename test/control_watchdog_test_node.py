#!/usr/bin/env python3
"""rostest (wiring): parking_controller alone, fed fake odometry, cone and camera heartbeats.

The controller hears the camera only through the detector's heartbeat
(/cone_detector/heartbeat, std_msgs/Header, one per usable frame) and the cone as
/relative_cone_stamped (geometry_msgs/PointStamped, base_link_gt, the image's stamp).

1. cone 8 m ahead, heartbeats at 20 Hz: the car is told to drive (speed > 0) and
   /parking_error says x_error = 8 - 2.73 m;
2. heartbeats stop (the cone keeps coming): within image_timeout (0.5 s) + a tick the
   speed is zero and stays zero;
3. heartbeats return: it drives again;
4. heartbeats stamped 0 (issue 22: no stamp cannot show a frame is fresh): within
   image_timeout + a tick the speed is zero and stays zero, with a WARN on /rosout;
5. stamped heartbeats again, every other odometry NaN: it drives, and the NaN
   odometry is dropped with a WARN (it used to be silent). Every command is finite.
"""
import math
import os
import sys
import threading
import time
import unittest

import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from std_msgs.msg import Header

from visual_servoing_tesse.msg import parking_error

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until  # noqa: E402


class WatchdogTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.images_on = True
        self.zero_stamps = False  # heartbeats stamped 0
        self.nan_odom = False     # every other odometry NaN
        self.warnings = []        # /parking_controller's WARN texts on /rosout
        self.drives = []          # (wall time, speed)
        self.last_error = None
        self.nonfinite = 0
        self.pub_odom = rospy.Publisher("/tesse/odom", Odometry, queue_size=5)
        self.pub_cone = rospy.Publisher("/relative_cone_stamped", PointStamped, queue_size=5)
        self.pub_beat = rospy.Publisher("/cone_detector/heartbeat", Header, queue_size=5)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=20)
        rospy.Subscriber("/parking_error", parking_error, self.on_error, queue_size=5)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=50)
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
        cone = PointStamped()
        cone.header.frame_id = "base_link_gt"
        cone.point.x = 8.0
        n = 0
        while not self.stop and not rospy.is_shutdown():
            n += 1
            now = rospy.Time.now()
            with self.lock:
                on, zero, nan = self.images_on, self.zero_stamps, self.nan_odom
            odom.header.stamp = now
            odom.pose.pose.position.x = float("nan") if nan and n % 2 else 0.0
            self.pub_odom.publish(odom)
            cone.header.stamp = now
            self.pub_cone.publish(cone)
            if on:
                stamp = rospy.Time(0) if zero else now
                self.pub_beat.publish(Header(stamp=stamp, frame_id="seg_cam"))
            time.sleep(0.05)

    def on_log(self, msg):
        if msg.name == "/parking_controller" and msg.level == Log.WARN:
            with self.lock:
                self.warnings.append(msg.msg)

    def warned(self, text):
        with self.lock:
            return [w for w in self.warnings if text in w]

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
        return bool(wait_until(predicate, timeout))

    def test_watchdog(self):
        t0 = time.time()
        self.assertTrue(self.wait_for(lambda: any(v > 0 for v in self.speeds_since(t0)), 20.0),
                        "never drove with a cone and camera heartbeats")
        # /parking_error of that tick travels on its own connection: it may come just after
        self.assertTrue(self.wait_for(lambda: self.last_error is not None, 2.0),
                        "no /parking_error while driving")
        with self.lock:
            err = self.last_error
        self.assertAlmostEqual(err.x_error, 8.0 - 2.73, places=3)
        self.assertAlmostEqual(err.y_error, 0.0, places=3)
        with self.lock:
            self.images_on = False
        time.sleep(0.8)                     # > image_timeout 0.5 s + one tick
        t_check = time.time()
        time.sleep(1.0)
        late = self.speeds_since(t_check)
        self.assertTrue(late, "no drive commands while heartbeats were missing")
        self.assertTrue(all(v == 0.0 for v in late),
                        f"still driving without camera heartbeats: {late}")
        with self.lock:
            self.images_on = True
        self.zero_stamps = False  # heartbeats stamped 0
        self.nan_odom = False     # every other odometry NaN
        self.warnings = []        # /parking_controller's WARN texts on /rosout
        t_on = time.time()
        self.assertTrue(self.wait_for(lambda: any(v > 0 for v in self.speeds_since(t_on)), 3.0),
                        "did not drive again when heartbeats returned")
        with self.lock:
            self.zero_stamps = True         # heartbeats keep coming, stamped 0
        time.sleep(0.8)
        t_check = time.time()
        time.sleep(1.0)
        late = self.speeds_since(t_check)
        self.assertTrue(late and all(v == 0.0 for v in late),
                        f"heartbeats stamped 0 kept the camera watchdog alive: {late}")
        self.assertTrue(self.wait_for(lambda: self.warned("stamp 0"), 2.0),
                        "no warning about heartbeats stamped 0")
        with self.lock:
            self.zero_stamps = False
            self.nan_odom = True
        t_on = time.time()
        self.assertTrue(self.wait_for(lambda: any(v > 0 for v in self.speeds_since(t_on)), 3.0),
                        "did not drive again on stamped heartbeats")
        self.assertTrue(self.wait_for(lambda: self.warned("odometry on /tesse/odom dropped"),
                                      3.0), "NaN odometry dropped without a warning")
        time.sleep(2.5)                     # > the 2 s throttle: one more, not one per message
        nan_warnings = self.warned("odometry on /tesse/odom dropped")
        self.assertLessEqual(len(nan_warnings), 3, nan_warnings)
        with self.lock:
            self.assertEqual(self.nonfinite, 0)


if __name__ == "__main__":
    rospy.init_node("control_watchdog_test")
    rostest.rosrun("visual_servoing_tesse", "control_watchdog", WatchdogTest, sys.argv)
