"""The safety envelope (control/safety.py) and the controller's safety behaviour:
braking bound, footprint clearance, params that cannot remove safety, clock jumps,
absurd inputs; a property test: random gains, measurements and dropouts never
command more than the braking bound."""
import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.controller import MARGIN_SIGMA, Controller
from visual_servoing_tesse.control.params import (LINE_FOLLOWER_YAML, PARKING_YAML,
                                                  ParkingParams, load_controller_params)
from visual_servoing_tesse.control.safety import (braking_speed, cone_clearance,
                                                  footprint_distance, speed_limit)
from visual_servoing_tesse.control.tracker import ConeTracker
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.robot import default_robot
from control_helpers import drive

PARAMS = load_controller_params()
V, S = PARAMS.vehicle, PARAMS.safety
BUMPER, HALF_W, R = V.bumper_offset, V.half_width, S.cone_radius     # robot.yaml's


# ------------------------------------------------------------------ the envelope's geometry
def test_clearance_of_the_parked_cone():
    # cone centre 0.53 m ahead of the bumper, straight ahead: 0.53 - r_base to its surface
    assert cone_clearance(BUMPER + 0.53, 0.0, V, S) == pytest.approx(0.53 - R)
    # beside the car, level with base_link_gt: half width + radius away from the centre
    assert cone_clearance(0.0, HALF_W + R + 0.4, V, S) == pytest.approx(0.4)
    # off the front corner: Euclidean distance to the corner
    assert footprint_distance(BUMPER + 0.3, HALF_W + 0.4, V, S) == pytest.approx(0.5)
    # inside the car: negative
    assert cone_clearance(1.0, 0.0, V, S) < -1.0


def test_braking_speed_stops_within_the_free_distance():
    a, tr = S.max_decel, S.reaction_time
    for free in (0.05, 0.5, 3.0, 20.0):
        v = braking_speed(free, S)
        assert v * tr + v * v / (2 * a) == pytest.approx(free)
    assert braking_speed(0.0, S) == 0.0 and braking_speed(-1.0, S) == 0.0


def test_speed_limit_uses_the_nearest_hypothesis_and_top_speed():
    far = speed_limit([(60.0, 0.0)], V, S)
    assert far == S.top_speed
    near = speed_limit([(60.0, 0.0), (4.0, 0.0)], V, S)
    assert near == pytest.approx(braking_speed(cone_clearance(4.0, 0, V, S) - 0.25, S))
    assert speed_limit([(BUMPER + R + 0.2, 0.0)], V, S) == 0.0     # inside min_clearance
    assert speed_limit([(math.nan, 0.0)], V, S) == 0.0
    assert speed_limit((), V, S, free_road=5.0) == pytest.approx(braking_speed(5.0, S))


# ------------------------------------------------------------------ parameters
def test_robot_facts_and_floors_are_refused_live():
    start = PARAMS
    for key, value in (("bumper_offset", 0.0), ("max_decel", 20.0), ("wheelbase", 3.0),
                       ("cone_radius", 0.01), ("top_speed", 30.0), ("reaction_time", 0.05),
                       ("command_hold", 0.05)):
        with pytest.raises(ConfigError, match="fact of the robot"):
            PARAMS.live_change(start, **{key: value})
    with pytest.raises(ConfigError, match="safety floor"):
        PARAMS.live_change(start, camera_vfov=0.5)        # a farther blind zone: refused
    with pytest.raises(ConfigError, match="safety floor"):
        PARAMS.live_change(start, min_clearance=0.2)
    assert PARAMS.live_change(start, min_clearance=0.3).safety.min_clearance == 0.3
    # the robot's facts are not the controller's keys (robot.yaml's) ...
    with pytest.raises(ConfigError, match="robot.yaml"):
        PARAMS.replace(bumper_offset=2.0)
    # ... another robot is another robot.yaml: its car and cone reach the laws and envelope
    robot = default_robot()
    other = dataclasses.replace(robot, vehicle=dataclasses.replace(robot.vehicle,
                                                                   bumper_offset=2.0),
                                cone=dataclasses.replace(robot.cone, r_base=0.25))
    p = PARAMS.with_robot(other)
    assert (p.vehicle.bumper_offset, p.safety.cone_radius) == (2.0, 0.25)
    assert p.target_distance == pytest.approx(2.0 + p.parking.target_gap)
    assert p.replace(k_speed=2.0).vehicle.bumper_offset == 2.0     # kept by replace


