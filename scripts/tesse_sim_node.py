#!/usr/bin/env python3
"""Headless TESSE stand-in: the ROS shell around ``visual_servoing_tesse.sim.simulator.Simulator``.

Speaks TESSE's interface:
  publishes  /tesse/seg_cam/rgb/image_raw  sensor_msgs/Image (rgb8, frame left_cam, 20 Hz)
             /tesse/seg_cam/camera_info    sensor_msgs/CameraInfo (same stamps, K from the FOV)
             /tesse/left_cam/rgb/image_raw sensor_msgs/Image, the RGB camera (rgb8, frame left_cam,
                                           the seg image's stamps; rendered only while this
                                           topic has a subscriber; docs/rgb_camera.md)
             /tesse/left_cam/camera_info   sensor_msgs/CameraInfo of the RGB camera (with it)
             /tesse/odom                   nav_msgs/Odometry world -> base_link_gt
             tf world -> base_link_gt; static base_link_gt -> left_cam (optical frame)
  subscribes /tesse/drive                  ackermann_msgs/AckermannDriveStamped (last one holds;
                                           the car brakes after 0.5 s of sim time without one)
             /tesse_sim/camera_enabled     std_msgs/Bool, fault injection: false stops the seg
                                           and RGB images and camera_infos (an outage) while
                                           odometry, tf, physics and ground truth go on;
                                           true resumes them (default on)
and, for scoring and rviz:
             /tesse_sim/ground_truth/cone  geometry_msgs/PointStamped, base_link_gt, image rate
                                           (parking tracks: the cone's centre on the ground)
             /tesse_sim/ground_truth/pose  geometry_msgs/PoseStamped, world, odom rate
             /tesse_sim/ground_truth/lane  nav_msgs/Path, world, latched (line tracks)
             /tesse_sim/ground_truth/cross_track_error  std_msgs/Float32 [m], image rate
             /tesse_sim/markers            visualization_msgs/MarkerArray, latched (car, cone, lane)
             /tesse_sim/real_time_factor   std_msgs/Float32, sim s per wall s, every 2 s
             /clock                        rosgraph_msgs/Clock when /use_sim_time is true

The spawn is the global /track param; params (params/sim.yaml) sit in ~sim, ~camera,
~rgb_camera, ~vehicle and ~ros, the robot (params/robot.yaml: the car, the seg camera's
mount, the cone) in ~robot. Extra node arguments ``section/key=value`` (sim.launch's
``sim_args``) override the first five, e.g. ``sim/rate_factor=5 camera/encoding=bgr8`` or
``rgb_camera/lighting_seed=3``.

Faults of a real TESSE setup, for the tests (and for trying check_tesse.py):
``sim/cone_height=0.45 sim/cone_r_base=0.25`` (a cone other than the params say),
``ros/stamp_offset=-1.5`` (every stamp 1.5 s behind: two machines' clocks apart),
``ros/encoding_label=bgr8`` (rgb8 data labelled bgr8, as a public bridge does),
``vehicle/keep_last_command=true`` (TESSE's way: no command timeout, no brake).

The loop runs on the wall clock (it is the clock master, so no rospy.Timer): step the
physics by 1/physics_rate of sim time, publish what is due, and sleep so that sim time
runs ``rate_factor`` times faster than wall time (0 = as fast as possible). What is due
and how long to sleep: ``sim/schedule.py``; the messages: ``ros/sim_messages.py``; this
file only reads params, publishes, subscribes and runs the loop.
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import math
import sys
import threading
import time

import rospy
import rospy.impl.simtime
import rospy.rostime
import tf2_ros
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped, PoseStamped
from nav_msgs.msg import Odometry, Path
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool, Float32, Header
from visualization_msgs.msg import MarkerArray

from visual_servoing_tesse import config
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.ros.image import numpy_to_image
from visual_servoing_tesse.ros.node import shutting_down
from visual_servoing_tesse.ros import sim_messages as msgs
from visual_servoing_tesse.sim.schedule import Pacer, RateMeter, Schedule
from visual_servoing_tesse.sim.simulator import RosParams, SimParams, Simulator
from visual_servoing_tesse.sim.node_params import read_sim_params
from visual_servoing_tesse.topics import Topics
from visual_servoing_tesse.sim.tracks import make_track


class SimNode:
    def __init__(self):
        params = read_sim_params(rospy.get_param("~", {}), rospy.myargv(sys.argv)[1:])
        self.p: SimParams = params["sim"]
        self.ros: RosParams = params["ros"]
        self.topics: Topics = params["topics"]
        track_name = rospy.get_param("/track", "big_cone_parking")
        seed = None if self.p.seed < 0 else self.p.seed
        labels = load_labels(self.p.csv_path or None)
        track = make_track(track_name, seed=seed, resolution=self.p.raster_resolution)
        robot = params["robot"]
        cone = self.p.cone(robot.cone)
        track.world.set_cone_shape(cone.height, cone.r_base, cone.r_top)
        self.sim = Simulator(track, camera=params["camera"], robot=robot,
                             vehicle_sim=params["vehicle"], rgb_camera=params["rgb_camera"],
                             labels=labels, physics_rate=self.p.physics_rate,
                             start_time=self.p.start_time)
        # Built now (its textures take a moment), not in the loop at the first subscriber.
        rgb = self.sim.rgb_renderer
        self.use_sim_time = bool(rospy.get_param("/use_sim_time", False))
        if not self.use_sim_time and self.p.rate_factor != 1.0:
            rospy.logwarn("tesse_sim: rate_factor %.2f needs /use_sim_time true; running at 1.0",
                          self.p.rate_factor)
            self.p.rate_factor = 1.0
        self.lock = threading.Lock()
        self._set_own_time = None
        if self.use_sim_time:
            # This node is the clock: rather than hearing its own /clock back over TCP (a
            # GIL-bound thread per tick that halves the achievable rate), it sets rospy's time
            # directly each tick, as rospy's own /clock callback would. rospy has no public
            # API for either step (a node that is its own clock master is not a case it
            # foresees): rospy.impl.simtime._clock_sub is the subscription init_node made,
            # rospy.rostime._set_rostime what its callback calls. Both are looked up with
            # getattr, so a rospy without them falls back to hearing /clock (slower, same
            # behaviour).
            sub = getattr(rospy.impl.simtime, "_clock_sub", None)
            setter = getattr(rospy.rostime, "_set_rostime", None)
            if sub is not None and setter is not None:
                sub.unregister()
                self._set_own_time = setter
        t, n = self.ros, self.topics
        self.pub_image = rospy.Publisher(n.seg_cam_topic, Image, queue_size=2)
        self.pub_info = rospy.Publisher(n.seg_cam_info_topic, CameraInfo, queue_size=2)
        self.pub_rgb = rospy.Publisher(n.rgb_cam_topic, Image, queue_size=2)
        self.pub_rgb_info = rospy.Publisher(n.rgb_cam_info_topic, CameraInfo, queue_size=2)
        self.pub_odom = rospy.Publisher(n.odometry_topic, Odometry, queue_size=10)
        self.pub_cone = rospy.Publisher(n.gt_cone_topic, PointStamped, queue_size=10)
        self.pub_pose = rospy.Publisher(n.gt_pose_topic, PoseStamped, queue_size=10)
        self.pub_cte = rospy.Publisher(n.gt_cross_track_topic, Float32, queue_size=10)
        self.pub_lane = rospy.Publisher(n.gt_lane_topic, Path, queue_size=1, latch=True)
        self.pub_markers = rospy.Publisher(n.sim_markers_topic, MarkerArray, queue_size=1,
                                           latch=True)
        self.pub_rtf = rospy.Publisher(n.rtf_topic, Float32, queue_size=1)
        self.pub_clock = rospy.Publisher("/clock", Clock, queue_size=10) if self.use_sim_time \
            else None
        self.tf = tf2_ros.TransformBroadcaster()
        self.static_tf = tf2_ros.StaticTransformBroadcaster()
        rospy.Subscriber(n.drive_topic, AckermannDriveStamped, self.on_drive, queue_size=10)
        self.camera_enabled = True
        rospy.Subscriber(n.camera_enabled_topic, Bool, self.on_camera_enabled, queue_size=10)
        self.info = msgs.camera_info(self.sim.camera, t.camera_frame)
        self.rgb_info = msgs.camera_info(self.sim.rgb_camera, t.camera_frame)
        rospy.loginfo("tesse_sim: track %s%s, start %s, %dx%d %s at %.0f Hz, rate_factor %.2f",
                      track_name, "" if seed is None else f" (seed {seed})", track.start,
                      self.sim.camera.width, self.sim.camera.height, self.sim.encoding,
                      self.p.image_rate, self.p.rate_factor)
        rospy.loginfo("tesse_sim: RGB camera %dx%d on %s, lighting seed %d (%s, %s)",
                      rgb.width, rgb.height, n.rgb_cam_topic, rgb.params.lighting_seed,
                      rgb.lighting.name, rgb.lighting.kind)

    # ------------------------------------------------------------ inputs
    def on_drive(self, msg) -> None:
        speed, steer = float(msg.drive.speed), float(msg.drive.steering_angle)
        if not (math.isfinite(speed) and math.isfinite(steer)):
            rospy.logwarn_throttle(2.0, "tesse_sim: ignoring non-finite drive command "
                                   "(speed=%s, steering_angle=%s)", speed, steer)
            return
        with self.lock:
            self.sim.set_command(speed, steer)

    def on_camera_enabled(self, msg) -> None:
        enabled = bool(msg.data)
        with self.lock:
            changed, self.camera_enabled = enabled != self.camera_enabled, enabled
            now = self.sim.time
        if changed:
            rospy.logwarn("tesse_sim: camera %s at sim time %.2f s (%s)",
                          "back on" if enabled else "OFF: no image, no camera_info", now,
                          self.topics.camera_enabled_topic)

    # ------------------------------------------------------------ messages
    def clock(self) -> rospy.Time:
        """Sim time (what /clock carries)."""
        return rospy.Time.from_sec(self.sim.time)

    def stamp(self) -> rospy.Time:
        """Header stamp of what is published now (``ros/stamp_offset`` added: clock skew)."""
        now = self.sim.time if self.use_sim_time else rospy.get_time()
        return rospy.Time.from_sec(max(1e-3, now + self.ros.stamp_offset))

    def publish_static(self) -> None:
        t, track = self.ros, self.sim.track
        self.static_tf.sendTransform(msgs.camera_transform(self.sim.camera.mount, self.stamp(),
                                                           t.base_frame, t.camera_frame))
        if track.lane is not None:
            self.pub_lane.publish(msgs.lane_path(track.lane, self.stamp(), t.world_frame))
        self.pub_markers.publish(msgs.markers(track.world, self.sim.vehicle_params,
                                              t.world_frame, t.base_frame))

    def publish_odom(self, stamp: rospy.Time) -> None:
        t = self.ros
        odom, tf, pose = msgs.odometry(self.sim.state, self.sim.body_velocity(), stamp,
                                       t.world_frame, t.base_frame)
        self.pub_odom.publish(odom)
        self.tf.sendTransform(tf)
        self.pub_pose.publish(pose)

    def publish_image(self, stamp: rospy.Time) -> None:
        """The seg image and camera_info (unless the camera is off), then the ground truth."""
        t = self.ros
        if self.camera_enabled:
            image = self.sim.render()
            header = Header(stamp=stamp, frame_id=t.camera_frame)
            msg = numpy_to_image(image, self.sim.encoding, header=header)
            if self.ros.encoding_label:
                msg.encoding = self.ros.encoding_label     # fault: a mislabelled image
            self.pub_image.publish(msg)
            self.info.header.stamp = stamp
            self.pub_info.publish(self.info)
            if self.pub_rgb.get_num_connections() > 0:
                rgb = numpy_to_image(self.sim.render_rgb(), "rgb8",
                                     header=Header(stamp=stamp, frame_id=t.camera_frame))
                self.pub_rgb.publish(rgb)
                self.rgb_info.header.stamp = stamp
                self.pub_rgb_info.publish(self.rgb_info)
        cone = self.sim.cone_in_base()
        if cone is not None:
            self.pub_cone.publish(msgs.point_stamped(cone, stamp, t.base_frame))
        if self.sim.track.lane is not None and self.pub_cte.get_num_connections() > 0:
            self.pub_cte.publish(Float32(self.sim.ground_truth().cross_track))

    # ------------------------------------------------------------ loop
    def spin(self) -> None:
        p = self.p
        schedule = Schedule(p.physics_rate, p.image_rate, p.odom_rate, p.clock_rate,
                            start=self.sim.time)
        if self.pub_clock is not None:
            self.pub_clock.publish(Clock(clock=self.clock()))
        self.publish_static()
        wall = time.perf_counter()
        pacer = Pacer(p.rate_factor, wall, self.sim.time)
        meter = RateMeter(wall, self.sim.time)
        while not rospy.is_shutdown():
            with self.lock:
                stamp = self.stamp()
                due = schedule.due(self.sim.time)
                if due.odom:
                    self.publish_odom(stamp)
                if due.image:
                    self.publish_image(stamp)
                self.sim.step(schedule.dt)
            if self._set_own_time is not None:
                self._set_own_time(self.clock())
            if self.pub_clock is not None and schedule.clock_due(self.sim.time):
                self.pub_clock.publish(Clock(clock=self.clock()))
            now = time.perf_counter()
            rtf = meter.update(now, self.sim.time)
            if rtf is not None:
                self.pub_rtf.publish(Float32(rtf))
                rospy.loginfo_throttle(30.0, "tesse_sim: real-time factor %.2f (sim %.1f s)",
                                       rtf, self.sim.time)
            sleep, behind = pacer.wait(now, self.sim.time)
            if sleep > 0:
                time.sleep(sleep)
            elif behind is not None:   # fell behind (slow machine): do not burst to catch up
                rospy.logwarn_throttle(10.0, "tesse_sim: %.2f s behind rate_factor %.2f",
                                       behind, p.rate_factor)


def main() -> None:
    rospy.init_node("tesse_sim")
    try:
        node = SimNode()
    except (config.ConfigError, LabelError, ValueError) as exc:
        rospy.logfatal("tesse_sim: %s", exc)
        raise SystemExit(2) from None
    try:
        node.spin()
    except rospy.ROSException:   # incl. ROSInterruptException; a publish racing the shutdown
        if not shutting_down():
            raise


if __name__ == "__main__":
    main()
