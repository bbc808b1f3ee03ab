#!/usr/bin/env python3
"""The figures of docs/briefing.md, regenerated from the package (ROS-free), and their check.

    .venv/bin/python scripts/briefing.py                 # every figure -> docs/briefing/
    .venv/bin/python scripts/briefing.py --check         # recompute, compare with figures.json
    .venv/bin/python scripts/briefing.py --only module1_failures,homography --check
    make briefing            (= the first)      make briefing CHECK=1   (= the second)

Every figure is measured here, not copied: closed-loop runs of the offline runner
(``evaluation.runner``: the built-in simulator and the nodes' core objects, simulated time,
seeded, so a run repeats to the last digit), static renders through the perception pipeline
(``scripts/evaluate_perception.py``'s cone table) and Module 1's harness
(``computer_vision/cv_test.py``) on the project's own generated sets, rendered afresh into a
temporary folder (same seed, same images; the course's photos are never used or written).

Each figure writes its PNG(s) into ``--out`` (default docs/briefing/) and its numbers into
``figures.json`` there, rounded: metres to 1 mm, seconds to 0.01 s, degrees to 0.01 deg,
IoU to 0.001. ``--check`` recomputes the figures (no PNG written) and exits 1, naming the
figure and the number, when a number differs from the committed figures.json by more than
``ABS_TOL + REL_TOL * |committed|`` (0.002 + 0.2 %: one control tick, 0.05 s, in a time to
park is beyond it), when a text or count differs at all, or when a key is missing or new.
The whole set is 24 closed-loop runs (21 min wall on a 2-core machine at load 30, 2 jobs by
default); ``--only`` picks figures.
"""
from __future__ import annotations

import argparse
import dataclasses
import json
import math
import os
import sys
import tempfile
import time
from typing import Callable, List, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
for _p in (os.path.join(ROOT, "src"), os.path.join(ROOT, "computer_vision"), HERE):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from visual_servoing_tesse.evaluation.pool import run_jobs  # noqa: E402
from visual_servoing_tesse.evaluation.runner import (  # noqa: E402
    EvalConfig, ParkingStart, lookahead_for_speed, run_line_follow, run_parking)
from visual_servoing_tesse.evaluation.scenarios import lookahead_law  # noqa: E402
from visual_servoing_tesse.topics import load_topics  # noqa: E402

#: /parking_error, from params/topics.yaml (the plots' axis labels)
ERROR_TOPIC = load_topics().parking_error_topic
OUT = os.path.join(ROOT, "docs", "briefing")
DATA = "figures.json"
ABS_TOL = 0.002     # [the number's own unit: m, s, deg, IoU] --check: allowed difference ...
REL_TOL = 0.002     # [-] ... plus this fraction of the committed number
DPI = 80            # [dots per inch] of the PNGs

#: the course's spawn, parked at three speed caps [m/s]
PARKING_SPEEDS = (1.0, 2.0, 3.0)
#: line following: speeds [m/s]; 130 m of line_follower_flat from its start: the left R30
#: bend and the right R25 bend whole (the README's 175 m add a R30 bend)
LINE_SPEEDS = (2.0, 3.0, 4.0)
LINE_DISTANCE = 130.0
#: lookahead sweep at 3 m/s: lookahead distances [m] (lookahead_base = L - 0.5 s * 3 m/s)
SWEEP_SPEED = 3.0
SWEEP_LOOKAHEADS = (4.0, 5.5, 7.0)
SWEEP_CROSS_TRACK_GAINS = (0.0, 0.2)
#: parking gain sweep: k_speed [1/s] x k_heading [1/m] from the course's spawn
SWEEP_K_SPEED = (0.4, 0.8, 1.6)
SWEEP_K_HEADING = (0.5, 1.0, 2.0)
SWEEP_STARTS = ("big_cone_parking",)
#: the parking law on the lookahead point vs pure pursuit, speeds [m/s]
LAW_SPEEDS = (2.0, 3.0)
#: the two /parking_error runs: parking at the default cap, line following at 3 m/s
FIELD_PARKING_SPEED = 2.0
FIELD_LINE_SPEED = 3.0


# ----------------------------------------------------------------------------- runs
def _defaults() -> dict:
    from visual_servoing_tesse.control.params import (LINE_FOLLOWER_YAML, PARKING_YAML,
                                                      load_controller_params)
    p = load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)
    return {**dataclasses.asdict(p.parking), **dataclasses.asdict(p.line)}


