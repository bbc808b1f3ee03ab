"""Scoring: when is a car parked, and the summaries the evaluation reports."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class ParkingCriteria:
    """The lab's parking success: stopped, cone centre 0.46-0.61 m (1.5-2 ft) ahead of the
    bumper, facing it, within the time limit (the runner's ``t_max``). The bumper (the
    robot's) and the target gap (the controller's) are the caller's: ``for_controller``
    takes both from a controller's params."""
    target_gap: float               # [m] what the controller aims for (parking.yaml's)
    bumper_offset: float            # [m] front bumper ahead of base_link_gt (robot.yaml's)
    gap_min: float = 0.46           # [m] cone centre ahead of the front bumper
    gap_max: float = 0.61           # [m]
    max_bearing_deg: float = 5.0    # [deg] |bearing of the cone| from base_link_gt's x axis
    stopped_speed: float = 0.05     # [m/s] |speed| below this counts as stopped

    @classmethod
    def for_controller(cls, params: Any, **kw: Any) -> ParkingCriteria:
        """The criteria of a controller's params (``control.params.ControllerParams``): its
        target gap, its car's bumper; ``kw`` sets the other fields."""
        return cls(target_gap=params.parking.target_gap,
                   bumper_offset=params.vehicle.bumper_offset, **kw)


def parking_outcome(cone_base, speed: float, crit: ParkingCriteria) -> Tuple[bool, str]:
    """(success, reason) for the true cone position (x, y) in base_link_gt and the car's speed."""
    if cone_base is None:
        return False, "no cone"
    x, y = float(cone_base[0]), float(cone_base[1])
    gap = math.hypot(x, y) - crit.bumper_offset
    bearing = math.degrees(math.atan2(y, x))
    reasons = []
    if abs(speed) >= crit.stopped_speed:
        reasons.append(f"moving {speed:.2f} m/s")
    if not crit.gap_min <= gap <= crit.gap_max:
        reasons.append(f"gap {gap:.2f} m")
    if abs(bearing) > crit.max_bearing_deg:
        reasons.append(f"bearing {bearing:.1f} deg")
    return (not reasons), ("ok" if not reasons else ", ".join(reasons))


def rms(values) -> float:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    return float(np.sqrt(np.mean(v ** 2))) if len(v) else math.nan


def start_kind(name: str) -> str:
    """Row of the success table a start belongs to (random starts share one row)."""
    return "random" if name.startswith("random") else name


def success_table(results: Iterable, target_gap: float) -> List[Dict]:
    """Rows {kind, runs, successes, rate, median_gap_error, median_abs_bearing, median_time,
    min_clearance_m (the closest any run came to the cone), too_close (runs that came
    within their floor: failures whatever their end)}.

    ``median_gap_error_m`` is the median |gap - target_gap| (the controller's,
    ``ParkingCriteria.target_gap``); the last row is "all".
    """
    target = target_gap
    groups: Dict[str, list] = {}
    results = list(results)
    for r in results:
        groups.setdefault(start_kind(r.start.name), []).append(r)
    groups["all"] = results
    rows = []
    for kind, rs in groups.items():
        rows.append(_row(kind, rs, target))
    return rows


def _median(values) -> Optional[float]:
    v = np.asarray([x for x in values if x is not None and math.isfinite(x)], dtype=float)
    return float(np.median(v)) if len(v) else None


def _row(kind: str, rs: list, target: float) -> Dict:
    n_ok = sum(r.success for r in rs)
    return {
        "kind": kind,
        "runs": len(rs),
        "successes": n_ok,
        "rate": n_ok / len(rs) if rs else math.nan,
        "median_gap_m": _median(r.gap for r in rs),
        "median_gap_error_m": _median(abs(r.gap - target) for r in rs),
        "median_abs_bearing_deg": _median(abs(r.bearing_deg) for r in rs),
        "max_abs_bearing_deg": max((abs(r.bearing_deg) for r in rs), default=None),
        "median_time_to_park_s": _median(r.time_to_park for r in rs),
        "min_clearance_m": min_finite(getattr(r, "min_clearance", math.nan) for r in rs),
        "too_close": sum(not getattr(r, "clearance_ok", True) for r in rs),
    }


def min_finite(values) -> Optional[float]:
    """The smallest finite value, or None."""
    v = [float(x) for x in values if x is not None and math.isfinite(x)]
    return min(v) if v else None
