"""Kinematic bicycle: turning radius, limits, reverse, braking on command timeout."""
import math

import numpy as np
import pytest

from visual_servoing_tesse import config
from visual_servoing_tesse.robot import ROBOT_YAML, VehicleParams, default_robot
from visual_servoing_tesse.sim.vehicle import (
    Vehicle, VehicleSimParams, VehicleState, step_state, turning_radius)

P = default_robot().vehicle       # the car of params/robot.yaml


def fit_circle(xy):
    """Least-squares circle through points: centre, radius."""
    x, y = xy[:, 0], xy[:, 1]
    a = np.column_stack([2 * x, 2 * y, np.ones_like(x)])
    cx, cy, c = np.linalg.lstsq(a, x ** 2 + y ** 2, rcond=None)[0]
    return np.array([cx, cy]), math.sqrt(c + cx ** 2 + cy ** 2)


def drive(vehicle, speed, steer, duration, dt=0.05, recommand=True):
    t, xs = 0.0, []
    vehicle.set_command(speed, steer, 0.0)
    while t < duration - 1e-9:
        if recommand:
            vehicle.set_command(speed, steer, t)
        vehicle.step(dt, t)
        t += dt
        xs.append((vehicle.state.x, vehicle.state.y, vehicle.state.yaw, vehicle.state.speed))
    return np.array(xs)


def test_defaults_are_the_contract():
    assert P.wheelbase == 2.7
    assert P.max_steer == pytest.approx(2 * math.pi / 9)
    assert VehicleSimParams().command_timeout == 0.5
    assert Vehicle().params == P and Vehicle().sim == VehicleSimParams()


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_turning_radius_at_full_lock(sign):
    # The body centre at full lock circles at sqrt((L / tan d)^2 + l_r^2).
    rear = P.wheelbase / math.tan(P.max_steer)
    expect = math.hypot(rear, P.cg_to_rear)
    assert turning_radius(P.max_steer, P) == pytest.approx(expect)
    v = Vehicle(P)
    traj = drive(v, 2.0, sign * 5.0, 20.0)          # steer beyond the limit: clamped
    steady = traj[len(traj) // 2:]
    centre, radius = fit_circle(steady[:, :2])
    assert radius == pytest.approx(expect, rel=1e-3)
    assert np.sign(centre[1]) == sign                # positive steer turns left
    assert v.state.steer == pytest.approx(sign * P.max_steer)
    # Yaw grows with positive steering (counter-clockwise).
    assert np.sign(np.unwrap(steady[:, 2])[-1] - steady[0, 2]) == sign


def test_straight_line_distance_with_acceleration_limit():
    v = Vehicle(P)
    drive(v, 1.5, 0.0, 3.0, dt=0.01)
    t_acc = 1.5 / P.max_accel
    expect = 1.5 * 3.0 - 0.5 * 1.5 * t_acc
    assert v.state.x == pytest.approx(expect, abs=1e-3)   # saturation mid-sub-step
    assert v.state.y == pytest.approx(0.0, abs=1e-12)
    assert v.state.speed == pytest.approx(1.5)


def test_limits_speed_steer_rate_and_accel():
    s = step_state(VehicleState(), 100.0, 0.3, 0.05, P)
    assert s.speed == pytest.approx(P.max_accel * 0.05)
    assert s.steer == pytest.approx(P.max_steer_rate * 0.05)
    for _ in range(400):
        s = step_state(s, 100.0, 100.0, 0.05, P)
    assert s.speed == pytest.approx(P.max_speed)
    assert s.steer == pytest.approx(P.max_steer)
    # Braking uses the deceleration limit.
    s2 = step_state(s, 0.0, 0.0, 0.1, P)
    assert s.speed - s2.speed == pytest.approx(P.max_decel * 0.1)


def test_reverse_is_allowed_and_limited():
    v = Vehicle(P)
    traj = drive(v, -2.0, 0.0, 3.0)
    assert v.state.speed == pytest.approx(-2.0)
    assert traj[-1, 0] < -3.0
    s = VehicleState()
    for _ in range(200):
        s = step_state(s, -100.0, 0.0, 0.05, P)
    assert s.speed == pytest.approx(-P.max_reverse_speed)


def test_switching_direction_goes_through_zero_with_the_brake():
    s = VehicleState(speed=2.0)
    s = step_state(s, -2.0, 0.0, 0.1, P)
    assert s.speed == pytest.approx(2.0 - P.max_decel * 0.1)


def test_brakes_to_a_stop_when_commands_stop():
    v = Vehicle(P)
    v.set_command(3.0, 0.2, 0.0)      # one command, never repeated
    t = 0.0
    speeds = []
    while t < 2.0 - 1e-9:
        v.step(0.01, t)
        t += 0.01
        speeds.append(v.state.speed)
    speeds = np.array(speeds)
    # Accelerates for 0.5 s (to 2 m/s at 4 m/s^2), then brakes at 8 m/s^2: stopped at 0.75 s.
    assert speeds[49] == pytest.approx(P.max_accel * 0.5, abs=1e-6)
    assert speeds[60] < speeds[49]
    stop = np.argmax(speeds <= 1e-12)
    assert (stop + 1) * 0.01 == pytest.approx(0.5 + 2.0 / P.max_decel, abs=0.011)
    assert np.all(speeds[stop:] == 0.0)
    x_stop = v.state.x
    v.step(1.0, t)
    assert v.state.x == x_stop
    # A fresh command moves it again.
    v.set_command(1.0, 0.0, t + 1.0)
    v.step(0.3, t + 1.0)
    assert v.state.speed > 0.5


def test_timeout_splits_a_long_step():
    v = Vehicle(P)
    v.set_command(1.0, 0.0, 0.0)
    v.step(0.25, 0.0)
    v.step(1.0, 0.25)     # the timeout (at 0.5 s) falls inside this step
    assert v.state.speed == 0.0


def test_nonfinite_command_is_rejected():
    with pytest.raises(ValueError):
        Vehicle(P).set_command(float("nan"), 0.0, 0.0)


def test_params_from_mapping_checks_bounds():
    car = config.load_yaml(ROBOT_YAML)["vehicle"]
    p = config.from_mapping(VehicleParams, {**car, "wheelbase": 3.0, "max_steer": 0.5})
    assert p.wheelbase == 3.0
    with pytest.raises(config.ConfigError):
        config.from_mapping(VehicleParams, {**car, "wheelbase": -1.0})
    with pytest.raises(config.ConfigError):
        config.from_mapping(VehicleParams, {**car, "wheel_base": 3.0})
    with pytest.raises(config.ConfigError, match="missing required parameter 'wheelbase'"):
        config.from_mapping(VehicleParams, {k: v for k, v in car.items() if k != "wheelbase"})
    sim = config.from_mapping(VehicleSimParams, {"keep_last_command": True})
    assert sim.keep_last_command and sim.command_timeout == 0.5