@pytest.mark.parametrize("change, why", [
    ({"target_gap": 0.0}, "min_clearance"),
    ({"image_timeout": 0.0}, "outside"),
    ({"lost_timeout": 0.0}, "outside"),
    ({"k_speed": math.inf}, "finite"),
    ({"k_speed": math.nan}, "finite"),
    ({"max_speed": 1e9}, "outside"),
    ({"min_speed": 2.0}, "gap_tolerance"),
    ({"unpark_gap": 0.005}, "unpark_gap"),
    ({"unpark_angle": 0.02}, "unpark_angle"),
    ({"line_speed": 12.0}, "top_speed"),
    # measurements that would be misdated or outlive their usefulness (issue #22)
    ({"k_speed": 20.0, "max_speed": 10.0, "max_stamp_age": 0.0, "measurement_latency": 1.0},
     "max_stamp_age"),
    ({"max_stamp_age": 0.0}, "max_stamp_age"),
    ({"measurement_latency": 0.8}, "measurement_latency"),
    ({"odom_timeout": 0.0, "target_timeout": 2.0}, "odom_timeout"),
])
def test_unsafe_changes_are_refused_not_clamped(change, why):
    with pytest.raises(ConfigError, match=why):
        PARAMS.live_change(PARAMS, **change)


def test_both_yaml_files_pass_the_cross_rules():
    load_controller_params(PARKING_YAML)
    load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)


# ------------------------------------------------------------------ controller behaviour


def test_envelope_caps_an_aggressive_law():
    ctl = Controller(PARAMS.replace(max_speed=10.0, k_speed=20.0))
    out = drive(ctl, 0.0, (5.0, 0.0))
    # the tracker's estimate, MARGIN_SIGMA of its std nearer, binds (the raw measurement
    # is the same place without the margin)
    pad = MARGIN_SIGMA * math.sqrt(np.max(np.linalg.eigvalsh(ctl.tracker.cov)))
    free = cone_clearance(5.0, 0.0, V, S) - S.min_clearance - pad
    # the reaction time: the control period (no step observed yet: the rate's) + command hold
    assert out.reaction_time == pytest.approx(1.0 / PARAMS.node.rate + S.command_hold)
    assert out.law_speed == 10.0                      # the law asks for its cap ...
    assert out.command.speed == pytest.approx(braking_speed(free, S, out.reaction_time))
    assert out.speed_limit == pytest.approx(out.command.speed)     # ... the envelope cuts


def test_envelope_binds_on_the_nearer_raw_measurement():
    ctl = Controller(PARAMS.replace(max_speed=10.0, k_speed=5.0))
    for i in range(5):
        drive(ctl, 0.05 * i, (20.0, 0.0))
    out = drive(ctl, 0.25, (4.0, 0.0))               # gated by the tracker, but near
    assert out.command.speed <= braking_speed(cone_clearance(4.0, 0, V, S) - 0.25, S,
                                              out.reaction_time) + 1e-9


def test_clock_jump_restarts_cleanly():
    ctl = Controller(PARAMS)
    for i in range(10):
        drive(ctl, 100.0 + 0.05 * i, (8.0, 0.0))
    assert ctl.tracker.has_estimate
    out = drive(ctl, 1.0, (8.0, 0.0))                # the simulator restarted
    assert out.status == "clock_jump" and out.command.speed == 0.0
    assert ctl.clock_jumps == 1 and not ctl.tracker.has_estimate
    speeds = [drive(ctl, 1.05 + 0.05 * i, (8.0, 0.0)).command.speed for i in range(5)]
    assert speeds[-1] > 0.0                          # and drives again on what it sees now


def test_absurd_measurements_are_dropped():
    ctl = Controller(PARAMS)
    drive(ctl, 0.0, (8.0, 0.0))
    for bad in ((1e20, 0.0), (0.0, -1e20), (101.0, 0.0), (math.inf, 0.0)):
        assert not ctl.plausible(*bad)
        assert not ctl.on_target(0.05, *bad)
    assert ctl.tracker.world() == pytest.approx((8.0, 0.0))


def test_tracker_survives_a_singular_covariance():
    tr = ConeTracker(dataclasses.replace(PARAMS.tracker))
    tr.update(0.0, Pose2D(0, 0, 0), 8.0, 0.0)
    tr.cov = np.zeros((2, 2))
    tr.params = dataclasses.replace(tr.params, process_noise=0.0)
    tr.measurement_cov = lambda *a: np.zeros((2, 2))       # degenerate: S = 0
    assert tr.update(0.05, Pose2D(0, 0, 0), 8.0, 0.0) is False
    assert tr.world() == pytest.approx((8.0, 0.0))


def test_estimate_expires_and_the_car_stops():
    ctl = Controller(PARAMS)
    drive(ctl, 0.0, (8.0, 0.0))
    t = 0.0
    out = None
    while t < PARAMS.tracker.lost_timeout + 0.5:      # frames, but no cone any more
        t += 0.05
        out = drive(ctl, t, None)
    assert out.command.speed == 0.0 and out.status == "no_target"


