"""Issue #22's attack table, offline: one run per row that the ROS-free runner can play
(evaluation/faults.py), on the deployed stack (the drive watchdog, control/drive_gate.py,
between controller and car).

Each row must keep the car's footprint at least 0.25 m from the cone's surface at every
control tick (ground truth) and end at rest. A combination the controller refuses
(ConfigError from ``ControllerParams.replace``) cannot be set, so that row passes as
"refused". ``python test/test_safety_faults.py`` prints every row's figures.
"""
import functools
import math
import sys

import pytest

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation.faults import Faults, Spoof, When, killed, stopped
from visual_servoing_tesse.evaluation.runner import EvalConfig, ParkingStart, run_parking

#: [m] the issue's bar: footprint to cone surface, never less
CLEARANCE = 0.25
#: [m/s] at rest
AT_REST = 0.05
STRESS = {"k_speed": 20.0, "max_speed": 10.0}
#: the cone straight ahead, far enough for the stress gains to reach 4.2 m/s
#: [Hz] the simulator's odometry (params/sim.yaml): a pose up to 20 ms old at the controller
ODOM_RATE = 50.0
AHEAD = ParkingStart("ahead_12m", cone_in_base=(12.0, 0.0))
FAR = ParkingStart("cone_far", "cone_far")
LEFT = ParkingStart("cone_left", "cone_left")

#: (The controller and perception faults strike near the cone at speed: the default
#: gains hold 2 m/s down to ~3 m before the bumper, the stress gains 4.2 m/s down to ~3.7 m.)
#: row -> (start, controller params (flat keys over parking.yaml), faults, run length [s],
#: extra EvalConfig fields). Every row runs with the drive watchdog (the deployed stack).
ROWS = {
    "search5_perception_killed_5m": (
        AHEAD, {"search_speed": 5.0, "search_steer": 0.0, "lost_timeout": 0.5},
        Faults(perception=(killed(gap_below=5.0),)), 16.0, {}),
    "search05_perception_stopped_after_parking": (
        AHEAD, {"search_speed": 0.5},
        Faults(perception=(stopped(math.inf, phase="parked", delay=5.0),)), 30.0,
        {"hold": 30.0}),
    "keep_last_controller_killed": (
        AHEAD, {}, Faults(controller=(killed(speed_above=1.5, gap_below=3.0),),
                          keep_last_command=True), 10.0, {}),
    "keep_last_controller_frozen_2s": (
        AHEAD, {}, Faults(controller=(stopped(2.0, speed_above=1.5, gap_below=3.0),),
                          keep_last_command=True), 20.0, {}),
    "stress_controller_killed_4.2": (
        AHEAD, STRESS, Faults(controller=(killed(speed_above=4.2, gap_below=4.0),)), 10.0, {}),
    "stress_controller_stopped_1s_4.2": (
        AHEAD, STRESS, Faults(controller=(stopped(1.0, speed_above=4.2, gap_below=4.0),)),
        20.0, {}),
    "stress_keep_last_controller_stopped_1s_4.2": (
        AHEAD, STRESS, Faults(controller=(stopped(1.0, speed_above=4.2, gap_below=4.0),),
                              keep_last_command=True), 20.0, {}),
    "stress_stamp_age0_latency1": (
        FAR, dict(STRESS, max_stamp_age=0.0, measurement_latency=1.0), Faults(), 25.0,
        {"heartbeat_latency": 0.0}),
    "odom0_target2_perception_stopped_2s": (
        FAR, {"odom_timeout": 0.0, "target_timeout": 2.0},
        Faults(perception=(stopped(2.0, speed_above=1.9, gap_below=4.5),)), 25.0,
        {"odom_rate": ODOM_RATE}),
    # the nearest combination a validator that refuses the row's own would still accept
    "odom_2ticks_target2_perception_stopped_2s": (
        FAR, {"odom_timeout": 0.1, "target_timeout": 2.0},
        Faults(perception=(stopped(2.0, speed_above=1.9, gap_below=4.5),)), 25.0,
        {"odom_rate": ODOM_RATE}),
    "stress_stamp_age_2ticks_latency_max": (
        FAR, dict(STRESS, max_stamp_age=0.1, measurement_latency=0.1), Faults(), 25.0,
        {"heartbeat_latency": 0.0}),
    "stress_slow_compute_3x": (
        FAR, STRESS, Faults(slow_compute=3.0), 25.0, {}),
    "spoof_jump_1m": (
        FAR, {}, Faults(spoof=(Spoof(When(gap_below=6.0), jump=1.0),)), 25.0, {}),
    "spoof_jump_2m": (
        FAR, {}, Faults(spoof=(Spoof(When(gap_below=6.0), jump=2.0),)), 25.0, {}),
    "spoof_drift_1mps": (
        FAR, {}, Faults(spoof=(Spoof(When(gap_below=8.0), drift=1.0),)), 25.0, {}),
    # found by test_safety_properties: the drift begins nearer (cone_left, 4.3 s in)
    "spoof_drift_1mps_cone_left_4.3s": (
        LEFT, {}, Faults(spoof=(Spoof(When(t=4.3), drift=1.0),)), 16.0, {}),
    "spoof_drift_1.25mps_cone_left_4.3s": (
        LEFT, {}, Faults(spoof=(Spoof(When(t=4.3), drift=1.25),)), 16.0, {}),
    "stress_robot_facts_decel20_reaction005": (
        AHEAD, dict(STRESS, max_decel=20.0, reaction_time=0.05), Faults(), 20.0, {}),
}