DEFAULTS = _defaults()


def _gains(gains) -> Tuple[Tuple[str, float], ...]:
    """Sorted gains without those at their YAML default: equal runs get equal specs."""
    return tuple(sorted((k, v) for k, v in gains if DEFAULTS.get(k) != v))


@dataclasses.dataclass(frozen=True)
class Park:
    """One parking run: a named start, the controller's gains over params/parking.yaml."""
    start: str
    gains: Tuple[Tuple[str, float], ...] = ()

    def __post_init__(self):
        object.__setattr__(self, "gains", _gains(self.gains))


@dataclasses.dataclass(frozen=True)
class Line:
    """One line-following run on line_follower_flat (over params/line_follower.yaml)."""
    speed: float
    lookahead: Optional[float] = None      # [m] None: line_follower.launch's law
    law: str = "pure_pursuit"
    gains: Tuple[Tuple[str, float], ...] = ()
    distance: float = LINE_DISTANCE

    def __post_init__(self):
        object.__setattr__(self, "gains", _gains(self.gains))
        if self.lookahead is not None and \
                abs(self.lookahead - lookahead_for_speed(self.speed)) < 1e-9:
            object.__setattr__(self, "lookahead", None)


def parking_law_gains(speed: float, lookahead: float, k_heading: Optional[float] = None
                      ) -> Tuple[Tuple[str, float], ...]:
    """The parking law's gains for the handout's line follower at ``speed``: its speed rule
    min(max_speed, k_speed (r - d*)) with r = the lookahead is constant; max_speed = the
    line speed and k_speed twice what reaches it make the cap bind (as pure pursuit's
    line_speed does), so both laws drive at the same speed."""
    crit = EvalConfig().criteria
    d_goal = crit.bumper_offset + crit.target_gap
    k_speed = min(20.0, 2.0 * speed / max(0.1, lookahead - d_goal))
    out = [("max_speed", speed), ("k_speed", round(k_speed, 4))]
    if k_heading is not None:
        out.append(("k_heading", round(k_heading, 4)))
    return tuple(out)


def play(spec):
    """Run one spec (module level: the pool pickles it)."""
    if isinstance(spec, Park):
        return run_parking(ParkingStart(spec.start, spec.start), EvalConfig(gains=dict(spec.gains)))
    base = None if spec.lookahead is None else spec.lookahead - lookahead_law()[1] * spec.speed
    cfg = EvalConfig(line_law=spec.law, gains=dict(spec.gains),
                     **({} if base is None else {"lookahead_base": base}))
    return run_line_follow("line_follower_flat", spec.speed, spec.distance, cfg)


def label(spec) -> str:
    if isinstance(spec, Park):
        return f"parking {spec.start} {dict(spec.gains)}"
    return (f"line {spec.speed:g} m/s {spec.law} lookahead "
            f"{'law' if spec.lookahead is None else spec.lookahead} {dict(spec.gains)}")


def r3(v: float) -> Optional[float]:
    return None if v is None or not math.isfinite(v) else round(float(v), 3)


def r2(v: float) -> Optional[float]:
    return None if v is None or not math.isfinite(v) else round(float(v), 2)


def park_numbers(r) -> dict:
    return {"parked": bool(r.success), "time_to_park_s": r2(r.time_to_park),
            "gap_m": r3(r.gap), "bearing_deg": r2(r.bearing_deg),
            "peak_speed_m_s": r2(float(np.max(np.abs(r.trace.column("speed")))))}


def line_numbers(r) -> dict:
    return {"rms_cross_track_m": r3(r.rms_cross_track), "max_cross_track_m": r3(r.max_cross_track),
            "lookahead_m": r2(r.lookahead), "distance_m": round(r.distance, 1),
            "lost_frames": int(r.lost_frames)}


def _save(fig, path: str) -> str:
    """The figure as a 256-color PNG (a few tens of KB; plots have few colors anyway)."""
    import io

    from PIL import Image
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, dpi=DPI, format="png")
    plt.close(fig)
    buf.seek(0)
    Image.open(buf).convert("RGB").quantize(256, dither=0).save(
        path, optimize=True)
    return path


def _t(trace) -> np.ndarray:
    t = trace.column("t")
    return t - t[0]