# ------------------------------------------------------------------ property
BOUNDS = {f.name: (f.metadata["lo"], f.metadata["hi"]) for f in dataclasses.fields(ParkingParams)}


@st.composite
def gains(draw):
    """Random parking gains and limits inside their bounds that pass the cross rules."""
    def pick(name, lo=None, hi=None):
        a, b = BOUNDS[name]
        return draw(st.floats(lo if lo is not None else a, hi if hi is not None else b))
    gap_tol = pick("gap_tolerance", hi=0.2)
    return dict(
        max_speed=pick("max_speed"), k_speed=pick("k_speed"), k_heading=pick("k_heading"),
        heading_slowdown=pick("heading_slowdown"), reverse_speed=pick("reverse_speed"),
        gap_tolerance=gap_tol,
        min_speed=draw(st.floats(0.0, min(BOUNDS["min_speed"][1],
                                          0.95 * gap_tol * PARAMS.node.rate))),
        unpark_gap=draw(st.floats(gap_tol * 1.1 + 1e-3, 2.0)),
        target_gap=draw(st.floats(0.43, 5.0)))


@settings(max_examples=60, deadline=None)
@given(g=gains(), cone=st.tuples(st.floats(2.0, 40.0), st.floats(-8.0, 8.0)),
       noise=st.floats(0.0, 0.3), drop=st.floats(0.0, 0.9), seed=st.integers(0, 2 ** 16))
def test_commanded_speed_never_exceeds_the_braking_bound(g, cone, noise, drop, seed):
    """A car driving its own commands (ideal odometry) toward a static cone, measured with
    noise and dropouts: every forward command is within the braking bound of the true
    cone's clearance (the envelope takes the nearest hypothesis; noise can only make a
    measurement nearer by ``noise``, so the bound is checked with that slack)."""
    params = PARAMS.replace(**g)
    ctl = Controller(params)
    rng = np.random.default_rng(seed)
    x = y = yaw = 0.0
    cone_w = cone
    dt = 1.0 / params.node.rate
    for i in range(200):
        t = i * dt
        pose = Pose2D(x, y, yaw)
        cx, cy = pose.point_to_base(*cone_w)
        meas = None
        if rng.random() > drop:
            meas = (cx + rng.normal(0, noise / 3), cy + rng.normal(0, noise / 3))
        out = drive(ctl, t, meas, pose)
        v = out.command.speed
        assert math.isfinite(v) and abs(v) <= params.safety.top_speed
        if v > 0.0:
            true_free = cone_clearance(cx, cy, V, S) - S.min_clearance
            assert out.reaction_time >= S.reaction_time
            assert v <= braking_speed(true_free + noise, S, out.reaction_time) + 1e-6
        # move: the commanded speed, straight on the commanded curvature (kinematic)
        k = math.tan(out.command.steer) / V.wheelbase
        x += v * dt * math.cos(yaw)
        y += v * dt * math.sin(yaw)
        yaw += v * dt * k


def test_a_learned_larger_cone_widens_the_envelope_and_a_smaller_one_does_not():
    ctl = Controller(PARAMS)
    base = ctl.envelope(0.0, None)
    drive(ctl, 0.0, (4.0, 0.0))
    before = ctl.envelope(0.0, None)
    ctl.learned_cone(0.10)                         # smaller: ignored
    assert ctl.safety.cone_radius == S.cone_radius and ctl.envelope(0.0, None) == before
    ctl.learned_cone(0.30)
    assert ctl.safety.cone_radius == 0.30 and ctl.envelope(0.0, None) < before
    assert base < S.top_speed      # no cone known: the blind zone caps (test_blind_zone_...)
    ctl.learned_cone(math.nan)
    assert ctl.safety.cone_radius == 0.30


def test_a_new_cone_size_restarts_the_tracker_and_the_track_samples_the_same_one_does_not():
    ctl = Controller(PARAMS)
    drive(ctl, 0.0, (4.0, 0.0))
    assert ctl.tracker.has_estimate
    ctl.cone_size(S.cone_radius)                    # the prior kept: nothing was ranged wrong
    assert ctl.tracker.has_estimate
    ctl.memory._track.append((np.array([4.0, 0.0]), np.eye(2) * 0.01))
    ctl.cone_size(0.25)                             # a squat cone adopted
    assert not ctl.tracker.has_estimate and ctl.memory._track == []
    assert ctl.safety.cone_radius == 0.25           # and the envelope keeps its radius
    drive(ctl, 0.05, (4.0, 0.0))
    ctl.cone_size(0.25)                             # said again (latched): no restart
    assert ctl.tracker.has_estimate
