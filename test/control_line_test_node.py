#!/usr/bin/env python3
"""rostest: closed-loop line following on the built-in simulator, judged by its ground truth.

Records /tesse_sim/ground_truth/cross_track_error (base_link_gt to the lane centre line)
while the car covers ``~distance`` m (path length from /tesse_sim/ground_truth/pose),
then asserts the RMS and max cross-track error against ``~max_rms`` / ``~max_abs`` and
that every drive command was finite. The controller's own estimate on
/line_follow/cross_track_error, each paired with the latest true value, must agree with
the truth within ``~max_estimate_rms`` (RMS), counted from ``~estimate_from`` m travelled
(default 0: the controller's estimate extends the first seen lane segment back to the
car, which measurement noise at the very start can tilt). With ``~max_lane_gap`` > 0 [s],
/lane_line must never pause longer than that while the car drives (no lost track, e.g.
at a crosswalk).
"""
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Float32

from visual_servoing_tesse.msg import LaneLine


class LineTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.errors = []
        self.travelled = 0.0
        self.last_xy = None
        self.nonfinite = 0
        rospy.Subscriber("/tesse_sim/ground_truth/cross_track_error", Float32, self.on_cte,
                         queue_size=50)
        rospy.Subscriber("/tesse_sim/ground_truth/pose", PoseStamped, self.on_pose,
                         queue_size=50)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=5)
        self.true_now = None
        self.pairs = []                 # (estimate, truth) [m]
        rospy.Subscriber("/line_follow/cross_track_error", Float32, self.on_estimate,
                         queue_size=50)
        self.estimate_from = float(rospy.get_param("~estimate_from", 0.0))
        self.last_lane = None           # [s] ROS time of the last /lane_line while driving
        self.lane_gap = 0.0             # [s] longest pause of /lane_line while driving
        rospy.Subscriber("/lane_line", LaneLine, self.on_lane, queue_size=50)

    def on_lane(self, msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            if self.travelled > 0.0:
                if self.last_lane is not None:
                    self.lane_gap = max(self.lane_gap, now - self.last_lane)
                self.last_lane = now

    def on_estimate(self, msg):
        with self.lock:
            if self.travelled > self.estimate_from and self.true_now is not None:
                self.pairs.append((msg.data, self.true_now))

    def on_cte(self, msg):
        with self.lock:
            self.true_now = msg.data
            if self.travelled > 0.0:
                self.errors.append(msg.data)

    def on_pose(self, msg):
        xy = (msg.pose.position.x, msg.pose.position.y)
        with self.lock:
            if self.last_xy is not None:
                self.travelled += math.hypot(xy[0] - self.last_xy[0], xy[1] - self.last_xy[1])
            self.last_xy = xy

    def on_drive(self, msg):
        d = msg.drive
        if not (math.isfinite(d.speed) and math.isfinite(d.steering_angle)):
            with self.lock:
                self.nonfinite += 1

    def test_follows_the_line(self):
        distance = float(rospy.get_param("~distance", 60.0))
        max_rms = float(rospy.get_param("~max_rms", 0.25))
        max_abs = float(rospy.get_param("~max_abs", 0.7))
        wall_limit = float(rospy.get_param("~wall_limit", 150.0))
        w0 = time.time()
        while not rospy.is_shutdown() and time.time() - w0 < wall_limit:
            time.sleep(0.1)
            with self.lock:
                if self.travelled >= distance:
                    break
        with self.lock:
            errors, travelled, nonfinite = list(self.errors), self.travelled, self.nonfinite
        self.assertEqual(nonfinite, 0, "non-finite drive command")
        self.assertGreaterEqual(travelled, distance, f"only {travelled:.1f} m driven")
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        worst = max(abs(e) for e in errors)
        rospy.loginfo("control_line_test: %.0f m, RMS %.3f m, max %.3f m", travelled, rms, worst)
        self.assertLessEqual(rms, max_rms, f"RMS cross-track {rms:.3f} m")
        self.assertLessEqual(worst, max_abs, f"max cross-track {worst:.3f} m")
        with self.lock:
            pairs = list(self.pairs)
        self.assertGreater(len(pairs), 100, "too few /line_follow/cross_track_error messages")
        diff = math.sqrt(sum((e - t) ** 2 for e, t in pairs) / len(pairs))
        rospy.loginfo("control_line_test: cross-track estimate vs truth RMS %.3f m (%d)",
                      diff, len(pairs))
        self.assertLessEqual(diff, float(rospy.get_param("~max_estimate_rms", 0.1)),
                             f"estimate differs from the truth by {diff:.3f} m RMS")
        max_gap = float(rospy.get_param("~max_lane_gap", 0.0))
        if max_gap > 0.0:
            with self.lock:
                gap = self.lane_gap
            rospy.loginfo("control_line_test: longest /lane_line pause %.2f s", gap)
            self.assertLessEqual(gap, max_gap, f"/lane_line paused {gap:.2f} s (lost track)")


if __name__ == "__main__":
    rospy.init_node("control_line_test")
    rostest.rosrun("visual_servoing_tesse", "control_line", LineTest, sys.argv)
