#!/usr/bin/env python3
"""parking_controller: park in front of the cone, or follow the lane's lookahead point.

Subscribes ``cone_topic`` (visual_servoing_tesse/cone_location, base_link_gt),
``odometry_topic`` (nav_msgs/Odometry) and ``image_topic`` (only the arrival times of
well-formed images: the wire bytes' layout is checked, the pixels never deserialised;
a malformed frame is no image for the watchdog); publishes ``drive_topic``
(ackermann_msgs/AckermannDriveStamped) from a steady rospy.Timer at ``rate`` and ``error_topic``
(visual_servoing_tesse/parking_error) on every tick with a target, for rqt_plot. In mode
line_follow /parking_error holds the lookahead point's offsets; the controller's estimate
of the car's own distance to the lane line goes on ``/line_follow/cross_track_error``
(std_msgs/Float32 [m], + = left of the line; control.line_errors), to plot against
the simulator's /tesse_sim/ground_truth/cross_track_error.
Each /relative_cone is dated by the header stamp of the homography node's input
(``stamp_topic``, /relative_cone_px or /lane_line: the image's stamp, read from the
wire bytes), so the tracker looks the car's pose up at the moment the image was
taken (odometry is kept by its own stamps, on the same clock); without a recent stamp
it assumes ``measurement_latency``.
Everything else is ``control.controller.Controller``. Private params: params/parking.yaml
(mode line_follow: plus params/line_follower.yaml); numeric ones live via
dynamic_reconfigure (cfg/Parking.cfg).
"""
import math
import struct
import threading

import rospy
from ackermann_msgs.msg import AckermannDriveStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Float32

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import controller_params
from visual_servoing_tesse.control.tracker import Pose2D, yaw_from_quaternion
from visual_servoing_tesse.msg import cone_location, parking_error
from visual_servoing_tesse.ros_image import serialized_image_problem
from visual_servoing_tesse.ros_node import quiet_at_shutdown, run_node

CROSS_TRACK_TOPIC = "/line_follow/cross_track_error"
LANE_END_AFTER = 2.0   # [s] no lane line this long (car stopped): the lane has ended


