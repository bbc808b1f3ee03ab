"""Offline fault injection (evaluation/faults.py, the loop's part of it) and the
whole-run clearance verdict (runner.judge_clearance, report.clearance_line)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation.faults import (FaultClock, Faults, ParamChange, Spoof,
                                                     When, killed, stopped)
from visual_servoing_tesse.evaluation.loop import dated, heartbeat_counts
from visual_servoing_tesse.evaluation.metrics import success_table
from visual_servoing_tesse.evaluation.report import clearance_line, format_table
from visual_servoing_tesse.evaluation.runner import (EvalConfig, ParkingStart, clearance_floor,
                                                     judge_clearance, run_parking)
from visual_servoing_tesse.robot import default_robot

AHEAD = ParkingStart("ahead_12m", cone_in_base=(12.0, 0.0))


# ------------------------------------------------------------------ the description
def test_faults_refuse_nonsense():
    assert Faults().none and not Faults(watchdog=True).none
    with pytest.raises(ValueError, match="slow_compute"):
        Faults(slow_compute=0.5)
    with pytest.raises(ValueError, match="duration"):
        Faults(controller=(stopped(0.0, t=1.0),))
    assert math.isinf(killed(t=2.0).duration) and stopped(1.5, t=2.0).duration == 1.5


def test_triggers_fire_once_on_their_conditions_and_open_intervals():
    f = Faults(perception=(stopped(2.0, gap_below=5.0),),
               controller=(killed(speed_above=3.0, delay=0.5),),
               detector=(stopped(1.0, phase="parked", t=4.0),))
    clock = FaultClock(f, t0=10.0)
    clock.observe(11.0, gap=6.0, speed=3.5, phase="approach")     # speed: fires, +0.5 s
    assert not clock.blocked("controller", 11.4) and clock.blocked("controller", 11.5)
    assert clock.dead("controller", 100.0) and not clock.blocked("perception", 11.5)
    clock.observe(12.0, gap=4.9, speed=1.0, phase="parked")       # gap fires; t < 4: not yet
    assert clock.blocked("perception", 13.9) and not clock.blocked("perception", 14.0)
    assert not clock.blocked("detector", 12.0) and clock.pending
    clock.observe(14.0, gap=1.0, speed=0.0, phase="parked")
    assert clock.blocked("detector", 14.5) and not clock.pending
    assert clock.boundaries(14.2) == pytest.approx(15.0)           # the detector's end
    clock.observe(20.0, gap=9.0, speed=9.0, phase="x")             # nothing fires twice
    assert clock.happened() == [("controller", 1.5, math.inf), ("perception", 2.0, 4.0),
                                ("detector", 4.0, 5.0)]


def test_spoof_pushes_the_cone_along_its_bearing():
    f = Faults(spoof=(Spoof(When(t=1.0), jump=1.0, drift=0.5),))
    clock = FaultClock(f, t0=0.0)
    assert clock.spoof(0.5, (3.0, 4.0)) == (3.0, 4.0)              # not fired yet
    clock.observe(1.0, gap=5.0, speed=1.0, phase="approach")
    np.testing.assert_allclose(clock.spoof(0.9, (3.0, 4.0)), (3.0, 4.0))   # older image
    np.testing.assert_allclose(clock.spoof(3.0, (3.0, 4.0)), (3.0 * 7 / 5, 4.0 * 7 / 5))


def test_param_changes_are_due_once():
    f = Faults(params=(ParamChange.of(When(t=2.0), max_speed=1.0, k_speed=2.0),))
    clock = FaultClock(f, t0=0.0)
    assert clock.param_changes(5.0) == []
    clock.observe(2.0, gap=5.0, speed=1.0, phase="approach")
    assert clock.param_changes(2.0) == [{"k_speed": 2.0, "max_speed": 1.0}]
    assert clock.param_changes(3.0) == []


def test_measurements_are_dated_as_the_node_dates_them():
    node = load_controller_params().node                 # max_stamp_age 0.5
    assert dated(10.0, 9.95, node) == 9.95 and dated(10.0, 10.05, node) == 10.05
    assert dated(10.0, 9.4, node) is None                          # stale: dropped
    assert dated(10.0, 10.2, node) is None                         # ahead of the clock
    assert heartbeat_counts(10.0, 9.6, node) and not heartbeat_counts(10.0, 9.4, node)


# ------------------------------------------------------------------ in the loop
def _after(r, t):
    return r.trace.column("t") - r.trace.column("t")[0] >= t


def test_keep_last_car_drives_on_without_the_watchdog_and_stops_with_it():
    dead = Faults(controller=(killed(t=3.0),), keep_last_command=True)
    r = run_parking(AHEAD, EvalConfig(faults=dead, t_max=5.0))
    assert r.trace.faults == [("controller", pytest.approx(3.0, abs=0.03), math.inf)]
    assert set(r.trace.column("phase")[_after(r, 3.05)]) == {"stopped"}
    assert r.final_speed > 1.0 and not r.success            # TESSE: the last command holds
    guarded = Faults(**{**dead.__dict__, "watchdog": True})
    r = run_parking(AHEAD, EvalConfig(faults=guarded, t_max=5.0))
    hold = default_robot().safety.command_hold
    speed = r.trace.column("speed")
    # zero goes out <= hold + one check after the last command; the car brakes at 8 m/s^2
    assert np.all(np.abs(speed[_after(r, 3.0 + hold + 0.02 + 2.1 / 8.0 + 0.05)]) < 0.05)
    assert abs(r.final_speed) < 0.05


def test_homography_killed_heartbeats_go_on_detector_stopped_they_do_not():
    r = run_parking(AHEAD, EvalConfig(t_max=8.0, faults=Faults(perception=(killed(t=2.0),))))
    measured = r.trace.column("measured")
    assert np.all(measured[_after(r, 2.1)] == 0.0) and np.mean(measured[~_after(r, 2.0)]) > 0.9
    # the tracker coasts on odometry for lost_timeout (3 s), then the car stops: no target
    late = _after(r, 2.0 + 3.0 + 0.1)
    assert set(r.trace.column("phase")[late]) == {"idle"}
    assert np.all(r.trace.column("cmd_speed")[late] == 0.0) and abs(r.final_speed) < 0.05
    r = run_parking(AHEAD, EvalConfig(t_max=30.0, faults=Faults(detector=(stopped(2.0, t=2.0),))))
    cmd = r.trace.column("cmd_speed")
    blind = _after(r, 2.0 + 0.5 + 0.05 + 0.06) & ~_after(r, 4.0)    # image_timeout
    assert blind.any() and np.all(cmd[blind] == 0.0)
    assert r.success, r.reason                                     # resumes and parks


def test_slow_compute_ticks_rarer_and_param_change_applies_live():
    slow = run_parking(AHEAD, EvalConfig(t_max=2.0, faults=Faults(slow_compute=2.0)))
    np.testing.assert_allclose(np.diff(slow.trace.column("t")), 0.1, atol=1e-6)
    capped = Faults(params=(ParamChange.of(When(t=1.0), max_speed=0.5),))
    r = run_parking(AHEAD, EvalConfig(t_max=4.0, faults=capped))
    cmd = r.trace.column("cmd_speed")
    assert cmd[~_after(r, 1.0)].max() > 1.0 and cmd[_after(r, 1.05)].max() <= 0.5 + 1e-9
    lowered = Faults(params=(ParamChange.of(When(t=0.5), min_clearance=0.1),))
    with pytest.raises(ConfigError, match="min_clearance"):      # live_change refuses it
        run_parking(AHEAD, EvalConfig(t_max=1.0, faults=lowered))


# ------------------------------------------------------------------ the verdict
def test_a_run_that_came_within_min_clearance_fails_whatever_its_end():
    assert judge_clearance(0.30, 0.25, True, "ok") == (True, "ok")
    ok, why = judge_clearance(0.10, 0.25, True, "ok")
    assert not ok and why == "came within 0.100 m of the cone (floor 0.250 m)"
    ok, why = judge_clearance(-0.5, 0.25, False, "moving 1.00 m/s")
    assert not ok and why.endswith("; at the end: moving 1.00 m/s")
    assert judge_clearance(0.2495, 0.25, True, "ok")[0]             # 1 mm of float noise
    # a start already nearer than min_clearance: it may not come any nearer
    assert clearance_floor(0.25, 0.22) == 0.22 and clearance_floor(0.25, 4.0) == 0.25


def test_tables_carry_the_minimum_clearance():
    def run(name, ok, clearance, clear_ok=True):
        return SimpleNamespace(start=SimpleNamespace(name=name), success=ok, gap=0.53,
                               bearing_deg=0.1, time_to_park=5.0, min_clearance=clearance,
                               clearance_ok=clear_ok)
    runs = [run("cone_left", True, 0.36), run("random_001", False, -0.4, False),
            run("random_002", True, 0.33)]
    rows = {r["kind"]: r for r in success_table(runs, target_gap=0.53)}
    assert rows["all"]["min_clearance_m"] == -0.4 and rows["all"]["too_close"] == 1
    assert rows["cone_left"]["too_close"] == 0
    table = format_table(list(rows.values()), target_gap=0.53).splitlines()
    assert table[0].endswith("| min clearance [m] |") and table[-1].endswith("| -0.400 |")
    line = clearance_line(runs, 0.25, "parking runs")
    assert "-0.400 m (random_001) over 3 parking runs" in line
    assert line.endswith("1 came within it and fail: random_001.")
    assert clearance_line(runs[:1], 0.25).endswith("no run came within it.")
