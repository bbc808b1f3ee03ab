"""Run results -> summary.json rows, CSV traces and Markdown tables (evaluate.py, the demo)."""
from __future__ import annotations

import csv
import math
from typing import Dict, List, Optional, Sequence

import numpy as np



def parking_run_json(r) -> dict:
    """One ParkingResult as a JSON-able dict."""
    return {"name": r.start.name, "track": r.start.track, "seed": r.start.seed,
            "success": r.success, "reason": r.reason, "gap_m": r.gap,
            "bearing_deg": r.bearing_deg, "final_speed": r.final_speed, "time_s": r.time,
            "time_to_park_s": None if math.isnan(r.time_to_park) else r.time_to_park,
            "initial_range_m": r.initial_range, "initial_bearing_deg": r.initial_bearing_deg,
            "max_speed": r.max_speed,
            "min_clearance_m": _num(r.min_clearance),
            "start_clearance_m": _num(getattr(r, "start_clearance", math.nan)),
            "clearance_ok": getattr(r, "clearance_ok", True)}


def _num(v: float) -> Optional[float]:
    return None if math.isnan(v) else v


def clearance_line(results, floor: float, what: str = "runs") -> str:
    """One sentence: the closest the car came to the cone over ``results`` (ground truth,
    footprint to cone surface) and how many runs came within their floor (failures)."""
    results = list(results)
    values = [r.min_clearance for r in results if math.isfinite(r.min_clearance)]
    if not values:
        return f"Minimum clearance to the cone: - (no {what})."
    bad = [r.start.name for r in results if not getattr(r, "clearance_ok", True)]
    worst = min(results, key=lambda r: r.min_clearance if math.isfinite(r.min_clearance)
                else math.inf)
    text = (f"Minimum clearance to the cone (footprint to surface, ground truth, every "
            f"control tick): {min(values):.3f} m ({worst.start.name}) over {len(values)} "
            f"{what}; min_clearance {floor:g} m: ")
    if not bad:
        return text + "no run came within it."
    return text + f"{len(bad)} came within it and fail: {', '.join(bad)}."


def line_run_json(r) -> dict:
    """One LineResult as a JSON-able dict."""
    return {"track": r.track, "speed": r.speed, "lookahead_m": r.lookahead,
            "distance_m": r.distance, "rms_cross_track_m": r.rms_cross_track,
            "max_cross_track_m": r.max_cross_track, "time_s": r.time,
            "lost_frames": r.lost_frames,
            "rms_cross_track_estimate_error_m": None if math.isnan(r.rms_estimate_error)
            else r.rms_estimate_error,
            "camera": r.camera, "longest_lost_s": r.longest_lost,
            "lost_along_m": [round(s, 2) for s in r.lost_along]}


def write_trace(path: str, trace) -> None:
    """A run's per-tick trace as CSV (header = the trace's columns)."""
    with open(path, "w", newline="") as handle:
        w = csv.writer(handle)
        w.writerow(trace.columns)
        for row in trace.rows:
            w.writerow([f"{v:.6g}" if isinstance(v, float) else v for v in row])


def parking_table_md(results, target_gap: float) -> list:
    """Markdown lines: one row per parking run (gap, bearing, time to park, success)."""
    lines = ["| start | from [m] | bearing0 [deg] | gap to bumper [m] | gap - target [m] "
             "| bearing [deg] | time to park [s] | parked |",
             "|---|---|---|---|---|---|---|---|"]
    for r in results:
        ttp = "-" if math.isnan(r.time_to_park) else f"{r.time_to_park:.1f}"
        lines.append(f"| {r.start.name} | {r.initial_range:.1f} | {r.initial_bearing_deg:+.0f} | "
                     f"{r.gap:.3f} | {r.gap - target_gap:+.3f} | {r.bearing_deg:+.2f} | {ttp} | "
                     f"{'yes' if r.success else 'NO: ' + r.reason} |")
    return lines


def line_table_md(results) -> list:
    """Markdown lines: one row per line-following run."""
    lines = ["| camera | speed [m/s] | lookahead [m] | distance [m] | RMS cross-track [m] "
             "| max [m] | lost frames | longest lost [s] |", "|---|---|---|---|---|---|---|---|"]
    lines += [f"| {getattr(r, 'camera', 'seg')} | {r.speed:g} | {r.lookahead:.1f} "
              f"| {r.distance:.0f} | {r.rms_cross_track:.3f} | {r.max_cross_track:.3f} "
              f"| {r.lost_frames} | {getattr(r, 'longest_lost', 0.0):.2f} |" for r in results]
    return lines


def format_table(rows: List[Dict], target_gap: float) -> str:
    """A Markdown table of ``success_table`` rows (``target_gap``: the one they were scored
    against, ``ParkingCriteria.target_gap``)."""
    target = target_gap
    head = (f"| start | runs | parked | rate | median gap [m] | median gap error (to {target:.2f})"
            " [m] | median abs bearing [deg] | max abs bearing [deg] | median time to park [s] "
            "| min clearance [m] |")
    lines = [head, "|" + "---|" * 10]

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    for r in rows:
        lines.append(f"| {r['kind']} | {r['runs']} | {r['successes']} | {100 * r['rate']:.0f}% "
                     f"| {f(r['median_gap_m'], '.3f')} | {f(r['median_gap_error_m'], '.3f')} "
                     f"| {f(r['median_abs_bearing_deg'], '.2f')} "
                     f"| {f(r['max_abs_bearing_deg'], '.2f')} "
                     f"| {f(r['median_time_to_park_s'], '.1f')} "
                     f"| {f(r.get('min_clearance_m'), '.3f')} |")
    return "\n".join(lines)


def speeds_table_md(results) -> list:
    """Markdown lines: one row per parking run at a different max speed."""
    lines = ["| max speed [m/s] | parked | gap [m] | bearing [deg] | time to park [s] "
             "| min clearance [m] |", "|---|---|---|---|---|---|"]
    lines += [f"| {r.max_speed:g} | {r.success} | {r.gap:.3f} | {r.bearing_deg:+.2f} | "
              f"{r.time_to_park:.1f} | {getattr(r, 'min_clearance', math.nan):.3f} |"
              for r in results]
    return lines


def stress_table_md(results, k_speeds: Sequence[float]) -> list:
    """Markdown lines: one row per k_speed of the safety stress runs (named ``...@k<k>``)."""
    lines = ["| k_speed [1/s] | parked | min clearance to the cone [m] | "
             "median time to park [s] | top speed [m/s] |", "|---|---|---|---|---|"]
    for k_speed in k_speeds:
        rs = [r for r in results if r.start.name.endswith(f"@k{k_speed:g}")]
        times = [r.time_to_park for r in rs if math.isfinite(r.time_to_park)]
        top = max(float(np.nanmax(r.trace.column("speed"))) for r in rs)
        lines.append(f"| {k_speed:g} | {sum(r.success for r in rs)}/{len(rs)} | "
                     f"{min(r.min_clearance for r in rs):.3f} | "
                     f"{np.median(times) if times else math.nan:.1f} | {top:.1f} |")
    return lines
