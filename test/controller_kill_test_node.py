#!/usr/bin/env python3
"""rostest: the controller killed mid-approach, on a simulator that keeps the last command.

TESSE executes the last drive command forever; the built-in simulator does too with
``vehicle/keep_last_command=true``. Once the car drives faster than ``~min_speed``, this
node ``rosnode kill``s /parking_controller and asserts, on /tesse/odom and /clock:
the car is at rest (speed below 0.05 m/s) within ``~stop_within`` s of sim time after
the kill, a zero command came right after it (the dying controller's), and the respawned controller
(parking.launch respawns it) parks the car after all (ground truth, 0.46-0.61 m).
"""
import math
import sys
import threading
import time
import unittest

import rosnode
import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry

from visual_servoing_tesse.robot import default_robot

BUMPER = default_robot().vehicle.bumper_offset     # params/robot.yaml, as the launch files pass


class KillTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.speed = None
        self.odom = []          # (sim t, speed)
        self.drives = []        # (sim t, commanded speed)
        self.cone = None
        rospy.Subscriber("/tesse/odom", Odometry, self.on_odom, queue_size=20)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=20)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, self.on_cone,
                         queue_size=5)

    def on_odom(self, msg):
        v = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        with self.lock:
            self.speed = v
            # the simulator's stamp, not this node's clock: under load /clock may reach
            # this node after the first odometry (rospy.get_time() is still 0 then)
            self.odom.append((msg.header.stamp.to_sec(), v))

    def on_drive(self, msg):
        with self.lock:
            self.drives.append((msg.header.stamp.to_sec() or rospy.get_time(), msg.drive.speed))

    def on_cone(self, msg):
        with self.lock:
            self.cone = (msg.point.x, msg.point.y)

    def wait(self, what, cond, wall=60.0):
        w0 = time.time()
        while not rospy.is_shutdown() and time.time() - w0 < wall:
            with self.lock:
                if cond():
                    return True
            time.sleep(0.02)
        self.fail(f"timed out waiting for {what}")

    def test_kill_stops_the_car(self):
        min_speed = float(rospy.get_param("~min_speed", 1.0))
        stop_within = float(rospy.get_param("~stop_within", 0.5))
        self.wait(f"the car faster than {min_speed} m/s",
                  lambda: self.speed is not None and self.speed > min_speed)
        self.wait("this node's clock", lambda: rospy.get_time() > 0.0)
        with self.lock:
            t_kill = max(rospy.get_time(), self.odom[-1][0])
        ok, fail = rosnode.kill_nodes(["/parking_controller"])
        self.assertEqual(fail, [], f"rosnode kill failed: {fail}")
        self.wait("the car at rest", lambda: self.odom and self.odom[-1][1] < 0.05
                  and self.odom[-1][0] > t_kill)
        with self.lock:
            stopped = next(t for t, v in self.odom if t > t_kill and v < 0.05)
            after = [v for t, v in self.drives if t >= t_kill]
            before = [v for t, v in self.drives if t < t_kill][-3:]
        rospy.loginfo("controller_kill_test: at rest %.2f s (sim) after the kill; last commands "
                      "before it %s, first after it %s", stopped - t_kill, before, after[:3])
        # (a tick already under way when the kill arrived may still publish once)
        self.assertIn(0.0, after[:3], f"no zero command right after the kill: {after[:3]}")
        self.assertLessEqual(stopped - t_kill, stop_within,
                             f"at rest only {stopped - t_kill:.2f} s after the kill")
        # the respawned controller parks the car
        settle = {"since": None}

        def parked():
            if self.cone is None or not self.odom or not self.drives:
                return False
            if self.odom[-1][1] < 0.05 and self.drives[-1][1] == 0.0 and \
                    self.drives[-1][0] > t_kill + 3.0:
                settle["since"] = settle["since"] or time.time()
                return time.time() - settle["since"] > 1.5
            settle["since"] = None
            return False
        self.wait("the respawned controller to park", parked, wall=90.0)
        with self.lock:
            gap = math.hypot(*self.cone) - BUMPER
            bearing = math.degrees(math.atan2(self.cone[1], self.cone[0]))
        rospy.loginfo("controller_kill_test: parked after the respawn: gap %.3f m, bearing "
                      "%.2f deg", gap, bearing)
        self.assertTrue(0.46 <= gap <= 0.61, f"gap {gap:.3f} m")
        self.assertLessEqual(abs(bearing), 5.0)


if __name__ == "__main__":
    rospy.init_node("controller_kill_test")
    rostest.rosrun("visual_servoing_tesse", "controller_kill", KillTest, sys.argv)
