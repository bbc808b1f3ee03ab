"""parking_controller's status log (control.status_log.StatusLog): start-up waits and a
lane's end at INFO (once), a stop after that at WARN; and its inputs
(control.inputs.ControllerInputs) that must not pass silently, nor count (issue 22)."""
import math
import threading
import types

import pytest
from control_helpers import RecordingLog

from visual_servoing_tesse.control.command import Status
from visual_servoing_tesse.control.inputs import ControllerInputs
from visual_servoing_tesse.control.modes import ground_contact_to_centre, mode_of
from visual_servoing_tesse.control.status_log import StatusLog
from visual_servoing_tesse.geometry.pose import odometry_pose

NAME = "/parking_controller"


NODE = types.SimpleNamespace(target_timeout=0.5, heartbeat_topic="/hb",
                             target_topic="/relative_cone_stamped", image_topic="/img")
OK, NO_IMAGE, NO_TARGET = Status.OK, Status.NO_IMAGE, Status.NO_TARGET


def run(mode, events):
    log = RecordingLog()
    status_log = StatusLog(NAME, log, mode_of(mode))
    for now, status in events:
        status_log.status(now, status, NODE)
    return [(lv, t) for lv, t, _ in log.lines]


def test_line_follow_start_up_is_info_and_the_lane_end_is_logged_once():
    events = [(0.1 * i, NO_IMAGE) for i in range(5)] + \
             [(0.5 + 0.1 * i, NO_TARGET) for i in range(5)] + \
             [(1.0 + 0.05 * i, OK) for i in range(100)] + \
             [(6.0 + 0.05 * i, NO_TARGET) for i in range(10)] + \
             [(6.5 + 0.05 * i, OK) for i in range(10)] + \
             [(7.0 + 0.05 * i, NO_TARGET) for i in range(100)]
    assert run("line_follow", events) == [
        ("INFO", "/parking_controller: waiting for the first usable camera frame on /hb (or, while "
         "none has come, an image on /img)"),
        ("INFO", "/parking_controller: waiting for the first lane point on /relative_cone_stamped"),
        ("WARN", "/parking_controller: lost the lane line for 1.0 s mid-lane "
                 "(stopped meanwhile)"),
        ("INFO", "/parking_controller: lane ended (no lane line in view for 2.5 s): stopped "
                 "until one is seen")]


def test_a_lane_back_in_view_after_its_end_is_info():
    events = [(0.0, OK)] + [(0.1 + 0.1 * i, NO_TARGET) for i in range(30)] + [(3.5, OK)]
    assert run("line_follow", events)[-1] == (
        "INFO", "/parking_controller: lane line back in view: following again")


def test_parking_cone_lost_after_seen_is_a_warning():
    assert run("parking", [(0.0, NO_TARGET), (0.1, NO_TARGET), (0.2, OK),
                           (0.3, NO_TARGET)]) == [
        ("INFO", "/parking_controller: waiting for the first cone on /relative_cone_stamped"),
        ("WARN", "/parking_controller: stopped: no_target")]


def test_the_envelope_log_warns_an_adopted_braking_and_a_grown_reaction_time():
    log = RecordingLog()
    status_log = StatusLog(NAME, log, mode_of("parking"))
    ok = types.SimpleNamespace(reaction_time=0.25, speed_limit=2.0, law_speed=1.0)
    status_log.envelope(ok, "observed braking 2.00 +- 0.01 m/s^2 ...", nominal=0.25)
    assert log.texts() == ["/parking_controller: observed braking 2.00 +- 0.01 m/s^2 ..."]
    slow = types.SimpleNamespace(reaction_time=0.9, speed_limit=1.0, law_speed=2.0)
    status_log.envelope(slow, None, nominal=0.25)
    assert "reaction time 0.90 s" in log.texts()[-1]
    assert "caps the speed at 1.00 m/s" in log.texts()[-1]
    assert log.lines[-1][2] is not None, "the reaction-time warning must be throttled"
    nan = types.SimpleNamespace(reaction_time=math.nan, speed_limit=0.0, law_speed=0.0)
    status_log.envelope(nan, None, nominal=0.25)
    assert len(log.lines) == 2


# --- inputs that must not pass silently, nor count (issue 22)
class FakeController:
    def __init__(self, mode):
        self.mode = mode_of(mode)
        self.frames, self.odometry, self.targets, self.sources = [], [], [], []
        self.hold_hidden = False
        self.safety = types.SimpleNamespace(cone_radius=0.15)

    def on_frame(self, now):
        self.frames.append(now)

    def on_odometry(self, t, pose):
        self.odometry.append((t, pose))

    def plausible(self, x, y):
        return math.isfinite(x) and math.isfinite(y) and math.hypot(x, y) < 30.0

    def on_target(self, t, x, y, now=None):
        self.targets.append((t, x, y))

    def on_course_target(self, arrival, x, y):
        self.targets.append((arrival, x, y))

    def on_course_source(self, t_image, arrival):
        self.sources.append((t_image, arrival))


def inputs(mode="parking"):
    """ControllerInputs over a recording controller; its log in ``.log``."""
    node = types.SimpleNamespace(
        mode=mode, max_stamp_age=0.5, measurement_latency=0.1,
        heartbeat_topic="/cone_detector/heartbeat", target_topic="/relative_cone_stamped",
        topics=types.SimpleNamespace(odometry_topic="/tesse/odom", cone_topic="/relative_cone"))
    params = types.SimpleNamespace(node=node, safety=types.SimpleNamespace(
        cone_radius=0.15, max_cone_range=30.0))
    return ControllerInputs(FakeController(mode), params, RecordingLog(), NAME, threading.Lock())


