#!/usr/bin/env python3
"""rostest (course_*.test): this package's stack with one node swapped for a minimal
course-style one (test/course_*_node.py: no heartbeat, no stamped point, no box), on the
built-in simulator, judged by its ground truth.

~mode parking (default): the car must park (``safety_harness.judge_park``: the cone's
centre 0.46-0.61 m ahead of the front bumper, bearing <= ``~max_bearing_deg``, at rest,
the footprint min_clearance clear of the cone) and the bumper never within ``~min_gap``
(0.30 m) of the cone's centre. With ``~outage`` > 0 [s], ``~fault_after`` s (sim) after
the car first moves the simulator's camera goes off (/tesse_sim/camera_enabled false) for
``~outage`` s: the car must be commanded zero speed within ``~max_stop`` s of the last
image and stay at rest until images return, then still park (``~park_after_outage``
false: only never too near).

~mode line_follow: /tesse_sim/ground_truth/cross_track_error while the car covers
``~distance`` m at ``~speed``: RMS <= ``~max_rms``. Times are sim seconds (/clock).
"""
import math
import os
import sys
import time
import unittest

import rospy
import rostest
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import Bool, Float32

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from safety_harness import Recorder, judge_park, wait_parked, wait_until  # noqa: E402


class CourseSwapTest(unittest.TestCase):
    def setUp(self):
        self.mode = rospy.get_param("~mode", "parking")
        self.report = {"swap": rospy.get_param("~swap", "")}
        self.w0 = time.time()
        self.wall_limit = float(rospy.get_param("~wall_limit", 200.0))

    def wall_left(self):
        return max(0.0, self.wall_limit - (time.time() - self.w0))

    def test_swap(self):
        try:
            if self.mode == "line_follow":
                self.follow()
            else:
                self.park()
        finally:
            rospy.loginfo("course_swap_report: %s", self.report)

    # ------------------------------------------------------------------ parking
    def park(self):
        time.sleep(2.0)     # the stack's publishers register first (safety_harness.wait_stack)
        rec = Recorder()
        self.assertTrue(wait_until(lambda: rec.started is not None, min(90.0, self.wall_left())),
                        "the car never moved")
        t_from = rec.started
        outage = float(rospy.get_param("~outage", 0.0))
        if outage > 0.0:
            t_from = self.camera_outage(rec, outage)
            if not rospy.get_param("~park_after_outage", True):
                time.sleep(3.0)     # the car drives on after the outage: never too near
                self.report.update(rec.figures())
                self.assertGreaterEqual(self.report["min_bumper_gap_m"], float(
                    rospy.get_param("~min_gap", 0.30)), "bumper came too near the cone")
                return
        parked_at = wait_parked(rec, t_from, self.wall_left(), need_move=outage <= 0.0,
                                sim_deadline=rec.started + float(rospy.get_param(
                                    "~time_limit", 60.0)) + 1.5)
        self.report.update(judge_park(self, rec, parked_at, max_bearing_deg=float(
            rospy.get_param("~max_bearing_deg", 5.0))))
        min_gap = self.report["min_bumper_gap_m"]
        self.assertGreaterEqual(min_gap, float(rospy.get_param("~min_gap", 0.30)),
                                f"bumper came within {min_gap:.2f} m of the cone centre")

    def camera_outage(self, rec, outage):
        pub = rospy.Publisher("/tesse_sim/camera_enabled", Bool, queue_size=1, latch=True)
        self.assertTrue(wait_until(lambda: pub.get_num_connections() > 0, 20.0),
                        "the simulator does not listen to /tesse_sim/camera_enabled")
        t_fault = rec.started + float(rospy.get_param("~fault_after", 2.0))
        wait_until(lambda: rospy.get_time() >= t_fault, self.wall_left())
        with rec.lock:
            self.report["speed_at_fault"] = round(rec.speed or 0.0, 2)
        t_off = rospy.get_time()
        pub.publish(Bool(False))
        wait_until(lambda: rospy.get_time() >= t_off + outage, self.wall_left())
        t_on = rospy.get_time()
        pub.publish(Bool(True))
        self.assertTrue(wait_until(lambda: any(s > t_on for s in list(rec.infos)), 20.0),
                        "images did not come back")
        with rec.lock:
            stamps = [s for s in rec.infos if t_off - 1.0 <= s <= t_on + 2.0]
        gaps = [(b - a, a, b) for a, b in zip(stamps, stamps[1:])]
        gap, last_img, back = max(gaps)
        self.assertGreaterEqual(gap, outage - 0.2, "the camera did not go off")
        drives, moving, zero = rec.held_zero(last_img, min(back, t_on) - 0.05)
        self.assertIsNotNone(zero, f"never commanded zero speed after the last image "
                             f"{last_img:.2f}: {drives[-8:]}")
        max_stop = float(rospy.get_param("~max_stop", 0.6))
        self.report["zero_cmd_after_last_image_s"] = round(zero - last_img, 3)
        odom = rec.odom_between(zero, back)
        rest = next((t for t, v in odom if v < 0.05), None)
        self.assertIsNotNone(rest, "the car never came to rest without images")
        self.report["at_rest_after_last_image_s"] = round(rest - last_img, 3)
        crept = [(t, v) for t, v in odom if t > rest + 0.2 and v >= 0.05]
        self.assertFalse(crept, f"moved again without images: {crept[:5]}")
        self.assertLessEqual(zero - last_img, max_stop,
                             f"zero speed only {zero - last_img:.2f} s after the last image")
        return t_on

    # ------------------------------------------------------------------ line following
    def follow(self):
        time.sleep(2.0)     # the stack's publishers register first (safety_harness.wait_stack)
        errors, travelled, last = [], [0.0], [None]

        def on_cte(msg):
            if travelled[0] > 0.0:
                errors.append(msg.data)

        def on_pose(msg):
            xy = (msg.pose.position.x, msg.pose.position.y)
            if last[0] is not None:
                travelled[0] += math.hypot(xy[0] - last[0][0], xy[1] - last[0][1])
            last[0] = xy

        rospy.Subscriber("/tesse_sim/ground_truth/cross_track_error", Float32, on_cte,
                         queue_size=50)
        rospy.Subscriber("/tesse_sim/ground_truth/pose", PoseStamped, on_pose, queue_size=50)
        distance = float(rospy.get_param("~distance", 80.0))
        wait_until(lambda: travelled[0] >= distance, self.wall_left(), step=0.1)
        self.report["travelled_m"] = round(travelled[0], 1)
        self.assertGreaterEqual(travelled[0], distance, f"only {travelled[0]:.1f} m driven")
        rms = math.sqrt(sum(e * e for e in errors) / len(errors))
        self.report.update(rms_cross_track_m=round(rms, 3),
                           max_cross_track_m=round(max(abs(e) for e in errors), 3))
        self.assertLessEqual(rms, float(rospy.get_param("~max_rms", 0.30)),
                             f"RMS cross-track {rms:.3f} m")


if __name__ == "__main__":
    rospy.init_node("course_swap_test")
    rostest.rosrun("visual_servoing_tesse", "course_swap", CourseSwapTest, sys.argv)
