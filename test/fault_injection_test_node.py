#!/usr/bin/env python3
"""rostest: faults injected into the running parking stack on the built-in simulator.

``~fault`` picks one, injected ``~fault_after`` s (sim) after the car first moves:

  outage     /tesse_sim/camera_enabled false for ``~outage`` s: no image, no camera_info,
             odometry goes on. The car must be commanded zero speed within
             image_timeout + 2 control ticks + ``~stop_slack`` of the last image, be at
             rest soon after, and stay so until images return.
  malformed  ``~mixed_duration`` s of bad input on top of the simulator's: Images with
             truncated data, a wrong step, unknown encodings, zero size, or a size that
             disagrees with camera_info; camera_info with a zero / NaN K or zero size;
             NaN, infinite, off-image and above-horizon cone pixels; cone boxes off the
             image or from another size; NaN / infinite lane lines; NaN, infinite and 1e20 m
             cone positions on /relative_cone_stamped (the controller's input).
             Perception must keep giving /relative_cone meanwhile. Then
             ``~garbage_duration`` s with the simulator's camera off and only malformed
             images on the topic: that is no camera, and the car must stop as for an outage.
  kill       ``rosnode kill`` each of ``~kill`` (default /cone_detector) in turn; each must
             be respawned (a new pid) within ``~respawn_limit`` s (wall) and publish again.

Every run must then end parked, judged on /tesse_sim/ground_truth/cone as
control_parking_test_node does (cone centre 0.46-0.61 m ahead of the front bumper,
2.2 m ahead of base_link_gt, within ``~max_bearing_deg``, at rest), and throughout:
every drive command finite, the bumper never within ``~min_gap`` of the cone, no
node but the killed ones restarted (same pid: respawn would hide a crash), no
'Traceback' and no ERROR/FATAL on /rosout or in the run's log files, and the
warnings the faults cause throttled (at most ``~max_warn_rate`` per sim second per node).
The measured figures are logged as one 'fault_report:' line.
"""
import math
import os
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
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool

from visual_servoing_tesse.msg import ConeObservation, LaneLine, cone_location

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from safety_harness import INJECTOR, STACK, pid_of, run_log_files, scan_logs  # noqa: E402

BUMPER = 2.2          # [m] front bumper ahead of base_link_gt
NAN, INF = float("nan"), float("inf")