class ParkingControllerNode:
    def __init__(self):
        self.params = controller_params(rospy.get_param("~"), where=rospy.get_name())
        node = self.params.node
        self.lock = threading.Lock()
        self.controller = Controller(self.params)
        self.last_phase = None
        self.drive_pub = rospy.Publisher(node.drive_topic, AckermannDriveStamped, queue_size=1)
        self.error_pub = rospy.Publisher(node.error_topic, parking_error, queue_size=10)
        self.cross_track_pub = None
        if node.mode == "line_follow":
            self.cross_track_pub = rospy.Publisher(CROSS_TRACK_TOPIC, Float32, queue_size=10)
        self.seen = {"image": False, "target": False}   # start-up waits log at INFO, once
        self.stop_logged = None
        self.lane_lost_at = None
        rospy.Subscriber(node.cone_topic, cone_location, self.on_cone, queue_size=1)
        rospy.Subscriber(node.odometry_topic, Odometry, self.on_odom, queue_size=5)
        if node.image_topic:
            rospy.Subscriber(node.image_topic, rospy.AnyMsg, self.on_image, queue_size=1,
                             buff_size=2 ** 24)
        self.last_stamp = None
        if node.stamp_topic:
            rospy.Subscriber(node.stamp_topic, rospy.AnyMsg, self.on_stamp, queue_size=5)
        self.reconfigure = self._start_reconfigure()
        self.timer = rospy.Timer(rospy.Duration(1.0 / node.rate), self.tick)
        if node.mode == "line_follow":
            rospy.loginfo("%s: mode line_follow, %.0f Hz, speed %.1f m/s; cross-track "
                          "estimate on %s", rospy.get_name(), node.rate,
                          self.params.line.line_speed, CROSS_TRACK_TOPIC)
        else:
            rospy.loginfo("%s: mode %s, %.0f Hz, target: cone %.2f m ahead of the front bumper "
                          "(target_gap), %.2f m from base_link_gt", rospy.get_name(), node.mode,
                          node.rate, self.params.parking.target_gap,
                          self.params.target_distance)

    def _start_reconfigure(self):
        try:
            from dynamic_reconfigure.server import Server

            from visual_servoing_tesse.cfg import ParkingConfig
        except ImportError as exc:
            rospy.logwarn("%s: dynamic_reconfigure unavailable (%s); params fixed",
                          rospy.get_name(), exc)
            return None
        return Server(ParkingConfig, self.on_reconfigure)

    def on_reconfigure(self, config, _level):
        flat = self.params.as_flat()
        changes = {k: config[k] for k in flat if k in config and config[k] != flat[k]}
        if not changes:
            return config
        try:
            new = self.params.replace(**changes)
        except ConfigError as exc:
            rospy.logerr("%s: reconfigure rejected: %s", rospy.get_name(), exc)
            for k in changes:
                config[k] = flat[k]
            return config
        with self.lock:
            self.params = new
            self.controller.set_params(new)
        rospy.loginfo("%s: reconfigured %s", rospy.get_name(), changes)
        return config

    # --- inputs: convert and hand over
    def on_stamp(self, msg):
        """Header stamp of a stamped message, from its wire bytes (seq, secs, nsecs first)."""
        try:
            secs, nsecs = struct.unpack_from("<II", msg._buff, 4)
        except (struct.error, TypeError, AttributeError):
            return
        with self.lock:
            self.last_stamp = secs + 1e-9 * nsecs

    def measurement_time(self, now: float) -> float:
        """When the image behind a measurement arriving ``now`` was taken."""
        node = self.params.node
        stamp = self.last_stamp
        if stamp is not None and 0.0 <= now - stamp <= node.max_stamp_age:
            return stamp
        return now - node.measurement_latency

    def on_cone(self, msg):
        x, y = float(msg.x_pos), float(msg.y_pos)
        if not (math.isfinite(x) and math.isfinite(y)):
            rospy.logwarn_throttle(2.0, "%s: non-finite cone location (%s, %s) on %s dropped",
                                   rospy.get_name(), x, y, self.params.node.cone_topic)
            return
        now = rospy.get_time()
        with self.lock:
            t = self.measurement_time(now)
            self.controller.on_target(t, x, y)

    def on_odom(self, msg):
        p, q = msg.pose.pose.position, msg.pose.pose.orientation
        pose = Pose2D(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w))
        if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.yaw)):
            return
        now = rospy.get_time()
        stamp = msg.header.stamp.to_sec()
        # On the images' clock (their stamps date the measurements) unless it is not ours.
        t = stamp if 0.0 <= now - stamp <= self.params.node.max_stamp_age else now
        with self.lock:
            self.controller.on_odometry(t, pose)

    def on_image(self, msg):
        buff = getattr(msg, "_buff", None)
        problem = None if buff is None else serialized_image_problem(buff)
        if problem is not None:
            rospy.logwarn_throttle(2.0, "%s: malformed image on %s does not count: %s",
                                   rospy.get_name(), self.params.node.image_topic, problem)
            return
        with self.lock:
            self.controller.on_image(rospy.get_time())

    # --- the tick
    @quiet_at_shutdown   # a tick racing the shutdown must not kill the timer with a traceback
    def tick(self, _event):
        now = rospy.get_time()
        with self.lock:
            out = self.controller.step(now)
        stamp = rospy.Time.now()
        drive = AckermannDriveStamped()
        drive.header.stamp = stamp
        drive.header.frame_id = self.params.node.frame_id
        drive.drive.speed = out.command.speed
        drive.drive.steering_angle = out.command.steer
        self.drive_pub.publish(drive)
        if out.errors is not None:
            e = out.errors
            if all(math.isfinite(v) for v in (e.x_error, e.y_error, e.distance_error)):
                self.error_pub.publish(parking_error(e.x_error, e.y_error, e.distance_error))
        if self.cross_track_pub is not None:
            with self.lock:
                cte = self.controller.cross_track(now)
            if cte is not None and math.isfinite(cte):
                self.cross_track_pub.publish(Float32(cte))
        self.log_status(now, out)
        if out.phase != self.last_phase:
            rospy.loginfo("%s: phase %s", rospy.get_name(), out.phase)
            self.last_phase = out.phase

    def log_status(self, now, out):
        """Why the car stands: waiting at start-up and a lane's end are INFO, once; a
        stop after that (cone lost, camera silent, a lane line lost for less than
        LANE_END_AFTER) is a WARN."""
        name, mode = rospy.get_name(), self.params.node.mode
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
                rospy.loginfo("%s: waiting for the first camera image on %s", name,
                              self.params.node.image_topic)
                self.stop_logged = "wait_image"
            return
        self.seen["image"] = True
        if out.status == "no_target" and not self.seen["target"]:
            if self.stop_logged != "wait_target":
                rospy.loginfo("%s: waiting for the first %s on %s", name,
                              "lane point" if mode == "line_follow" else "cone",
                              self.params.node.cone_topic)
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
