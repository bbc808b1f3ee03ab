#!/usr/bin/env python3
"""dashboard: the lab in a browser, http://127.0.0.1:8080 (roslaunch visual_servoing_tesse
dashboard.launch, or dashboard:=true on parking.launch / line_follower.launch).

The page (``visual_servoing_tesse.dashboard.server``, aiohttp) shows the seg camera with
the overlay (the detector's box and ground point, the lane line, the target), a top-down
view (car and trail, cone estimate, lane line estimate, and the simulator's ground truth
where it publishes it), rqt_plot-like plots (/parking_error and the cross-track error by
default; any numeric field of any published topic on demand), the controller's phase and
the drive command, sliders for the controller's dynamic_reconfigure params, teleop keys and
buttons, and a start/stop button for the controller.

Cost: with no page open it subscribes only the controller's latched ``phase_topic``
(std_msgs/String, a message per phase change) and asks the master who publishes the
drive topic once a second; not even ``/clock`` (ros/dashboard_clock.py: each subscriber
of it costs the simulator a writer thread woken at every tick). A page subscribes /clock and
the small topics (odometry, detections, errors, drive, ground truth); a camera stream
subscribes the preview of the mode's perception node (``~preview_topic``, default topics.yaml's
cone_preview_topic when parking, lane_preview_topic when line following: a JPEG of the
camera already shrunk to half size, at most 10 a second, which the node makes only while
subscribed, preview.py), and only while no node publishes that, the raw camera topic itself
(the camera file's ``camera_topics``: seg_cam_topic or rgb_cam_topic; shrunk to ``~scale``,
0.5, here). A second raw subscriber would make the camera's publisher copy every 1 MB frame
once more and this process receive it, which on a 2-core machine delays the detector by
most of a millisecond; the preview is a few kB. Frames are drawn on and JPEG-encoded
(``~jpeg_quality`` 70) here, at most ``~fps`` (10) a second.

Teleop from the page publishes ``~drive_topic`` at ``~teleop_rate`` from the first key until
the page releases it (q) or closes; like scripts/teleop.py it publishes nothing while the
controller (``~controller_node``) publishes the drive topic. Start runs
``roslaunch visual_servoing_tesse parking_controller.launch mode:=<~controller_mode>`` as a
child process (its output in the ROS log folder, dashboard_controller.log); stop ends that
child with SIGINT, or pauses the controller when something else launched it (parking.launch
respawns a killed one: dynamic_reconfigure ``enabled`` false stops the car and releases the
drive topic; Start resumes it), then sends one zero command.

Priority: the web server and the subscriptions a page makes run at nice ``~nice`` (10;
0 = unchanged), and the camera path (receiving frames, shrinking and encoding them) in
Linux's SCHED_IDLE class (``~camera_idle`` true; false: at the nice value), so on a small
machine the page's work waits for perception and control, never the other way round (the
controller it starts runs at the normal priority).

Security: ``~host`` is 127.0.0.1 unless set; any other address logs a warning (ROS 1 and this
page have no authentication: use an SSH tunnel, ssh -L 8080:127.0.0.1:8080 host).
``~port`` 0 picks a free port; the URL is set as ``~url`` for scripts and tests.
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import asyncio
import errno
import math
import os
import threading
import time
from collections import deque

import cv2
import rosgraph
import rospkg
import rospy
from ackermann_msgs.msg import AckermannDriveStamped
from aiohttp import web
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import CameraInfo, CompressedImage, Image
from std_msgs.msg import Float32, String

from visual_servoing_tesse.dashboard import overlay as ovl
from visual_servoing_tesse.ros.dashboard_clock import PageClock
from visual_servoing_tesse.ros.dashboard_link import ControllerLink
from visual_servoing_tesse.dashboard.series import SeriesStore
from visual_servoing_tesse.dashboard.server import make_app
from visual_servoing_tesse.dashboard.validate import (RequestError, numeric_fields,
                                                      read_field, validate_action,
                                                      validate_key, validate_series)
from visual_servoing_tesse.geometry.camera import (CameraMount, PinholeCamera, validate_k)
from visual_servoing_tesse.geometry.homography import GroundHomography
from visual_servoing_tesse.ros.msgs import drive_msg, odometry_to_pose
from visual_servoing_tesse.msg import ConeObservation, LaneLine, cone_location, parking_error
from visual_servoing_tesse.ros.image import (ImageConversionError, compressed_to_numpy,
                                             image_to_numpy)
from visual_servoing_tesse.robot import default_robot, robot_from_mapping
from visual_servoing_tesse.teleop import (DRIVE_WATCHDOG, Command, TeleopParams, apply_key,
                                          yielding_to)
from visual_servoing_tesse.topics import SHARED_KEYS, load_topics
from visual_servoing_tesse.vision.cone import BoxPreference

#: the plots a page starts with: (topics.yaml key, field)
DEFAULT_SERIES = [("parking_error_topic", "x_error"), ("parking_error_topic", "y_error"),
                  ("parking_error_topic", "distance_error"), ("gt_cross_track_topic", "data")]
#: topics.yaml key -> its type, plottable before anything publishes it
KNOWN_TYPES = {"parking_error_topic": parking_error, "gt_cross_track_topic": Float32}
SHUTDOWN_TIMEOUT = 1.0   # [s] open pages' requests at shutdown (Ctrl-C with a page open)
STATE_RATE = 5.0   # [1/s] state pushes to a page (the plots and the top-down view redraw at it)
LINGER = 5.0       # [s] topics stay subscribed after the last page closes (a reload keeps them)


def lower_priority(nice: int) -> None:
    """This thread, and the threads it starts from now on, at ``nice`` (Linux: the nice
    value is per thread): the page's work yields the CPU to perception and control."""
    if nice <= 0:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), nice)
    except (AttributeError, OSError) as exc:
        rospy.logwarn("dashboard: cannot lower the priority of the page's work: %s", exc)


