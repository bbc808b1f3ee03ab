"""Line following: pure pursuit on a lookahead point, closed loop on bends with a perfect lane."""
import dataclasses
import math

import numpy as np
import pytest

from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import (LINE_FOLLOWER_YAML, PARKING_YAML,
                                                  load_controller_params)
from visual_servoing_tesse.control.pure_pursuit import line_follow_law, pursuit_curvature
from visual_servoing_tesse.geometry.pose import Pose2D

from test_control_parking import Bicycle

PARAMS = load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)


def test_pursuit_curvature_is_the_arc_through_the_point():
    for x, y in [(5.0, 1.0), (6.0, -2.0), (3.0, 0.0)]:
        k = pursuit_curvature(x, y)
        if k == 0.0:
            assert y == 0.0
            continue
        centre = np.array([0.0, 1.0 / k])
        np.testing.assert_allclose(np.hypot(x - centre[0], y - centre[1]), abs(1.0 / k))


def test_law_rejects_bad_points():
    v, lp = PARAMS.vehicle, PARAMS.line
    assert line_follow_law(-3.0, 1.0, v, lp) is None
    assert line_follow_law(float("nan"), 1.0, v, lp) is None
    assert line_follow_law(0.5, 0.0, v, lp) is None
    cmd = line_follow_law(6.0, 0.5, v, lp)
    assert cmd.speed == pytest.approx(lp.line_speed) and cmd.steer > 0


def arc_path(radius, length=120.0, straight=30.0, step=0.05):
    """A straight then a left arc of ``radius``: dense points (N,2)."""
    pts = [(s, 0.0) for s in np.arange(0.0, straight, step)]
    for a in np.arange(0.0, length / radius, step / radius):
        pts.append((straight + radius * math.sin(a), radius * (1 - math.cos(a))))
    return np.array(pts)


def lookahead_on(path, pose, distance):
    """The path point at ``distance`` from base_link_gt, ahead of the car (perfect perception)."""
    near = int(np.argmin(np.hypot(path[:, 0] - pose.x, path[:, 1] - pose.y)))
    ahead = path[near:]
    d = np.hypot(ahead[:, 0] - pose.x, ahead[:, 1] - pose.y)
    i = int(np.argmax(d >= distance))
    return pose.point_to_base(*ahead[i])


def test_cross_track_correction_steers_back_toward_the_line():
    v = PARAMS.vehicle
    lp = dataclasses.replace(PARAMS.line, line_cross_track_gain=0.2)
    plain = line_follow_law(6.0, 0.5, v, lp)
    assert line_follow_law(6.0, 0.5, v, lp, None).steer == plain.steer
    assert line_follow_law(6.0, 0.5, v, lp, float("nan")).steer == plain.steer
    left = line_follow_law(6.0, 0.5, v, lp, 0.1)       # the car 0.1 m left of the line
    k_plain = pursuit_curvature(6.0 + v.cg_to_rear, 0.5)
    assert math.tan(left.steer) / v.wheelbase == pytest.approx(k_plain - 0.02)
    assert line_follow_law(6.0, 0.5, v, lp, -0.1).steer > plain.steer
    off = dataclasses.replace(lp, line_cross_track_gain=0.0)
    assert line_follow_law(6.0, 0.5, v, off, 0.1).steer == plain.steer


def bend_errors(radius, speed, lookahead, gain=None):
    """[m] the car's distance to a straight-then-arc path each tick after the speed-up,
    chasing a perfect lookahead point."""
    params = PARAMS.replace(line_speed=speed)
    if gain is not None:
        params = params.replace(line_cross_track_gain=gain)
    ctl = Controller(params)
    car = Bicycle()
    path = arc_path(radius)
    errors = []
    t = 0.0
    for _ in range(int(100 / speed / 0.05)):
        pose = car.pose
        ctl.on_odometry(t, pose)
        ctl.on_frame(t)
        ctl.on_target(t, *lookahead_on(path, pose, lookahead))
        out = ctl.step(t)
        car.cmd = (out.command.speed, out.command.steer)
        car.step(0.05)
        t += 0.05
        d = np.hypot(path[:, 0] - car.x, path[:, 1] - car.y)
        errors.append(d.min())
    return np.array(errors[int(10 / speed / 0.05):])   # after the speed-up


@pytest.mark.parametrize("radius,speed,lookahead", [(25.0, 2.0, 6.0), (25.0, 4.0, 9.0),
                                                    (30.0, 4.0, 9.0)])
def test_follows_a_bend_with_perfect_lookahead(radius, speed, lookahead):
    errors = bend_errors(radius, speed, lookahead, gain=0.0)
    # Entering the bend pure pursuit cuts it by about lookahead^2 / (8 R); in it, ~0.04 m.
    assert np.sqrt(np.mean(errors ** 2)) < 0.2
    assert errors.max() < 1.2 * lookahead ** 2 / (8 * radius)
    assert np.median(errors) < 0.06


@pytest.mark.parametrize("radius,speed,lookahead", [(25.0, 2.0, 5.0), (25.0, 6.0, 7.0)])
def test_cross_track_gain_cuts_the_bend_less(radius, speed, lookahead):
    plain = bend_errors(radius, speed, lookahead, gain=0.0)
    fed_back = bend_errors(radius, speed, lookahead)          # line_follower.yaml's gain
    assert PARAMS.line.line_cross_track_gain > 0.0
    assert fed_back.max() < 0.7 * plain.max()
    assert np.sqrt(np.mean(fed_back ** 2)) < 0.7 * np.sqrt(np.mean(plain ** 2))


def test_line_follow_stops_when_the_line_is_lost():
    ctl = Controller(PARAMS)
    ctl.on_odometry(0.0, Pose2D(0, 0, 0))
    ctl.on_frame(0.0)
    ctl.on_target(0.0, 6.0, 0.2)
    assert ctl.step(0.0).command.speed > 0
    ctl.on_odometry(0.3, Pose2D(0.6, 0, 0))
    ctl.on_frame(0.3)
    out = ctl.step(0.3)
    # the stored point is carried by odometry: 0.6 m nearer now
    assert out.target[0] == pytest.approx(5.4, abs=1e-6)
    ctl.on_odometry(0.6, Pose2D(1.2, 0, 0))
    ctl.on_frame(0.6)
    out = ctl.step(0.6)
    assert out.command.speed == 0.0 and out.status == "no_target"
