#!/usr/bin/env python3
"""drive_watchdog: between the controller and the vehicle, zero when the commands stop.

TESSE executes the last drive command for ever: a controller killed (kill -9), frozen
(SIGSTOP) or starved would leave the car driving. This node subscribes
``controller_drive_topic`` (params/topics.yaml, /parking_controller/drive) and publishes
ackermann_msgs/AckermannDriveStamped on ``drive_topic`` (the vehicle's: params_tesse.yaml's
/tesse/drive, or racecar.yaml's). Fresh commands are forwarded as they arrive; zero speed
goes out when none arrived for the robot's ``safety.command_hold`` (params/robot.yaml,
0.2 s), when the newest one's stamp is that old, or at once for a non-finite command
(``control.drive_gate.DriveGate``). After ``release_after`` s of zeros with no command the
drive topic is released (unregistered at the master, ``ros.node.ReleasablePublisher``), so
a teleop or the dashboard may drive (they yield to this node while it is listed); the next
command takes it back.

The check runs on a rospy.Timer at ``rate`` on ROS time (sim time under /use_sim_time: the
car moves in sim time). No parameter switches it off while running (no
dynamic_reconfigure); the timeout is the robot's fact, not this node's. On shutdown
(SIGINT, rosnode kill) it sends zero if it holds the topic. launch/parking_controller.launch
starts it with respawn: a new one starts by sending zeros for ``release_after``.
"""
import os
import sys
import threading
import time

import rospy
from ackermann_msgs.msg import AckermannDriveStamped

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.drive_gate import (FRESH, RELEASED, START, STOPPING, TIMEOUT,
                                                   watchdog_setup)
from visual_servoing_tesse.ros.msgs import drive_msg
from visual_servoing_tesse.ros.node import ReleasablePublisher, guard_timer, run_node
from visual_servoing_tesse.throttle import KeyedThrottle


LOG_EVERY = 2.0    # [s] at most one log line of each kind this often


class DriveWatchdogNode:
    def __init__(self):
        self.name = rospy.get_name()
        self.setup = setup = watchdog_setup(rospy.get_param("~", {}), where=self.name)
        self.gate = setup.gate()
        self.lock = threading.Lock()
        self.frame_id = ""               # the last forwarded command's, for the zeros
        self.pub = ReleasablePublisher(setup.output_topic, AckermannDriveStamped, queue_size=5)
        self.last_reason = START
        self.last_speed = 0.0            # [m/s] the last forwarded command's
        self.throttle = KeyedThrottle(LOG_EVERY)
        rospy.on_shutdown(self.stop)
        rospy.Subscriber(setup.input_topic, AckermannDriveStamped, self.on_command,
                         queue_size=1)
        # reset=True: a clock that jumps back (restarted simulator) must not kill the timer
        self.timer = rospy.Timer(rospy.Duration(1.0 / setup.params.rate), self.tick, reset=True)
        rospy.loginfo("%s: %s -> %s; zero speed %.2f s after the last command "
                      "(robot.yaml safety.command_hold), checked at %.0f Hz; the topic "
                      "released after %.2f s of zeros", self.name, setup.input_topic,
                      setup.output_topic, setup.timeout, setup.params.rate,
                      setup.params.release_after)

    # --- the vehicle's topic, held or released (under self.lock)
    def _engage(self):
        self.pub.take()

    def _release(self):
        self.pub.release()

    def _send(self, command, stamp=None):
        self.pub.publish(drive_msg(command.speed, command.steer, self.frame_id, stamp))

    # --- callbacks
    def on_command(self, msg):
        now = rospy.get_time()
        if now <= 0.0:
            return              # sim time before the first /clock: nothing to judge
        with self.lock:
            d = msg.drive
            decision = self.gate.on_command(now, msg.header.stamp.to_sec(), float(d.speed),
                                            float(d.steering_angle))
            if decision.command is None:
                return
            self._engage()
            if decision.reason == FRESH:
                self.frame_id = msg.header.frame_id
                self.last_speed = decision.command.speed
                self.pub.publish(msg)       # as it came: its stamp, all its fields
            else:
                self._send(decision.command)
            self._note(decision.reason, now)

    def tick(self, _event):
        now = rospy.get_time()
        if now <= 0.0:
            return              # sim time before the first /clock: nothing to judge
        guard_timer(lambda: self._check(now), self._fatal)

    def _check(self, now: float) -> None:
        with self.lock:
            decision = self.gate.on_tick(now)
            if decision.command is not None:
                self._engage()
                self._send(decision.command)
            elif not decision.engaged:
                self._release()
            self._note(decision.reason, now)

    def _fatal(self):
        """The check itself failed: a zero if possible, then exit so roslaunch respawns a
        watchdog that checks (rospy's Timer thread would die and leave it forwarding)."""
        rospy.logfatal("%s: the timeout check failed (%r); sending zero and exiting so "
                       "roslaunch restarts the node", self.name, sys.exc_info()[1])
        self.stop()
        os._exit(1)

    def _note(self, reason, now):
        """One log line per change of what the node does, at most one per LOG_EVERY s
        (wall) of each kind: commands that flip between fresh and stale must not flood
        the log, nor one kind hide another. Under self.lock."""
        if reason == self.last_reason or reason in (STOPPING, START):
            return
        before, self.last_reason = self.last_reason, reason
        quiet = reason == TIMEOUT and before == FRESH and self.last_speed == 0.0
        kind = "quiet" if quiet else reason
        if not self.throttle.due(kind, time.monotonic()):
            return
        topic = self.setup.output_topic
        if reason == FRESH:
            rospy.loginfo("%s: forwarding %s to %s", self.name, self.setup.input_topic, topic)
        elif reason == RELEASED:
            rospy.loginfo("%s: no command, zeros sent for %.2f s: %s released (a teleop may "
                          "drive)", self.name, self.setup.params.release_after, topic)
        elif quiet:
            rospy.loginfo("%s: the controller went quiet after a stop command (paused or "
                          "shut down?): zero speed on %s", self.name, topic)
        else:
            rospy.logwarn("%s: %s: zero speed on %s", self.name, _WHY.get(reason, reason),
                          topic)

    def stop(self):
        """Shutdown: a last zero if the topic is ours, nothing forwarded after it."""
        try:
            with self.lock:
                decision = self.gate.stop()
                if decision.command is not None and self.pub.held:
                    self._send(decision.command)
            time.sleep(0.2)     # the zero leaves from the publisher's queue thread
        except Exception:   # noqa: BLE001 - the topic may already be closed
            pass


_WHY = {"timeout": "no controller command within the command hold",
        "stale": "the controller's commands are stamped too long ago",
        "ahead": "the controller's commands are stamped ahead of this node's clock",
        "non_finite": "non-finite controller command",
        "clock_jump": "the clock went back (simulator restarted?)"}


def main():
    run_node("drive_watchdog", DriveWatchdogNode, startup_errors=(ConfigError,))


if __name__ == "__main__":
    main()