def idle_priority() -> bool:
    """This thread in Linux's SCHED_IDLE class: it runs only on CPU time nothing else wants,
    and a waking perception node preempts it at once (a nice value only weighs the share).
    For the camera path (each 1 MB frame received, 10 a second shrunk and encoded), which
    arrives at the very moment the detector's copy does. False where it is not available."""
    try:
        os.sched_setscheduler(threading.get_native_id(), os.SCHED_IDLE, os.sched_param(0))
        return True
    except (AttributeError, OSError):
        return False


def finite(v):
    return v if v is None or math.isfinite(v) else None


def xy(p):
    return None if p is None else [finite(float(p[0])), finite(float(p[1]))]


class Dashboard:
    """The backend of ``server.make_app``: ROS in, plain data out."""

    def __init__(self):
        g = rospy.get_param
        self.host = str(g("~host", "127.0.0.1"))
        self.port = int(g("~port", 8080))
        if not 0 <= self.port <= 65535:
            raise ValueError(f"~port {self.port} is not a TCP port")
        self.fps = float(g("~fps", 10.0))
        if not (math.isfinite(self.fps) and 0.5 <= self.fps <= 60.0):
            raise ValueError(f"~fps {self.fps} must be in [0.5, 60]")
        self.quality = int(g("~jpeg_quality", 70))
        if not 10 <= self.quality <= 100:
            raise ValueError(f"~jpeg_quality {self.quality} must be in [10, 100]")
        self.scale = float(g("~scale", 0.5))
        if not (math.isfinite(self.scale) and 0.1 <= self.scale <= 1.0):
            raise ValueError(f"~scale {self.scale} must be in [0.1, 1]")
        # The topic names: params_tesse.yaml and topics.yaml, which dashboard.launch loads
        # into ~ (a key set there wins; without the launch file, the package's files); the
        # camera file's camera_topics (camera:=) picks the seg or the RGB camera's image.
        private = g("~", {})
        self.topic_names = load_topics(**{k: str(v) for k, v in private.items()
                                          if k in SHARED_KEYS})
        t = self.topic_names
        camera_topics = str(g("~camera_topics", "seg_cam"))
        if camera_topics not in ("seg_cam", "rgb_cam"):
            raise ValueError(f"~camera_topics {camera_topics!r}: seg_cam or rgb_cam")
        self.topics_p = {
            "image_topic": getattr(t, f"{camera_topics}_topic"),
            "camera_info_topic": getattr(t, f"{camera_topics}_info_topic"),
            "odom_topic": t.odometry_topic, "drive_topic": t.drive_topic,
            "cone_topic": t.cone_topic, "cone_box_topic": t.cone_box_topic,
            "cone_px_topic": t.cone_px_topic, "lane_topic": t.lane_line_topic,
            "gt_cone_topic": t.gt_cone_topic, "gt_lane_topic": t.gt_lane_topic,
            "rtf_topic": t.rtf_topic, "phase_topic": t.phase_topic,
            "preview_topic": str(g("~preview_topic", ""))}
        self.default_series = [(getattr(t, key), f) for key, f in DEFAULT_SERIES]
        self.known_types = {getattr(t, key): cls for key, cls in KNOWN_TYPES.items()}
        self.drive_topic = rospy.resolve_name(self.topics_p["drive_topic"])
        # the controller drives through the drive watchdog (launch/parking_controller.launch)
        self.command_topic = rospy.resolve_name(t.controller_drive_topic)
        self.controller_node = str(g("~controller_node", "/parking_controller"))
        self.controller_mode = str(g("~controller_mode", "parking"))
        if self.controller_mode not in ("parking", "line_follow"):
            raise ValueError(f"~controller_mode {self.controller_mode!r}: parking or line_follow")
        # the camera as the perception node of the mode sees it, shrunk (its preview), or
        # the raw camera topic while no such node publishes one
        self.preview_topic = rospy.resolve_name(
            self.topics_p["preview_topic"] or (t.cone_preview_topic
                                               if self.controller_mode == "parking"
                                               else t.lane_preview_topic))
        self.preview_up = None           # does somebody publish it (the master, once a second)
        self.image_source = None         # the topic self.image_sub takes
        self.controller_speed = float(g("~controller_speed", 2.0))
        # the camera's mount: ~camera_mount if set; else the one ~camera (the launch file's
        # camera file: seg_cam, left_cam, zed) names in ~robot (params/robot.yaml)
        m, robot = g("~camera_mount", None), g("~robot", None)
        robot = default_robot() if robot is None else robot_from_mapping(robot, where="~robot")
        self.mount = (robot.camera(str(g("~camera", "seg_cam"))) if m is None
                      else CameraMount(float(m["x"]), float(m["y"]), float(m["z"])))
        v = robot.vehicle        # the top-down view draws the car at its size
        self.car = {"front": v.bumper_offset, "rear": v.bumper_offset, "half_width": v.half_width}
        self.teleop_p = TeleopParams(
            speed_step=float(g("~teleop/speed_step", 0.5)),
            steer_step=float(g("~teleop/steer_step", 0.1)),
            max_speed=float(g("~teleop/max_speed", 5.0)))
        self.teleop_rate = float(g("~teleop/rate", 20.0))
        self.nice = int(g("~nice", 10))
        self.camera_idle = bool(g("~camera_idle", True)) and self.nice > 0
        self.camera_thread = threading.local()   # .idle: this receive thread is SCHED_IDLE

        self.lock = threading.Lock()
        self.series = SeriesStore()
        self.series_subs = {}            # topic -> (Subscriber, [fields])
        self.pages = 0
        self.viewers = 0
        self.subs = []
        self.image_sub = None
        self.active_until = None         # linger deadline after the last page
        # latest data (under self.lock)
        self.pose = None                 # (x, y, yaw) world
        self.trail = deque(maxlen=400)
        self.trail_t = 0.0
        self.cone_est = None             # world (x, y) and wall time
        self.cone_base = None            # base_link_gt (x, y) and wall time
        self.cone_gt = None
        self.box = None                  # (stamp, (u0, v0, u1, v1), ground_px)
        self.box_pref = BoxPreference(1.0)   # [s] a box this recent wins over the pixel
        self.lane = None                 # (stamp, m, b)
        self.lane_gt = None
        self.drive = None                # (speed, steer, who, wall)
        self.phase = None
        self.rtf = None
        self.camera = None               # (PinholeCamera, GroundHomography, key)
        self.image_msg = None
        self.image_seq = 0
        self.jpeg = (0, None)
        self.frame_times = deque(maxlen=30)
        # controller
        self.driver = None               # who publishes the drive topic among yield_to
        self.holder = None               # the drive watchdog, while it holds the drive topic
        self.present = None              # the controller node, driving or paused
        # teleop
        self.teleop_cmd = Command()
        self.teleop_active = False
        self.drive_pub = rospy.Publisher(self.topics_p["drive_topic"], AckermannDriveStamped,
                                         queue_size=10)
        self.master = rosgraph.Master(rospy.get_name())
        self.clock = PageClock(rospy.get_param("/use_sim_time", False))
        self.stop = threading.Event()
        rospy.Subscriber(self.topics_p["phase_topic"], String, self.on_phase, queue_size=5)
        threading.Thread(target=self.watch, daemon=True, name="watch").start()
        threading.Thread(target=self.teleop_loop, daemon=True, name="teleop").start()
        threading.Thread(target=self.encode_loop, daemon=True, name="jpeg").start()
        # created here, before the main thread lowers its priority: the link's launcher
        # thread (which forks the controller's roslaunch) keeps the normal one
        self.link = ControllerLink(self.controller_node, self.controller_mode,
                                   self.controller_speed, rospkg.get_log_dir())

    # ------------------------------------------------------------------ page lifecycle
    def page_joined(self):
        with self.lock:
            self.pages += 1
            self.active_until = None
            start = not self.subs
        if start:
            self.subscribe()

    def page_left(self):
        with self.lock:
            self.pages = max(0, self.pages - 1)
            if self.pages == 0:
                self.active_until = time.time() + LINGER
                release = self.teleop_active
            else:
                release = False
        if release:
            self.release_teleop()

    def viewer_joined(self):
        with self.lock:
            self.viewers += 1
            known = self.preview_up is not None
        if not known:
            self.check_preview()
        self.camera_source()

    def viewer_left(self):
        with self.lock:
            self.viewers = max(0, self.viewers - 1)
        self.camera_source()

    def check_preview(self, pubs=None):
        """Is the perception node's preview published (``pubs``: the master's publishers)?"""
        try:
            pubs = self.master.getSystemState()[0] if pubs is None else pubs
        except Exception:
            return
        up = any(topic == self.preview_topic and nodes for topic, nodes in pubs)
        with self.lock:
            self.preview_up = up

    def camera_source(self):
        """Subscribe what a camera stream needs (nothing without one): the preview while it is
        published, else the raw camera; switch when that changes."""
        with self.lock:
            want = None if self.viewers == 0 else (
                self.preview_topic if self.preview_up else self.topics_p["image_topic"])
            if want == self.image_source:
                return
            old, self.image_sub, self.image_source = self.image_sub, None, want
            self.image_msg = None
            if want is not None:
                cls, buff = ((CompressedImage, 2 ** 20) if want == self.preview_topic
                             else (Image, 2 ** 24))
                self.image_sub = rospy.Subscriber(want, cls, self.on_image, queue_size=1,
                                                  buff_size=buff)
        if old is not None:
            old.unregister()
        if want is not None:
            rospy.loginfo("dashboard: camera stream from %s", want)

    def subscribe(self):
        t = self.topics_p
        self.clock.start()
        subs = [
            rospy.Subscriber(t["odom_topic"], Odometry, self.on_odom, queue_size=5),
            rospy.Subscriber(t["drive_topic"], AckermannDriveStamped, self.on_drive,
                             queue_size=5),
            rospy.Subscriber(t["cone_topic"], cone_location, self.on_cone, queue_size=5),
            rospy.Subscriber(t["lane_topic"], LaneLine, self.on_lane, queue_size=5),
            rospy.Subscriber(t["cone_px_topic"], PointStamped, self.on_cone_px, queue_size=5),
            rospy.Subscriber(t["gt_cone_topic"], PointStamped, self.on_gt_cone, queue_size=5),
            rospy.Subscriber(t["gt_lane_topic"], Path, self.on_gt_lane, queue_size=1),
            rospy.Subscriber(t["rtf_topic"], Float32, self.on_rtf, queue_size=1),
            rospy.Subscriber(t["camera_info_topic"], CameraInfo, self.on_camera_info,
                             queue_size=1),
            rospy.Subscriber(t["cone_box_topic"], ConeObservation, self.on_box, queue_size=5),
        ]
        with self.lock:
            self.subs = subs
        for topic, field in self.default_series:
            self._plot(topic, field, self.known_types[topic])
        for topic, field in self.series.keys():
            if topic not in self.series_subs:
                self._plot(topic, field, None)

    def unsubscribe(self):
        with self.lock:
            subs, self.subs = self.subs, []
            series, self.series_subs = self.series_subs, {}
        for s in subs:
            s.unregister()
        for s, _ in series.values():
            s.unregister()
        self.clock.stop()

    # ------------------------------------------------------------------ callbacks
    def on_phase(self, msg):
        with self.lock:
            self.phase = msg.data

    def on_odom(self, msg):
        pose, _problem = odometry_to_pose(msg)
        if pose is None:
            return
        pose = (pose.x, pose.y, pose.yaw)
        now = time.time()
        with self.lock:
            self.pose = pose
            if now - self.trail_t > 0.25:
                self.trail.append((round(pose[0], 3), round(pose[1], 3)))
                self.trail_t = now

    def on_drive(self, msg):
        who = (getattr(msg, "_connection_header", None) or {}).get("callerid", "?")
        with self.lock:
            self.drive = (finite(msg.drive.speed), finite(msg.drive.steering_angle), who,
                          time.time())

    def on_cone(self, msg):
        c = (float(msg.x_pos), float(msg.y_pos))
        if not all(math.isfinite(v) for v in c):
            return
        with self.lock:
            self.cone_base = (c, time.time())
            if self.pose is not None:
                self.cone_est = (ovl.base_to_world(self.pose, c), time.time())

    def on_cone_px(self, msg):
        with self.lock:
            if self.box_pref.preferred(time.time()):
                return      # boxes arrive: they carry the same point
            self.box = (msg.header.stamp.to_sec(), None, (msg.point.x, msg.point.y),
                        time.time())

    def on_box(self, msg):
        with self.lock:
            self.box_pref.box(time.time())
            self.box = (msg.header.stamp.to_sec(), (msg.u_min, msg.v_min, msg.u_max, msg.v_max),
                        (msg.bottom_u, msg.bottom_v), time.time())

    def on_lane(self, msg):
        with self.lock:
            self.lane = (msg.header.stamp.to_sec(), float(msg.m), float(msg.b), time.time())

    def on_gt_cone(self, msg):
        c = (msg.point.x, msg.point.y)
        with self.lock:
            if self.pose is not None:
                self.cone_gt = ovl.base_to_world(self.pose, c)

    def on_gt_lane(self, msg):
        pts = [(round(p.pose.position.x, 2), round(p.pose.position.y, 2)) for p in msg.poses]
        with self.lock:
            self.lane_gt = pts[:5000]

    def on_rtf(self, msg):
        with self.lock:
            self.rtf = finite(float(msg.data))

    def on_camera_info(self, msg):
        key = (msg.width, msg.height, tuple(msg.K))
        if self.camera is not None and self.camera[2] == key:
            return
        try:
            cam = PinholeCamera(validate_k(msg.K), msg.width, msg.height, self.mount)
            hom = GroundHomography(cam)
        except ValueError as exc:
            rospy.logwarn_throttle(10.0, "dashboard: unusable camera_info: %s", exc)
            return
        with self.lock:
            self.camera = (cam, hom, key)

    def on_image(self, msg):
        if self.camera_idle and not getattr(self.camera_thread, "idle", False):
            # rospy's receive thread of this connection: idle class from its first frame
            self.camera_thread.idle = idle_priority()
        with self.lock:
            self.image_msg = msg
            self.image_seq += 1

    # ------------------------------------------------------------------ camera frames
    def encode_loop(self):
        lower_priority(self.nice)
        if self.camera_idle and not idle_priority():
            rospy.logwarn("dashboard: no SCHED_IDLE here: the camera stream runs at nice %d",
                          self.nice)
        period = 1.0 / self.fps
        done = 0
        while not self.stop.is_set():
            t0 = time.time()
            with self.lock:
                msg, seq, viewers = self.image_msg, self.image_seq, self.viewers
            if viewers and msg is not None and seq != done:
                done = seq
                try:
                    self.jpeg = (seq, self.render(msg))
                    self.frame_times.append(time.time())
                except ImageConversionError as exc:
                    rospy.logwarn_throttle(5.0, "dashboard: cannot show the camera image: %s",
                                           exc)
                except Exception as exc:     # a bad frame never stops the stream
                    rospy.logwarn_throttle(5.0, "dashboard: frame failed: %r", exc)
            self.stop.wait(max(0.005, period - (time.time() - t0)))

    def frame(self, msg, camera):
        """The RGB image to show, and the camera's (width, height) its pixels scale from
        (``camera``: the last camera_info's, or None)."""
        if isinstance(msg, CompressedImage):     # a perception node's preview: shrunk there
            rgb = compressed_to_numpy(msg)
            return rgb, ((camera[0].width, camera[0].height) if camera is not None
                         else (rgb.shape[1], rgb.shape[0]))
        full = image_to_numpy(msg, desired="rgb8")
        return ovl.shrink(full, self.scale), (full.shape[1], full.shape[0])

    def render(self, msg) -> bytes:
        with self.lock:
            box, lane, cone, camera = self.box, self.lane, self.cone_base, self.camera
        rgb, size = self.frame(msg, camera)
        sx = rgb.shape[1] / size[0]
        stamp = msg.header.stamp.to_sec()
        now = time.time()
        ov = ovl.Overlay()
        if box is not None and abs(box[0] - stamp) < 0.3 and now - box[3] < 1.0:
            ov.box, ov.ground_px = box[1], box[2]
        if lane is not None and abs(lane[0] - stamp) < 0.3 and now - lane[3] < 1.0:
            ov.lane = (lane[1], lane[2])
        horizon = None
        if camera is not None and (camera[0].width, camera[0].height) == size:
            horizon = camera[0].horizon_v() * sx
            if cone is not None and now - cone[1] < 1.0:
                ov.target_px = ovl.target_pixel(camera[0], cone[0])
        return ovl.encode_jpeg(ovl.draw_overlay(rgb, ov.scaled(sx), horizon), self.quality)

    def latest_jpeg(self):
        return self.jpeg

    # ------------------------------------------------------------------ state
    def state(self, cursor, full=True):
        now = time.time()
        with self.lock:
            pose, cone_est, cone_gt = self.pose, self.cone_est, self.cone_gt
            lane, camera, drive = self.lane, self.camera, self.drive
            trail, lane_gt = list(self.trail), self.lane_gt
            out = {
                "wall": now, "ros_time": self.clock.now_sec(), "pages": self.pages,
                "viewers": self.viewers, "rtf": self.rtf, "phase": self.phase,
                "camera_fps": self._fps(now),
                "controller": {"running": self.driver is not None, "node": self.controller_node,
                               "paused": self.driver is None and self.present is not None,
                               "started_here": self.link.child_running(),
                               "mode": self.controller_mode,
                               "params": self.link.has_params()},
                "teleop": {"active": self.teleop_active, "speed": self.teleop_cmd.speed,
                           "steer": self.teleop_cmd.steer,
                           "paused_by": self.driver},
            }
        out["pose"] = None if pose is None else [finite(v) for v in pose]
        out["trail"] = trail
        out["cone_est"] = xy(cone_est[0]) if cone_est and now - cone_est[1] < 2.0 else None
        out["cone_gt"] = xy(cone_gt)
        out["lane_gt"] = lane_gt if full else None
        out["car"] = self.car if full else None
        out["default_series"] = [f"{topic}/{f}" for topic, f in self.default_series] \
            if full else None
        out["lane_est"] = None
        if lane is not None and camera is not None and pose is not None and now - lane[3] < 1.0:
            seg = ovl.lane_on_ground(camera[0], camera[1], lane[1], lane[2])
            if seg is not None:
                out["lane_est"] = [xy(ovl.base_to_world(pose, p)) for p in seg]
        out["drive"] = None if drive is None or now - drive[3] > 2.0 else {
            "speed": drive[0], "steer": drive[1], "from": drive[2]}
        cur, samples = self.series.since(cursor or 0)
        out["samples"] = samples if cursor is not None else {}
        return out, cur

    def _fps(self, now):
        times = [t for t in self.frame_times if now - t < 3.0]
        if len(times) < 2:
            return 0.0
        return round((len(times) - 1) / (times[-1] - times[0] + 1e-9), 1)

    # ------------------------------------------------------------------ plots
    def topics(self):
        out = []
        try:
            published = self.master.getPublishedTopics("")
        except Exception:
            published = []
        import roslib.message
        for topic, kind in sorted(published):
            cls = roslib.message.get_message_class(kind)
            if cls is None or kind == "sensor_msgs/Image":
                continue
            fields = numeric_fields(cls)
            if fields:
                out.append({"topic": topic, "type": kind, "fields": fields})
        return out

    def add_series(self, body):
        known = {t["topic"]: t["fields"] for t in self.topics()}
        for topic, cls in self.known_types.items():
            known.setdefault(topic, numeric_fields(cls))
        topic, field = validate_series(body, known)
        if not self.series.ensure((topic, field)):
            raise RequestError("too many plotted series (12); reload the page to reset", 409)
        self._plot(topic, field, self.known_types.get(topic))
        return f"{topic}/{field}"

    def _plot(self, topic, field, cls):
        self.series.ensure((topic, field))
        with self.lock:
            entry = self.series_subs.get(topic)
            if entry is not None:
                if field not in entry[1]:
                    entry[1].append(field)
                return
            if not self.subs:
                return          # no page: subscribed when one opens
        if cls is None:
            import roslib.message
            import rostopic
            kind = rostopic.get_topic_type(topic)[0]
            cls = roslib.message.get_message_class(kind) if kind else None
            if cls is None:
                raise RequestError(f"the type of {topic} is not known")
        fields = [field]
        sub = rospy.Subscriber(topic, cls, self.on_series, callback_args=(topic, fields),
                               queue_size=20)
        with self.lock:
            self.series_subs[topic] = (sub, fields)

    def on_series(self, msg, args):
        topic, fields = args
        t = self.clock.now_sec()
        if t is None:
            return          # sim time, no /clock yet since the page opened
        for f in list(fields):
            try:
                v = read_field(msg, f)
            except (AttributeError, TypeError, ValueError):
                continue
            if math.isfinite(v):
                self.series.add((topic, f), t, v)

    # ------------------------------------------------------------------ teleop
    def teleop_key(self, body):
        key = validate_key(body)
        with self.lock:
            if self.driver is not None:
                raise RequestError(f"{self.driver} drives: teleop paused (stop the controller)",
                                   409)
            if key == "q":
                release = True
            else:
                self.teleop_cmd, _ = apply_key(self.teleop_cmd, key, self.teleop_p)
                self.teleop_active = True
                release = False
            cmd = self.teleop_cmd
        if release:
            self.release_teleop()
            cmd = Command()
        return {"speed": cmd.speed, "steer": cmd.steer, "active": not release}

    def release_teleop(self):
        with self.lock:
            self.teleop_active = False
            self.teleop_cmd = Command()
            driver = self.driver
        if driver is None:
            self.publish(Command())

    def publish(self, cmd):
        msg = drive_msg(cmd.speed, cmd.steer, "base_link_gt",
                        self.clock.now() or rospy.Time())      # zero: no clock yet
        try:
            self.drive_pub.publish(msg)
        except rospy.ROSException:
            pass      # shutting down

    def teleop_loop(self):
        period = 1.0 / self.teleop_rate
        while not self.stop.wait(period):
            with self.lock:
                go = self.teleop_active and self.driver is None and self.holder is None
                cmd = self.teleop_cmd
            if go:
                self.publish(cmd)

    # ------------------------------------------------------------------ controller
    def watch(self):
        """Once a second: who drives, the reconfigure client, the linger deadline."""
        while not self.stop.wait(1.0):
            try:
                pubs = self.master.getSystemState()[0]
                self.check_preview(pubs)
                driver = yielding_to(pubs, self.command_topic, [self.controller_node]) or \
                    yielding_to(pubs, self.drive_topic, [self.controller_node])
                holder = yielding_to(pubs, self.drive_topic, [DRIVE_WATCHDOG])
                # up, driving or paused: it publishes its latched phase either way
                present = yielding_to(pubs, self.topics_p["phase_topic"],
                                      [self.controller_node])
            except Exception:
                continue
            self.camera_source()
            with self.lock:
                if driver is not None and self.driver is None:
                    self.teleop_active = False
                    self.teleop_cmd = Command()
                self.driver, self.present, self.holder = driver, present, holder
                linger = self.active_until
            if linger is not None and time.time() > linger:
                with self.lock:
                    self.active_until = None
                    idle = self.pages == 0
                if idle:
                    self.unsubscribe()
            self.link.update(present)

    def params(self):
        return self.link.params()

    def set_param(self, body):
        return self.link.set_param(body)

    def controller(self, body):
        action = validate_action(body, ("start", "stop"))
        with self.lock:
            driver, present = self.driver, self.present
        if action == "start":
            with self.lock:
                self.teleop_active = False
                self.teleop_cmd = Command()
            return self.link.start(driver, present)
        out = self.link.stop(driver, present)
        self.publish(Command())      # TESSE keeps the last command: end with a zero
        return out

    def shutdown(self):
        self.stop.set()
        self.link.shutdown()


