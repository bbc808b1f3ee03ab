"""Time series of numeric message fields: record, save as CSV, plot like rqt_plot (headless).

Used by ``scripts/plot_errors.py`` (live topics or a rosbag) so users without a display
get the plots the lab asks for. ROS-free: callers hand in (time, {field: value}) samples.
"""
from __future__ import annotations

import csv
import math
import os
from typing import Dict, Iterable, List, Optional, Sequence


class SeriesRecorder:
    """Samples of named numeric fields over time, for one or more topics."""

    def __init__(self) -> None:
        self.times: List[float] = []
        self.rows: List[Dict[str, float]] = []

    def add(self, t: float, values: Dict[str, float]) -> None:
        self.times.append(float(t))
        self.rows.append({k: float(v) for k, v in values.items()})

    def __len__(self) -> int:
        return len(self.times)

    def fields(self) -> List[str]:
        names: List[str] = []
        for row in self.rows:
            names.extend(k for k in row if k not in names)
        return names

    def column(self, name: str) -> List[float]:
        return [row.get(name, math.nan) for row in self.rows]

    def relative_times(self) -> List[float]:
        t0 = self.times[0] if self.times else 0.0
        return [t - t0 for t in self.times]

    def write_csv(self, path: str) -> None:
        """CSV with a header ``t,<fields...>``, t in seconds from the first sample."""
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        names = self.fields()
        with open(path, "w", newline="") as handle:
            out = csv.writer(handle)
            out.writerow(["t"] + names)
            for t, row in zip(self.relative_times(), self.rows):
                out.writerow([f"{t:.4f}"] + [f"{row.get(n, math.nan):.6g}" for n in names])


def numeric_fields(msg, prefix: str = "") -> Dict[str, float]:
    """Flatten a ROS message's numeric fields (``x_error``, ``pose.position.x``, ...)."""
    out: Dict[str, float] = {}
    for slot in getattr(msg, "__slots__", []):
        if slot == "header":
            continue
        value = getattr(msg, slot)
        name = prefix + slot
        if isinstance(value, bool):
            out[name] = float(value)
        elif isinstance(value, (int, float)):
            out[name] = float(value)
        elif hasattr(value, "__slots__"):
            out.update(numeric_fields(value, name + "."))
    return out


def plot_series(times: Sequence[float], series: Dict[str, Iterable[float]], path: str,
                title: str = "", ylabel: str = "error [m]", xlabel: str = "time [s]",
                series_times: Optional[Dict[str, Sequence[float]]] = None) -> str:
    """One PNG with every series against time, labelled like rqt_plot's view; a series
    named in ``series_times`` is drawn against its own times (topics of different rates)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 4.5), dpi=110)
    # Series that lie on top of each other (parking: x_error and distance_error while the
    # cone is straight ahead) all stay visible: each later one thinner and dashed, over
    # the earlier, wider ones.
    styles = ["-", "--", ":", "-."]
    n = len(series)
    for i, (name, values) in enumerate(series.items()):
        ax.plot((series_times or {}).get(name, times), list(values), label=name,
                linewidth=1.4 + 1.6 * (n - 1 - i) / max(1, n - 1),
                linestyle=styles[i % len(styles)] if i else "-")
    ax.axhline(0.0, color="0.6", linewidth=0.8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    if series:
        ax.legend(loc="best")
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path