# -------------------------------------------------------------------------- figures
class Figure:
    """A figure of the briefing: the runs it needs, and what makes its PNGs and numbers."""

    def __init__(self, name: str, runs: Callable[[], List], build: Callable):
        self.name, self.runs, self.build = name, runs, build


def _parking_speed_specs():
    return [Park("big_cone_parking", (("max_speed", v),)) for v in PARKING_SPEEDS]


def fig_parking_speeds(res, out: Optional[str]) -> dict:
    specs = _parking_speed_specs()
    runs = [res[s] for s in specs]
    if out:
        names = ("x_error", "y_error", "distance_error")
        fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
        colors = plt.cm.viridis(np.linspace(0.0, 0.8, len(runs)))
        for r, c in zip(runs, colors):
            t = _t(r.trace)
            for ax, n in zip(axes, names):
                ax.plot(t, r.trace.column(n), color=c, lw=1.6,
                        label=f"max_speed {r.max_speed:.0f} m/s: parked at {r.time_to_park:.2f} s, "
                              f"gap {r.gap:.3f} m")
                ax.plot(t, r.trace.column("true_" + n), color=c, lw=0.8, ls="--")
        for ax, n in zip(axes, names):
            ax.axhline(0.0, color="k", lw=0.5)
            ax.set_ylabel(f"{ERROR_TOPIC}/{n} [m]", fontsize=9)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        axes[0].set_title("big_cone_parking (cone 9.0 m ahead, 2.2 m right) at three speed caps\n"
                          "solid: published /parking_error, dashed: ground truth", fontsize=10)
        axes[-1].set_xlabel("time since start [s]")
        _save(fig, os.path.join(out, "parking_speeds.png"))
    nums = {}
    for v, r in zip(PARKING_SPEEDS, runs):
        tr = r.trace
        x_err = tr.column("x_error")
        ok = np.isfinite(x_err)
        t = _t(tr)
        # when the published x_error first fell within 0.1 m of zero
        near = t[ok][np.abs(x_err[ok]) < 0.1]
        n = park_numbers(r)
        n["x_error_within_0.1m_s"] = r2(float(near[0])) if near.size else None
        n["max_abs_y_error_m"] = r3(float(np.nanmax(np.abs(tr.column("y_error")))))
        diff = tr.column("x_error") - tr.column("true_x_error")
        n["max_abs_x_error_minus_truth_m"] = r3(float(np.nanmax(np.abs(diff))))
        nums[f"max_speed_{v:g}"] = n
    return nums


def _line_speed_specs():
    return [Line(v) for v in LINE_SPEEDS]


def fig_line_speeds(res, out: Optional[str]) -> dict:
    runs = [res[s] for s in _line_speed_specs()]
    if out:
        fig, ax = plt.subplots(figsize=(9, 3.8))
        colors = plt.cm.plasma(np.linspace(0.0, 0.75, len(runs)))
        _cross_track_panel(
            ax, [(r, f"{r.speed:.0f} m/s, lookahead {r.lookahead:.1f} m: RMS "
                     f"{r.rms_cross_track:.3f} m, max {r.max_cross_track:.3f} m", c)
                 for r, c in zip(runs, colors)],
            "line_follower_flat, pure pursuit (the package's line mode), lookahead 4 m + "
            "0.5 s x speed\nground truth of base_link_gt to the lane centre line; grey: bends")
        _save(fig, os.path.join(out, "line_speeds.png"))
    return {f"speed_{v:g}": line_numbers(r) for v, r in zip(LINE_SPEEDS, runs)}


def _bends(ax) -> None:
    """Shade the arcs of line_follower_flat (tracks.LINE_SEGMENTS), in distance from the start."""
    from visual_servoing_tesse.sim.tracks import LINE_SEGMENTS, make_track
    track = make_track("line_follower_flat")
    start = track.along_track(np.array([track.start.x, track.start.y]))
    s = 0.0
    for seg in LINE_SEGMENTS:
        length = seg[1] if seg[0] == "straight" else seg[1] * abs(seg[2])
        if seg[0] == "arc" and s + length > start and s - start < LINE_DISTANCE:
            ax.axvspan(max(0.0, s - start), min(LINE_DISTANCE, s + length - start),
                       color="0.88", zorder=0)
        s += length