async def serve(dash: Dashboard):
    loopback = dash.host in ("127.0.0.1", "localhost", "::1")
    app = make_app(dash, fps=dash.fps, state_rate=STATE_RATE, log_error=rospy.logerr,
                   log_warn=rospy.logwarn,
                   loopback_only=loopback)
    runner = web.AppRunner(app, access_log=None, handle_signals=False)
    await runner.setup()
    # open streams and websockets never end by themselves: at shutdown they get this long
    # (aiohttp's default, 60 s, would outlast roslaunch's SIGINT -> SIGTERM escalation)
    site = web.TCPSite(runner, dash.host, dash.port, reuse_address=True,
                       shutdown_timeout=SHUTDOWN_TIMEOUT)
    try:
        await site.start()
    except OSError as exc:
        hint = ""
        if exc.errno == errno.EADDRINUSE:
            hint = (" (another program has the port: dashboard_port:=0 on parking.launch / "
                    "line_follower.launch, or port:=0 on dashboard.launch, takes any free one)")
        rospy.logfatal("dashboard: cannot listen on %s:%d: %s%s", dash.host, dash.port, exc,
                       hint)
        await runner.cleanup()
        raise SystemExit(2) from None
    port = site._server.sockets[0].getsockname()[1]
    host = dash.host if dash.host not in ("0.0.0.0", "::", "") else "127.0.0.1"
    url = f"http://{host}:{port}/"
    rospy.set_param("~url", url)
    rospy.loginfo("dashboard: open %s", url)
    if not loopback:
        rospy.logwarn("dashboard: listening on %s: anyone who reaches this address can drive "
                      "the car and change the controller (ROS 1 and this page have no "
                      "authentication). Prefer the default 127.0.0.1 and an SSH tunnel: "
                      "ssh -L %d:127.0.0.1:%d <this host>", dash.host, port, port)
    while not rospy.is_shutdown():
        await asyncio.sleep(0.2)
    await runner.shutdown()
    await runner.cleanup()


def main():
    # no /clock until a page opens (PageClock says why); rospy's time is then the wall clock
    rospy.init_node("dashboard", disable_rostime=True)
    # one thread for OpenCV's resize/convert/encode: a parallel one would take both cores of
    # a small machine at once, each frame, from perception
    cv2.setNumThreads(1)
    try:
        dash = Dashboard()
    except (ValueError, TypeError, KeyError) as exc:
        rospy.logfatal("dashboard: cannot start: %s", exc)
        raise SystemExit(2) from None
    rospy.on_shutdown(dash.shutdown)
    lower_priority(dash.nice)      # the web server and the threads it starts
    try:
        asyncio.run(serve(dash))
    finally:
        dash.shutdown()


if __name__ == "__main__":
    main()
