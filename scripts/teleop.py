#!/usr/bin/env python3
"""Keyboard teleop in the terminal: drive the car in the simulator (built-in or TESSE).

    roslaunch visual_servoing_tesse teleop.launch     # or: rosrun visual_servoing_tesse teleop.py

Keys (``visual_servoing_tesse.teleop``): w / up faster, s / down slower (and reverse),
a / left and d / right steer, c centres the steering, space stops, q (or Ctrl-C, Ctrl-D)
quits. One status line shows the current command.

Publishes ackermann_msgs/AckermannDriveStamped on ``~drive_topic`` (/tesse/drive) at
``~rate`` from a rospy.Timer, the same command until a key changes it. When it quits, the
terminal closes (EOF, SIGHUP), it gets SIGTERM or the node is shut down, it sends a zero
command first.

The controller wins: while a node of ``~yield_to`` (default /parking_controller and
/drive_watchdog, which forwards the controller's commands) publishes the drive topic,
the teleop publishes nothing and resets its command to zero
(so stopping the controller never resumes an old teleop command); the status line says
who drives.
"""
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)
import os
import select
import signal
import sys
import termios
import threading
import time
import tty

import rosgraph
import rospy
from ackermann_msgs.msg import AckermannDriveStamped

from visual_servoing_tesse.ros.msgs import drive_msg
from visual_servoing_tesse.teleop import (Command, apply_key, read_terminal_teleop, split_keys,
                                          status_line, yielding_to)
from visual_servoing_tesse.topics import load_topics


class TerminalTeleop:
    def __init__(self, fd: int):
        self.fd = fd
        # teleop.launch loads params_tesse.yaml into ~; rosrun alone: the package's file
        private = dict(rospy.get_param("~", {}))
        private.setdefault("drive_topic", load_topics().drive_topic)
        node, self.p = read_terminal_teleop(private, where=rospy.get_name() + "/")
        self.topic, self.frame_id, self.yield_to = node.drive_topic, node.frame_id, node.yield_to
        self.lock = threading.Lock()
        self.cmd = Command()
        self.driver = None          # the node we yield to, while it publishes
        self.quit = threading.Event()
        self.zero_sent = False
        self.pub = rospy.Publisher(self.topic, AckermannDriveStamped, queue_size=10)
        self.master = rosgraph.Master(rospy.get_name())
        rospy.core.add_preshutdown_hook(lambda _reason: self.send_zero())
        self.timer = rospy.Timer(rospy.Duration(1.0 / self.p.rate), self.tick)
        threading.Thread(target=self.watch_controller, daemon=True).start()

    # --- who drives
    def watch_controller(self):
        while not self.quit.is_set() and not rospy.is_shutdown():
            try:
                pubs = self.master.getSystemState()[0]
                driver = yielding_to(pubs, self.resolved_topic(), self.yield_to)
            except Exception:      # the master is gone or busy: keep the last answer
                driver = self.driver
            with self.lock:
                if driver is not None and self.driver is None:
                    self.cmd = Command()
                self.driver = driver
            self.show()
            self.quit.wait(1.0)

    def resolved_topic(self) -> str:
        return rospy.resolve_name(self.topic)

    # --- output
    def make_msg(self, cmd: Command) -> AckermannDriveStamped:
        return drive_msg(cmd.speed, cmd.steer, self.frame_id)

    def tick(self, _event):
        with self.lock:
            cmd, driver = self.cmd, self.driver
        if driver is None and not self.quit.is_set():
            try:
                self.pub.publish(self.make_msg(cmd))
            except rospy.ROSException:
                pass    # shutting down: send_zero has the last word

    def send_zero(self):
        """Zero speed and steering, a few times, then give the sender thread time."""
        if self.zero_sent:
            return
        self.zero_sent = True
        self.quit.set()
        with self.lock:
            self.cmd = Command()
            driver = self.driver
        if driver is not None:
            return      # the controller drives: not ours to stop
        try:
            for _ in range(3):
                self.pub.publish(self.make_msg(Command()))
                time.sleep(0.05)
        except rospy.ROSException:
            pass

    def show(self):
        with self.lock:
            cmd, driver = self.cmd, self.driver
        note = f"{driver} drives: teleop paused" if driver else ""
        sys.stdout.write("\r" + status_line(cmd, note) + "\x1b[K")
        sys.stdout.flush()

    # --- input
    def run(self):
        pending = ""
        self.show()
        while not self.quit.is_set() and not rospy.is_shutdown():
            ready, _, _ = select.select([self.fd], [], [], 0.1)
            if not ready:
                continue
            try:
                data = os.read(self.fd, 64)
            except OSError:
                data = b""
            if not data:            # EOF: the terminal went away
                break
            keys, pending = split_keys(pending + data.decode("utf-8", "ignore"))
            for key in keys:
                if key == "q":
                    self.quit.set()
                    break
                with self.lock:
                    if self.driver is None:
                        self.cmd, _ = apply_key(self.cmd, key, self.p)
            self.show()
        self.send_zero()
        sys.stdout.write("\r\nteleop: stopped (zero command sent)\r\n")
        sys.stdout.flush()


def main():
    rospy.init_node("teleop", disable_signals=False)
    fd = sys.stdin.fileno()
    if not os.isatty(fd):
        rospy.logfatal("teleop: stdin is not a terminal; run it in a terminal "
                       "(rosrun visual_servoing_tesse teleop.py)")
        raise SystemExit(2)
    try:
        node = TerminalTeleop(fd)
    except (ValueError, TypeError) as exc:
        rospy.logfatal("teleop: cannot start: %s", exc)
        raise SystemExit(2) from None

    def on_signal(_signum, _frame):
        node.quit.set()
    signal.signal(signal.SIGHUP, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    old = termios.tcgetattr(fd)
    try:
        tty.setcbreak(fd)
        attrs = termios.tcgetattr(fd)
        attrs[3] &= ~termios.ISIG        # Ctrl-C arrives as a key: quit with a zero command
        termios.tcsetattr(fd, termios.TCSADRAIN, attrs)
        node.run()
    finally:
        try:
            termios.tcsetattr(fd, termios.TCSADRAIN, old)
        except termios.error:
            pass      # the terminal is gone
    rospy.signal_shutdown("teleop quit")


if __name__ == "__main__":
    main()
