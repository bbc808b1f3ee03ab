#!/usr/bin/env python3
"""parking_controller: park in front of the cone, or follow the lane's lookahead point.

Subscribes ``cone_stamped_topic`` (geometry_msgs/PointStamped in base_link_gt from
homography_node: the cone, or the lane's lookahead point; its header stamp is the
image's, so the tracker looks the car's pose up at the moment the image was taken),
``odometry_topic`` (nav_msgs/Odometry, kept by its own stamps) and the mode's heartbeat
(``cone_heartbeat_topic`` parking, ``lane_heartbeat_topic`` line_follow; std_msgs/Header,
one per camera frame the detector could use, stamped with the image: only those keep the
camera watchdog alive, so rejected or garbage frames stop the car like an outage).
The course's topics are enough (issue #23, docs/safety.md): while no stamped target was
ever seen (or is published) the target is ``cone_topic`` (/relative_cone, cone_location, no
header: a student's or the skeleton's converter), dated by its arrival; while no
heartbeat was ever seen the camera watchdog counts the arrivals of the camera's image
topic (``image_topic``, subscribed as rospy.AnyMsg: nothing deserialised).
Publishes ``drive_topic`` (ackermann_msgs/AckermannDriveStamped; with ``drive_watchdog``
true, as the launch files set it, ``controller_drive_topic``, which drive_watchdog.py
forwards to ``drive_topic`` or zeroes when the commands stop) from a steady
rospy.Timer at ``rate`` and ``parking_error_topic`` (visual_servoing_tesse/parking_error) on
every tick with a target, for rqt_plot, and ``phase_topic`` (std_msgs/String, latched: the
control law's phase, idle / search / approach / backup / turn / parked, or paused, on
every change) and ``~reaction_time`` (std_msgs/Float32 [s], every tick: the envelope's
measured reaction time, for rqt_plot). dynamic_reconfigure ``enabled`` false pauses the
node: the car is stopped and the drive topic released (``set_enabled``); true resumes.

Everything else is ``control.controller.Controller``, under the safety envelope of
``control.safety``. Private params: params/parking.yaml (mode line_follow: plus
params/line_follower.yaml) and the topic names (params/params_tesse.yaml,
params/topics.yaml), the robot (params/robot.yaml: the car, the cone) in ``~robot``;
numeric ones live via dynamic_reconfigure (cfg/Parking.cfg),
except the robot's facts, and never below the safety floors or against the
cross-parameter rules: a refused change is logged and shown in ``refused``
(``dynparam get``).

Safe exits: zero speed is published at start-up, on shutdown (Ctrl-C, rosnode kill,
roslaunch stop) and on a fatal error in the control tick; the latter also ends the
process (exit 1) so roslaunch respawns it rather than leave a live, silent node. Sim
time going backwards (a restarted simulator, a looping bag) restarts the controller's
state with one warning.
In mode line_follow /parking_error holds the lookahead point's offsets; the controller's
estimate of the car's own distance to the lane line goes on ``cross_track_topic``
(std_msgs/Float32 [m], + = left of the line; control.line_errors), to plot against
the simulator's /tesse_sim/ground_truth/cross_track_error. Start-up waits and a lane's
end are logged at INFO once; WARN means a problem.
"""
import math
import os
import sys
import threading
import time
import traceback

import rospy
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped, Vector3
from nav_msgs.msg import Odometry
from std_msgs.msg import Float32, Header, String

from visual_servoing_tesse.clock_skew import ClockSkew
from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import controller_params
from visual_servoing_tesse.geometry.pose import odometry_pose
from visual_servoing_tesse.msg import cone_location, parking_error
from visual_servoing_tesse.ros_image import serialized_stamp
from visual_servoing_tesse.ros_node import run_node, shutting_down

#: [s] a stamp this far ahead of this node's clock is still fresh (this node's /clock trails
#: the simulator's by a tick or so)
STAMP_AHEAD = 0.1
LANE_END_AFTER = 2.0   # [s] no lane line this long (car stopped): the lane has ended


