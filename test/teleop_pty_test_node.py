#!/usr/bin/env python3
"""rostest: scripts/teleop.py driven through a pseudo-terminal, as a user types.

1. keys change the published command (w w -> 1.0 m/s, left -> +0.1 rad, an arrow
   escape sequence too), the status line shows it, space stops; q quits: the last
   command is zero and the process exits 0;
2. closing the terminal (EOF on the pty) also sends zero and ends the process;
3. while another node of ``~yield_to`` (this test node) publishes the drive topic, the
   teleop publishes nothing; when it goes away, the teleop resumes with zero.
"""
import os
import pty
import select
import subprocess
import sys
import threading
import time
import unittest

import rospy
import rostest
from catkin.find_in_workspaces import find_in_workspaces
from ackermann_msgs.msg import AckermannDriveStamped

TOPIC = "/tesse/drive"


def teleop_executable() -> str:
    """The devel space's relay of scripts/teleop.py (what rosrun would start)."""
    found = find_in_workspaces(["libexec"], project="visual_servoing_tesse", path="teleop.py",
                               first_match_only=True)
    if not found:
        raise RuntimeError("teleop.py is not in the devel space: build the workspace")
    return found[0]


class Teleop:
    """teleop.py on the slave side of a pty; the test holds the master side."""

    def __init__(self, *args):
        self.master, slave = pty.openpty()
        cmd = [teleop_executable(), "__name:=teleop_under_test", *args]
        self.proc = subprocess.Popen(cmd, stdin=slave, stdout=slave, stderr=slave,
                                     start_new_session=True, close_fds=True)
        os.close(slave)
        self.screen = ""

    def type(self, text: str):
        os.write(self.master, text.encode())

    def read(self, seconds: float = 0.3) -> str:
        end = time.time() + seconds
        while time.time() < end:
            ready, _, _ = select.select([self.master], [], [], 0.05)
            if ready:
                try:
                    self.screen += os.read(self.master, 4096).decode("utf-8", "ignore")
                except OSError:
                    break
        return self.screen

    def close_terminal(self):
        os.close(self.master)
        self.master = None

    def stop(self):
        if self.master is not None:
            os.close(self.master)
            self.master = None
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(5.0)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()


class TeleopPtyTest(unittest.TestCase):
    def setUp(self):
        self.lock = threading.Lock()
        self.msgs = []    # (wall time, speed, steer)
        self.sub = rospy.Subscriber(TOPIC, AckermannDriveStamped, self.on_drive, queue_size=50)
        self.teleop = None

    def tearDown(self):
        if self.teleop is not None:
            self.teleop.stop()
        self.sub.unregister()

    def on_drive(self, msg):
        with self.lock:
            self.msgs.append((time.time(), msg.drive.speed, msg.drive.steering_angle))

    def latest(self):
        with self.lock:
            return self.msgs[-1] if self.msgs else None

    def since(self, t0):
        with self.lock:
            return [m for m in self.msgs if m[0] >= t0]

    def wait_for(self, pred, timeout=10.0, what=""):
        end = time.time() + timeout
        while time.time() < end:
            last = self.latest()
            if last is not None and pred(last):
                return last
            self.teleop.read(0.05)
        self.fail(f"timed out waiting for {what}; last command {self.latest()}, "
                  f"screen tail {self.teleop.screen[-300:]!r}")

    def start(self, *args):
        self.teleop = Teleop(*args)
        self.wait_for(lambda m: m[1] == 0.0 and m[2] == 0.0, 30.0, "the first zero command")

    def test_keys_change_command_and_quit_sends_zero(self):
        self.start()
        self.teleop.type("ww")
        self.wait_for(lambda m: abs(m[1] - 1.0) < 1e-6, what="speed 1.0 after w w")
        self.teleop.type("a")
        self.wait_for(lambda m: abs(m[2] - 0.1) < 1e-6 and abs(m[1] - 1.0) < 1e-6,
                      what="steer +0.1 after a")
        self.teleop.type("\x1b[C\x1b[C")      # right arrow twice
        self.wait_for(lambda m: abs(m[2] + 0.1) < 1e-6, what="steer -0.1 after right right")
        self.assertIn("speed +1.00 m/s", self.teleop.read(0.5))
        self.teleop.type(" ")
        self.wait_for(lambda m: m[1] == 0.0 and m[2] == 0.0, what="zero after space")
        self.teleop.type("\x1b[A")           # up arrow
        self.wait_for(lambda m: abs(m[1] - 0.5) < 1e-6, what="speed 0.5 after up")
        self.teleop.type("q")
        self.assertEqual(self.teleop.proc.wait(15.0), 0)
        time.sleep(0.5)
        last = self.latest()
        self.assertEqual((last[1], last[2]), (0.0, 0.0), "the last command after q is zero")
        self.assertIn("zero command sent", self.teleop.read(0.3))

    def test_terminal_closing_sends_zero(self):
        self.start()
        self.teleop.type("www")
        self.wait_for(lambda m: abs(m[1] - 1.5) < 1e-6, what="speed 1.5")
        self.teleop.close_terminal()
        self.teleop.proc.wait(15.0)
        time.sleep(0.5)
        last = self.latest()
        self.assertEqual((last[1], last[2]), (0.0, 0.0), "the last command is zero")

    def test_yields_while_the_controller_publishes(self):
        me = rospy.get_name()
        self.start(f"_yield_to:=[{me}]")
        self.teleop.type("w")
        self.wait_for(lambda m: abs(m[1] - 0.5) < 1e-6, what="speed 0.5")
        controller = rospy.Publisher(TOPIC, AckermannDriveStamped, queue_size=1)
        time.sleep(3.0)                      # the teleop checks the master once a second
        t0 = time.time()
        self.teleop.read(2.0)
        self.assertEqual(self.since(t0), [], "the teleop published while the controller did")
        self.assertIn("drives: teleop paused", self.teleop.screen)
        controller.unregister()
        last = self.wait_for(lambda m: m[0] > t0 + 2.0, what="the teleop to resume")
        self.assertEqual((last[1], last[2]), (0.0, 0.0), "it resumes with zero, not 0.5 m/s")


if __name__ == "__main__":
    rospy.init_node("teleop_pty_test")
    rostest.rosrun("visual_servoing_tesse", "teleop_pty", TeleopPtyTest, sys.argv)
