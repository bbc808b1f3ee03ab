"""Gain tuning without ROS: the search space, the scenario suite, one trial's score, the overlay.

``scripts/tune.py`` drives Optuna over this; everything here is plain Python on the offline
runner (``evaluation/runner.py``), so a trial is exactly what ``scripts/evaluate.py`` runs.

* ``SPACES``: the gains searched per mode (parking: speeds, heading gains, slowdowns,
  tolerances; line: the lookahead law and the curvature slowdown), each a (lo, hi, log) range
  inside the controller's own bounds (control/params.py).
* ``parking_suite`` / ``line_suite``: the scenarios a trial runs, in order (cheap and
  close-to-the-cone starts first, so a hopeless trial fails on its first scenarios).
* ``run_scenario``: one scenario with a set of gains -> its figures (a dict).
* ``objectives``: the figures of all scenarios -> what is minimised.
* ``write_overlay`` / ``load_gains``: the YAML overlay the launch files take
  (``gains_file:=``) and ``scripts/evaluate.py --gains`` checks.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple

import yaml

from ..config import ConfigError, load_yaml
from ..control.params import FROM_ROBOT, ControllerParams, load_controller_params
from ..robot import Robot, load_robot
from .metrics import ParkingCriteria
from .runner import CLEARANCE_TOLERANCE, run_line_follow, run_parking
from .scenarios import NAMED_PARKING, EvalConfig, ParkingStart

MODES = ("parking", "line")

#: gain -> (lo, hi, log scale): today's defaults (params/parking.yaml) lie inside each range.
#: Parking's tolerances stay below the unpark band (unpark_gap 0.07 m, unpark_angle 0.052 rad).
PARKING_SPACE: Dict[str, Tuple[float, float, bool]] = {
    "max_speed": (1.0, 4.0, False),          # [m/s]
    "k_speed": (0.3, 3.0, True),             # [1/s]
    "k_heading": (0.3, 4.0, True),           # [1/m]
    "heading_slowdown": (0.0, 0.9, False),   # [-]
    "min_speed": (0.05, 0.3, False),         # [m/s] (x control period < gap_tolerance)
    "steer_margin": (0.6, 0.95, False),      # [-]
    "reverse_speed": (0.5, 2.0, False),      # [m/s]
    "maneuver_margin": (0.3, 1.5, False),    # [m]
    "gap_tolerance": (0.005, 0.03, True),    # [m]
    "angle_tolerance": (0.01, 0.045, True),  # [rad]
}
#: Line following: the controller's curvature slowdown and line_follower.launch's
#: lookahead law (``LAW_KEYS``: launch args, not controller keys).
LINE_SPACE: Dict[str, Tuple[float, float, bool]] = {
    "curvature_slowdown": (0.0, 20.0, False),  # [m]
    "lookahead_base": (2.0, 7.0, False),       # [m]
    "lookahead_per_speed": (0.0, 1.0, False),  # [s]
}
SPACES = {"parking": PARKING_SPACE, "line": LINE_SPACE}
#: line_follower.launch args (lookahead = base + per_speed * speed), not parameters of the
#: controller: the overlay names them in its comments, the launch takes them as args.
LAW_KEYS = ("lookahead_base", "lookahead_per_speed")
#: objective names and units per mode (all minimised)
OBJECTIVES = {"parking": (("time_to_park", "s"), ("gap_error", "m")),
              "line": (("rms_cross_track", "m"), ("lap_time_per_100m", "s"))}
#: parking starts first in a trial: the cheapest and the nearest the cone
FIRST_STARTS = ("cone_too_close", "cone_near")


@dataclass(frozen=True)
class Scenario:
    """One run of a trial: a parking start, or a line speed, with its EvalConfig."""
    name: str
    cfg: EvalConfig
    start: Optional[ParkingStart] = None     # parking
    track: str = "line_follower_flat"        # line
    speed: float = 0.0                       # [m/s] line
    distance: float = 0.0                    # [m] line


def robot_config(robot_file: Optional[str]) -> Tuple[Optional[Robot], Dict[str, Any]]:
    """(robot or None, EvalConfig keyword arguments) for a robot description file: the
    simulated car, the controller on that car and the parking criteria's bumper."""
    if not robot_file:
        return None, {}
    robot = load_robot(robot_file)
    controller = load_controller_params().with_robot(robot)
    return robot, {"vehicle": robot.vehicle, "controller": controller,
                   "criteria": ParkingCriteria.for_controller(controller)}