def test_nan_odometry_is_dropped_with_a_throttled_warning():
    ins = inputs()
    ins.odometry(*odometry_pose(1.0, 2.0, 0.0, 0.0, 0.0, 1.0), 100.0, 100.0)
    assert len(ins.controller.odometry) == 1 and ins.log.lines == []
    t, pose = ins.controller.odometry[0]
    assert (pose.x, pose.y, pose.yaw) == (1.0, 2.0, 0.0)
    for bad in ((math.nan, 0.0, 0.0, 1.0), (0.0, 0.0, math.inf, 1.0),
                (0.0, -math.inf, 0.0, math.nan)):
        x, y, qz, qw = bad
        ins.odometry(*odometry_pose(x, y, 0.0, 0.0, qz, qw), 100.0, 100.0)
    assert len(ins.controller.odometry) == 1, "a NaN pose reached the tracker"
    assert len(ins.log.lines) == 3
    assert all(every is not None and every > 0 for _, _, every in ins.log.lines), \
        "every NaN odometry warning must be throttled"
    assert ins.log.texts()[0] == \
        "/parking_controller: odometry on /tesse/odom dropped: non-finite x=nan"
    assert "non-finite y=-inf, qw=nan" in ins.log.texts()[2]


def test_a_heartbeat_stamped_zero_does_not_keep_the_camera_watchdog_alive():
    ins = inputs()
    ins.heartbeat(99.98, 100.0)
    assert ins.controller.frames == [100.0], "a fresh stamped frame counts"
    for _ in range(20):
        ins.heartbeat(0.0, 100.0)
    assert ins.controller.frames == [100.0], "a heartbeat stamped 0 counted as a frame"
    assert len(ins.log.lines) == 20
    assert all(every is not None and every >= 2.0 for _, _, every in ins.log.lines), \
        "the stamp-0 warning must be throttled"
    assert "stamp 0 on /cone_detector/heartbeat does not count" in ins.log.texts()[0]


def learn(ins, now=100.0):
    """Twenty heartbeats on this node's clock: the skew is learned as 0."""
    for _ in range(20):
        ins.heartbeat(now - 0.02, now)
    assert not ins.fresh.learning


def test_a_heartbeat_stamped_ahead_names_the_ahead_rule():
    """issue #26 item 6: "camera frame -0.15 s old ... (max_stamp_age 0.5 s)" named a limit
    that was not broken; the warning names the 0.1 s-ahead window."""
    ins = inputs()
    learn(ins)
    ins.heartbeat(100.15, 100.0)
    assert ins.log.texts() == [
        "/parking_controller: camera frame on /cone_detector/heartbeat does not count: stamped "
        "0.15 s ahead of this node's clock (> the 0.1 s a stamp may lead it)"]
    ins.heartbeat(99.0, 100.0)
    assert ins.log.texts()[-1].endswith("does not count: 1.00 s old (> max_stamp_age 0.5 s)")


def test_a_stale_target_is_dropped_and_a_fresh_one_carries_its_stamp():
    ins = inputs()
    learn(ins, now=10.0)
    ins.target(8.0, 0.0, 10.0 - 2.0, 10.0)                  # 2 s old: stale
    assert ins.controller.targets == []
    assert any("2.00 s old" in t and "dropped" in t for t in ins.log.texts())
    ins.target(8.0, 0.0, 10.0 - 0.1, 10.0)                  # fresh: dated by its stamp
    assert ins.controller.targets == [(9.9, 8.0, 0.0)]


def test_a_target_while_the_skew_is_learned_is_dated_by_its_arrival():
    ins = inputs()
    ins.target(8.0, 0.0, 3.0, 10.0)
    assert ins.controller.targets == [(10.0 - 0.1, 8.0, 0.0)]


def test_the_course_target_drives_only_without_stamped_targets_and_not_twice():
    ins = inputs()
    ins.course_target(4.0, 0.0, 10.0, stamped_published=False)
    ins.course_target(4.0, 0.0, 10.1, stamped_published=False)     # the skeleton's repeat
    assert ins.controller.targets == [(10.0, 4.15, 0.0)]           # its centre: + r_base
    ins.course_target(5.0, 0.0, 10.2, stamped_published=True)
    assert len(ins.controller.targets) == 1
    assert ins.controller.hold_hidden


def test_the_course_converters_stamped_input_is_handed_over_once_the_skew_is_known():
    ins = inputs()
    ins.course_source(9.9, 10.0)
    assert ins.controller.sources == []          # skew still learned: its stamp says nothing
    learn(ins, now=10.0)
    ins.course_source(0.0, 10.0)
    ins.course_source(9.9, 10.0)
    assert ins.controller.sources == [(9.9, 10.0)]


def test_ground_contact_to_centre():
    assert ground_contact_to_centre(3.0, 4.0, 0.5) == pytest.approx((3.3, 4.4))
    assert ground_contact_to_centre(0.0, 0.0, 0.5) == (0.0, 0.0)


def test_images_feed_the_watchdog_until_a_heartbeat_arrives():
    ins = inputs()
    assert ins.image(9.95, 10.0) and ins.controller.frames == [10.0]
    ins.heartbeat(10.05, 10.1)
    assert not ins.image(10.1, 10.2) and ins.controller.frames == [10.0, 10.1]