def ground_contact_to_centre(x: float, y: float, r_base: float):
    """The course's /relative_cone is the cone's ground contact (the pixel where it meets
    the ground, through the homography): its centre lies ``r_base`` farther along the ray."""
    r = math.hypot(x, y)
    if not (math.isfinite(r) and r > 1e-6):
        return x, y
    k = (r + r_base) / r
    return x * k, y * k


class ParkingControllerNode:
    def __init__(self):
        # (dynamic_reconfigure writes its string "refused" into ~ too: a respawned node sees it)
        self.params = controller_params(rospy.get_param("~"), where=rospy.get_name(),
                                        ignore=("refused", "enabled"))
        self.start_params = self.params
        node = self.params.node
        self.lock = threading.Lock()
        self.skew = ClockSkew()     # learned from the heartbeats' (the images') stamps
        self.controller = Controller(self.params)
        self.last_phase = None
        self.stopping = False       # stop_car ran: no more ticks
        self.enabled = True         # dynamic_reconfigure ``enabled``: false = paused
        self.drive_lock = threading.Lock()   # the drive publisher is swapped while pausing
        self.name = rospy.get_name()
        self.drive_pub = rospy.Publisher(node.command_topic, AckermannDriveStamped,
                                         queue_size=1)
        self.error_pub = rospy.Publisher(node.error_topic, parking_error, queue_size=10)
        # Latched: a dashboard or `rostopic echo` that comes later still gets the current phase.
        self.phase_pub = rospy.Publisher(node.phase_topic, String, queue_size=1, latch=True)
        # the envelope's measured reaction time [s] each tick, for rqt_plot (issue #22)
        self.reaction_pub = rospy.Publisher("~reaction_time", Float32, queue_size=10)
        rospy.on_shutdown(self.stop_car)
        self.target_sub = rospy.Subscriber(node.target_topic, PointStamped, self.on_target,
                                           queue_size=1)
        # The course's contract (issue #23): /relative_cone (no header) drives while no
        # stamped target arrives, and the image topic's own arrivals are the camera
        # watchdog while no heartbeat was ever seen; ours win when present.
        self.stamped_seen = False
        self.last_course = None     # the last /relative_cone point (x, y) [m]
        self.controller.hold_hidden = True      # until our heartbeat and stamped target
        self.heartbeat_seen = False
        rospy.Subscriber(node.cone_topic, cone_location, self.on_course_target, queue_size=1)
        self.image_sub = rospy.Subscriber(node.image_topic, rospy.AnyMsg, self.on_image,
                                          queue_size=1, buff_size=2 ** 24)
        self.cross_track_pub = None
        if node.mode == "line_follow":
            self.cross_track_pub = rospy.Publisher(node.cross_track_topic, Float32, queue_size=10)
        self.seen = {"image": False, "target": False}   # start-up waits log at INFO, once
        self.stop_logged = None
        self.lane_lost_at = None
        rospy.Subscriber(node.odometry_topic, Odometry, self.on_odom, queue_size=5)
        rospy.Subscriber(node.heartbeat_topic, Header, self.on_heartbeat, queue_size=5)
        if node.cone_size_topic:
            rospy.Subscriber(node.cone_size_topic, Vector3, self.on_cone_size, queue_size=1)
        self.reconfigure = self._start_reconfigure()
        with self.drive_lock:
            if self.enabled:            # (a paused one already did, and released the topic)
                self.publish_drive(0.0, 0.0)    # a respawned controller starts by stopping
        # reset=True: a clock that jumps back (restarted simulator) must not kill the timer
        self.timer = rospy.Timer(rospy.Duration(1.0 / node.rate), self.tick, reset=True)
        p = self.params
        if node.mode == "line_follow":
            rospy.loginfo("%s: mode line_follow, %.0f Hz, speed %.1f m/s; cross-track "
                          "estimate on %s", self.name, node.rate, p.line.line_speed,
                          node.cross_track_topic)
        else:
            rospy.loginfo("%s: mode %s, %.0f Hz, target: cone %.2f m ahead of the front bumper "
                          "(target_gap), %.2f m from base_link_gt; never nearer than %.2f m to "
                          "the cone, braking at %.1f m/s^2 after at least %.2f s (robot.yaml)",
                          self.name, node.mode, node.rate, p.parking.target_gap,
                          p.target_distance, p.safety.min_clearance, p.safety.max_decel,
                          p.safety.reaction_time)

    # --- live parameters
    def _start_reconfigure(self):
        try:
            from dynamic_reconfigure.server import Server

            from visual_servoing_tesse.cfg import ParkingConfig
        except ImportError as exc:
            rospy.logwarn("%s: dynamic_reconfigure unavailable (%s); params fixed",
                          self.name, exc)
            return None
        return Server(ParkingConfig, self.on_reconfigure)

    def on_reconfigure(self, config, _level):
        if "enabled" in config:
            self.set_enabled(bool(config["enabled"]))
        flat = self.params.as_flat()
        changes = {k: config[k] for k in flat if k in config and config[k] != flat[k]}
        if not changes:
            return config
        try:
            new = self.params.live_change(self.start_params, **changes)
        except ConfigError as exc:
            why = f"{changes} refused: {exc}"
            rospy.logwarn("%s: reconfigure %s", self.name, why)
            for k in changes:
                config[k] = flat[k]
            if "refused" in config:
                config["refused"] = why
            return config
        with self.lock:
            self.params = new
            self.controller.set_params(new)
        if "refused" in config:
            config["refused"] = ""
        rospy.loginfo("%s: reconfigured %s", self.name, changes)
        return config

    def set_enabled(self, enabled: bool) -> None:
        """``enabled`` false pauses: one zero command (TESSE keeps the last one), then the
        drive topic is released (the publisher unregistered), so a teleop or the dashboard
        may drive while the node stays up (a kill would only make roslaunch respawn it).
        True takes the car back with a fresh tracker and phase (the car may have moved)."""
        if enabled == self.enabled:
            return
        node = self.params.node
        if enabled:
            with self.lock:
                self.controller.reset()
            with self.drive_lock:
                self.drive_pub = rospy.Publisher(node.command_topic, AckermannDriveStamped,
                                                 queue_size=1)
                self.enabled = True
            rospy.loginfo("%s: enabled: controlling the car again", self.name)
            return
        with self.drive_lock:
            self.enabled = False
            self.publish_drive(0.0, 0.0)
        time.sleep(0.2)                 # the zero leaves from the publisher's queue thread
        with self.drive_lock:
            if not self.enabled:
                self.drive_pub.unregister()
        self.last_phase = "paused"
        self.phase_pub.publish(String("paused"))
        rospy.loginfo("%s: paused (enabled false): car stopped, %s released; resume with "
                      "rosrun dynamic_reconfigure dynparam set %s enabled true", self.name,
                      node.command_topic, self.name)

    # --- inputs: convert and hand over
    def stamp_time(self, stamp, now: float) -> float:
        """When the image behind a message arriving ``now`` with this stamp was taken."""
        node = self.params.node
        t = self.skew.local(stamp.to_sec())
        if not stamp.is_zero() and not self.skew.learning and \
                -STAMP_AHEAD <= now - t <= node.max_stamp_age:
            return t
        return now - node.measurement_latency

    def plausible(self, x: float, y: float, topic: str) -> bool:
        """The controller's plausibility check, with a throttled warning when it drops."""
        if self.controller.plausible(x, y):
            return True
        rospy.logwarn_throttle(
            2.0, f"{self.name}: absurd target ({x:.3g}, {y:.3g}) m on {topic} dropped "
            f"(non-finite or beyond max_cone_range {self.params.safety.max_cone_range:g} m)")
        return False

    def on_target(self, msg: PointStamped):
        if not self.stamped_seen:
            self.stamped_seen = True
            self.update_hold()
        x, y = float(msg.point.x), float(msg.point.y)
        now = rospy.get_time()
        with self.lock:
            if not self.plausible(x, y, self.params.node.target_topic):
                return
            stamp = msg.header.stamp
            age = now - self.skew.local(stamp.to_sec())
            if not stamp.is_zero() and not self.skew.learning and \
                    not -STAMP_AHEAD <= age <= self.params.node.max_stamp_age:
                # stale (or from the future): dropped, not re-dated as if fresh (issue #22)
                rospy.logwarn_throttle(
                    2.0, f"{self.name}: target {age:.2f} s old on "
                    f"{self.params.node.target_topic} dropped (max_stamp_age "
                    f"{self.params.node.max_stamp_age} s)")
                return
            self.controller.on_target(self.stamp_time(stamp, now), x, y, now=now)

    def update_hold(self) -> None:
        """Our perception (heartbeats and the stamped target) measures a cone under the hood
        from its box; anything else sees ground contacts only: the tracker keeps a cone
        within hidden_range (``Controller.hold_hidden``)."""
        with self.lock:
            self.controller.hold_hidden = not (self.heartbeat_seen and self.stamped_seen)

    def on_course_target(self, msg):
        """The course's /relative_cone (cone_location, no header): used only while no stamped
        target was ever seen and none is published (a student's or the skeleton's homography
        node), dated by its arrival minus measurement_latency. Never both: one measurement
        must not feed the tracker twice. A bit-identical repeat of the last point is the
        skeleton's 10 Hz loop republishing it, not a measurement: dropped (fed at the car's
        new pose it would drag the tracker along with the car)."""
        if self.stamped_seen or self.target_sub.get_num_connections() > 0:
            return
        x, y = float(msg.x_pos), float(msg.y_pos)
        now = rospy.get_time()
        if now <= 0.0:
            return          # no time yet (sim time before the first /clock)
        if (x, y) == self.last_course:
            return          # the skeleton's loop republishing its last point: no measurement
        self.last_course = (x, y)
        if self.params.node.mode == "parking":
            # a course converter maps the cone's ground contact: its centre is a base
            # radius (robot.yaml) farther along the ray
            x, y = ground_contact_to_centre(x, y, self.params.safety.cone_radius)
        with self.lock:
            if not self.plausible(x, y, self.params.node.cone_topic):
                return
            self.controller.on_target(now - self.params.node.measurement_latency, x, y,
                                      now=now)

    def on_image(self, msg):
        """A camera image arrived (rospy.AnyMsg: not deserialised). The camera watchdog's
        input while no heartbeat was ever seen: a student's perception node publishes none,
        and a converter republishing its last point must not keep the car driving after
        the camera stops. Once a heartbeat is seen the images are not watched any more."""
        if self.heartbeat_seen:
            self.image_sub.unregister()
            return
        now = rospy.get_time()
        if now <= 0.0:
            return
        # the image's stamp teaches the clock skew the heartbeats would (a stamped target
        # from our homography_node is then dated by its stamp); never the pixels
        stamp = serialized_stamp(getattr(msg, "_buff", b""))
        if stamp is not None:
            note = self.skew.observe(stamp, now)
            if note:
                rospy.logwarn("%s: %s", self.name, note)
        with self.lock:
            self.controller.on_frame(now)

    def on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        pose, problem = odometry_pose(p.x, p.y, q.x, q.y, q.z, q.w)
        if pose is None:
            rospy.logwarn_throttle(2.0, f"{self.name}: odometry on "
                                   f"{self.params.node.odometry_topic} dropped: {problem}")
            return
        now = rospy.get_time()
        stamp = self.skew.local(msg.header.stamp.to_sec())
        # On the images' clock (their stamps date the measurements) unless it is not ours.
        fresh = not self.skew.learning and \
            -STAMP_AHEAD <= now - stamp <= self.params.node.max_stamp_age
        t = stamp if fresh else now
        with self.lock:
            self.controller.on_odometry(t, pose)

    def on_heartbeat(self, msg: Header):
        if not self.heartbeat_seen:
            self.heartbeat_seen = True      # from now on only heartbeats feed the watchdog
            self.update_hold()
        now = rospy.get_time()
        if now <= 0.0:
            return          # no time yet (sim time before the first /clock): nothing to judge
        if msg.stamp.is_zero():
            # no stamp, no age: it cannot show the frame is fresh (a replayed or unstamped
            # heartbeat would keep the watchdog alive through an outage)
            rospy.logwarn_throttle(10.0, f"{self.name}: camera heartbeat with stamp 0 on "
                                   f"{self.params.node.heartbeat_topic} does not count as a "
                                   "frame (the image's stamp is needed to judge its age)")
            return
        note = self.skew.observe(msg.stamp.to_sec(), now)
        if note:
            rospy.logwarn("%s: %s", self.name, note)
        age = self.skew.age(msg.stamp.to_sec(), now)
        if not -STAMP_AHEAD <= age <= self.params.node.max_stamp_age:
            if self.skew.learning:
                return      # the first frames: skew or staleness is not told apart yet
            rospy.logwarn_throttle(2.0, f"{self.name}: camera frame {age:.2f} s old on "
                                   f"{self.params.node.heartbeat_topic} does not count "
                                   f"(max_stamp_age {self.params.node.max_stamp_age} s)")
            return
        with self.lock:
            self.controller.on_frame(now)

    def on_cone_size(self, msg: Vector3):
        with self.lock:
            before = self.controller.safety.cone_radius
            self.controller.cone_size(float(msg.y))
            after = self.controller.safety.cone_radius
        if after > before:
            rospy.loginfo("%s: the cone's base radius was measured %.3f m (params %.3f m): "
                          "the safety envelope keeps its clearance from that", self.name, after,
                          self.params.safety.cone_radius)

    # --- outputs
    def publish_drive(self, speed: float, steer: float) -> None:
        drive = AckermannDriveStamped()
        drive.header.stamp = rospy.Time.now()
        drive.header.frame_id = self.params.node.frame_id
        drive.drive.speed = speed
        drive.drive.steering_angle = steer
        self.drive_pub.publish(drive)

    def stop_car(self) -> None:
        """Zero speed (TESSE keeps executing the last command): on shutdown and fatal errors.

        The control tick is stopped first (it would override the zero), and the publisher,
        which sends from its own queue thread, is given a moment before teardown.
        """
        self.stopping = True
        timer = getattr(self, "timer", None)
        if timer is not None:
            timer.shutdown()
        try:
            self.publish_drive(0.0, 0.0)
            time.sleep(0.2)
        except Exception:   # noqa: BLE001 - the topic may already be closed
            pass

    # --- the tick
    def tick(self, _event):
        if self.stopping:
            return
        try:
            self._tick()
        except rospy.ROSException:
            if not shutting_down():     # publish to a closed topic at shutdown is expected
                self._fatal()
        except Exception:   # noqa: BLE001 - a dead control thread must not leave a silent node
            self._fatal()

    def _fatal(self):
        _, exc, tb = sys.exc_info()
        where = traceback.extract_tb(tb)[-1]
        rospy.logfatal("%s: control tick failed (%r at %s:%d); stopping the car and exiting "
                       "so roslaunch restarts the node", self.name, exc,
                       os.path.basename(where.filename), where.lineno)
        self.stop_car()
        os._exit(1)

    def _tick(self):
        if not self.enabled:
            return
        now = rospy.get_time()
        with self.lock:
            out = self.controller.step(now)
        with self.drive_lock:
            if not self.enabled:
                return
            self.publish_drive(out.command.speed, out.command.steer)
        self.log_envelope(out)
        if out.errors is not None:
            e = out.errors
            if all(math.isfinite(v) for v in (e.x_error, e.y_error, e.distance_error)):
                self.error_pub.publish(parking_error(e.x_error, e.y_error, e.distance_error))
        if self.cross_track_pub is not None:
            with self.lock:
                cte = self.controller.cross_track(now)
            if cte is not None and math.isfinite(cte):
                self.cross_track_pub.publish(Float32(cte))
        if out.status == "clock_jump":
            self.skew.reset()
            rospy.logwarn("%s: the clock went back (simulator restarted?): tracker, odometry "
                          "and watchdogs restarted", self.name)
        else:
            self.log_status(now, out)
        if out.phase != self.last_phase:
            rospy.loginfo("%s: phase %s", self.name, out.phase)
            self.phase_pub.publish(String(str(out.phase)))
            self.last_phase = out.phase

    def log_envelope(self, out):
        """The envelope's measured reaction time on ~reaction_time; a WARN when it grows
        (slow ticks, old measurements) and when braking weaker than planned is adopted."""
        if math.isfinite(out.reaction_time):
            self.reaction_pub.publish(Float32(out.reaction_time))
        with self.lock:
            note = self.controller.braking.take_note()
            nominal = 1.0 / self.params.node.rate + self.params.safety.command_hold
        if note:
            rospy.logwarn("%s: %s", self.name, note)
        if out.reaction_time > 1.5 * nominal and out.speed_limit < out.law_speed:
            rospy.logwarn_throttle(5.0, f"{self.name}: reaction time {out.reaction_time:.2f} s "
                                   f"(nominal {nominal:.2f} s: slow ticks or old measurements): "
                                   f"the envelope caps the speed at {out.speed_limit:.2f} m/s")

    def log_status(self, now, out):
        """Why the car stands: waiting at start-up and a lane's end are INFO, once; a
        stop after that (cone lost, camera silent, a lane line lost for less than
        LANE_END_AFTER) is a WARN."""
        name, mode = self.name, self.params.node.mode
        if out.status == "ok":
            if self.stop_logged == "lane_end":
                rospy.loginfo("%s: lane line back in view: following again", name)
            elif self.lane_lost_at is not None:
                rospy.logwarn("%s: lost the lane line for %.1f s mid-lane (stopped meanwhile)",
                              name, now - self.lane_lost_at + self.params.node.target_timeout)
            self.seen["image"] = self.seen["target"] = True
            self.stop_logged = self.lane_lost_at = None
            return
        if out.status == "no_image" and not self.seen["image"]:
            if self.stop_logged != "wait_image":
                rospy.loginfo("%s: waiting for the first usable camera frame on %s (or, "
                              "while none has come, an image on %s)", name,
                              self.params.node.heartbeat_topic, self.params.node.image_topic)
                self.stop_logged = "wait_image"
            return
        self.seen["image"] = True
        if out.status == "no_target" and not self.seen["target"]:
            if self.stop_logged != "wait_target":
                rospy.loginfo("%s: waiting for the first %s on %s", name,
                              "lane point" if mode == "line_follow" else "cone",
                              self.params.node.target_topic)
                self.stop_logged = "wait_target"
            return
        if out.status == "no_target" and mode == "line_follow":
            # a short dropout mid-lane is a problem (WARN once it is over); a lane that
            # stays out of view has ended (INFO)
            if self.lane_lost_at is None:
                self.lane_lost_at = now
            if self.stop_logged != "lane_end" and now - self.lane_lost_at >= LANE_END_AFTER:
                rospy.loginfo("%s: lane ended (no lane line in view for %.1f s): stopped "
                              "until one is seen", name,
                              now - self.lane_lost_at + self.params.node.target_timeout)
                self.stop_logged = "lane_end"
            return
        rospy.logwarn_throttle(5.0, f"{name}: stopped: {out.status}")


def main():
    run_node("parking_controller", ParkingControllerNode, startup_errors=(ConfigError,))


if __name__ == "__main__":
    main()
