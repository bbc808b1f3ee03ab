"""The parking law, open loop and in closed loop on a kinematic bicycle with perfect perception.

The bicycle here is this test's own (body-centre reference, steering-rate and
acceleration limits, the contract's 2.7 m wheelbase and 40 deg lock), so the law is
checked independently of the simulator package. "Perfect perception" reports the
true cone position whenever the cone's top is in the camera's view; the tracker
carries it from odometry when it is not.
"""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visual_servoing_tesse.control.command import ControlErrors
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.control.parking import (
    ParkingState, Phase, parking_errors, parking_law, plan_aligns, steer_for_curvature)
from visual_servoing_tesse.control.pure_pursuit import line_follow_errors
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.sim.tracks import PARKING_CONE_XY

PARAMS = load_controller_params()
VEH = PARAMS.vehicle
D_GOAL = PARAMS.target_distance          # 2.73 m from base_link_gt
BUMPER = VEH.bumper_offset


class Bicycle:
    """Kinematic bicycle about the body centre (l_r = 1.35 m) with actuator limits."""

    def __init__(self, wheelbase=2.7, lr=1.35, max_steer=2 * math.pi / 9, steer_rate=3.0,
                 accel=4.0, decel=8.0):
        self.x = self.y = self.yaw = self.v = self.delta = 0.0
        self.L, self.lr, self.max_steer, self.steer_rate = wheelbase, lr, max_steer, steer_rate
        self.accel, self.decel = accel, decel
        self.cmd = (0.0, 0.0)

    def step(self, dt, substeps=5):
        v_cmd, d_cmd = self.cmd
        d_cmd = max(-self.max_steer, min(self.max_steer, d_cmd))
        h = dt / substeps
        for _ in range(substeps):
            self.delta += max(-self.steer_rate * h, min(self.steer_rate * h, d_cmd - self.delta))
            rate = self.decel if abs(v_cmd) < abs(self.v) or v_cmd * self.v < 0 else self.accel
            self.v += max(-rate * h, min(rate * h, v_cmd - self.v))
            beta = math.atan(self.lr * math.tan(self.delta) / self.L)
            self.x += self.v * math.cos(self.yaw + beta) * h
            self.y += self.v * math.sin(self.yaw + beta) * h
            self.yaw += self.v * math.cos(beta) * math.tan(self.delta) / self.L * h

    @property
    def pose(self):
        return Pose2D(self.x, self.y, self.yaw)


HALF_FOV = math.radians(40.0)


def cone_visible(rx, ry, half_fov=HALF_FOV):
    """The cone's top is in view: ahead of the camera (1.5 m) by 0.9 m and inside the FOV."""
    depth = rx - 1.5
    return depth > 0.9 and abs(math.atan2(ry - 0.05, depth)) < half_fov


def park(cone_xy, params=PARAMS, t_max=40.0, dt=0.05, noise=0.0, seed=0, hold=1.0):
    """Closed loop at 20 Hz; returns (time, gap to bumper, bearing deg, final phase, log)."""
    rng = np.random.default_rng(seed)
    ctl = Controller(params)
    car = Bicycle()
    t, parked_since, log = 0.0, None, []
    while t < t_max:
        pose = car.pose
        ctl.on_odometry(t, pose)
        ctl.on_frame(t)
        rx, ry = pose.point_to_base(*cone_xy)
        if cone_visible(rx, ry):
            r = math.hypot(rx, ry)
            ctl.on_target(t, rx + noise * r * rng.normal(), ry + noise * r * rng.normal())
        out = ctl.step(t)
        assert math.isfinite(out.command.speed) and math.isfinite(out.command.steer)
        car.cmd = (out.command.speed, out.command.steer)
        log.append((t, out.command.speed, out.phase))
        car.step(dt)
        t += dt
        if out.phase == "parked" and abs(car.v) < 1e-3:
            parked_since = t if parked_since is None else parked_since
            if t - parked_since >= hold:
                break
        else:
            parked_since = None
    rx, ry = car.pose.point_to_base(*cone_xy)
    return t, math.hypot(rx, ry) - BUMPER, math.degrees(math.atan2(ry, rx)), out.phase, log


def direction_changes(log):
    signs = [np.sign(v) for _, v, _ in log if abs(v) > 0.05]
    return sum(1 for a, b in zip(signs, signs[1:]) if a != b)


STARTS = {
    "straight_mid": (8.0, 0.0),
    "left_mid": (8.0, 3.0),
    "right_mid": (8.0, -3.0),
    "left_long": (15.0, 6.0),
    "right_long": (15.0, -8.0),
    "very_far": (20.0, 1.0),
    "very_far_side": (18.0, -10.0),
    "near_left": (3.5, 1.5),
    "near_right": (3.2, -1.3),
    "near_wide": (5.0, 2.8),
    "too_close": (2.5, 0.0),
    "too_close_side": (2.6, 0.35),
    "course_spawn": PARKING_CONE_XY,     # big_cone_parking: the car starts at the origin
}


@pytest.mark.parametrize("name", sorted(STARTS))
def test_parks_from_every_kind_of_start(name):
    t, gap, bearing, phase, log = park(STARTS[name])
    assert phase == "parked", f"{name}: ended {phase} after {t:.1f} s"
    assert t < 40.0
    assert 0.46 <= gap <= 0.61, f"{name}: gap {gap:.3f} m"
    assert abs(bearing) <= 2.0, f"{name}: bearing {bearing:.2f} deg"
    assert direction_changes(log) <= 3, f"{name}: oscillates"