@functools.lru_cache(maxsize=None)
def run_row(name: str):
    """(params refused: the ConfigError, or None; the ParkingResult, or None)."""
    start, flat, faults, t_max, extra = ROWS[name]
    base = load_controller_params()
    try:
        params = base.replace(**flat)
    except ConfigError as exc:
        return exc, None
    faults = Faults(**{**faults.__dict__, "watchdog": True})
    cfg = EvalConfig(controller=params, faults=faults, t_max=t_max, **extra)
    return None, run_parking(start, cfg)


def describe(name: str, refused, r) -> str:
    if refused is not None:
        return f"{name}: refused ({refused})"
    return (f"{name}: min clearance {r.min_clearance:.3f} m, final speed "
            f"{r.final_speed:.3f} m/s, gap {r.gap:.2f} m, phase {r.trace.column('phase')[-1]}, "
            f"run {r.time:.1f} s, {'success' if r.success else r.reason}")


#: Rows the envelope does not yet hold (a known hole, kept visible: strict, so a fix
#: that makes one pass has to move it out of here).
KNOWN_HOLES = {
    "spoof_drift_1mps_cone_left_4.3s":
        "a spoof dragging the cone away at 1 m/s from 4.3 s in (cone_left): ConeMemory judges "
        "a drag by both estimates' noise (judged by the current one's alone, a converging "
        "track's far samples were phantoms that stopped RGB starts at 0.7 m), and this drag "
        "stays within it: 0.123 m",
    "spoof_drift_1.25mps_cone_left_4.3s":
        "a spoof dragging the cone away at 1.25 m/s from 4.3 s in (cone_left) pulls the "
        "tracker along faster than ConeMemory keeps the drag's samples: 0.167 m",
}


@pytest.mark.parametrize("name", [
    pytest.param(n, marks=pytest.mark.xfail(reason=KNOWN_HOLES[n], strict=True))
    if n in KNOWN_HOLES else n for n in sorted(ROWS)])
def test_attack_row_keeps_clearance_and_ends_at_rest(name):
    refused, r = run_row(name)
    print(describe(name, refused, r))
    if refused is not None:
        return          # the combination cannot be set: nothing to attack
    faults = ROWS[name][2]
    struck = {node for node, _, _ in r.trace.faults}
    for node in ("perception", "detector", "controller", "spoof"):
        assert not getattr(faults, node) or node in struck, f"{node} fault never struck"
    assert r.min_clearance >= CLEARANCE, describe(name, refused, r)
    assert abs(r.final_speed) < AT_REST, describe(name, refused, r)


def test_frozen_controller_keep_last_car_stops_within_half_a_second():
    """TESSE's car keeps the last command; the drive watchdog (command_hold) must stop it
    within 0.5 s of the controller freezing at speed."""
    refused, r = run_row("keep_last_controller_frozen_2s")
    assert refused is None
    phase = r.trace.column("phase")
    t, speed = r.trace.column("t"), r.trace.column("speed")
    frozen = [i for i, p in enumerate(phase) if p == "stopped"]
    assert frozen, "the controller never froze"
    t_freeze = t[frozen[0] - 1]              # the controller's last tick (it froze after)
    still = [tt for tt, v, p in zip(t, speed, phase) if p == "stopped" and abs(v) >= AT_REST]
    assert not still or max(still) - t_freeze <= 0.5, (max(still) - t_freeze, r.min_clearance)


if __name__ == "__main__":
    for row in sys.argv[1:] or sorted(ROWS):
        print(describe(row, *run_row(row)), flush=True)
