#!/usr/bin/env python3
"""parking_controller: park in front of the cone, or follow the lane's lookahead point.

Inputs go through ``control.inputs.ControllerInputs``; a steady rospy.Timer steps
``control.controller.Controller``, publishes the drive command and the diagnostics, and
``control.status_log.StatusLog`` says why the car stands. Topics, params, live params,
pausing and the safe exits: docs/architecture.md ("parking_controller"), docs/safety.md.
"""
import contextlib
import math
import os
import sys
import threading
import time
import traceback

import rospy
from geometry_msgs.msg import PointStamped, Vector3
from nav_msgs.msg import Odometry
from std_msgs.msg import Float32, Header, String

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.command import Status
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.inputs import ControllerInputs
from visual_servoing_tesse.control.params import controller_params, reconfigured
from visual_servoing_tesse.control.status_log import StatusLog
from visual_servoing_tesse.msg import cone_location, parking_error
from visual_servoing_tesse.ros.image import serialized_stamp
from visual_servoing_tesse.ros.msgs import DriveTopic, odometry_to_pose
from visual_servoing_tesse.ros.node import (RosLog, guard_timer, parking_reconfigure_server,
                                           run_node)


class ParkingControllerNode:
    def __init__(self):
        # (dynamic_reconfigure writes its string "refused" into ~ too: a respawned node sees it)
        self.params = self.start_params = controller_params(
            rospy.get_param("~"), where=rospy.get_name(), ignore=("refused", "enabled"))
        node, topics = self.params.node, self.params.node.topics
        self.name = rospy.get_name()
        self.lock = threading.Lock()
        self.controller = Controller(self.params)
        mode = self.controller.mode     # control.modes: what the mode does differently
        log = RosLog()
        self.inputs = ControllerInputs(self.controller, self.params, log, self.name, self.lock)
        self.status_log = StatusLog(self.name, log, mode)
        self.last_phase, self.stopping = None, False    # stopping: stop_car ran, no more ticks
        # dynamic_reconfigure ``enabled`` false releases it (paused)
        self.drive = DriveTopic(node.command_topic, node.frame_id)
        self.error_pub = rospy.Publisher(node.error_topic, parking_error, queue_size=10)
        # latched: a dashboard or `rostopic echo` that comes later gets the current phase
        self.phase_pub = rospy.Publisher(topics.phase_topic, String, queue_size=1, latch=True)
        self.reaction_pub = rospy.Publisher("~reaction_time", Float32, queue_size=10)
        self.cross_track_pub = (rospy.Publisher(topics.cross_track_topic, Float32, queue_size=10)
                                if mode.follows_lane else None)
        rospy.on_shutdown(self.stop_car)
        self.target_sub = rospy.Subscriber(node.target_topic, PointStamped, self.on_target,
                                           queue_size=1)
        # the course's contract (issue #23): /relative_cone and the images; ours win
        rospy.Subscriber(topics.cone_topic, cone_location, self.on_course_target, queue_size=1)
        self.image_sub = rospy.Subscriber(node.image_topic, rospy.AnyMsg, self.on_image,
                                          queue_size=1, buff_size=2 ** 24)
        source = topics.lane_line_topic if mode.follows_lane else topics.cone_px_topic
        if source:
            rospy.Subscriber(source, rospy.AnyMsg, self.on_course_source, queue_size=5)
        rospy.Subscriber(topics.odometry_topic, Odometry, self.on_odom, queue_size=5)
        rospy.Subscriber(node.heartbeat_topic, Header, self.on_heartbeat, queue_size=5)
        if topics.cone_size_topic:
            rospy.Subscriber(topics.cone_size_topic, Vector3, self.on_cone_size, queue_size=1)
        self.reconfigure = parking_reconfigure_server(self.name, self.on_reconfigure)
        # a respawned controller starts by stopping (a paused one already did, and released)
        self.drive.publish(0.0, 0.0)
        # reset=True: a clock that jumps back (restarted simulator) must not kill the timer
        self.timer = rospy.Timer(rospy.Duration(1.0 / node.rate), self.tick, reset=True)
        pub = self.cross_track_pub
        rospy.loginfo("%s: %s%s", self.name, mode.start_line(self.params),
                      f"; cross-track estimate on {pub.resolved_name}" if pub else "")

    # --- live parameters
    def on_reconfigure(self, config, _level):
        if "enabled" in config:
            self.set_enabled(bool(config["enabled"]))
        new, changes, why = reconfigured(self.params, self.start_params, config)
        if why is not None:
            rospy.logwarn("%s: reconfigure %s", self.name, why)
        elif new is not None:
            with self.lock:
                self.params = new
                self.controller.set_params(new)
                self.inputs.set_params(new)
            rospy.loginfo("%s: reconfigured %s", self.name, changes)
        return config

    def set_enabled(self, enabled: bool) -> None:
        """False pauses: a zero, then the drive topic released (a teleop or the dashboard may
        drive; a kill would respawn the node); true takes it back with a fresh tracker."""
        if enabled == self.drive.enabled:
            return
        if enabled:
            with self.lock:
                self.controller.reset()
            self.drive.take()
            rospy.loginfo("%s: enabled: controlling the car again", self.name)
            return
        self.drive.release()
        self.last_phase = "paused"
        self.phase_pub.publish(String("paused"))
        rospy.loginfo("%s: paused (enabled false): car stopped, %s released; resume with "
                      "rosrun dynamic_reconfigure dynparam set %s enabled true", self.name,
                      self.drive.topic, self.name)

    # --- inputs: convert and hand over (control.inputs)
    def on_target(self, msg: PointStamped):
        self.inputs.target(float(msg.point.x), float(msg.point.y), msg.header.stamp.to_sec(),
                           rospy.get_time())

    def on_course_target(self, msg):
        self.inputs.course_target(float(msg.x_pos), float(msg.y_pos), rospy.get_time(),
                                  self.target_sub.get_num_connections() > 0)

    def on_course_source(self, msg):    # rospy.AnyMsg: only the header's stamp is read
        self.inputs.course_source(serialized_stamp(msg._buff) or 0.0, rospy.get_time())

    def on_image(self, msg):
        """A camera image (rospy.AnyMsg: not deserialised; only its stamp is read)."""
        stamp = serialized_stamp(getattr(msg, "_buff", b""))
        if not self.inputs.image(stamp, rospy.get_time()):
            self.image_sub.unregister()     # heartbeats arrive: images not watched

    def on_odom(self, msg):
        pose, problem = odometry_to_pose(msg)
        self.inputs.odometry(pose, problem, msg.header.stamp.to_sec(), rospy.get_time())

    def on_heartbeat(self, msg: Header):
        self.inputs.heartbeat(msg.stamp.to_sec(), rospy.get_time())

    def on_cone_size(self, msg: Vector3):
        self.inputs.cone_size(float(msg.y))

    def stop_car(self) -> None:
        """Zero speed (TESSE keeps the last command) on shutdown and fatal errors: the tick
        stopped first (it would override the zero), the zero given time to leave."""
        self.stopping = True
        if getattr(self, "timer", None) is not None:
            self.timer.shutdown()
        with contextlib.suppress(Exception):    # the topic may already be closed
            self.drive.publish(0.0, 0.0)
            time.sleep(0.2)

    def tick(self, _event):
        if not self.stopping:
            guard_timer(self._tick, self._fatal)

    def _fatal(self):   # the tick failed: stop, exit 1 (roslaunch respawns the node)
        _, exc, tb = sys.exc_info()
        where = traceback.extract_tb(tb)[-1]
        rospy.logfatal("%s: control tick failed (%r at %s:%d); stopping the car and exiting "
                       "so roslaunch restarts the node", self.name, exc,
                       os.path.basename(where.filename), where.lineno)
        self.stop_car()
        os._exit(1)

    def _tick(self):
        if not self.drive.enabled:
            return
        now = rospy.get_time()
        with self.lock:
            out = self.controller.step(now)
            note = self.controller.braking.take_note()
            cte = self.controller.cross_track(now) if self.cross_track_pub else None
        if not self.drive.publish(out.command.speed, out.command.steer):
            return      # paused meanwhile
        if math.isfinite(out.reaction_time):
            self.reaction_pub.publish(Float32(out.reaction_time))
        node = self.params.node
        self.status_log.envelope(out, note, 1.0 / node.rate + self.params.safety.command_hold)
        e = out.errors
        if e is not None and all(map(math.isfinite, (e.x_error, e.y_error, e.distance_error))):
            self.error_pub.publish(parking_error(e.x_error, e.y_error, e.distance_error))
        if cte is not None and math.isfinite(cte):
            self.cross_track_pub.publish(Float32(cte))
        if out.status == Status.CLOCK_JUMP:
            self.inputs.clock_jump()
            rospy.logwarn("%s: the clock went back (simulator restarted?): tracker, odometry "
                          "and watchdogs restarted", self.name)
        else:
            self.status_log.status(now, out.status, node)
        if out.phase != self.last_phase:
            rospy.loginfo("%s: phase %s", self.name, out.phase)
            self.phase_pub.publish(String(str(out.phase)))
            self.last_phase = out.phase


def main():
    run_node("parking_controller", ParkingControllerNode, startup_errors=(ConfigError,))


if __name__ == "__main__":
    main()