def bad_images(width: int, height: int, with_wrong_size: bool):
    """Malformed Image messages, one per kind (size = the camera's, from camera_info)."""
    def img(**kw):
        msg = Image(**kw)
        msg.header.frame_id = INJECTOR
        msg.header.stamp = rospy.Time.now()
        return msg
    row = width * 3
    out = [
        img(height=height, width=width, encoding="rgb8", step=row, data=bytes(1000)),
        img(height=height, width=width, encoding="rgb8", step=row // 2,
            data=bytes(row // 2 * height)),
        img(height=4, width=4, encoding="32FC1", step=16, data=bytes(64)),
        img(height=4, width=4, encoding="yuv422", step=8, data=bytes(32)),
        img(height=0, width=0, encoding="rgb8", step=0, data=b""),
        img(height=height, width=0, encoding="rgb8", step=0, data=b""),
    ]
    if with_wrong_size:   # well formed, but not the camera's size: all cone-colored
        small = bytes([194, 253, 94]) * (64 * 48)
        out.append(img(height=48, width=64, encoding="rgb8", step=64 * 3, data=small))
    return out


def bad_infos(width: int, height: int):
    k_nan = [NAN, 0.0, width / 2, 0.0, NAN, height / 2, 0.0, 0.0, 1.0]
    k_good = [400.0, 0.0, width / 2, 0.0, 400.0, height / 2, 0.0, 0.0, 1.0]
    out = [CameraInfo(width=width, height=height, K=[0.0] * 9),
           CameraInfo(width=width, height=height, K=k_nan),
           CameraInfo(width=0, height=0, K=k_good)]
    for info in out:
        info.header.frame_id = INJECTOR
    return out


class Monitor:
    """Everything the checks need, recorded from the topics (times are sim seconds)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.drives = []            # (t, speed)
        self.nonfinite = 0
        self.started = None         # sim time of the first moving command
        self.speed = None           # last odometry speed [m/s]
        self.odom = []              # (t, speed)
        self.cone = None            # last ground-truth cone (x, y) in base_link_gt
        self.min_gap = math.inf     # [m] closest the cone centre came to the bumper
        self.infos = []             # stamps of the simulator's camera_info
        self.relative_cone = []     # t of /relative_cone messages
        self.boxes = []             # t of /relative_cone_box messages
        self.bad_logs = []          # (node, level, first line)
        self.warns = []             # (t, node, first line)
        rospy.Subscriber("/tesse/drive", AckermannDriveStamped, self.on_drive, queue_size=50)
        rospy.Subscriber("/tesse/odom", Odometry, self.on_odom, queue_size=50)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, self.on_cone,
                         queue_size=20)
        rospy.Subscriber("/tesse/seg_cam/camera_info", CameraInfo, self.on_info, queue_size=20)
        rospy.Subscriber("/relative_cone", cone_location, self.on_relative_cone, queue_size=50)
        rospy.Subscriber("/relative_cone_box", ConeObservation, self.on_box, queue_size=50)
        # rostest starts no rosout node (no /rosout_agg): hear the nodes directly.
        rospy.Subscriber("/rosout", Log, self.on_log, queue_size=500)

    def on_drive(self, msg):
        t, d = msg.header.stamp.to_sec(), msg.drive
        with self.lock:
            if not (math.isfinite(d.speed) and math.isfinite(d.steering_angle)):
                self.nonfinite += 1
            self.drives.append((t, d.speed))
            if self.started is None and abs(d.speed) > 1e-3:
                self.started = t

    def on_odom(self, msg):
        v = math.hypot(msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        with self.lock:
            self.speed = v
            self.odom.append((msg.header.stamp.to_sec(), v))

    def on_cone(self, msg):
        with self.lock:
            self.cone = (msg.point.x, msg.point.y)
            self.min_gap = min(self.min_gap, math.hypot(*self.cone) - BUMPER)

    def on_info(self, msg):
        if msg.header.frame_id != INJECTOR:
            with self.lock:
                self.infos.append(msg.header.stamp.to_sec())

    def on_relative_cone(self, _msg):
        with self.lock:
            self.relative_cone.append(rospy.get_time())

    def on_box(self, _msg):
        with self.lock:
            self.boxes.append(rospy.get_time())

    def on_log(self, msg):
        if msg.name == rospy.get_name():
            return
        first = msg.msg.splitlines()[0] if msg.msg else ""
        with self.lock:
            if "Traceback" in msg.msg or msg.level >= Log.ERROR:
                self.bad_logs.append((msg.name, msg.level, msg.msg[:500]))
            if msg.level == Log.WARN:
                self.warns.append((msg.header.stamp.to_sec(), msg.name, first))

    # --- queries
    def outage(self, t_off, t_on):
        """(last image before, first image after) the longest gap in the simulator's images
        around a switch-off at ``t_off`` and on at ``t_on`` (this node's clock, which may
        trail the simulator's, so the gap is found in the stamps rather than cut at t_on)."""
        with self.lock:
            stamps = [s for s in self.infos if t_off - 1.0 <= s <= t_on + 2.0]
        if len(stamps) < 2:
            return None, None
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        i = max(range(len(gaps)), key=gaps.__getitem__)
        return stamps[i], stamps[i + 1]

    def first_info_after(self, t):
        with self.lock:
            after = [s for s in self.infos if s > t]
        return after[0] if after else None

    def drives_between(self, t0, t1):
        with self.lock:
            return [(t, v) for t, v in self.drives if t0 <= t <= t1]

    def odom_between(self, t0, t1):
        with self.lock:
            return [(t, v) for t, v in self.odom if t0 <= t <= t1]


class FaultTest(unittest.TestCase):
    def setUp(self):
        # Subscribe once the stack has registered: subscribing while a node's publishers
        # are still registering makes rospy race its own handshakes (logged with a
        # traceback, retried). Log lines before that are in the log files, scanned at the end.
        deadline = time.time() + 60.0
        while time.time() < deadline and not all(pid_of(n) for n in STACK):
            time.sleep(0.1)
        time.sleep(0.5)
        self.m = Monitor()
        self.fault = rospy.get_param("~fault")
        self.rate_factor = float(rospy.get_param("~rate_factor", 1.0))
        self.wall_limit = float(rospy.get_param("~wall_limit", 240.0))
        self.w0 = time.time()
        self.report = {"fault": self.fault}
        self.pub_enable = rospy.Publisher("/tesse_sim/camera_enabled", Bool, queue_size=1,
                                          latch=True)

    def make_injectors(self):
        """Publishers on the stack's own topics, made once it runs: a publisher that appears
        while a node is still subscribing can make rospy open a duplicate connection (and
        log the aborted one's traceback)."""
        self.pub_image = rospy.Publisher("/tesse/seg_cam/rgb/image_raw", Image, queue_size=10)
        self.pub_info = rospy.Publisher("/tesse/seg_cam/camera_info", CameraInfo, queue_size=10)
        self.pub_px = rospy.Publisher("/relative_cone_px", PointStamped, queue_size=10)
        self.pub_box = rospy.Publisher("/relative_cone_box", ConeObservation, queue_size=10)
        self.pub_line = rospy.Publisher("/lane_line", LaneLine, queue_size=10)
        self.pub_cone = rospy.Publisher("/relative_cone_stamped", PointStamped, queue_size=10)
        # images: cone_detector (the controller no longer watches them); camera_info: both
        subscribers = {self.pub_image: 1, self.pub_info: 2, self.pub_px: 1, self.pub_box: 1,
                       self.pub_line: 1, self.pub_cone: 1}
        self.assertTrue(self.wait_until(lambda: all(
            p.get_num_connections() >= n for p, n in subscribers.items()), 20.0),
            "the stack did not subscribe to the injected topics")

    # ------------------------------------------------------------------ helpers
    def wall_left(self):
        return self.wall_limit - (time.time() - self.w0)

    def wait_until(self, pred, wall_timeout):
        end = time.time() + min(wall_timeout, max(0.0, self.wall_left()))
        while not rospy.is_shutdown() and time.time() < end:
            if pred():
                return True
            time.sleep(0.02)
        return pred()

    def wait_sim(self, until):
        """Sleep until sim time ``until``."""
        self.wait_until(lambda: rospy.get_time() >= until, 1e9)

    def set_camera(self, on: bool):
        """Switch the simulator's camera; returns the sim time just before the switch."""
        t = rospy.get_time()
        self.pub_enable.publish(Bool(on))
        return t

    def camera_size(self):
        info = rospy.wait_for_message("/tesse/seg_cam/camera_info", CameraInfo, timeout=20.0)
        return int(info.width), int(info.height)

    def inject(self, duration, kinds, rate_hz=40.0):
        """Publish the messages of ``kinds()`` round robin for ``duration`` s of sim time."""
        end = rospy.get_time() + duration
        i = n = 0
        while not rospy.is_shutdown() and rospy.get_time() < end and self.wall_left() > 0:
            msgs = kinds()
            pub, msg = msgs[i % len(msgs)]
            pub.publish(msg)
            i += 1
            n += 1
            time.sleep(1.0 / rate_hz)
        return n

    # ------------------------------------------------------------------ the test
    def test_fault(self):
        m = self.m
        self.assertTrue(self.wait_until(lambda: all(pid_of(n) for n in STACK), 60.0),
                        f"stack not up: { {n: pid_of(n) for n in STACK} }")
        pids = {n: pid_of(n) for n in STACK}
        self.assertTrue(self.wait_until(lambda: m.started is not None, 90.0),
                        "the car never moved")
        t_fault = m.started + float(rospy.get_param("~fault_after", 1.0))
        self.wait_sim(t_fault)
        with m.lock:
            self.report["speed_at_fault"] = round(m.speed or 0.0, 2)
        killed = getattr(self, f"run_{self.fault}")()
        t_end = rospy.get_time()
        self.report["sim_s_to_fault_end"] = round(t_end - m.started, 2)
        parked_at = self.wait_parked(t_end)
        self.check_everything(pids, killed, parked_at, t_end)

    # --- the faults -----------------------------------------------------------------------
    def check_stopped(self, t_off, t_on, label):
        """Zero speed commanded soon after the last image before ``t_on`` and kept until
        images came back; returns (last image, first zero command, at rest) sim times."""
        m = self.m
        rate = float(rospy.get_param("~control_rate", 20.0))
        timeout = float(rospy.get_param("~image_timeout", 0.5))
        slack = float(rospy.get_param("~stop_slack", 0.25))
        last_img, back = m.outage(t_off, t_on)
        self.assertIsNotNone(last_img, f"{label}: no images around the fault")
        # Drive stamps are the controller's clock, which may trail the simulator's by a
        # tick: a command stamped just before ``back`` can already answer that image.
        # Before ``t_on`` (this node's clock, behind the simulator's) none can.
        drives = m.drives_between(last_img, min(back, t_on) - 0.05)
        # The law itself may command zero for a moment; what counts is the zero that held.
        moving = [t for t, v in drives if v != 0.0]
        zero = next((t for t, v in drives if v == 0.0 and (not moving or t > moving[-1])), None)
        self.assertIsNotNone(zero, f"{label}: never commanded zero speed between the last "
                             f"image {last_img:.2f} and {t_on:.2f}: {drives[-8:]}")
        latency = zero - last_img
        # (the message is built eagerly: with no moving command at all there is no last one)
        last_moving = f"{moving[-1] - last_img:.2f} s after it" if moving else "none"
        self.assertLessEqual(latency, timeout + 2.0 / rate + slack,
                             f"{label}: zero speed only {latency:.2f} s after the last image "
                             f"(last moving command {last_moving})")
        odom = m.odom_between(zero, back)
        rest = next((t for t, v in odom if v < 0.05), None)
        self.assertIsNotNone(rest, f"{label}: the car never came to rest")
        self.assertLessEqual(rest - last_img, timeout + 2.0 / rate + slack + 1.0,
                             f"{label}: at rest only {rest - last_img:.2f} s after the last "
                             "image")
        crept = [(t, v) for t, v in odom if t > rest + 0.2 and v >= 0.05]
        self.assertFalse(crept, f"{label}: moved again without images: {crept[:5]}")
        self.report[f"{label}_zero_cmd_after_last_image_s"] = round(latency, 3)
        self.report[f"{label}_at_rest_after_last_image_s"] = round(rest - last_img, 3)
        self.report[f"{label}_stopped_s"] = round(back - rest, 2)
        return last_img, zero, rest

    def run_outage(self):
        m = self.m
        duration = float(rospy.get_param("~outage", 3.0))
        self.assertTrue(self.wait_until(lambda: self.pub_enable.get_num_connections() > 0, 20),
                        "the simulator does not listen to /tesse_sim/camera_enabled")
        t_off = self.set_camera(False)
        self.wait_sim(t_off + duration)
        t_on = self.set_camera(True)
        self.assertTrue(self.wait_until(lambda: m.first_info_after(t_on) is not None, 20.0),
                        "images did not come back")
        last_img, back = m.outage(t_off, t_on)
        gap = back - last_img
        self.report["outage_image_gap_s"] = round(gap, 2)
        self.assertGreaterEqual(gap, duration - 0.2, "the camera did not go off")
        self.check_stopped(t_off, t_on, "outage")
        self.t_resume = t_on
        return ()

    def run_malformed(self):
        m = self.m
        width, height = self.camera_size()
        self.make_injectors()
        px_bad = [(NAN, 300.0), (INF, 300.0), (300.0, -INF), (width / 2, 10.0),
                  (width / 2, height * 0.25), (-500.0, height - 1.0), (1e9, 1e9)]
        lines = [(NAN, 0.0), (INF, 100.0), (1.0, NAN), (-INF, INF)]

        def box(**kw):
            msg = ConeObservation(image_width=width, image_height=height, u_min=10, v_min=300,
                                  u_max=20, v_max=320, bottom_u=15.0, bottom_v=320.5,
                                  centroid_u=15.0, centroid_v=310.0, area_px=100)
            for k, v in kw.items():
                setattr(msg, k, v)
            msg.header.frame_id = INJECTOR
            msg.header.stamp = rospy.Time.now()
            return msg

        def pixel(u, v):
            msg = PointStamped()
            msg.header.frame_id, msg.header.stamp = INJECTOR, rospy.Time.now()
            msg.point.x, msg.point.y = u, v
            return msg

        def line(mm, b):
            msg = LaneLine(m=mm, b=b)
            msg.header.frame_id, msg.header.stamp = INJECTOR, rospy.Time.now()
            return msg

        def mixed():
            out = [(self.pub_image, i) for i in bad_images(width, height, True)]
            out += [(self.pub_info, i) for i in bad_infos(width, height)]
            out += [(self.pub_px, pixel(u, v)) for u, v in px_bad]
            out += [(self.pub_line, line(a, b)) for a, b in lines]
            out += [(self.pub_box, box(image_width=width // 2)),
                    (self.pub_box, box(u_max=width + 5)),
                    (self.pub_box, box(v_min=500, v_max=400)),
                    (self.pub_box, box(bottom_u=NAN))]
            out += [(self.pub_cone, pixel(NAN, 0.0)), (self.pub_cone, pixel(INF, -INF)),
                    (self.pub_cone, pixel(1e20, 0.0))]   # the controller's input, in metres
            return out

        def garbage():
            return [(self.pub_image, i) for i in bad_images(width, height, False)]

        with m.lock:
            n_cone0 = len(m.relative_cone)
        t0 = rospy.get_time()
        n = self.inject(float(rospy.get_param("~mixed_duration", 3.0)), mixed, rate_hz=60.0)
        t1 = rospy.get_time()
        with m.lock:
            n_cone = len(m.relative_cone) - n_cone0
        self.report["mixed_injected_msgs"] = n
        self.report["mixed_relative_cone_msgs"] = n_cone
        self.assertGreater(n_cone, 0, "no /relative_cone while bad input came with good")
        self.assertEqual(m.nonfinite, 0, "non-finite drive command during bad input")
        # The simulator's camera off, only garbage on the image topic: no camera.
        self.assertTrue(self.wait_until(lambda: self.pub_enable.get_num_connections() > 0, 20),
                        "the simulator does not listen to /tesse_sim/camera_enabled")
        t_off = self.set_camera(False)
        n = self.inject(float(rospy.get_param("~garbage_duration", 2.5)), garbage, rate_hz=20.0)
        t_on = self.set_camera(True)
        self.report["garbage_injected_msgs"] = n
        self.assertTrue(self.wait_until(lambda: m.first_info_after(t_on) is not None, 20.0),
                        "images did not come back")
        self.check_stopped(t_off, t_on, "garbage")
        self.warn_window = (t0, rospy.get_time())
        self.report["mixed_sim_s"] = round(t1 - t0, 2)
        self.t_resume = t_on
        return ()

    def run_kill(self):
        m = self.m
        names = rospy.get_param("~kill", ["/cone_detector"])
        limit = float(rospy.get_param("~respawn_limit", 30.0))
        for name in names:
            old = pid_of(name)
            self.assertIsNotNone(old, f"{name} is not running")
            w_kill, t_kill = time.time(), rospy.get_time()
            _, failed = rosnode.kill_nodes([name])
            self.assertFalse(failed, f"rosnode kill {name} failed")
            self.assertTrue(self.wait_until(lambda n=name, o=old: pid_of(n) not in (None, o),
                                            limit), f"{name} was not respawned in {limit} s")
            w_up, t_up = time.time(), rospy.get_time()
            series = m.boxes if name == "/cone_detector" else m.relative_cone
            self.assertTrue(self.wait_until(lambda s=series, t=t_up: any(x > t for x in s),
                                            limit), f"{name} respawned but publishes nothing")
            t_pub = next(x for x in list(series) if x > t_up)
            key = name.strip("/")
            self.report[f"{key}_respawn_wall_s"] = round(w_up - w_kill, 2)
            self.report[f"{key}_respawn_sim_s"] = round(t_up - t_kill, 2)
            self.report[f"{key}_first_output_after_kill_sim_s"] = round(t_pub - t_kill, 2)
            with m.lock:
                self.report[f"{key}_speed_while_down"] = round(m.speed or 0.0, 2)
        self.t_resume = rospy.get_time()
        return tuple(names)

    # --- the end --------------------------------------------------------------------------
    def wait_parked(self, t_from):
        """Sim time the car came to rest (``~settle`` s, zero command) after ``t_from``."""
        m = self.m
        settle = float(rospy.get_param("~settle", 1.5))
        time_limit = float(rospy.get_param("~time_limit", 60.0))
        still = None
        while not rospy.is_shutdown() and self.wall_left() > 0:
            time.sleep(0.05)
            now = rospy.get_time()
            if now - m.started > time_limit + settle:
                return None
            with m.lock:
                speed = m.speed
                cmd = m.drives[-1][1] if m.drives else None
                fresh = bool(m.infos) and now - m.infos[-1] < 0.5
            if now < t_from + 0.5 or not fresh:
                still = None
                continue
            if speed < 0.05 and cmd is not None and abs(cmd) < 1e-6:
                still = still or now
                if now - still >= settle:
                    return still
            else:
                still = None
        return None

    def check_everything(self, pids, killed, parked_at, t_end):
        m = self.m
        with m.lock:
            cone, nonfinite, min_gap = m.cone, m.nonfinite, m.min_gap
            bad_logs, warns = list(m.bad_logs), list(m.warns)
        self.assertEqual(nonfinite, 0, "non-finite drive command")
        self.assertIsNotNone(parked_at, "the car did not come to rest after the fault")
        self.assertIsNotNone(cone, "no ground-truth cone")
        gap = math.hypot(*cone) - BUMPER
        bearing = math.degrees(math.atan2(cone[1], cone[0]))
        self.report.update(final_gap_m=round(gap, 3), final_bearing_deg=round(bearing, 2),
                           parked_sim_s_after_start=round(parked_at - m.started, 2),
                           parked_sim_s_after_fault_end=round(parked_at - self.t_resume, 2),
                           min_gap_m=round(min_gap, 3))
        # Pids: only the killed nodes may have changed (respawn would hide a crash).
        now_pids = {n: pid_of(n) for n in STACK}
        for name in STACK:
            if name in killed:
                self.assertNotIn(now_pids[name], (None, pids[name]), f"{name} pid")
            else:
                self.assertEqual(now_pids[name], pids[name],
                                 f"{name} restarted (crashed?) during the fault")
        # Logs: /rosout and the run's log files.
        window = getattr(self, "warn_window", None)
        if window is not None:
            span = max(1.0, window[1] - window[0])
            per_node = {}
            for t, name, _ in warns:
                if window[0] <= t <= window[1]:
                    per_node[name] = per_node.get(name, 0) + 1
            self.report["warnings_per_node"] = per_node
            limit = float(rospy.get_param("~max_warn_rate", 3.0))
            for name, count in per_node.items():
                self.assertLessEqual(count / span, limit, f"{name}: {count} warnings in "
                                     f"{span:.1f} s: not throttled")
        texts = sorted({f"{name}: {first[:110]}" for _, name, first in warns})
        rospy.loginfo("fault_report warnings:\n  %s", "\n  ".join(texts))
        self.assertFalse(bad_logs, f"ERROR/FATAL or Traceback on /rosout: {bad_logs[:3]}")
        paths = run_log_files()
        tracebacks, noise = scan_logs(paths)
        self.report["log_files_scanned"] = len(paths)
        self.report["rospy_transport_tracebacks"] = len(noise)
        for path, record in noise:   # the first line only: it names what rospy retried
            rospy.logwarn("fault_test: rospy transport noise in %s: %s",
                          os.path.basename(path), record.splitlines()[0][:160])
        rospy.loginfo("fault_report: %s", self.report)
        self.assertFalse(tracebacks, f"Traceback in the logs: {tracebacks[:2]}")
        self.assertGreaterEqual(min_gap, float(rospy.get_param("~min_gap", 0.3)),
                                f"bumper came within {min_gap:.2f} m of the cone centre")
        self.assertTrue(0.46 <= gap <= 0.61, f"gap to bumper {gap:.3f} m")
        self.assertLessEqual(abs(bearing), float(rospy.get_param("~max_bearing_deg", 5.0)),
                             f"bearing {bearing:.2f} deg")


if __name__ == "__main__":
    rospy.init_node("fault_test")
    rostest.rosrun("visual_servoing_tesse", "fault_injection", FaultTest, sys.argv)
