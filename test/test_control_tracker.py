"""The world-frame cone tracker, the odometry history and the image watchdog."""
import math

import numpy as np
import pytest

from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.control.tracker import ConeTracker, OdometryHistory
from visual_servoing_tesse.control.watchdog import Watchdog
from visual_servoing_tesse.geometry.pose import Pose2D, yaw_from_quaternion

PARAMS = load_controller_params()


def test_pose_round_trip():
    pose = Pose2D(3.0, -2.0, 0.7)
    wx, wy = pose.point_to_world(4.0, 1.5)
    np.testing.assert_allclose(pose.point_to_base(wx, wy), (4.0, 1.5), atol=1e-12)
    np.testing.assert_allclose(Pose2D(0, 0, math.pi / 2).point_to_world(1.0, 0.0), (0.0, 1.0),
                               atol=1e-12)
    # the array forms (the simulator's) agree with the one-point forms (the controller's)
    np.testing.assert_allclose(pose.to_world([[4.0, 1.5]])[0], (wx, wy), atol=1e-12)
    np.testing.assert_allclose(pose.to_base([[wx, wy]])[0], (4.0, 1.5), atol=1e-12)


@pytest.mark.parametrize("yaw", [-3.0, -1.0, 0.0, 0.5, 2.9])
def test_yaw_from_quaternion(yaw):
    q = (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))
    assert yaw_from_quaternion(*q) == pytest.approx(yaw)


def test_odometry_history_interpolates_and_trims():
    h = OdometryHistory(span=1.0)
    for i in range(30):
        h.add(0.1 * i, Pose2D(float(i), 0.0, 0.1 * i))
    p = h.at(2.55)
    assert p.x == pytest.approx(25.5) and p.yaw == pytest.approx(2.55)
    assert h.at(-5.0) == h.at(0.0) and h.at(0.0).x >= 19.0   # clamped to the kept span
    h.add(0.0, Pose2D(0, 0, 0))                      # clock went back: start over
    assert h.latest() == (0.0, Pose2D(0, 0, 0))


def test_tracker_averages_noisy_measurements_from_a_moving_car():
    rng = np.random.default_rng(1)
    cone = np.array([12.0, 3.0])
    tr = ConeTracker(PARAMS.tracker)
    for i in range(200):
        pose = Pose2D(0.04 * i, 0.01 * i, 0.002 * i)
        rel = np.array(pose.point_to_base(*cone))
        r = np.hypot(*rel)
        tr.update(0.05 * i, pose, *(rel + rng.normal(0, 0.005 * r, 2)))
    np.testing.assert_allclose(tr.world(), cone, atol=0.05)
    # Carried by odometry alone, without a measurement:
    pose = Pose2D(9.0, 2.0, 0.4)
    np.testing.assert_allclose(tr.relative(pose), pose.point_to_base(*cone), atol=0.05)


def test_tracker_rejects_an_outlier_then_resets_on_a_moved_cone():
    tr = ConeTracker(PARAMS.tracker)
    pose = Pose2D(0.0, 0.0, 0.0)
    for i in range(20):
        assert tr.update(0.05 * i, pose, 5.0, 0.0)
    assert not tr.update(1.0, pose, 8.0, 2.0)          # one wild measurement
    np.testing.assert_allclose(tr.world(), (5.0, 0.0), atol=0.01)
    for i in range(PARAMS.tracker.reset_after):
        tr.update(1.1 + 0.05 * i, pose, 8.0, 2.0)       # it stays there: the cone moved
    np.testing.assert_allclose(tr.world(), (8.0, 2.0), atol=0.01)


def test_near_measurements_weigh_more():
    tr = ConeTracker(PARAMS.tracker)
    tr.update(0.0, Pose2D(0, 0, 0), 15.3, 0.0)         # far, 0.3 m off
    for i in range(5):
        tr.update(1.0 + 0.05 * i, Pose2D(12.0, 0, 0), 3.0, 0.0)
    assert tr.world()[0] == pytest.approx(15.0, abs=0.03)


def test_tracker_lost_timeout():
    tr = ConeTracker(PARAMS.tracker)
    assert tr.lost(0.0)
    tr.update(0.0, Pose2D(0, 0, 0), 5.0, 0.0)
    assert PARAMS.tracker.lost_timeout == 3.0          # finite: an unmeasured cone expires
    assert not tr.lost(2.9) and tr.lost(3.1)
    tr.params = PARAMS.replace(lost_timeout=2.0).tracker
    assert not tr.lost(1.5) and tr.lost(2.5)


def test_tracker_ignores_nan():
    tr = ConeTracker(PARAMS.tracker)
    assert not tr.update(0.0, Pose2D(0, 0, 0), float("nan"), 0.0)
    assert not tr.has_estimate


def test_watchdog():
    w = Watchdog(0.5)
    assert not w.alive(0.0)
    w.tick(1.0)
    assert w.alive(1.4) and not w.alive(1.6) and not w.alive(0.5)
    assert Watchdog(0.0).alive(123.0)


def feed(ctl, t, cone=(6.0, 0.0), image=True, target=True):
    pose = Pose2D(0.0, 0.0, 0.0)
    ctl.on_odometry(t, pose)
    if image:
        ctl.on_frame(t)
    if target:
        ctl.on_target(t, *cone)
    return ctl.step(t)


def test_controller_stops_without_images_and_resumes():
    ctl = Controller(PARAMS)
    assert feed(ctl, 0.0).command.speed > 0
    out = None
    for i in range(1, 12):
        out = feed(ctl, 0.05 * i, image=False)
    assert out.status == "no_image" and out.command.speed == 0.0
    assert out.errors is not None                      # errors still published
    assert feed(ctl, 0.65).command.speed > 0


def test_controller_stays_stopped_when_the_cone_is_never_seen():
    ctl = Controller(PARAMS)
    for i in range(20):
        out = feed(ctl, 0.05 * i, target=False)
        assert out.command.speed == 0.0 and out.status == "no_target" and out.errors is None


def test_controller_search_behaviour():
    ctl = Controller(PARAMS.replace(search_speed=0.5, search_steer=0.3))
    out = feed(ctl, 0.0, target=False)
    assert out.phase == "search" and out.command.speed == 0.5 and out.command.steer == 0.3


def test_controller_without_odometry_uses_fresh_measurements_only():
    ctl = Controller(PARAMS)
    ctl.on_frame(0.0)
    ctl.on_target(0.0, 6.0, 0.0)
    assert ctl.step(0.0).command.speed > 0
    ctl.on_frame(0.6)
    assert ctl.step(0.6).status == "no_target"


def test_controller_never_outputs_nan():
    ctl = Controller(PARAMS)
    ctl.on_odometry(0.0, Pose2D(0, 0, 0))
    ctl.on_frame(0.0)
    ctl.on_target(0.0, float("inf"), float("nan"))
    out = ctl.step(0.0)
    assert math.isfinite(out.command.speed) and math.isfinite(out.command.steer)


def test_odometry_pose_names_what_is_not_finite():
    from visual_servoing_tesse.geometry.pose import odometry_pose
    s = math.sin(0.3)
    pose, why = odometry_pose(1.0, -2.0, 0.0, 0.0, s, math.cos(0.3))
    assert why is None and pose.yaw == pytest.approx(0.6)
    # an infinite qz used to pass: atan2(inf, -inf) is a finite heading
    assert odometry_pose(0.0, 0.0, 0.0, 0.0, math.inf, 1.0) == (None, "non-finite qz=inf")
    assert odometry_pose(math.nan, 0.0, 0.0, 0.0, 0.0, 1.0) == (None, "non-finite x=nan")