def _cross_track_panel(ax, lines, title: str, legend_loc: str = "best") -> None:
    """Cross-track error along the lane of each (run, label, color), the bends shaded."""
    for r, text, color in lines:
        s = r.trace.column("along_track") - r.trace.column("along_track")[0]
        ax.plot(s, r.trace.column("cross_track"), color=color, lw=1.1, label=text)
    _bends(ax)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("distance along the lane [m]")
    ax.set_ylabel("cross-track error [m] (left +)")
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc=legend_loc)


def _sweep_line_specs():
    return [Line(SWEEP_SPEED, lk, gains=(("line_cross_track_gain", g),))
            for g in SWEEP_CROSS_TRACK_GAINS for lk in SWEEP_LOOKAHEADS]


def fig_line_lookaheads(res, out: Optional[str]) -> dict:
    nums = {}
    for g in SWEEP_CROSS_TRACK_GAINS:
        for lk in SWEEP_LOOKAHEADS:
            r = res[Line(SWEEP_SPEED, lk, gains=(("line_cross_track_gain", g),))]
            nums[f"gain_{g:g}_lookahead_{lk:g}"] = line_numbers(r)
    if out:
        fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.8), gridspec_kw={"width_ratios": [2, 1]})
        colors = plt.cm.cividis(np.linspace(0.0, 0.85, len(SWEEP_LOOKAHEADS)))
        runs = [res[Line(SWEEP_SPEED, lk, gains=(("line_cross_track_gain", 0.2),))]
                for lk in SWEEP_LOOKAHEADS]
        _cross_track_panel(a, [(r, f"lookahead {lk:g} m: RMS {r.rms_cross_track:.3f} m", c)
                               for r, lk, c in zip(runs, SWEEP_LOOKAHEADS, colors)],
                           f"{SWEEP_SPEED:g} m/s, pure pursuit + cross-track gain 0.2 1/m^2")
        for g, m in zip(SWEEP_CROSS_TRACK_GAINS, ("o", "s")):
            row = [nums[f"gain_{g:g}_lookahead_{lk:g}"] for lk in SWEEP_LOOKAHEADS]
            rms = [n["rms_cross_track_m"] for n in row]
            mx = [n["max_cross_track_m"] for n in row]
            b.plot(SWEEP_LOOKAHEADS, rms, marker=m, label=f"RMS, gain {g:g}")
            b.plot(SWEEP_LOOKAHEADS, mx, marker=m, ls="--", label=f"max, gain {g:g}")
        b.set_xlabel("lookahead distance [m]")
        b.set_ylabel("cross-track error [m]")
        b.set_title(f"sweep at {SWEEP_SPEED:g} m/s (default: 5.5 m, 0.2)", fontsize=10)
        b.grid(alpha=0.3)
        b.legend(fontsize=7)
        _save(fig, os.path.join(out, "line_lookaheads.png"))
    return nums


def _gain_sweep_specs():
    return [Park(st, (("k_speed", ks), ("k_heading", kh)))
            for st in SWEEP_STARTS for ks in SWEEP_K_SPEED for kh in SWEEP_K_HEADING]


def fig_parking_gain_sweep(res, out: Optional[str]) -> dict:
    nums = {}
    grid_t = np.zeros((len(SWEEP_K_SPEED), len(SWEEP_K_HEADING)))
    grid_b = np.zeros_like(grid_t)
    for i, ks in enumerate(SWEEP_K_SPEED):
        for j, kh in enumerate(SWEEP_K_HEADING):
            rows = [res[Park(st, (("k_speed", ks), ("k_heading", kh)))] for st in SWEEP_STARTS]
            for st, r in zip(SWEEP_STARTS, rows):
                nums[f"k_speed_{ks:g}_k_heading_{kh:g}_{st}"] = park_numbers(r)
            grid_t[i, j] = np.mean([r.time_to_park if r.success else np.nan for r in rows])
            grid_b[i, j] = np.max([np.max(np.abs(r.trace.column("cmd_steer"))) for r in rows])
    if out:
        fig, axes = plt.subplots(1, 2, figsize=(9, 3.6))
        for ax, grid, title, fmt in ((axes[0], grid_t, "mean time to park [s]", "{:.2f}"),
                                     (axes[1], np.degrees(grid_b), "largest steering command [deg]",
                                      "{:.0f}")):
            im = ax.imshow(grid, cmap="viridis_r", origin="lower")
            for i in range(grid.shape[0]):
                for j in range(grid.shape[1]):
                    ax.text(j, i, fmt.format(grid[i, j]), ha="center", va="center",
                            color="w" if grid[i, j] > np.nanmean(grid) else "k", fontsize=9)
            ax.set_xticks(range(len(SWEEP_K_HEADING)), [f"{v:g}" for v in SWEEP_K_HEADING])
            ax.set_yticks(range(len(SWEEP_K_SPEED)), [f"{v:g}" for v in SWEEP_K_SPEED])
            ax.set_xlabel("k_heading [1/m]")
            ax.set_ylabel("k_speed [1/s]")
            ax.set_title(title, fontsize=10)
            fig.colorbar(im, ax=ax, shrink=0.8)
        fig.suptitle(f"Parking gain sweep from {' and '.join(SWEEP_STARTS)} (max_speed 2 m/s; "
                     "defaults k_speed 0.8, k_heading 1.0)", fontsize=10)
        _save(fig, os.path.join(out, "parking_gain_sweep.png"))
    return nums


