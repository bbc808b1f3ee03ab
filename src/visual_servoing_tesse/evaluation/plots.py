"""PNG figures of evaluation runs (matplotlib, Agg backend: no display needed).

* ``plot_parking_errors``: x_error, y_error and distance_error over time, one line per speed on
  one figure (the handout's "compare plots at different speeds"); solid = what the
  controller published on /parking_error, dashed = ground truth.
* ``plot_parking_trajectories``: top-down paths of many parking runs around the cone.
* ``plot_line_errors``: cross-track error of base_link_gt along the lane, per speed.
* ``plot_line_trajectory``: the lane centre line and the car's paths, top-down (+ a zoom).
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
    # cropped to what is drawn: equal-aspect top-down plots leave no empty bands
    fig.savefig(path, dpi=110, bbox_inches="tight", pad_inches=0.15)
    plt.close(fig)
    return path


def plot_parking_errors(results: Sequence, path: str, crit: ParkingCriteria,
                        title: str = "") -> str:
    """x_error, y_error and distance_error vs time for runs from one start at several speeds
    (green: ``crit``'s success window)."""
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
    mid = 0.5 * (crit.gap_min + crit.gap_max)
    for ax, name in zip(axes, names):
        if name != "y_error":
            ax.axhspan(crit.gap_min - mid, crit.gap_max - mid, color="tab:green", alpha=0.2, lw=0)
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_ylabel(f"{name} [m]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8, loc="upper right")
    starts = sorted({r.start.name.split("@")[0] for r in results})
    axes[0].set_title(title or f"Parking errors from {', '.join(starts)} at different speed "
                      "caps\n(solid: /parking_error, dashed: ground truth; green: success "
                      "window)", fontsize=10)
    axes[-1].set_xlabel("time [s]")
    return _save(fig, path)


def _fit_figure(ax_extent: Sequence[float], width: float = 9.0) -> plt.Figure:
    """A figure whose height follows the data's aspect (for equal-aspect top-down plots)."""
    x0, x1, y0, y1 = ax_extent
    aspect = (y1 - y0) / max(1e-9, x1 - x0)
    height = min(12.0, max(3.5, width * aspect + 1.2))
    return plt.figure(figsize=(width, height))


def plot_parking_trajectories(results: Sequence, path: str, crit: ParkingCriteria,
                              title: str = "") -> str:
    """Top-down paths of base_link_gt around the cone, each named start labelled at its
    start point (random starts: thin, unlabelled); a red cross marks a failed run's end;
    dotted: the ring of ``crit``'s success window."""
    named = [r for r in results if not r.start.name.startswith("random")]
    randoms = [r for r in results if r.start.name.startswith("random")]
    xs = np.concatenate([r.trace.column("x") for r in results] or [np.zeros(1)])
    ys = np.concatenate([r.trace.column("y") for r in results] or [np.zeros(1)])
    ring = crit.bumper_offset + crit.gap_max
    if results:   # the cone and its success ring are inside the view too
        cx, cy = results[0].cone_world
        xs = np.concatenate([xs, [cx - ring, cx + ring]])
        ys = np.concatenate([ys, [cy - ring, cy + ring]])
    pad = 1.0
    extent = (xs.min() - pad, xs.max() + pad, ys.min() - pad, ys.max() + pad)
    fig = _fit_figure(extent)
    ax = fig.add_subplot(1, 1, 1)
    colors = plt.cm.tab10(np.arange(max(1, len(named))) % 10)
    cone = None

    def draw(r, color, lw, label=None):
        tr = r.trace
        x, y = tr.column("x"), tr.column("y")
        ax.plot(x, y, color=color, lw=lw, alpha=0.85, label=label)
        ax.plot(x[0], y[0], "o", color=color, ms=4 if label else 2.5)
        yaw = tr.column("yaw")[-1]
        ax.arrow(x[-1], y[-1], 0.8 * math.cos(yaw), 0.8 * math.sin(yaw), color=color,
                 width=0.04, head_width=0.3, length_includes_head=True, zorder=3)
        if not r.success:
            ax.plot(x[-1], y[-1], "x", color="red", ms=12, mew=2.5, zorder=6)
        return x[0], y[0]

    for r in randoms:
        cone = r.cone_world
        draw(r, "tab:gray", 0.7)
    if randoms:
        ax.plot([], [], color="tab:gray", lw=0.7,
                label=f"{len(randoms)} random starts ({sum(r.success for r in randoms)} parked)")
    for k, (r, c) in enumerate(zip(named, colors), start=1):
        cone = r.cone_world
        verdict = "parked" if r.success else "FAILED"
        x0, y0 = draw(r, c, 1.6, label=f"{k}: {r.start.name}, {verdict}, gap {r.gap:.2f} m")
        ax.annotate(str(k), (x0, y0), xytext=(-3, 5), textcoords="offset points",
                    fontsize=9, fontweight="bold", color=c, ha="right")
    if cone is not None:
        for radius in (crit.bumper_offset + crit.gap_min, crit.bumper_offset + crit.gap_max):
            ax.add_patch(Circle(cone, radius, fill=False, ls=":", color="gray", lw=0.8))
        ax.add_patch(Circle(cone, 0.18, color="orange", zorder=5))
    n_ok = sum(r.success for r in results)
    ax.set_title(title or f"Parking paths of base_link_gt, top-down: {n_ok}/{len(results)} "
                 "parked\n(number and dot: start, arrow: final heading, orange: cone, dotted: the "
                 "ring base_link_gt must end in)", fontsize=10)
    ax.set_aspect("equal")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.grid(alpha=0.3)
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.legend(fontsize=7, loc="best", framealpha=0.85)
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
        if "est_cross_track" in tr.columns:
            ax.plot(s, tr.column("est_cross_track"), color=c, lw=0.8, ls=":")
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set_xlabel("arc length along the lane [m]")
    ax.set_ylabel("cross-track error [m] (left +)")
    ax.set_title(title or "Line following: cross-track error of base_link_gt at different speeds"
                 "\n(solid: ground truth; dotted: the controller's estimate, "
                 "/line_follow/cross_track_error)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return _save(fig, path)


def plot_line_trajectory(results, lane_xy: np.ndarray, path: str, title: str = "") -> str:
    """The lane centre line and the car's path at each speed, top-down, with an inset
    magnified where the fastest run strayed furthest (at full scale the paths overlap)."""
    if not isinstance(results, (list, tuple)):
        results = [results]
    pad = 5.0
    extent = (lane_xy[:, 0].min() - pad, lane_xy[:, 0].max() + pad,
              lane_xy[:, 1].min() - pad, lane_xy[:, 1].max() + pad)
    fig = _fit_figure(extent, width=10.0)
    ax = fig.add_subplot(1, 1, 1)
    colors = plt.cm.plasma(np.linspace(0.0, 0.8, max(1, len(results))))

    def draw(axis, lw_lane, lw_path, label):
        axis.plot(lane_xy[:, 0], lane_xy[:, 1], color="navy", lw=lw_lane, alpha=0.35,
                  ls="-" if label else "--", label="lane centre" if label else None)
        for r, c in zip(results, colors):
            axis.plot(r.trace.column("x"), r.trace.column("y"), color=c, lw=lw_path,
                      label=f"base_link_gt at {r.speed:.1f} m/s (RMS {r.rms_cross_track:.3f} m)"
                      if label else None)

    draw(ax, 2.5, 1.0, True)
    ax.set_aspect("equal")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.grid(alpha=0.3)
    ax.set_xlabel("world x [m]")
    ax.set_ylabel("world y [m]")
    ax.legend(fontsize=8, loc="upper right")
    worst = max(results, key=lambda r: r.max_cross_track) if results else None
    if worst is not None and len(worst.trace.rows):
        err = np.abs(np.nan_to_num(worst.trace.column("cross_track")))
        k = int(np.argmax(err))
        cx, cy = worst.trace.column("x")[k], worst.trace.column("y")[k]
        fig.tight_layout()
        box = ax.get_window_extent()
        hx = 4.0
        hy = hx * box.height / box.width        # the inset's own scale is 1:1 as well
        inset = ax.inset_axes([0.33, 0.07, 0.3, 0.3])   # an empty part of this course
        draw(inset, 1.5, 1.4, False)
        inset.set_xlim(cx - hx, cx + hx)
        inset.set_ylim(cy - hy, cy + hy)
        inset.set_title(f"zoom: {2 * hx:.0f} m x {2 * hy:.0f} m around the largest error "
                        f"({err[k]:.2f} m at "
                        f"{worst.speed:g} m/s; dashed: lane centre)", fontsize=7)
        inset.tick_params(labelsize=6)
        inset.grid(alpha=0.3)
        ax.indicate_inset_zoom(inset, edgecolor="gray")
    ax.set_title(title or "Line following on line_follower_flat, top-down (start at the "
                 "origin, driving +x)", fontsize=10)
    return _save(fig, path)


def plot_success_table(rows: Sequence[dict], path: str) -> str:
    """The success table as a figure (for slides)."""
    cols = ["start", "runs", "parked", "rate", "median gap [m]", "median |bearing| [deg]",
            "median time to park [s]"]

    def f(v, fmt):
        return "-" if v is None else format(v, fmt)

    cells = [[r["kind"], r["runs"], r["successes"], f"{100 * r['rate']:.0f}%",
              f(r["median_gap_m"], ".3f"), f(r["median_abs_bearing_deg"], ".2f"),
              f(r["median_time_to_park_s"], ".1f")] for r in rows]
    fig, ax = plt.subplots(figsize=(10, 0.3 * (len(rows) + 1) + 0.5))
    ax.axis("off")
    # the table fills the axes (no empty bands); widths follow each column's longest text
    widths = [max(len(str(c)), *(len(str(row[j])) for row in cells)) + 2
              for j, c in enumerate(cols)]
    table = ax.table(cellText=cells, colLabels=cols, cellLoc="center", bbox=[0, 0, 1, 1],
                     colWidths=[w / sum(widths) for w in widths])
    table.auto_set_font_size(False)
    table.set_fontsize(9)
    for (i, _), cell in table.get_celld().items():
        if i == 0:
            cell.set_text_props(fontweight="bold")
            cell.set_facecolor("#e8e8e8")
        elif cells[i - 1][3] != "100%":
            cell.set_facecolor("#fde0dc")
    n_ok = sum(r["successes"] for r in rows if r["kind"] != "all")
    n = sum(r["runs"] for r in rows if r["kind"] != "all")
    ax.set_title(f"Parking success per start: {n_ok}/{n} parked (gap = cone centre ahead of "
                 "the front bumper; time = first moment in the success window)", fontsize=9)
    return _save(fig, path)
