"""Scoring of parking runs and the summaries of the evaluation."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from visual_servoing_tesse.evaluation.metrics import (ParkingCriteria, parking_outcome, rms,
                                                      start_kind, success_table)
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation.report import format_table
from visual_servoing_tesse.robot import default_robot

CRIT = ParkingCriteria.for_controller(load_controller_params())
B = CRIT.bumper_offset          # robot.yaml's bumper


def test_the_bumper_is_the_robots_and_the_gap_the_controllers():
    assert CRIT.bumper_offset == default_robot().vehicle.bumper_offset
    assert CRIT.target_gap == load_controller_params().parking.target_gap
    assert ParkingCriteria(target_gap=0.5, bumper_offset=1.0).bumper_offset == 1.0
    with pytest.raises(TypeError):
        ParkingCriteria()           # no file is read for a default: the caller gives both


@pytest.mark.parametrize("cone,speed,ok,why", [
    ((2.73, 0.0), 0.0, True, "ok"),
    ((B + 0.461, 0.0), 0.0, True, "ok"),
    ((B + 0.62, 0.0), 0.0, False, "gap"),
    ((B + 0.45, 0.0), 0.0, False, "gap"),
    ((2.73, 2.73 * math.tan(math.radians(5.5))), 0.0, False, "bearing"),
    ((2.73, 2.73 * math.tan(math.radians(4.5))), 0.0, True, "ok"),
    ((2.73, 0.0), 0.2, False, "moving"),
])
def test_parking_outcome(cone, speed, ok, why):
    success, reason = parking_outcome(np.array(cone), speed, CRIT)
    assert success is ok and why in reason


def test_rms_ignores_nan():
    assert rms([3.0, -4.0, math.nan]) == pytest.approx(math.sqrt(12.5))
    assert math.isnan(rms([]))


def fake(name, success, gap, bearing, t):
    return SimpleNamespace(start=SimpleNamespace(name=name), success=success, gap=gap,
                           bearing_deg=bearing, time_to_park=t)


def test_success_table_groups_random_starts():
    runs = [fake("cone_near", True, 0.53, 0.4, 5.0), fake("random_000", True, 0.54, -0.2, 7.0),
            fake("random_001", False, 0.70, 3.0, math.nan),
            fake("random_002", True, 0.52, 0.1, 9.0)]
    rows = {r["kind"]: r for r in success_table(runs, 0.53)}
    assert start_kind("random_017") == "random"
    assert rows["random"]["runs"] == 3 and rows["random"]["successes"] == 2
    assert rows["random"]["median_abs_bearing_deg"] == pytest.approx(0.2)
    assert rows["random"]["median_time_to_park_s"] == pytest.approx(8.0)
    assert rows["all"]["rate"] == pytest.approx(0.75)
    text = format_table(list(rows.values()), 0.53)
    assert text.count("\n") == len(rows) + 1 and "| random | 3 | 2 | 67% |" in text
