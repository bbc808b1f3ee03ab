"""PNG figures of evaluation runs (matplotlib, Agg backend: no display needed).

* ``plot_parking_errors``: x_error, y_error and distance_error over time, one line per speed on
  one figure (the handout's "compare plots at different speeds"); solid = what the
  controller published on /parking_error, dashed = ground truth.
* ``plot_parking_trajectories``: top-down paths of many parking runs around the cone.
* ``plot_line_errors``: cross-track error of base_link_gt along the lane, per speed.
* ``plot_line_trajectory``: the lane centre line and the car's path, top-down.
"""
from __future__ import annotations

import math
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

from .metrics import ParkingCriteria  # noqa: E402


def _save(fig, path: str) -> str:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_parking_errors(results: Sequence, path: str, title: str = "") -> str:
    """x_error, y_error and distance_error vs time for runs from one start at several speeds."""
    names = ("x_error", "y_error", "distance_error")
    fig, axes = plt.subplots(len(names), 1, figsize=(9, 8), sharex=True)
    colors = plt.cm.viridis(np.linspace(0.0, 0.85, max(1, len(results))))
    for r, c in zip(results, colors):
        tr = r.trace
        t = tr.column("t") - tr.column("t")[0]
        label = (f"max {r.max_speed:.1f} m/s: parked in {r.time_to_park:.1f} s, "
                 f"gap {r.gap:.3f} m, {r.bearing_deg:+.2f} deg")
        for ax, name in zip(axes, names):
            ax.plot(t, tr.column(name), color=c, lw=1.6, label=label)
            ax.plot(t, tr.column("true_" + name), color=c, lw=0.8, ls="--")
    crit = ParkingCriteria()
    mid = 0.5 * (crit.gap_min + crit.gap_max)
    for ax, name in zip(axes, names):
        if name != "y_error":
            ax.axhspan(crit.gap_min - mid, crit.gap_max - mid, color="tab:green", alpha=0.2, lw=0)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{name} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[0].set_title(title or "Parking errors at different speeds "
                      "(solid: /parking_error, dashed: ground truth; green: success window)",
                      fontsize=10)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)


def plot_parking_trajectories(results: Sequence, path: str, title: str = "") -> str:
    """Top-down paths of base_link_gt around the cone; green = parked, red = failed."""
    fig, ax = plt.subplots(figsize=(8, 8))
    cone = None
    for r in results:
        tr = r.trace
        x, y = tr.column("x"), tr.column("y")
        cone = r.cone_world
        color = "tab:green" if r.success else "tab:red"
        ax.plot(x, y, color=color, lw=0.9, alpha=0.8)
        ax.plot(x[0], y[0], "o", color=color, ms=3)
        yaw = tr.column("yaw")[-1]
        ax.arrow(x[-1], y[-1], 1.0 * math.cos(yaw), 1.0 * math.sin(yaw), color=color,
                 width=0.05, head_width=0.35, length_includes_head=True)
    if cone is not None:
        crit = ParkingCriteria()
        for radius in (crit.bumper_offset + crit.gap_min, crit.bumper_offset + crit.gap_max):
            ax.add_patch(Circle(cone, radius, fill=False, ls=":", color="gray", lw=0.8))
        ax.add_patch(Circle(cone, 0.18, color="orange", zorder=5))
    n_ok = sum(r.success for r in results)
    ax.set_title(title or f"Parking paths of base_link_gt: {n_ok}/{len(results)} parked "
                 "(dotted: base_link_gt's success ring)")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    return _save(fig, path)


def plot_line_errors(results: Sequence, path: str, title: str = "") -> str:
    """Cross-track error of base_link_gt against distance along the lane, per speed."""
    fig, ax = plt.subplots(figsize=(10, 4.5))
    colors = plt.cm.plasma(np.linspace(0.0, 0.8, max(1, len(results))))
    for r, c in zip(results, colors):
        tr = r.trace
        s = tr.column("along_track")
        ax.plot(s, tr.column("cross_track"), color=c, lw=1.2,
                label=f"{r.speed:.1f} m/s (lookahead {r.lookahead:.1f} m): "
                      f"RMS {r.rms_cross_track:.3f} m, max {r.max_cross_track:.3f} m")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("arc length along the lane [m]")
    ax.set_ylabel("cross-track error [m] (left +)")
    ax.set_title(title or "Line following: cross-track error of base_link_gt at different speeds")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_line_trajectory(result, lane_xy: np.ndarray, path: str, title: str = "") -> str:
    """The lane centre line and the car's path (exaggeration-free), top-down."""
    fig, ax = plt.subplots(figsize=(8, 8))
    ax.plot(lane_xy[:, 0], lane_xy[:, 1], color="navy", lw=2.5, alpha=0.4, label="lane centre")
    tr = result.trace
    ax.plot(tr.column("x"), tr.column("y"), color="tab:red", lw=1.0,
            label=f"base_link_gt at {result.speed:.1f} m/s")
    ax.set_aspect("equal")
    ax.grid(alpha=0.3)
    ax.legend()
    ax.set_title(title or "Line following, top-down")
    return _save(fig, path)


def plot_success_table(rows: Sequence[dict], path: str) -> str:
    """The success table as a figure (for slides)."""
    cols = ["start", "runs", "parked", "rate", "median gap [m]", "median |bearing| [deg]",
            "median time [s]"]

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    cells = [[r["kind"], r["runs"], r["successes"], f"{100 * r['rate']:.0f}%",
              f(r["median_gap_m"], ".3f"), f(r["median_abs_bearing_deg"], ".2f"),
              f(r["median_time_to_park_s"], ".1f")] for r in rows]
    fig, ax = plt.subplots(figsize=(9, 0.45 * (len(rows) + 2)))
    ax.axis("off")
    table = ax.table(cellText=cells, colLabels=cols, loc="center")
    table.auto_set_font_size(False)
    table.set_fontsize(8)
    for (i, _), cell in table.get_celld().items():
        if i > 0 and cells[i - 1][3] != "100%":
            cell.set_facecolor("#fde0dc")
    return _save(fig, path)
