#!/usr/bin/env python3
"""rostest: closed-loop parking on the built-in simulator, judged by its ground truth.

Waits until the car has stood still for ``~settle`` s after driving (speed from
/tesse/odom below 0.05 m/s, the last /tesse/drive speed zero), then asserts on
/tesse_sim/ground_truth/cone (base_link_gt): the cone centre 0.46-0.61 m ahead of the
front bumper (robot.yaml's bumper_offset ahead of base_link_gt) and within
``~max_bearing_deg`` of straight ahead, reached within ``~time_limit`` s of sim time from
the first drive command that moved the car. Also asserts that every drive command was
finite and that /parking_error was published. Times are sim time (/clock).

Optional:
  ~gap_window         "LO,HI" [m]: the gap window instead of 0.46-0.61 (the edge-convention
                      tests: the 0.53 m target +- 15 mm)

Optional, for a real TESSE's surprises:
  ~expect_cone_size   "H,R" [m]: /homography_node/cone_size (latched geometry_msgs/Vector3)
                      must be published, height and base radius within 10 %
  ~expect_warning     a regex: some WARN on /rosout matches it, and no node says it twice
  ~final_phases       the latched ~phase the controller may end in (default [parked]); a
                      cone hidden under the hood once parked is forgotten after the
                      tracker's lost_timeout, and the controller says idle (at rest)
"""
import math
import re
import sys
import threading
import time
import unittest

import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped, Vector3
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Log
from std_msgs.msg import String

from visual_servoing_tesse.msg import parking_error
from visual_servoing_tesse.robot import default_robot

BUMPER = default_robot().vehicle.bumper_offset     # params/robot.yaml, as the launch files pass


class ParkingTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.cone = None
        self.speed = None
        self.drive_speed = None
        self.drive_count = 0
        self.nonfinite = 0
        self.errors = 0
        self.started = None          # sim time of the first moving command
        self.still_since = None
        # the controller's phase (latched): a rest counts only in one of ~final_phases, not a
        # stop for a stale image (a loaded machine's simulator falls behind: frames 1 s old)
        self.phase = None
        rospy.Subscriber(rospy.get_param("~phase_topic", "/parking_controller/phase"), String,
                         self.on_phase, queue_size=5)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, self.on_cone, queue_size=5)
        rospy.Subscriber("/tesse/odom", Odometry, self.on_odom, queue_size=5)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=5)
        rospy.Subscriber("/parking_error", parking_error, self.on_error, queue_size=5)
        self.cone_size = None
        self.warnings = []           # (node, text) of every WARN on /rosout
        rospy.Subscriber("/homography_node/cone_size", Vector3, self.on_cone_size, queue_size=1)
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=200)

    def on_cone_size(self, msg):
        with self.lock:
            self.cone_size = (msg.x, msg.y)

    def on_log(self, msg):
        if msg.level == Log.WARN:
            with self.lock:
                self.warnings.append((msg.name, msg.msg))

    def on_phase(self, msg):
        with self.lock:
            self.phase = msg.data

    def on_cone(self, msg):
        with self.lock:
            self.cone = (msg.point.x, msg.point.y)

    def on_odom(self, msg):
        with self.lock:
            self.speed = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)

    def on_drive(self, msg):
        with self.lock:
            d = msg.drive
            if not (math.isfinite(d.speed) and math.isfinite(d.steering_angle)):
                self.nonfinite += 1
            self.drive_speed = d.speed
            self.drive_count += 1
            # the controller's stamp (sim time), else this node's clock once /clock came
            t = msg.header.stamp.to_sec() or rospy.get_time()
            if self.started is None and abs(d.speed) > 1e-3 and t > 0.0:
                self.started = t

    def on_error(self, msg):
        with self.lock:
            if all(math.isfinite(v) for v in (msg.x_error, msg.y_error, msg.distance_error)):
                self.errors += 1
            else:
                self.nonfinite += 1

    def test_parks(self):
        time_limit = float(rospy.get_param("~time_limit", 40.0))
        settle = float(rospy.get_param("~settle", 1.5))
        max_bearing = float(rospy.get_param("~max_bearing_deg", 5.0))
        wall_limit = float(rospy.get_param("~wall_limit", 150.0))
        final = rospy.get_param("~final_phases", ["parked"])
        w0 = time.time()
        parked_at = None
        while not rospy.is_shutdown() and time.time() - w0 < wall_limit:
            time.sleep(0.05)
            now = rospy.get_time()
            with self.lock:
                started, speed, cmd, phase = self.started, self.speed, self.drive_speed, self.phase
            if started is None or speed is None:
                continue
            if now - started > time_limit + settle + 5.0:
                break
            if speed < 0.05 and cmd is not None and abs(cmd) < 1e-6 and phase in final:
                self.still_since = self.still_since or now
                if now - self.still_since >= settle:
                    parked_at = now
                    break
            else:
                self.still_since = None
        with self.lock:
            cone, started = self.cone, self.started
            self.assertEqual(self.nonfinite, 0, "non-finite drive command or parking error")
            self.assertGreater(self.drive_count, 0, "no /tesse/drive")
            self.assertGreater(self.errors, 0, "no /parking_error")
        self.assertIsNotNone(started, "the car never moved")
        self.assertIsNotNone(parked_at, "the car did not come to rest")
        self.assertLessEqual(self.still_since - started, time_limit,
                             f"parked after {self.still_since - started:.1f} s of sim time")
        self.assertIsNotNone(cone, "no ground-truth cone")
        gap = math.hypot(*cone) - BUMPER
        bearing = math.degrees(math.atan2(cone[1], cone[0]))
        rospy.loginfo("control_parking_test: gap %.3f m, bearing %.2f deg, parked %.1f s after "
                      "start", gap, bearing, self.still_since - started)
        lo, hi = (float(v) for v in str(rospy.get_param("~gap_window", "0.46,0.61")).split(","))
        self.assertTrue(lo <= gap <= hi, f"gap to bumper {gap:.3f} m, not in {lo:g}-{hi:g} m")
        self.assertLessEqual(abs(bearing), max_bearing, f"bearing {bearing:.2f} deg")
        # A late subscriber (a dashboard opened now) gets the latched phase at once.
        phase = rospy.wait_for_message("/parking_controller/phase", String, timeout=5.0)
        self.assertIn(phase.data, final, "the controller's latched ~phase")
        self.check_expectations()

    def check_expectations(self):
        size = rospy.get_param("~expect_cone_size", "")
        if size:
            h, r = (float(v) for v in str(size).split(","))
            with self.lock:
                got = self.cone_size
            self.assertIsNotNone(got, "no /homography_node/cone_size: the size was not learned")
            rospy.loginfo("control_parking_test: learned cone height %.3f m (true %.3f), base "
                          "radius %.3f m (true %.3f)", got[0], h, got[1], r)
            self.assertLessEqual(abs(got[0] / h - 1.0), 0.10, f"learned height {got[0]:.3f} m")
            self.assertLessEqual(abs(got[1] / r - 1.0), 0.10, f"learned radius {got[1]:.3f} m")
        pattern = rospy.get_param("~expect_warning", "")
        if pattern:
            with self.lock:
                hits = [(n, m) for n, m in self.warnings if re.search(pattern, m)]
            rospy.loginfo("control_parking_test: warnings matching %r: %s", pattern, hits)
            self.assertTrue(hits, f"no WARN on /rosout matches {pattern!r}")
            nodes = [n for n, _ in hits]
            self.assertEqual(len(nodes), len(set(nodes)), f"repeated warning: {hits}")


if __name__ == "__main__":
    rospy.init_node("control_parking_test")
    rostest.rosrun("visual_servoing_tesse", "control_parking", ParkingTest, sys.argv)
