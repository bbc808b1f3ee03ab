#!/usr/bin/env python3
"""rostest (issue 17): the car never drives into the cone, whatever happens mid-approach.

The parking stack runs on the built-in simulator (cone_far: cone 16 m ahead). ``~scenario``
picks what happens ``~fault_after`` s (sim) after the car first moves:

  gains          ``~k_speed`` (a list) set live, one value per ``~k_speed_every`` s, through
                 dynamic_reconfigure (the test files start parking.launch max_speed:=10):
                 each accepted (read back, ``refused`` empty). The envelope must hold.
  camera_info    a wrong camera_info (fx, fy x3, cy +60: finite, pinhole-shaped, the
                 camera's size) for ``~duration`` s at 20 Hz on /tesse/seg_cam/camera_info,
                 interleaved with the simulator's; with ``~exclusive`` the simulator's
                 camera topics are remapped to /tesse_sim/raw/* and this node relays them,
                 and while the fault lasts only the wrong camera_info is relayed. The gate
                 must hold it back (a 'held back' warning from both perception nodes, no
                 'changed and persisted'), and every /relative_cone_stamped must stay
                 within ``~max_range_error`` (+ 5 %) of the ground-truth range.
  rejected       the simulator's camera off for ``~duration`` s, meanwhile only frames
                 the perception must reject: the wrong size for camera_info, 1x1,
                 4000x3000, and the simulator's last true frame stamped 2 s old. The car
                 must be commanded zero within image_timeout + 2 ticks + ``~stop_slack``
                 of the last usable frame, be at rest, and not creep until the camera is
                 back; no heartbeat young enough to count may come meanwhile.
  reconfigure    refused live changes: ``dynparam set target_gap 0`` (the command line
                 users type) and, with the client, max_stamp_age 0 (misdates measurements),
                 image_timeout 0, k_speed inf: each refused (values read back unchanged, ``refused``
                 non-empty, a WARN from /parking_controller on /rosout).
  sim_restart    ``kill -9`` of the simulator (respawned by the test's launch file): sim
                 time jumps back to the start and the car is back at the spawn. The
                 controller must warn exactly once about the clock, keep publishing (no gap in
                 /tesse/drive's stamps longer than ``~max_drive_gap`` sim s once the
                 simulator is back) and must not have restarted (same pid).
  absurd_target  ``~duration`` s of /relative_cone_stamped at (1e20, 0) and (NaN, NaN),
                 20 Hz: dropped, with throttled 'absurd target' warnings (at most one per
                 2 s, at least one).

Every run must then end parked (cone centre 0.46-0.61 m ahead of the front bumper,
within ``~max_bearing_deg``, at rest) and, throughout, the car's footprint must stay
``min_clearance`` (params/parking.yaml, 0.25 m) clear of the cone's surface on ground
truth; every command finite, no node restarted (but the simulator in sim_restart), no
ERROR/FATAL or Traceback on /rosout or in the logs. One 'safety_report:' line per run.
"""
import math
import os
import signal
import subprocess
import sys
import threading
import time
import unittest

import numpy as np
import rospy
import rostest
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool

from visual_servoing_tesse.ros.image import image_to_numpy, numpy_to_image

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from safety_harness import (INJECTOR, STACK, Recorder, check_logs, judge_park,  # noqa: E402
                            log_report, pid_of, wait_parked, wait_stack, wait_until)

NODE = "/parking_controller"
NAN = float("nan")


def wrong_info(info: CameraInfo) -> CameraInfo:
    """The camera's info with fx, fy x3 and cy +60 px: plausible-looking, and wrong."""
    bad = CameraInfo()
    bad.header.frame_id = INJECTOR
    bad.width, bad.height = info.width, info.height
    bad.distortion_model, bad.D, bad.R = info.distortion_model, list(info.D), list(info.R)
    k = list(info.K)
    k[0], k[4], k[5] = 3.0 * k[0], 3.0 * k[4], k[5] + 60.0
    bad.K = k
    p = list(info.P)
    p[0], p[5], p[6] = 3.0 * p[0], 3.0 * p[5], p[6] + 60.0
    bad.P = p
    return bad


#: scenarios whose fault does not stop the car (refused or absorbed changes)
DRIVES_ON = ("reconfigure",)


