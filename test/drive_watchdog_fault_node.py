#!/usr/bin/env python3
"""rostest node: kill -9 or SIGSTOP of the controller or of the drive watchdog mid-approach,
on a simulator that keeps the last command (TESSE's way, ``vehicle/keep_last_command``).

``~fault``: ``controller_kill`` / ``controller_stop`` (SIGSTOP for ``~stop_for`` s of sim
time, then SIGCONT) of /parking_controller, ``watchdog_kill`` / ``watchdog_stop`` of
/drive_watchdog; injected once the car drives faster than ``~min_speed`` (odometry;
``~inject_at`` speeding_up) or, nearer the cone, once it slows below it again
(slowing_down; with ``~judge_park`` false only measured: a held command may then drive
through the cone).
Judged in sim time on the simulator's ground truth (/tesse_sim/ground_truth/*;
clearance = the footprint to the cone's surface, ``control.safety.cone_clearance``):

* controller faults: the watchdog's zero on /tesse/drive within ``command_hold`` + two
  of its ticks + ``~zero_slack`` of the last controller command, the car at rest within
  ``~stop_within`` s of the fault, the footprint never within ``~min_clearance`` of the
  cone, and the controller (respawned after the kill, resumed after SIGCONT) parks the car;
* watchdog faults: the car holds the last command until a watchdog forwards again (what
  the watchdog cannot guarantee for itself: measured and reported, not asserted); asserted:
  it respawns after the kill (a new pid; the same one after SIGSTOP), commands reach
  /tesse/drive again, and the run ends parked.

The figures go into one 'safety_report: watchdog_report' line: speed at the fault, time and distance
without a moving command stopped (controller faults: fault -> at rest; watchdog faults:
fault -> first command on /tesse/drive again, and the distance in that time), minimum
clearance over the run, the final gap.
"""
import math
import os
import signal
import sys
import threading
import time
import unittest

import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PoseStamped
from std_msgs.msg import String

from visual_servoing_tesse.robot import default_robot

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from safety_harness import (STACK, Recorder, judge_park, log_report,  # noqa: E402
                            pid_of, wait_stack, wait_until)

CONTROLLER, WATCHDOG = "/parking_controller", "/drive_watchdog"
FAULTS = ("controller_kill", "controller_stop", "watchdog_kill", "watchdog_stop")
HOLD = default_robot().safety.command_hold      # [s] the watchdog's timeout (robot.yaml)