def parking_suite(n_random: int = 4, seed: int = 0, named: Optional[Sequence[str]] = None,
                  base: Optional[EvalConfig] = None) -> List[Scenario]:
    """Named starts (``named``; None: all of ``NAMED_PARKING``, ``FIRST_STARTS`` first) and
    ``n_random`` random ones (seeds ``seed`` .. ``seed + n_random - 1``, as
    ``scripts/evaluate.py --parking`` numbers them)."""
    base = base or EvalConfig()
    if named is None:
        named = [n for n in FIRST_STARTS if n in NAMED_PARKING] + [
            n for n in NAMED_PARKING if n not in FIRST_STARTS]
    unknown = sorted(set(named) - set(NAMED_PARKING))
    if unknown:
        raise ConfigError(f"unknown parking start(s) {unknown}; named: {list(NAMED_PARKING)}")
    names = list(named)
    out = [Scenario(n, base, start=ParkingStart(n, n)) for n in names]
    out += [Scenario(f"random_{seed + i:03d}", base,
                     start=ParkingStart(f"random_{seed + i:03d}", "big_cone_parking", seed + i))
            for i in range(n_random)]
    if not out:
        raise ConfigError("the parking suite is empty: give random starts or keep the named")
    return out


def line_suite(speeds: Sequence[float] = (2.0, 4.0), distance: float = 100.0,
               track: str = "line_follower_flat",
               base: Optional[EvalConfig] = None) -> List[Scenario]:
    """Line following on ``track`` for ``distance`` m at each speed [m/s], fastest first."""
    base = base or EvalConfig()
    if not speeds:
        raise ConfigError("the line suite is empty: give --line-speeds")
    return [Scenario(f"{track}@{v:g}mps", base, track=track, speed=float(v),
                     distance=float(distance)) for v in sorted(speeds, reverse=True)]


def split_gains(gains: Mapping[str, float]) -> Tuple[Dict[str, float], Dict[str, float]]:
    """(controller keys, lookahead-law keys) of a trial's gains."""
    ctrl = {k: v for k, v in gains.items() if k not in LAW_KEYS}
    law = {k: v for k, v in gains.items() if k in LAW_KEYS}
    return ctrl, law


def invalid_reason(scenario: Scenario, gains: Mapping[str, float]) -> Optional[str]:
    """Why these gains are not a valid controller (its cross-parameter rules), or None."""
    ctrl, _ = split_gains(gains)
    try:
        scenario.cfg.controller_params("parking" if scenario.start else "line_follow") \
            .replace(**ctrl)
    except ConfigError as exc:
        return str(exc)
    return None


def run_scenario(scenario: Scenario, gains: Mapping[str, float]) -> Dict[str, Any]:
    """One scenario with ``gains`` over the YAML defaults -> its figures.

    Parking: ``ok`` (parked and never within ``min_clearance`` of the cone), ``safe``,
    ``gap_error`` [m] (|gap - target_gap|), ``bearing_deg``, ``time_to_park`` [s],
    ``min_clearance`` [m]. Line: ``ok`` (covered the distance), ``rms_cross_track`` [m],
    ``max_cross_track`` [m], ``mean_speed`` [m/s], ``lap_time_per_100m`` [s].
    """
    ctrl, law = split_gains(gains)
    cfg = dataclasses.replace(scenario.cfg, gains={**scenario.cfg.gains, **ctrl}, **law)
    if scenario.start is not None:
        r = run_parking(scenario.start, cfg)
        target = cfg.criteria.target_gap
        return {"scenario": scenario.name, "ok": bool(r.success), "safe": bool(r.clearance_ok),
                "reason": r.reason, "gap": r.gap, "gap_error": abs(r.gap - target),
                "bearing_deg": r.bearing_deg, "time_to_park": r.time_to_park,
                "min_clearance": r.min_clearance}
    r = run_line_follow(scenario.track, scenario.speed, scenario.distance, cfg)
    mean_speed = r.distance / r.time if r.time > 0 else 0.0
    covered = r.distance >= 0.95 * scenario.distance
    return {"scenario": scenario.name, "ok": bool(covered), "safe": True,
            "reason": "ok" if covered else f"covered {r.distance:.0f} of {scenario.distance:.0f} m",
            "rms_cross_track": r.rms_cross_track, "max_cross_track": r.max_cross_track,
            "mean_speed": mean_speed, "lookahead": r.lookahead,
            "lap_time_per_100m": 100.0 / mean_speed if mean_speed > 0 else math.inf,
            "lost_frames": r.lost_frames}


def objectives(mode: str, rows: Sequence[Mapping[str, Any]]) -> Tuple[float, ...]:
    """What a trial minimises, from its scenarios' figures: parking (mean time to park [s],
    mean |gap error| [m]); line (mean RMS cross-track [m], mean time per 100 m [s])."""
    names = [n for n, _ in OBJECTIVES[mode]]
    return tuple(float(sum(r[n] for r in rows) / len(rows)) for n in names)


#: figures the chosen trial must not be worse on than the defaults besides the objectives
#: (parking: the lab's other precision figure, the final bearing)
SECONDARY = {"parking": (("abs_bearing_deg", "deg"),), "line": (("max_cross_track", "m"),)}


def secondary(mode: str, rows: Sequence[Mapping[str, Any]]) -> Tuple[float, ...]:
    """Means of the ``SECONDARY`` figures over a trial's scenarios (parking: mean |final
    bearing| [deg]; line: mean max cross-track [m])."""
    if mode == "parking":
        return (float(sum(abs(r["bearing_deg"]) for r in rows) / len(rows)),)
    return (float(sum(r["max_cross_track"] for r in rows) / len(rows)),)