class SafetyTest(unittest.TestCase):
    def setUp(self):
        self.scenario = rospy.get_param("~scenario")
        self.exclusive = bool(rospy.get_param("~exclusive", False))
        self.lock = threading.Lock()
        self.hold_info = None        # exclusive camera_info: what to relay instead
        self.held = 0                # how many times it was relayed
        if self.exclusive:           # the stack sees the camera only through this node
            self.relay_image = rospy.Publisher("/tesse/seg_cam/rgb/image_raw", Image,
                                               queue_size=2)
            self.relay_info = rospy.Publisher("/tesse/seg_cam/camera_info", CameraInfo,
                                              queue_size=2)
            rospy.Subscriber("/tesse_sim/raw/image", Image, self.on_raw_image,
                             queue_size=2, buff_size=2 ** 24)
            rospy.Subscriber("/tesse_sim/raw/camera_info", CameraInfo, self.on_raw_info,
                             queue_size=2)
        self.assertTrue(wait_stack(STACK, 90.0),
                        f"stack not up: { {n: pid_of(n) for n in STACK} }")
        self.rec = Recorder()
        self.w0 = time.time()
        self.wall_limit = float(rospy.get_param("~wall_limit", 150.0))
        self.report = {"scenario": self.scenario + ("_exclusive" if self.exclusive else "")}
        self.pub_enable = rospy.Publisher("/tesse_sim/camera_enabled", Bool, queue_size=1,
                                          latch=True)

    @staticmethod
    def _relay(pub, msg) -> None:
        """Publish, except once this node's topics are closed at shutdown (a message may
        still arrive then: relaying it is no longer needed, and no traceback)."""
        try:
            pub.publish(msg)
        except rospy.ROSException:
            if not rospy.is_shutdown() and not getattr(pub.impl, "closed", True):
                raise

    def on_raw_image(self, msg):
        self._relay(self.relay_image, msg)

    def on_raw_info(self, msg):
        with self.lock:
            bad = self.hold_info
        if bad is None:
            self._relay(self.relay_info, msg)
        else:
            bad.header.stamp = msg.header.stamp
            self._relay(self.relay_info, bad)
            self.held += 1

    # ------------------------------------------------------------------ helpers
    def wall_left(self):
        return max(0.0, self.wall_limit - (time.time() - self.w0))

    def wait_sim(self, until):
        wait_until(lambda: rospy.get_time() >= until, self.wall_left())

    def client(self):
        from dynamic_reconfigure.client import Client
        return Client(NODE, timeout=30.0)

    def connected(self, pub, n=1, timeout=20.0):
        self.assertTrue(wait_until(lambda: pub.get_num_connections() >= n, timeout),
                        f"nobody subscribes {pub.resolved_name}")

    # ------------------------------------------------------------------ the test
    def test_safety(self):
        rec = self.rec
        pids = {n: pid_of(n) for n in STACK}
        self.assertTrue(wait_until(lambda: rec.started is not None, min(90.0, self.wall_left())),
                        "the car never moved")
        try:
            getattr(self, f"start_{self.scenario}", lambda: None)()
            self.wait_sim(rec.started + float(rospy.get_param("~fault_after", 1.0)))
            with rec.lock:
                self.report["speed_at_fault"] = round(rec.speed or 0.0, 2)
            t_fault = rospy.get_time()
            restarted = getattr(self, f"run_{self.scenario}")()
            t_end = rospy.get_time()
            if self.scenario in DRIVES_ON:
                # The car drives on through these faults, and on a loaded machine the
                # fault's own processes (dynparam, several wall seconds each) may outlast
                # the approach: a rest from the fault's start on counts, and judge_park
                # judges where it is.
                parked_at = wait_parked(rec, t_fault, self.wall_left(), need_move=False)
            else:
                parked_at = wait_parked(rec, t_end, self.wall_left())
            if parked_at is not None:
                self.report["parked_sim_s_after_fault_end"] = round(parked_at - t_end, 2)
            with rec.lock:
                self.report["peak_speed_mps"] = round(max((v for _, v in rec.odom),
                                                          default=0.0), 2)
            self.report.update(judge_park(self, rec, parked_at,
                                          max_bearing_deg=float(
                                              rospy.get_param("~max_bearing_deg", 5.0))))
            getattr(self, f"after_{self.scenario}", lambda: None)()
            for name in STACK:
                now = pid_of(name)
                if name in restarted:
                    self.assertNotIn(now, (None, pids[name]), f"{name} pid")
                else:
                    self.assertEqual(now, pids[name], f"{name} restarted (crashed?)")
            self.check_warn_rate()
            check_logs(self, rec, self.report)
        finally:
            self.report.update({k: v for k, v in rec.figures().items()
                                if k not in self.report})
            log_report(self.id().split(".")[-1] + ":" + self.report["scenario"], self.report)

    def check_warn_rate(self):
        """Warnings throttled: at most ``~max_warn_rate`` per sim second per node over the
        fault (some are per event, e.g. a camera switched: at least 1 s counted)."""
        window = getattr(self, "warn_window", None)
        if window is None:
            return
        span = max(1.0, window[1] - window[0])
        per_node = {}
        for t, name, _ in self.rec.warnings():
            if window[0] <= t <= window[1]:
                per_node[name] = per_node.get(name, 0) + 1
        self.report["warnings_per_node"] = per_node
        limit = float(rospy.get_param("~max_warn_rate", 3.0))
        for name, count in per_node.items():
            self.assertLessEqual(count / span, limit,
                                 f"{name}: {count} warnings in {span:.1f} s: not throttled")

    # --- a. gains ---------------------------------------------------------------------
    def start_gains(self):
        client = self.client()
        every = float(rospy.get_param("~k_speed_every", 1.0))
        for i, k in enumerate(rospy.get_param("~k_speed")):
            self.wait_sim(self.rec.started + 0.2 + i * every)
            config = client.update_configuration({"k_speed": float(k)})   # the server's answer
            self.assertEqual(config["k_speed"], float(k), f"k_speed {k} not taken: {config}")
            self.assertEqual(config["refused"], "", f"k_speed {k} refused: {config}")
            self.assertTrue(self.read_back(client, "k_speed", float(k)), "k_speed read back")
            self.report[f"k_speed_{i}"] = float(k)
        self.report["max_speed_param"] = rospy.get_param(f"{NODE}/max_speed")

    def read_back(self, client, key, value, timeout=10.0):
        """``key`` == ``value`` in the server's published update (the client's cache
        follows it asynchronously) and on the parameter server."""
        return wait_until(lambda: client.get_configuration(timeout=timeout).get(key) == value
                          and rospy.get_param(f"{NODE}/{key}") == value, timeout, step=0.05)

    def run_gains(self):
        return ()

    # --- b. a wrong camera_info ---------------------------------------------------------
    def start_camera_info(self):
        self.gt = {}              # stamp ns -> ground-truth range
        self.errors = []          # (t, measured range, true range)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, self.on_gt,
                         queue_size=50)
        rospy.Subscriber("/relative_cone_stamped", PointStamped, self.on_measured,
                         queue_size=50)

    def on_gt(self, msg):
        with self.lock:
            self.gt[msg.header.stamp.to_nsec()] = math.hypot(msg.point.x, msg.point.y)

    def on_measured(self, msg):
        t = msg.header.stamp.to_nsec()
        measured = math.hypot(msg.point.x, msg.point.y)
        deadline = time.time() + 0.5       # the ground truth of that image may trail a bit
        while time.time() < deadline:
            with self.lock:
                true = self.gt.get(t)
            if true is not None:
                with self.lock:
                    self.errors.append((t * 1e-9, measured, true))
                return
            time.sleep(0.01)

    def run_camera_info(self):
        duration = float(rospy.get_param("~duration", 4.0))
        if self.exclusive:
            info = rospy.wait_for_message("/tesse_sim/raw/camera_info", CameraInfo, 20.0)
        else:
            info = rospy.wait_for_message("/tesse/seg_cam/camera_info", CameraInfo, 20.0)
        bad = wrong_info(info)
        t0 = rospy.get_time()
        n = 0
        if self.exclusive:
            with self.lock:
                self.hold_info = bad
            self.wait_sim(t0 + duration)
            with self.lock:
                self.hold_info = None
                n = self.held
            self.assertGreater(n, 40, "the wrong camera_info was not relayed")
        else:
            pub = rospy.Publisher("/tesse/seg_cam/camera_info", CameraInfo, queue_size=5)
            self.connected(pub, 2)
            end = t0 + duration
            while not rospy.is_shutdown() and rospy.get_time() < end and self.wall_left() > 0:
                bad.header.stamp = rospy.Time.now()
                pub.publish(bad)
                n += 1
                time.sleep(0.05)
        t1 = rospy.get_time()
        self.fault_window = (t0, t1)
        self.warn_window = (t0, t1 + 1.0)
        self.report.update(wrong_info_s=round(t1 - t0, 2), wrong_infos_published=n,
                           wrong_fx=round(bad.K[0], 1), wrong_cy=round(bad.K[5], 1))
        return ()

    def after_camera_info(self):
        t0, t1 = self.fault_window
        tol = float(rospy.get_param("~max_range_error", 0.5))
        with self.lock:
            during = [e for e in self.errors if t0 <= e[0] <= t1 + 1.0]
            worst_all = max((abs(m - g) - 0.05 * g for _, m, g in self.errors), default=None)
        self.assertGreater(len(during), 10, "too few /relative_cone_stamped during the fault")
        worst = max(during, key=lambda e: abs(e[1] - e[2]))
        self.report.update(cones_during_fault=len(during),
                           worst_range_error_during_fault_m=round(worst[1] - worst[2], 3),
                           at_true_range_m=round(worst[2], 2),
                           worst_excess_error_whole_run_m=round(worst_all, 3))
        self.assertLessEqual(abs(worst[1] - worst[2]), tol + 0.05 * worst[2],
                             f"/relative_cone_stamped {worst[1]:.2f} m for a cone {worst[2]:.2f} "
                             "m away during the wrong camera_info: it was used")
        for node in ("/cone_detector", "/homography_node"):
            held = self.rec.warnings(node, "held back")
            self.assertTrue(held, f"{node} did not report the held-back camera_info")
            adopted = self.rec.warnings(node, "changed and persisted")
            self.assertFalse(adopted, f"{node} adopted the wrong camera_info: {adopted[:1]}")

    # --- c. rejected frames ---------------------------------------------------------------
    def run_rejected(self):
        rec = self.rec
        duration = float(rospy.get_param("~duration", 3.0))
        true = rospy.wait_for_message("/tesse/seg_cam/rgb/image_raw", Image, 20.0)
        arr = image_to_numpy(true, desired="rgb8")
        h, w = arr.shape[:2]
        small = numpy_to_image(np.ascontiguousarray(arr[::2, ::2]), "rgb8")
        tiny = numpy_to_image(np.full((1, 1, 3), 128, np.uint8), "rgb8")
        huge = Image(height=3000, width=4000, encoding="rgb8", step=4000 * 3,
                     data=bytes(4000 * 3000 * 3))
        pub = rospy.Publisher("/tesse/seg_cam/rgb/image_raw", Image, queue_size=2)
        self.connected(pub, 1)
        self.connected(self.pub_enable, 1)
        t_off = rospy.get_time()
        self.pub_enable.publish(Bool(False))
        counts = {"wrong_size": 0, "1x1": 0, "4000x3000": 0, "2s_old": 0}
        i = 0
        end = t_off + duration
        while not rospy.is_shutdown() and rospy.get_time() < end and self.wall_left() > 0:
            now = rospy.Time.now()
            kind = "4000x3000" if i % 20 == 10 else ("wrong_size", "2s_old", "1x1")[i % 3]
            msg = {"wrong_size": small, "1x1": tiny, "4000x3000": huge, "2s_old": true}[kind]
            msg.header.frame_id = INJECTOR if kind != "2s_old" else true.header.frame_id
            msg.header.stamp = now - rospy.Duration(2.0) if kind == "2s_old" else now
            pub.publish(msg)
            counts[kind] += 1
            i += 1
            time.sleep(0.05)
        t_on = rospy.get_time()
        self.pub_enable.publish(Bool(True))
        self.assertTrue(wait_until(lambda: any(s > t_on for s in list(rec.infos)), 20.0),
                        "the camera did not come back")
        self.report.update(rejected_frames=counts, camera_size=f"{w}x{h}")
        self.check_stopped(t_off, t_on)
        self.assertTrue(wait_until(lambda: any(t > t_on and v > 1e-3 for t, v in
                                               rec.drives_between(t_on, math.inf)), 30.0),
                        "did not drive again once the camera was back")
        self.report["drives_again_s_after_camera_on"] = round(next(
            t for t, v in rec.drives_between(t_on, math.inf) if v > 1e-3) - t_on, 2)
        self.warn_window = (t_off, t_on)
        return ()

    def check_stopped(self, t_off, t_on):
        rec = self.rec
        rate = float(rospy.get_param("~control_rate", 20.0))
        timeout = rec.params.node.image_timeout
        slack = float(rospy.get_param("~stop_slack", 0.25))
        with rec.lock:
            infos = [s for s in rec.infos if t_off - 1.0 <= s <= t_on + 2.0]
            beats = [(s, a) for s, a in rec.beats if t_off <= a <= t_on]
        self.assertGreaterEqual(len(infos), 2, "no camera frames around the fault")
        gaps = [b - a for a, b in zip(infos, infos[1:])]
        k = max(range(len(gaps)), key=gaps.__getitem__)
        last, back = infos[k], infos[k + 1]
        self.report["camera_gap_s"] = round(back - last, 2)
        # Heartbeats during the fault: only for frames too old to count (the 2 s old ones).
        usable = [(s, a) for s, a in beats if s > last and a - s <= rec.params.node.max_stamp_age]
        self.report["heartbeats_during_fault"] = len(beats)
        self.assertFalse(usable, f"usable heartbeats from rejected frames: {usable[:3]}")
        drives, _, zero = rec.held_zero(last, min(back, t_on) - 0.05)
        self.assertIsNotNone(zero, f"never commanded zero speed after the last usable frame "
                             f"{last:.2f}: {drives[-8:]}")
        latency = zero - last
        self.report["stop_cmd_latency_s"] = round(latency, 3)
        self.assertLessEqual(latency, timeout + 2.0 / rate + slack,
                             f"zero speed only {latency:.2f} s after the last usable frame")
        odom = rec.odom_between(zero, back)
        rest = next((t for t, v in odom if v < 0.05), None)
        self.assertIsNotNone(rest, "the car never came to rest")
        self.report["at_rest_after_last_frame_s"] = round(rest - last, 3)
        self.assertLessEqual(rest - last, timeout + 2.0 / rate + slack + 1.0)
        crept = [(t, v) for t, v in odom if t > rest + 0.2 and v >= 0.05]
        self.assertFalse(crept, f"moved again without usable frames: {crept[:5]}")

    # --- d. refused reconfigure -----------------------------------------------------------
    def run_reconfigure(self):
        rec = self.rec
        client = self.client()
        keys = ("target_gap", "max_stamp_age", "image_timeout", "k_speed")
        before = {k: rospy.get_param(f"{NODE}/{k}") for k in keys}
        attempts = [("target_gap", 0.0), ("max_stamp_age", 0.0), ("image_timeout", 0.0),
                    ("k_speed", math.inf)]
        refused = {}
        for i, (name, value) in enumerate(attempts):
            n_warn = len(rec.warnings(NODE, "refused"))
            if i == 0:    # the command line a user types
                cmd = ["rosrun", "dynamic_reconfigure", "dynparam", "set", NODE, name,
                       str(value)]
                out = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
                self.assertEqual(out.returncode, 0, f"{cmd}: {out.stderr[-500:]}")
                # its answer went to dynparam: read the published update
                self.assertTrue(wait_until(lambda n=name: n in client.get_configuration(
                    timeout=30.0)["refused"], 60.0), f"{name}={value}: 'refused' does not say")
                answer = client.get_configuration(timeout=30.0)
            else:
                answer = client.update_configuration({name: value})   # the server's answer
            for key in keys:
                self.assertEqual(answer[key], before[key], f"{key} changed by {name}={value}")
                self.assertEqual(rospy.get_param(f"{NODE}/{key}"), before[key],
                                 f"{key} on the parameter server changed by {name}={value}")
            self.assertIn(name, answer["refused"], f"{name}={value}: 'refused' does not say")
            self.assertTrue(wait_until(lambda n=n_warn: len(rec.warnings(NODE, "refused")) > n,
                                       60.0), f"{name}={value}: no WARN on /rosout")
            refused[name] = answer["refused"][:100]
        out = subprocess.run(["rosrun", "dynamic_reconfigure", "dynparam", "get", NODE],
                             capture_output=True, text=True, timeout=120)
        self.assertIn("refused", out.stdout)
        self.report["refused"] = refused
        self.report["values_kept"] = before
        return ()

    # --- e. simulator kill -9 and restart ---------------------------------------------------
    def run_sim_restart(self):
        rec = self.rec
        old = pid_of("/tesse_sim")
        self.assertIsNotNone(old)
        t_kill, w_kill = rospy.get_time(), time.time()
        os.kill(old, signal.SIGKILL)
        limit = float(rospy.get_param("~respawn_limit", 30.0))
        self.assertTrue(wait_until(lambda: pid_of("/tesse_sim") not in (None, old), limit),
                        "the simulator was not respawned")
        self.assertTrue(wait_until(lambda: rec.odom_wall and rec.odom_wall[-1] > w_kill + 0.2
                                   and rospy.get_time() < t_kill, limit),
                        "no odometry on a restarted clock")
        w_back, t_back = time.time(), rospy.get_time()
        with rec.lock:
            rec.started = None      # the car is back at the spawn: a new approach
        self.report.update(sim_killed_at_sim_s=round(t_kill, 2), sim_back_at_sim_s=round(t_back, 2),
                           sim_down_wall_s=round(w_back - w_kill, 2))
        self.w_back, self.t_back = w_back, t_back
        self.assertTrue(wait_until(lambda: rec.started is not None, 30.0),
                        "the car did not move again after the simulator restarted")
        return ("/tesse_sim",)

    def after_sim_restart(self):
        rec = self.rec
        # The gaps by the commands' stamps (the restarted simulator's clock), not wall time:
        # a loaded machine delays every process alike, a controller stuck in a sleep on the
        # old clock leaves a gap in sim time.
        with rec.lock:
            stamps = [t for t, w, _ in rec.drives if w >= self.w_back - 1e-3]
        stamps = [self.t_back] + stamps
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        worst = max(gaps, default=math.inf)
        self.report.update(drives_after_restart=len(stamps) - 1,
                           max_drive_gap_after_restart_sim_s=round(worst, 3))
        self.assertLessEqual(worst, float(rospy.get_param("~max_drive_gap", 1.0)),
                             "the controller went silent after the simulator restarted")
        jumps = rec.warnings(NODE, "clock went back")
        self.report["clock_jump_warnings"] = len(jumps)
        self.assertEqual(len(jumps), 1, f"one clock jump, one warning: {jumps}")

    # --- f. absurd targets --------------------------------------------------------------
    def run_absurd_target(self):
        duration = float(rospy.get_param("~duration", 3.0))
        pub = rospy.Publisher("/relative_cone_stamped", PointStamped, queue_size=5)
        self.connected(pub, 1)
        t0 = rospy.get_time()
        n = 0
        while not rospy.is_shutdown() and rospy.get_time() < t0 + duration \
                and self.wall_left() > 0:
            msg = PointStamped()
            msg.header.frame_id, msg.header.stamp = "base_link_gt", rospy.Time.now()
            msg.point.x, msg.point.y = (1e20, 0.0) if n % 2 == 0 else (NAN, NAN)
            pub.publish(msg)
            n += 1
            time.sleep(0.05)
        t1 = rospy.get_time()
        self.fault_window = (t0, t1)
        self.warn_window = (t0, t1)
        self.report.update(absurd_targets_published=n, absurd_s=round(t1 - t0, 2))
        return ()

    def after_absurd_target(self):
        t0, t1 = self.fault_window
        warns = [w for w in self.rec.warnings(NODE, "absurd target") if t0 - 0.5 <= w[0] <= t1 + 1]
        self.report["absurd_target_warnings"] = len(warns)
        self.assertGreaterEqual(len(warns), 1, "absurd targets dropped silently")
        self.assertLessEqual(len(warns), math.ceil((t1 - t0 + 1.5) / 2.0) + 1,
                             f"absurd-target warnings not throttled: {len(warns)}")


if __name__ == "__main__":
    rospy.init_node("safety_test")
    rostest.rosrun("visual_servoing_tesse", "safety", SafetyTest, sys.argv)