def _law_specs():
    out = []
    for v in LAW_SPEEDS:
        lk = lookahead_for_speed(v)
        out += [Line(v), Line(v, gains=(("line_cross_track_gain", 0.0),)),
                Line(v, law="parking", gains=parking_law_gains(v, lk)),
                Line(v, law="parking_approach", gains=parking_law_gains(v, lk, k_heading=1.0 / lk))]
    return out


LAW_KEYS = ("pure_pursuit", "pure_pursuit_no_cross_track", "parking_law",
            "parking_approach_k_heading_1_over_L")
LAW_NAMES = ("pure pursuit + cross-track term (the package)", "pure pursuit alone",
             "parking law on the lookahead point (k_heading 1.0)",
             "its approach rule alone, k_heading = 1/L")


def fig_lookahead_law(res, out: Optional[str]) -> dict:
    nums = {}
    specs = _law_specs()
    per = len(LAW_NAMES)
    for i, v in enumerate(LAW_SPEEDS):
        for key, spec in zip(LAW_KEYS, specs[i * per:(i + 1) * per]):
            n = line_numbers(res[spec])
            n["gains"] = {k: v_ for k, v_ in spec.gains}
            nums[f"speed_{v:g}_{key}"] = n
    if out:
        fig, (a, b) = plt.subplots(1, 2, figsize=(10.5, 3.9), gridspec_kw={"width_ratios": [2, 1]})
        colors = ("tab:blue", "tab:cyan", "tab:red", "tab:orange")
        i = LAW_SPEEDS.index(3.0)
        runs = [res[spec] for spec in specs[i * per:(i + 1) * per]]
        _cross_track_panel(a, [(r, f"{name}: RMS {r.rms_cross_track:.3f} m", c)
                               for r, name, c in zip(runs, LAW_NAMES, colors)],
                           "3 m/s, lookahead 5.5 m: the handout's law beside pure pursuit",
                           "lower left")
        width = 0.8 / per
        for k, (key, c) in enumerate(zip(LAW_KEYS, colors)):
            vals = [nums[f"speed_{v:g}_{key}"]["rms_cross_track_m"] for v in LAW_SPEEDS]
            b.bar(np.arange(len(LAW_SPEEDS)) + (k - (per - 1) / 2) * width, vals, width, color=c)
        b.set_xticks(range(len(LAW_SPEEDS)), [f"{v:g} m/s" for v in LAW_SPEEDS])
        b.set_ylabel("RMS cross-track [m]")
        b.set_title(f"RMS over {LINE_DISTANCE:g} m, per speed", fontsize=10)
        b.grid(alpha=0.3, axis="y")
        _save(fig, os.path.join(out, "lookahead_law.png"))
    return nums


def _field_specs():
    return [Park("big_cone_parking", (("max_speed", FIELD_PARKING_SPEED),)), Line(FIELD_LINE_SPEED)]