def failure(row: Mapping[str, Any]) -> Optional[str]:
    """Why a scenario's figures fail the trial ("unsafe: ...", "not parked: ..."), or None."""
    if not row["safe"]:
        return f"unsafe on {row['scenario']}: {row['reason']}"
    if not row["ok"]:
        return f"failed {row['scenario']}: {row['reason']}"
    return None


def closest_approach(rows: Sequence[Mapping[str, Any]], min_clearance: float) -> float:
    """[m] the closest a trial's parking runs came to the cone, over the runs that start
    outside ``min_clearance`` (a safe run nearer than that started there and backed away:
    ``runner.clearance_floor``); nan without any."""
    near = [r["min_clearance"] for r in rows if math.isfinite(r.get("min_clearance", math.nan))
            and r["min_clearance"] >= min_clearance - CLEARANCE_TOLERANCE]
    return min(near) if near else math.nan


def dominated(partial: Sequence[float], others: Sequence[Sequence[float]],
              margin: float = 0.1) -> bool:
    """True when some other trial is better than ``partial`` on every objective by more
    than ``margin`` (relative) over the same first scenarios: the trial is hopeless."""
    return any(all(o * (1.0 + margin) < p for o, p in zip(other, partial)) for other in others)


def defaults(mode: str, cfg: Optional[EvalConfig] = None) -> Dict[str, float]:
    """Today's values of the searched gains (params/*.yaml, line_follower.launch's law)."""
    cfg = cfg or EvalConfig()
    if mode == "parking":
        flat = cfg.controller_params("parking").as_flat()
        return {k: float(flat[k]) for k in PARKING_SPACE}
    flat = cfg.controller_params("line_follow").as_flat()
    out = {k: float(flat[k]) for k in LINE_SPACE if k not in LAW_KEYS}
    out.update(lookahead_base=cfg.lookahead_base, lookahead_per_speed=cfg.lookahead_per_speed)
    return out


def write_overlay(path: str, gains: Mapping[str, float], header: Sequence[str] = ()) -> str:
    """Write the controller keys of ``gains`` as a flat YAML overlay (a ``# [unit]`` comment
    on each) to ``path``, lookahead-law keys as comments naming the launch args; the path."""
    ctrl, law = split_gains(gains)
    units = _units()
    lines = [f"# {h}" if h else "#" for h in header]
    for key in sorted(ctrl):
        lines.append(f"{key}: {_num(ctrl[key])}".ljust(34) + f"# [{units.get(key, '-')}]")
    if law:
        args = " ".join(f"{k}:={_num(v)}" for k, v in sorted(law.items()))
        lines += ["# the lookahead law is line_follower.launch's (args, not controller keys):",
                  f"#   roslaunch visual_servoing_tesse line_follower.launch {args} "
                  f"gains_file:={path}"]
        lines += [f"# {k}: {_num(v)}" for k, v in sorted(law.items())]
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as handle:
        handle.write("\n".join(lines) + "\n")
    return path


def load_gains(path: str) -> Dict[str, Any]:
    """A gains overlay (flat controller keys, as ``write_overlay`` writes) -> a dict;
    ConfigError for a key the controller does not have or a robot fact."""
    data = load_yaml(path)
    known = set(load_controller_params().as_flat())
    robot = sorted(set(data) & FROM_ROBOT)
    unknown = sorted(set(data) - known)
    if robot or unknown or "mode" in data:
        raise ConfigError(f"{path}: not a gains overlay: unknown {unknown}"
                          + (f" (robot facts {robot}: params/robot.yaml)" if robot else "")
                          + (" ('mode' is the launch file's)" if "mode" in data else ""))
    load_controller_params().replace(**data)        # bounds and cross rules: fail here
    return dict(data)


def law_of(path: str) -> Dict[str, float]:
    """The lookahead law written in an overlay's comments by ``write_overlay`` (or {})."""
    out = {}
    with open(path) as handle:
        for line in handle:
            text = line.lstrip("# ").strip()
            for key in LAW_KEYS:
                if text.startswith(f"{key}:"):
                    out[key] = float(yaml.safe_load(text)[key])
    return out


def _num(v: float) -> str:
    """6 significant digits, a float stays a float in YAML (2.0, not 2)."""
    if not isinstance(v, float):
        return str(v)
    text = f"{v:.6g}"
    return text if any(c in text for c in ".en") else text + ".0"


def _units() -> Dict[str, str]:
    """[unit] of every controller key (the fields' metadata)."""
    out = {}
    for f in dataclasses.fields(ControllerParams):
        if f.name != "vehicle":
            part = type(getattr(load_controller_params(), f.name))
            out.update({sub.name: sub.metadata.get("unit") or "-"
                        for sub in dataclasses.fields(part)})
    return out