class Arrivals:
    """/tesse/drive by arrival (sim s) and the ground-truth path."""

    def __init__(self):
        self.lock = threading.Lock()
        self.drives = []        # (arrival, speed, stamp)
        self.path = []          # (stamp, x, y)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=100)
        rospy.Subscriber("/parking_controller/drive", AckermannDriveStamped,
                         self.on_command, queue_size=100)
        rospy.Subscriber("/tesse_sim/ground_truth/pose", PoseStamped, self.on_pose,
                         queue_size=100)
        self.commands = []      # arrival of the controller's commands
        self.phase = None       # the controller's (latched)
        rospy.Subscriber("/parking_controller/phase", String, self.on_phase, queue_size=10)

    def on_phase(self, msg):
        with self.lock:
            self.phase = msg.data

    def on_drive(self, msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            self.drives.append((now, msg.drive.speed, msg.header.stamp.to_sec()))

    def on_command(self, _msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            self.commands.append(now)

    def on_pose(self, msg):
        with self.lock:
            self.path.append((msg.header.stamp.to_sec(), msg.pose.position.x,
                              msg.pose.position.y))

    def distance(self, t0, t1):
        """[m] path length of base_link_gt between sim times t0 and t1 (once the poses up
        to t1 have arrived: they may trail the odometry)."""
        def arrived():
            with self.lock:
                return bool(self.path) and self.path[-1][0] >= t1
        wait_until(arrived, 10.0)
        with self.lock:
            pts = [(x, y) for t, x, y in self.path if t0 <= t <= t1]
        return sum(math.dist(a, b) for a, b in zip(pts, pts[1:]))


class DriveWatchdogFault(unittest.TestCase):
    def setUp(self):
        wait_stack(STACK + (WATCHDOG,), 90.0)
        self.rec = Recorder()
        self.arr = Arrivals()
        self.report = {}

    def test_fault(self):
        fault = rospy.get_param("~fault")
        self.assertIn(fault, FAULTS)
        min_speed = float(rospy.get_param("~min_speed", 1.5))
        stop_for = float(rospy.get_param("~stop_for", 2.0))
        floor = float(rospy.get_param("~min_clearance", 0.25))
        node = CONTROLLER if fault.startswith("controller") else WATCHDOG
        rec = self.rec
        self.assertTrue(wait_until(lambda: pid_of(node) is not None, 60.0), f"no {node}")
        self.assertTrue(wait_until(lambda: (rec.speed or 0.0) > min_speed, 120.0),
                        f"the car never drove faster than {min_speed} m/s")
        inject_at = rospy.get_param("~inject_at", "speeding_up")
        self.assertIn(inject_at, ("speeding_up", "slowing_down"))
        if inject_at == "slowing_down":     # nearer the cone: the worst case of a held command
            self.assertTrue(wait_until(lambda: (rec.speed or 0.0) < min_speed, 120.0),
                            f"the car never slowed below {min_speed} m/s")
        pid = pid_of(node)
        with rec.lock:
            speed = rec.speed
        t_fault = rospy.get_time()
        os.kill(pid, signal.SIGKILL if fault.endswith("kill") else signal.SIGSTOP)
        with rec.lock:
            cone = rec.cone
        self.report.update(fault=fault, inject_at=inject_at, speed_at_fault=round(speed, 2),
                           bumper_to_cone_at_fault_m=None if cone is None else
                           round(math.hypot(*cone) - default_robot().vehicle.bumper_offset, 2))
        if fault.endswith("stop"):
            wait_until(lambda: rospy.get_time() >= t_fault + stop_for, 60.0)
            os.kill(pid, signal.SIGCONT)
        t_end = rospy.get_time()
        if node == CONTROLLER:
            self.check_controller_fault(t_fault)
        else:
            self.check_watchdog_fault(t_fault)
        new_pid = pid_of(node) if wait_until(lambda: pid_of(node) is not None, 30.0) else None
        if fault.endswith("kill"):
            self.assertNotIn(new_pid, (None, pid), f"{node} did not respawn")
        else:
            self.assertEqual(new_pid, pid, f"{node} restarted after SIGSTOP/SIGCONT")
        if not rospy.get_param("~judge_park", True):      # a measurement only
            t_back = rospy.get_time()
            wait_until(lambda: rospy.get_time() > t_back + 3.0, 60.0)    # the car settles
            self.report.update(rec.figures())
            log_report(f"watchdog_report {fault} {inject_at}", self.report)
            return
        parked_at = self.wait_parked(t_end, settle=1.5, wall=120.0)
        try:
            self.report.update(judge_park(self, rec, parked_at,
                                          min_clearance=floor if node == CONTROLLER
                                          else -math.inf))
        finally:
            self.report["min_clearance_m"] = rec.figures()["min_clearance_m"]
            log_report(f"watchdog_report {fault} {inject_at}", self.report)

    def wait_parked(self, t_from, settle, wall):
        """Sim time the car came to rest parked after ``t_from``: the controller's phase
        parked (a stop for stale perception on a busy machine is not the end), speed below
        0.05 m/s and a zero command for ``settle`` s; None after ``wall`` s."""
        rec, arr = self.rec, self.arr
        still, end = None, time.time() + wall
        while not rospy.is_shutdown() and time.time() < end:
            time.sleep(0.05)
            now = rospy.get_time()
            with rec.lock:
                speed = rec.speed
                cmd = rec.drives[-1][2] if rec.drives else None
            with arr.lock:
                phase = arr.phase
            if now > t_from + 0.5 and phase == "parked" and speed is not None and \
                    speed < 0.05 and cmd == 0.0:
                still = still or now
                if now - still >= settle:
                    return still
            else:
                still = None
        return None

    def check_controller_fault(self, t_fault):
        """The watchdog's zero, the car at rest, the distance."""
        rec, arr = self.rec, self.arr
        stop_within = float(rospy.get_param("~stop_within", 0.5))
        slack = float(rospy.get_param("~zero_slack", 0.1))
        self.assertTrue(wait_until(lambda: any(t > t_fault and v < 0.05
                                               for t, v in rec.odom_between(t_fault, 1e12)),
                                   30.0), "the car never came to rest")
        rest = next(t for t, v in rec.odom_between(t_fault, 1e12) if v < 0.05)
        with arr.lock:
            last_cmd = max([t for t in arr.commands if t <= t_fault + 0.05], default=None)
            zero = next((t for t, v, _ in arr.drives if t > t_fault and v == 0.0), None)
        self.assertIsNotNone(zero, "no zero command on /tesse/drive after the fault")
        self.report.update(at_rest_after_fault_s=round(rest - t_fault, 3),
                           zero_after_last_command_s=round(zero - last_cmd, 3),
                           distance_fault_to_rest_m=round(arr.distance(t_fault, rest), 3))
        self.assertLessEqual(zero - last_cmd, HOLD + 2.0 / 50.0 + slack,
                             f"the watchdog's zero {zero - last_cmd:.3f} s after the last "
                             "controller command")
        self.assertLessEqual(rest - t_fault, stop_within,
                             f"at rest only {rest - t_fault:.2f} s after the fault")

    def back(self, t_fault, gap):
        """Arrival of the first /tesse/drive message after the fault that follows a gap of
        more than ``gap`` s (the watchdog's silence), or None yet."""
        with self.arr.lock:
            times = [t for t, _, _ in self.arr.drives if t >= t_fault - 1.0]
        for a, b in zip(times, times[1:]):
            if b > t_fault and b - a > gap:
                return b
        return None

    def check_watchdog_fault(self, t_fault):
        """The time and distance the car held the last command; control back."""
        arr = self.arr
        # the first command after the gap the fault left (messages already on their way
        # when the watchdog was killed still arrive just after it)
        gap = 2.0 * HOLD
        self.assertTrue(wait_until(lambda: self.back(t_fault, gap) is not None, 60.0),
                        "no command on /tesse/drive after the watchdog's fault")
        back = self.back(t_fault, gap)
        with arr.lock:
            before = [v for t, v, _ in arr.drives if t <= t_fault][-1:]
        self.report.update(last_command_before_fault=before,
                           uncontrolled_s=round(back - t_fault, 3),
                           uncontrolled_distance_m=round(arr.distance(t_fault, back), 3))
        wait_until(lambda: len(self.rec.odom_between(back, 1e12)) > 5, 10.0)
        odom = self.rec.odom_between(back, back + 1.0)
        self.report["speed_when_control_back"] = round(odom[0][1], 2) if odom else None


if __name__ == "__main__":
    rospy.init_node("drive_watchdog_fault")
    rostest.rosrun("visual_servoing_tesse", "drive_watchdog_fault", DriveWatchdogFault,
                   sys.argv)