def fig_parking_error_fields(res, out: Optional[str]) -> dict:
    park, line = (res[s] for s in _field_specs())
    nums = {}
    for field in ("x_error", "y_error", "distance_error"):
        for mode, r in (("parking", park), ("line_follow", line)):
            v = r.trace.column(field)
            v = v[np.isfinite(v)]
            nums[f"{mode}_{field}"] = {"first_m": r3(v[0]), "last_m": r3(v[-1]),
                                       "min_m": r3(v.min()), "max_m": r3(v.max()),
                                       "median_m": r3(float(np.median(v)))}
        if out:
            fig, (a, b) = plt.subplots(1, 2, figsize=(10, 3.2))
            a.plot(_t(park.trace), park.trace.column(field), lw=1.4,
                   label=f"{ERROR_TOPIC}/{field}")
            a.plot(_t(park.trace), park.trace.column("true_" + field), lw=0.8, ls="--",
                   label="ground truth")
            a.set_title(f"mode parking: big_cone_parking, max_speed {FIELD_PARKING_SPEED:g} m/s",
                        fontsize=10)
            t = _t(line.trace)
            keep = t <= 40.0
            b.plot(t[keep], line.trace.column(field)[keep], lw=1.0, color="tab:purple",
                   label=f"{ERROR_TOPIC}/{field}")
            b.set_title(f"mode line_follow: line_follower_flat, {FIELD_LINE_SPEED:g} m/s "
                        "(first 40 s)", fontsize=10)
            for ax in (a, b):
                ax.axhline(0.0, color="k", lw=0.5)
                ax.set_xlabel("time [s]")
                ax.set_ylabel(f"{field} [m]")
                ax.grid(alpha=0.3)
                ax.legend(fontsize=8)
            _save(fig, os.path.join(out, f"parking_error_{field}.png"))
    return nums


