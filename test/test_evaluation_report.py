"""The Markdown tables evaluate.py and the demo print (evaluation/report.py)."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

from visual_servoing_tesse.evaluation.report import (line_table_md, speeds_table_md,
                                                     stress_table_md)


def _trace(speeds):
    return SimpleNamespace(column=lambda name: np.asarray(speeds) if name == "speed" else None)


def _run(name, success, clearance, ttp, speeds):
    return SimpleNamespace(start=SimpleNamespace(name=name), success=success,
                           min_clearance=clearance, time_to_park=ttp, trace=_trace(speeds))


def test_stress_table_groups_runs_by_k_speed():
    runs = [_run("random_000@k5", True, 0.40, 3.0, [0.0, 7.4, np.nan]),
            _run("random_001@k5", False, 0.36, math.nan, [6.0]),
            _run("random_000@k20", True, 0.33, 3.2, [7.0]),
            _run("random_001@k20", True, 0.35, 3.6, [7.3])]
    lines = stress_table_md(runs, (5.0, 20.0))
    assert lines[0].startswith("| k_speed [1/s] | parked |") and lines[1] == "|---|---|---|---|---|"
    # parked count, the worst clearance, the median over parked runs only, the top speed
    assert lines[2] == "| 5 | 1/2 | 0.360 | 3.0 | 7.4 |"
    assert lines[3] == "| 20 | 2/2 | 0.330 | 3.4 | 7.3 |"


def test_speeds_and_line_tables_one_row_per_run():
    speeds = [SimpleNamespace(max_speed=2.0, success=True, gap=0.5351, bearing_deg=-0.004,
                              time_to_park=9.24, min_clearance=0.3551)]
    assert speeds_table_md(speeds)[2] == "| 2 | True | 0.535 | -0.00 | 9.2 | 0.355 |"
    line = SimpleNamespace(speed=3.0, lookahead=5.5, distance=175.2, rms_cross_track=0.0764,
                           max_cross_track=0.185, lost_frames=0)
    lines = line_table_md([line])
    assert lines[0].startswith("| camera | speed [m/s] | lookahead [m] |") and len(lines) == 3
    assert lines[2] == "| seg | 3 | 5.5 | 175 | 0.076 | 0.185 | 0 | 0.00 |"
    rgb = SimpleNamespace(**{**vars(line), "lost_frames": 3}, camera="rgb dusk (seed 4)",
                          longest_lost=0.1)
    assert line_table_md([rgb])[2] == ("| rgb dusk (seed 4) | 3 | 5.5 | 175 | 0.076 | 0.185 "
                                       "| 3 | 0.10 |")


def test_the_conventions_table_counts_the_window_and_names_the_worst_starts():
    from visual_servoing_tesse.evaluation.report import convention_rows, conventions_table_md

    def run(name, gap, bearing, ttp=6.0, ok=True):
        return SimpleNamespace(start=SimpleNamespace(name=name), gap=gap, bearing_deg=bearing,
                               time_to_park=ttp, success=ok)
    groups = {"centre": [run("a", 0.531, 0.1), run("b", 0.5385, -0.3, math.nan)],
              "inclusive": [run("a@inclusive", 0.519, 0.6, 5.0, False)]}
    rows = convention_rows(groups, 0.53, 0.010)
    assert [r["within"] for r in rows] == [2, 0] and [r["parked"] for r in rows] == [2, 0]
    assert rows[0]["worst_start"] == "b" and rows[0]["worst_gap_error_m"] == pytest.approx(0.0085)
    assert rows[0]["median_time_to_park_s"] == 6.0 and rows[1]["max_bearing_start"] == "a@inclusive"
    table = conventions_table_md(rows, 0.010).splitlines()
    assert len(table) == 4 and "within +-10 mm" in table[0]
    assert "+8.5 (b)" in table[2] and "-11.0 (a@inclusive)" in table[3]
