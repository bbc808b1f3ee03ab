#!/usr/bin/env python3
"""rostest node of drive_watchdog_wiring.test: the watchdog alone (wall time, no simulator).

This node plays the controller on /parking_controller/drive and the car on /tesse/drive:

1. commands at 20 Hz are forwarded unchanged (stamp, speed, steering angle);
2. when they stop, zero speed (steering kept) follows, not before command_hold (robot.yaml,
   0.2 s) after the last one's stamp (how much later is logged: wall time measures the
   machine); zeros, then /drive_watchdog stops publishing /tesse/drive (the master's list);
3. the next command takes the topic back and is forwarded;
4. a NaN command gives zero at once, and so do commands stamped 1 s in the past;
5. SIGINT (rosnode kill) of the watchdog while it forwards: a last zero.
"""
import math
import os
import sys
import threading
import time
import unittest

import rosgraph
import rosnode
import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped

from visual_servoing_tesse.robot import default_robot

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until  # noqa: E402

HOLD = default_robot().safety.command_hold
WATCHDOG = "/drive_watchdog"


class Wiring(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("drive_watchdog_wiring")
        cls.lock = threading.Lock()
        cls.got = []        # (wall arrival, stamp, speed, steer)
        cls.pub = rospy.Publisher("/parking_controller/drive", AckermannDriveStamped,
                                  queue_size=10)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, cls.on_drive, queue_size=100)
        cls.master = rosgraph.Master(rospy.get_name())

    @classmethod
    def on_drive(cls, msg):
        with cls.lock:
            cls.got.append((time.time(), msg.header.stamp.to_sec(), msg.drive.speed,
                            msg.drive.steering_angle))

    def since(self, t):
        with self.lock:
            return [g for g in self.got if g[0] >= t]

    def send(self, speed, steer, age=0.0):
        msg = AckermannDriveStamped()
        msg.header.stamp = rospy.Time.from_sec(time.time() - age)
        msg.drive.speed, msg.drive.steering_angle = speed, steer
        self.pub.publish(msg)
        return msg.header.stamp.to_sec()

    def stream(self, seconds, speed=1.5, steer=0.1, age=0.0):
        end = time.time() + seconds
        stamps = []
        while time.time() < end:
            stamps.append(self.send(speed, steer, age))
            time.sleep(0.05)
        return stamps

    def holds(self):
        pubs = self.master.getSystemState()[0]
        return any(t == "/tesse/drive" and WATCHDOG in nodes for t, nodes in pubs)

    def stream_until(self, cond, timeout, what, speed=1.5, steer=0.1):
        """Commands at 20 Hz until ``cond()`` (at least 1 s): the watchdog advertises
        /tesse/drive anew when it takes the topic, and on a loaded machine this node's
        subscriber connects to it later than the first commands are forwarded."""
        start = time.time()
        stamps = self.stream(1.0, speed, steer)
        while not cond():
            if time.time() - start > timeout:
                self.fail(f"timed out waiting for {what}")
            stamps += self.stream(0.2, speed, steer)
        return stamps

    def wait(self, cond, timeout, what):
        wait_until(cond, timeout, what, step=0.02)

    def test_wiring(self):
        self.wait(lambda: self.pub.get_num_connections() > 0, 30.0, "the watchdog to subscribe")
        self.wait(lambda: not self.holds(), 10.0, "the start-up zeros to end (release)")
        # 1. forwarded unchanged
        t0 = time.time()
        stamps = self.stream_until(
            lambda: self.holds() and len([g for g in self.since(t0) if g[2] != 0.0]) > 5,
            20.0, "the watchdog to take /tesse/drive and forward commands")
        time.sleep(0.05)
        fwd = [g for g in self.since(t0) if g[2] != 0.0]
        self.assertGreater(len(fwd), 5, "commands not forwarded")
        self.assertTrue(all(g[1] in stamps and g[2] == 1.5 and
                            math.isclose(g[3], 0.1, rel_tol=1e-6) for g in fwd), fwd[:3])
        # 2. silence: zero after the hold (not before it), zeros, then released. Wall time,
        # no simulator: how late the zero comes measures this machine, so it is logged, not
        # judged (drive_watchdog_*.test judge it in sim time; test_control_drive_gate.py the
        # release).
        t_last = stamps[-1]
        self.wait(lambda: not self.holds(), 5.0, "/tesse/drive released after the zeros")
        after = self.since(t_last)
        zeros = [g for g in after if g[2] == 0.0]
        self.assertTrue(zeros, "no zero after the commands stopped")
        self.assertGreaterEqual(zeros[0][0] - t_last, HOLD - 0.01,
                                f"zero {zeros[0][0] - t_last:.3f} s after the last command")
        self.assertTrue(all(math.isclose(g[3], 0.1, rel_tol=1e-6) for g in zeros))
        self.assertFalse([g for g in after if g[2] != 0.0 and g[1] > t_last],
                         "a moving command after silence")
        self.assertGreaterEqual(len(zeros), 2, f"{len(zeros)} zero(s) before the release")
        span = zeros[-1][0] - zeros[0][0]
        rospy.loginfo("drive_watchdog_wiring: first zero %.3f s after the last command, "
                      "zeros for %.2f s, then released", zeros[0][0] - t_last, span)
        # 3. the next command takes it back
        t1 = time.time()
        self.stream_until(lambda: self.holds() and [g for g in self.since(t1) if g[2] == 1.0],
                          20.0, "the watchdog to take /tesse/drive back and forward again",
                          speed=1.0, steer=0.0)
        # 4. NaN -> zero at once; stale stamps -> zero while they keep coming
        t2 = time.time()
        self.send(math.nan, 0.0)

        def after_nan():       # (a 1.0 command sent before t2 may arrive after it)
            return [g for g in self.since(t2) if not (g[2] == 1.0 and g[1] < t2)]
        self.wait(after_nan, 5.0, "anything after a NaN command")
        got = after_nan()
        self.assertTrue(got and got[0][2] == 0.0 and all(math.isfinite(g[2]) for g in got), got)
        self.stream(0.3, speed=1.0, steer=0.0)
        t3 = time.time()
        self.stream(1.0, speed=2.0, steer=0.0, age=1.0)
        # (a fresh 1.0 command sent before t3 may arrive after it)
        got = [g for g in self.since(t3) if not (g[2] == 1.0 and g[1] < t3)]
        self.assertTrue(got, "nothing sent for stale commands")
        self.assertTrue(all(g[2] == 0.0 for g in got), [g[2] for g in got][:10])
        self.assertTrue(self.holds(), "released while stale commands keep coming")
        # 5. shutdown while forwarding: a last zero
        streamer = threading.Thread(target=self.stream, args=(2.0, 1.0, 0.0))
        streamer.start()
        time.sleep(0.5)
        t4 = time.time()
        rosnode.kill_nodes([WATCHDOG])      # while commands keep coming
        streamer.join()
        got = self.since(t4)
        self.assertTrue(got and got[-1][2] == 0.0, f"no zero at shutdown: {got[-3:]}")


if __name__ == "__main__":
    rostest.rosrun("visual_servoing_tesse", "drive_watchdog_wiring", Wiring)