def fig_homography(res, out: Optional[str]) -> dict:
    import evaluate_perception as ep
    from visual_servoing_tesse.labels import load_labels
    from visual_servoing_tesse.perception import load_perception_params
    rows = ep.evaluate_cone(load_labels(), load_perception_params(), cameras=ep.CAMERAS[:1])
    seen = [r for r in rows if r.estimate is not None]
    nums = {"spots": len(rows), "seen": len(seen)}
    for r in seen:
        key = f"x_{r.spot[0]:g}_y_{r.spot[1]:g}"
        nums[key] = {"error_m": r3(r.error), "hidden_base": bool(r.hidden),
                     "ground_contact_error_m": None if r.contact is None else r3(r.contact_error)}
    if out:
        fig, ax = plt.subplots(figsize=(7.5, 3.6))
        rng = [r.range for r in seen]
        ax.plot(rng, [100 * r.error for r in seen], "o", label="the package (cone centre)")
        cont = [r for r in seen if r.contact is not None]
        ax.plot([r.range for r in cont], [100 * r.contact_error for r in cont], "x", ms=8,
                label="the course's way (box bottom centre through the homography,\n"
                      "moved back by the base radius)")
        hid = [r for r in seen if r.hidden]
        if hid:
            ax.axvspan(min(r.range for r in hid) - 0.1, max(r.range for r in hid) + 0.1,
                       color="0.88", zorder=0, label="cone base hidden by the hood")
        ax.set_yscale("log")
        ax.set_xlabel("true range from base_link_gt [m]")
        ax.set_ylabel("position error [cm]")
        ax.set_title("Cone position from one 720x480 seg image, against the simulator's truth",
                     fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        _save(fig, os.path.join(out, "homography.png"))
    return nums


#: Module 1: (kind, algorithm) scored on the project's own sets
CV_RUNS = (("cone", "color_segmentation"), ("cone", "template_matching"), ("cone", "SIFT"),
           ("citgo", "template_matching"), ("citgo", "SIFT"), ("map", "template_matching"))
#: the worst image of these is drawn
CV_WORST = (("cone", "color_segmentation"), ("cone", "SIFT"), ("citgo", "SIFT"),
            ("map", "template_matching"))


def fig_module1(res, out: Optional[str]) -> dict:
    import cv2
    import cv_test
    nums, results, data = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for kind in ("cone", "citgo", "map"):
            d = os.path.join(tmp, kind)
            cv_test.generate(kind, d, cv_test.GENERATED_COUNT[kind], cv_test.DEFAULT_SEED)
            data[kind] = d
        for kind, algo in CV_RUNS:
            k = cv_test.KINDS[kind]
            rows = cv_test.load_dataset(data[kind], kind)
            template = cv_test.load_template(data[kind], kind)
            backdrop = cv2.imread(cv_test.template_path(data[kind], kind)) if k.swap else None
            rs = cv_test.run_algorithm(cv_test.ALGORITHMS[algo], rows, template, None, k.swap,
                                       backdrop)
            results[(kind, algo)] = (rs, backdrop)
            scores = [r.score for r in rs]
            worst = min(rs, key=lambda r: r.score)
            nums[f"{kind}_{algo}"] = {
                "images": len(rs), "mean_iou": r3(np.mean(scores)),
                "median_iou": r3(np.median(scores)), "min_iou": r3(min(scores)),
                "below_0.5": int(sum(s < 0.5 for s in scores)),
                "worst_image": os.path.basename(worst.path),
                "sift_fell_back": int(sum(bool(r.note) for r in rs))}
        if out:
            _module1_iou_plot(results, os.path.join(out, "module1_iou.png"))
            _module1_worst(results, os.path.join(out, "module1_worst.png"))
    return nums


def _module1_iou_plot(results, path: str) -> None:
    fig, ax = plt.subplots(figsize=(9, 3.6))
    rng = np.random.default_rng(0)
    for i, key in enumerate(CV_RUNS):
        scores = [r.score for r in results[key][0]]
        ax.plot(i + rng.uniform(-0.18, 0.18, len(scores)), scores, "o", ms=3.5, alpha=0.7)
        ax.plot([i - 0.3, i + 0.3], [np.mean(scores)] * 2, "k-", lw=2)
    ax.set_xticks(range(len(CV_RUNS)),
                  [f"{k}\n{a.replace('_', chr(10))}" for k, a in CV_RUNS], fontsize=8)
    ax.set_ylabel("IoU (inclusive pixels)")
    ax.set_ylim(-0.03, 1.03)
    ax.set_title("Module 1 on the project's own generated sets (cone 48, citgo 24, map 16 "
                 "images)\nIoU per image against the exact boxes; bar = mean", fontsize=10)
    ax.grid(alpha=0.3, axis="y")
    _save(fig, path)


def _module1_worst(results, path: str) -> None:
    import cv2
    fig, axes = plt.subplots(1, len(CV_WORST), figsize=(11.5, 3.7))
    for ax, key in zip(axes, CV_WORST):
        rs, backdrop = results[key]
        r = min(rs, key=lambda x: x.score)
        img = backdrop if backdrop is not None else cv2.imread(r.path)
        boxes = [r.truth] + ([r.pred] if r.pred and r.pred != ((0, 0), (0, 0)) else [])
        x0 = min(b[0][0] for b in boxes)
        y0 = min(b[0][1] for b in boxes)
        x1 = max(b[1][0] for b in boxes)
        y1 = max(b[1][1] for b in boxes)
        m = int(max(20, 0.4 * max(x1 - x0, y1 - y0)))
        h, w = img.shape[:2]
        cx0, cy0, cx1, cy1 = max(0, x0 - m), max(0, y0 - m), min(w, x1 + m), min(h, y1 + m)
        ax.imshow(cv2.cvtColor(img[cy0:cy1, cx0:cx1], cv2.COLOR_BGR2RGB),
                  extent=(cx0 - 0.5, cx1 - 0.5, cy1 - 0.5, cy0 - 0.5))
        for b, c, lab in zip(boxes, ("lime", "magenta"), ("true box", "detected")):
            (bx0, by0), (bx1, by1) = b
            ax.add_patch(plt.Rectangle((bx0 - 0.5, by0 - 0.5), bx1 - bx0 + 1, by1 - by0 + 1,
                                       fill=False, ec=c, lw=1.5, label=lab))
        kind, algo = key
        ax.set_title(f"{kind}, {algo.replace('_', ' ')}\n{os.path.basename(r.path)}: "
                     f"IoU {r.score:.2f}" + (" (SIFT fell back)" if r.note else ""), fontsize=8)
        ax.set_xlabel("x [px]", fontsize=8)
        ax.tick_params(labelsize=7)
    axes[0].set_ylabel("y [px]", fontsize=8)
    axes[0].legend(fontsize=7, loc="lower left")
    fig.suptitle("The worst image of each: green = true box, magenta = the detector's "
                 "(cropped around both)", fontsize=10)
    _save(fig, path)


FIGURES = [
    Figure("parking_speeds", _parking_speed_specs, fig_parking_speeds),
    Figure("parking_error_fields", _field_specs, fig_parking_error_fields),
    Figure("parking_gain_sweep", _gain_sweep_specs, fig_parking_gain_sweep),
    Figure("line_speeds", _line_speed_specs, fig_line_speeds),
    Figure("line_lookaheads", _sweep_line_specs, fig_line_lookaheads),
    Figure("lookahead_law", _law_specs, fig_lookahead_law),
    Figure("homography", list, fig_homography),
    Figure("module1_failures", list, fig_module1),
]
NAMES = [f.name for f in FIGURES]


# ---------------------------------------------------------------------------- check
def differences(name: str, new, old, path: str = "") -> List[str]:
    """Lines naming every number of ``new`` not within tolerance of ``old``."""
    where = f"{name}: {path or '(figure)'}"
    if isinstance(old, dict) and isinstance(new, dict):
        out = []
        for k in sorted(set(old) | set(new)):
            sub = f"{path}.{k}" if path else k
            if k not in new:
                out.append(f"{name}: {sub} is in figures.json but no longer measured")
            elif k not in old:
                out.append(f"{name}: {sub} = {new[k]!r} is measured but not in figures.json")
            else:
                out += differences(name, new[k], old[k], sub)
        return out
    if isinstance(old, bool) or isinstance(new, bool) or isinstance(old, str) or \
            isinstance(new, str) or old is None or new is None or \
            (isinstance(old, int) and isinstance(new, int)):
        return [] if old == new else [f"{where}: {old!r} in figures.json, {new!r} now"]
    tol = ABS_TOL + REL_TOL * abs(old)
    if abs(new - old) <= tol:
        return []
    return [f"{where}: {old!r} in figures.json, {new!r} now (tolerance {tol:.3g})"]


def main(argv: Optional[Sequence[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=OUT, help="folder of the PNGs and figures.json [%(default)s]")
    ap.add_argument("--check", action="store_true",
                    help="recompute and compare with OUT/figures.json; write nothing")
    ap.add_argument("--only", default="", help=f"comma-separated figures (of: {', '.join(NAMES)})")
    ap.add_argument("--jobs", type=int, default=2, help="processes for the runs [%(default)s]")
    args = ap.parse_args(argv)
    chosen = [n.strip() for n in args.only.split(",") if n.strip()] or NAMES
    unknown = [n for n in chosen if n not in NAMES]
    if unknown:
        ap.error(f"unknown figure(s) {', '.join(unknown)}; the figures: {', '.join(NAMES)}")
    figures = [f for f in FIGURES if f.name in chosen]
    data_path = os.path.join(args.out, DATA)
    old = {}
    if os.path.isfile(data_path):
        with open(data_path) as fh:
            old = json.load(fh)
    elif args.check:
        print(f"briefing --check: no {data_path}: run scripts/briefing.py first", file=sys.stderr)
        return 2

    specs = []
    for f in figures:
        for s in f.runs():
            if s not in specs:
                specs.append(s)
    # the longest first (slow lines, then parking), so the pool's workers end together
    specs.sort(key=lambda sp: (0, sp.speed) if isinstance(sp, Line) else (1, 0.0))
    t0 = time.perf_counter()
    res = {}
    for i, r in run_jobs(play, specs, args.jobs):
        res[specs[i]] = r
        print(f"[briefing {len(res)}/{len(specs)}] {label(specs[i])}  "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    if not args.check:
        os.makedirs(args.out, exist_ok=True)
    new = dict(old)
    for f in figures:
        new[f.name] = f.build(res, None if args.check else args.out)
        print(f"[briefing] {f.name}: done ({time.perf_counter() - t0:.0f} s)", flush=True)
    if args.check:
        bad = []
        for f in figures:
            if f.name not in old:
                bad.append(f"{f.name}: not in {data_path}")
            else:
                bad += differences(f.name, new[f.name], old[f.name])
        for line in bad:
            print(f"briefing --check: {line}", file=sys.stderr)
        if bad:
            failed = sorted({b.split(":")[0] for b in bad})
            print(f"briefing --check: FAILED for {', '.join(failed)}: the package no longer "
                  f"produces the committed figures; rerun scripts/briefing.py (make briefing) "
                  f"and update docs/briefing.md where its text quotes them", file=sys.stderr)
            return 1
        print(f"briefing --check: {', '.join(f.name for f in figures)} match {data_path}")
        return 0
    ordered = {n: new[n] for n in NAMES if n in new}
    with open(data_path + ".tmp", "w") as fh:
        json.dump(ordered, fh, indent=1, sort_keys=False)
        fh.write("\n")
    os.replace(data_path + ".tmp", data_path)
    print(f"[briefing] wrote {len(figures)} figure(s) and {data_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