def test_near_side_start_needs_a_maneuver():
    _, _, _, phase, log = park(STARTS["near_right"])
    assert phase == "parked"
    assert any(p == "backup" for _, _, p in log)
    assert any(v < -0.1 for _, v, _ in log) and any(v > 0.1 for _, v, _ in log)


def test_too_close_backs_up_straight():
    _, gap, _, _, log = park(STARTS["too_close"])
    assert all(v <= 1e-9 for _, v, _ in log), "should only reverse"
    assert 0.46 <= gap <= 0.61


def test_parks_with_noisy_measurements():
    t, gap, bearing, phase, _ = park((10.0, 2.0), noise=0.01, seed=3)
    assert phase == "parked" and 0.46 <= gap <= 0.61 and abs(bearing) <= 2.5


@settings(max_examples=25, deadline=None)
@given(r=st.floats(3.0, 18.0), bearing=st.floats(-0.6, 0.6))
def test_parks_from_random_starts_in_view(r, bearing):
    cone = (r * math.cos(bearing), r * math.sin(bearing))
    if not cone_visible(*cone):
        return
    t, gap, b, phase, _ = park(cone)
    assert phase == "parked" and 0.46 <= gap <= 0.61 and abs(b) <= 2.0, (cone, t, gap, b)


def test_parked_is_sticky_within_hysteresis():
    state = ParkingState(Phase.PARKED)
    for dx, dy in [(0.04, 0.0), (-0.05, 0.0), (0.0, 0.1)]:
        cmd, new = parking_law(D_GOAL + dx, dy, state, VEH, PARAMS.parking)
        assert cmd.speed == 0.0 and new.phase == Phase.PARKED
    cmd, new = parking_law(D_GOAL + 1.0, 0.0, state, VEH, PARAMS.parking)
    assert new.phase == Phase.APPROACH and cmd.speed > 0


def test_directions_of_the_law():
    far = parking_law(10.0, 1.0, ParkingState(Phase.APPROACH), VEH, PARAMS.parking)[0]
    assert far.speed > 0 and far.steer > 0
    close = parking_law(2.3, 0.0, ParkingState(Phase.APPROACH), VEH, PARAMS.parking)[0]
    assert close.speed < 0
    side, state = parking_law(3.0, 1.5, ParkingState(Phase.APPROACH), VEH, PARAMS.parking)
    assert state.phase == Phase.BACKUP and side.steer < 0   # reverse, nose swings left


def test_nan_target_stops():
    cmd, state = parking_law(float("nan"), 1.0, ParkingState(Phase.APPROACH), VEH,
                             PARAMS.parking)
    assert cmd.speed == 0.0 and state.phase == Phase.IDLE


def test_plan_aligns_geometry():
    p = PARAMS.parking
    assert plan_aligns(12.0, 3.0, D_GOAL, VEH, p)          # plenty of room
    assert not plan_aligns(3.0, 1.5, D_GOAL, VEH, p)       # inside the turning circle
    assert plan_aligns(2.4, 0.0, D_GOAL, VEH, p)           # straight back
    assert not plan_aligns(-3.0, 0.5, D_GOAL, VEH, p)      # behind


def test_steer_for_curvature_inverts_the_bicycle():
    for k in np.linspace(-0.28, 0.28, 15):
        steer = steer_for_curvature(k, VEH)
        np.testing.assert_allclose(VEH.curvature(steer), k, atol=1e-9)
    assert steer_for_curvature(10.0, VEH) == pytest.approx(VEH.max_steer)


def test_errors_definition():
    """The cone minus the goal (D_GOAL straight ahead), and that vector's length."""
    e = parking_errors(3.0, 0.4, D_GOAL)
    np.testing.assert_allclose([e.x_error, e.y_error, e.distance_error],
                               [3.0 - D_GOAL, 0.4, math.hypot(3.0 - D_GOAL, 0.4)])
    near = parking_errors(D_GOAL - 0.2, 0.0, D_GOAL)      # too close: x_error has the sign
    np.testing.assert_allclose([near.x_error, near.distance_error], [-0.2, 0.2])
    assert parking_errors(D_GOAL, 0.0, D_GOAL) == ControlErrors(0.0, 0.0, 0.0)


def test_line_follow_errors_definition():
    """The lookahead point against the point straight ahead at the same distance."""
    ld = math.hypot(3.0, -0.8)
    e = line_follow_errors(3.0, -0.8)
    np.testing.assert_allclose([e.x_error, e.y_error, e.distance_error],
                               [3.0 - ld, -0.8, math.hypot(3.0 - ld, -0.8)])
    assert e.x_error < 0.0 and e.distance_error > 0.0
    straight = line_follow_errors(4.0, 0.0)
    assert (straight.x_error, straight.y_error, straight.distance_error) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("speed", [1.0, 3.0])
def test_parks_at_other_speeds(speed):
    params = PARAMS.replace(max_speed=speed)
    t, gap, bearing, phase, _ = park((14.0, -3.0), params=params)
    assert phase == "parked" and 0.46 <= gap <= 0.61 and abs(bearing) <= 2.0
