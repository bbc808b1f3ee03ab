"""Shared by the fault rostest nodes (fault_camera_outage_node.py,
fault_malformed_images_node.py, fault_kill_perception_node.py): the running parking stack
on the built-in simulator (parking.launch, cone_far), a fault injected ``~fault_after`` s
(sim) after the car first moves, then the judgement.

``FaultTest`` is the unittest case; a subclass names its fault (``FAULT``) and injects it
in ``inject()``, which returns the nodes it killed (whose pid may change). Every run must
then end parked, judged on /tesse_sim/ground_truth/cone by ``safety_harness.judge_park``
(``evaluation.metrics.parking_outcome``: cone centre 0.46-0.61 m ahead of the robot.yaml
front bumper, within ``~max_bearing_deg``, at rest), and throughout: every drive command
finite, the car's footprint ``min_clearance`` clear of the cone's surface and the bumper
never within ``~min_gap`` of the cone's centre, no node but the killed ones restarted
(same pid: respawn would hide a crash), no 'Traceback' and no ERROR/FATAL on /rosout or in
the run's log files, and the warnings the faults cause throttled (at most
``~max_warn_rate`` per sim second per node, in the window a subclass sets in
``warn_window``). The measured figures are logged as one 'fault_report:' line.

Times are sim seconds (/clock) unless a name says wall.
"""
import os
import sys
import time
import unittest

import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Bool

from visual_servoing_tesse.msg import ConeObservation, LaneLine, cone_location

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until  # noqa: E402
from safety_harness import (STACK, Recorder, check_logs, judge_park,  # noqa: E402
                            pid_of, wait_parked, wait_stack)


class FaultRecorder(Recorder):
    """``safety_harness.Recorder`` plus the perception's outputs (arrival, sim s)."""

    def __init__(self):
        super().__init__()
        self.relative_cone = []     # t of /relative_cone messages
        self.boxes = []             # t of /relative_cone_box messages
        rospy.Subscriber("/relative_cone", cone_location, self.on_relative_cone, queue_size=50)
        rospy.Subscriber("/relative_cone_box", ConeObservation, self.on_box, queue_size=50)

    def on_relative_cone(self, _msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            self.relative_cone.append(now)

    def on_box(self, _msg):
        now = rospy.get_time()
        if now <= 0.0:
            return  # /clock has not reached this node yet (rospy.get_time() is 0 then, under load)
        with self.lock:
            self.boxes.append(now)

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


class FaultTest(unittest.TestCase):
    """One fault injected into the running stack; see the module's docstring."""

    FAULT = ""      # the fault's name in the report

    def setUp(self):
        # Subscribe once the stack has registered (safety_harness.wait_stack says why).
        wait_stack(STACK, 60.0)
        self.rec = FaultRecorder()
        self.wall_limit = float(rospy.get_param("~wall_limit", 240.0))
        self.w0 = time.time()
        self.report = {"fault": self.FAULT}
        self.warn_window = None     # (t0, t1): the sim span whose warnings must be throttled
        self.t_resume = None        # sim time the fault ended
        self.pub_enable = rospy.Publisher("/tesse_sim/camera_enabled", Bool, queue_size=1,
                                          latch=True)

    def inject(self):
        """The fault; returns the names of the nodes it killed."""
        raise NotImplementedError

    # ------------------------------------------------------------------ helpers
    def wall_left(self):
        return self.wall_limit - (time.time() - self.w0)

    def wait_until(self, pred, wall_timeout):
        return wait_until(pred, min(wall_timeout, max(0.0, self.wall_left())), step=0.02)

    def wait_sim(self, until):
        """Sleep until sim time ``until``."""
        self.wait_until(lambda: rospy.get_time() >= until, 1e9)

    def set_camera(self, on: bool):
        """Switch the simulator's camera; returns the sim time just before the switch."""
        self.assertTrue(self.wait_until(lambda: self.pub_enable.get_num_connections() > 0, 20),
                        "the simulator does not listen to /tesse_sim/camera_enabled")
        t = rospy.get_time()
        self.pub_enable.publish(Bool(on))
        return t

    def camera_size(self):
        info = rospy.wait_for_message("/tesse/seg_cam/camera_info", CameraInfo, timeout=20.0)
        return int(info.width), int(info.height)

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

    def inject_round_robin(self, duration, kinds, rate_hz=40.0):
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

    def check_stopped(self, t_off, t_on, label):
        """Zero speed commanded soon after the last image before ``t_on`` and kept until
        images came back; returns (last image, first zero command, at rest) sim times."""
        rec = self.rec
        rate = float(rospy.get_param("~control_rate", 20.0))
        timeout = float(rospy.get_param("~image_timeout", 0.5))
        slack = float(rospy.get_param("~stop_slack", 0.25))
        last_img, back = rec.outage(t_off, t_on)
        self.assertIsNotNone(last_img, f"{label}: no images around the fault")
        # Drive stamps are the controller's clock, which may trail the simulator's by a
        # tick: a command stamped just before ``back`` can already answer that image.
        # Before ``t_on`` (this node's clock, behind the simulator's) none can.
        drives, moving, zero = rec.held_zero(last_img, min(back, t_on) - 0.05)
        self.assertIsNotNone(zero, f"{label}: never commanded zero speed between the last "
                             f"image {last_img:.2f} and {t_on:.2f}: {drives[-8:]}")
        latency = zero - last_img
        # (the message is built eagerly: with no moving command at all there is no last one)
        last_moving = f"{moving[-1] - last_img:.2f} s after it" if moving else "none"
        self.assertLessEqual(latency, timeout + 2.0 / rate + slack,
                             f"{label}: zero speed only {latency:.2f} s after the last image "
                             f"(last moving command {last_moving})")
        odom = rec.odom_between(zero, back)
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

    # ------------------------------------------------------------------ the test
    def test_fault(self):
        rec = self.rec
        self.assertTrue(self.wait_until(lambda: all(pid_of(n) for n in STACK), 60.0),
                        f"stack not up: { {n: pid_of(n) for n in STACK} }")
        pids = {n: pid_of(n) for n in STACK}
        self.assertTrue(self.wait_until(lambda: rec.started is not None, 90.0),
                        "the car never moved")
        t_fault = rec.started + float(rospy.get_param("~fault_after", 1.0))
        self.wait_sim(t_fault)
        with rec.lock:
            self.report["speed_at_fault"] = round(rec.speed or 0.0, 2)
        killed = self.inject()
        t_end = rospy.get_time()
        self.report["sim_s_to_fault_end"] = round(t_end - rec.started, 2)
        time_limit = float(rospy.get_param("~time_limit", 60.0))
        settle = float(rospy.get_param("~settle", 1.5))
        parked_at = wait_parked(rec, t_end, max(0.0, self.wall_left()), settle=settle,
                                need_move=False,
                                sim_deadline=rec.started + time_limit + settle)
        self.check_everything(pids, killed, parked_at)

    def check_everything(self, pids, killed, parked_at):
        rec = self.rec
        with rec.lock:
            warns = list(rec.warns)
        # Pids: only the killed nodes may have changed (respawn would hide a crash).
        now_pids = {n: pid_of(n) for n in STACK}
        for name in STACK:
            if name in killed:
                self.assertNotIn(now_pids[name], (None, pids[name]), f"{name} pid")
            else:
                self.assertEqual(now_pids[name], pids[name],
                                 f"{name} restarted (crashed?) during the fault")
        # Warnings the fault causes: throttled.
        if self.warn_window is not None:
            t0, t1 = self.warn_window
            span = max(1.0, t1 - t0)
            per_node = {}
            for t, name, _ in warns:
                if t0 <= t <= t1:
                    per_node[name] = per_node.get(name, 0) + 1
            self.report["warnings_per_node"] = per_node
            limit = float(rospy.get_param("~max_warn_rate", 3.0))
            for name, count in per_node.items():
                self.assertLessEqual(count / span, limit, f"{name}: {count} warnings in "
                                     f"{span:.1f} s: not throttled")
        texts = sorted({f"{name}: {(text.splitlines() or [''])[0][:110]}"
                        for _, name, text in warns})
        rospy.loginfo("fault_report warnings:\n  %s", "\n  ".join(texts))
        # The end: parked, never too near; the logs clean. The report is logged either way.
        try:
            self.report.update(rec.figures())
            self.assertIsNotNone(parked_at, "the car did not come to rest after the fault")
            self.report.update(judge_park(
                self, rec, parked_at,
                max_bearing_deg=float(rospy.get_param("~max_bearing_deg", 5.0))))
            if self.t_resume is not None:
                self.report["parked_sim_s_after_fault_end"] = round(parked_at - self.t_resume,
                                                                    2)
            check_logs(self, rec, self.report)
            min_gap = self.report["min_bumper_gap_m"]
            self.assertGreaterEqual(min_gap, float(rospy.get_param("~min_gap", 0.3)),
                                    f"bumper came within {min_gap:.2f} m of the cone centre")
        finally:
            rospy.loginfo("fault_report: %s", self.report)
