"""Every cone position the controller held, kept as obstacles of the safety envelope.

The cone is static. Whatever the tracker believes now (it may lose the cone, be reset on
resume, or re-initialise after ``reset_after`` rejected measurements: the cone was
moved, its first fix was wrong, or someone publishes a spoof), a place where it was
confidently estimated stays an obstacle of the envelope in the world (odometry) frame,
until the clock jumps (``clear``: the world restarted). Confident: a track supported by
at least ``min_count`` measurements (the number of rejects that may replace it).

* When a track ends (lost, reset, re-initialised) its last estimate is kept, until a
  later confident track agrees with it (the same cone found again, e.g. after a camera
  outage longer than ``lost_timeout``; kept, its 2-sigma margin stopped the car 0.64 m
  short instead of parking it).
* While a track lives, its estimates are sampled every ``spacing`` metres; a sample the
  current estimate no longer agrees with (farther than ``agree`` and beyond ``gate_sigma``
  of the two estimates' noise, the sum of their covariances: the estimate was pulled
  further than either's noise allows, a drag) is an obstacle too. (Judged by the current
  estimate's noise alone, the far, uncertain first samples of a track converging on the
  cone looked like a drag: phantoms 0.2 m short of it, the car stopped at a 0.7 m gap.)
  Samples it agrees with are the same cone, refined, and do not count.

What this cannot tell apart: a cone really moved by someone from a spoof. Its old place
stays an obstacle: the car stops short of it (safe) rather than drive through it.
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

Point = Tuple[float, float, float]      # world x, y [m] and the estimate's std [m]


def sigma(cov: np.ndarray) -> float:
    """[m] the largest standard deviation of a 2x2 covariance (0 when unusable)."""
    try:
        top = float(np.max(np.linalg.eigvalsh(0.5 * (cov + cov.T))))
    except (np.linalg.LinAlgError, ValueError):
        return 0.0
    return math.sqrt(top) if math.isfinite(top) and top > 0.0 else 0.0


class ConeMemory:
    def __init__(self, gate_sigma: float, min_count: int, spacing: float = 0.02,
                 agree: float = 0.05):
        self.gate_sigma = gate_sigma
        self.min_count = min_count
        self.spacing = spacing        # [m] samples of a track at least this far apart
        self.agree = agree            # [m] a sample this near the estimate always agrees
        self.clear()

    def clear(self) -> None:
        self.kept: List[Point] = []                                # world [m], std [m]
        self._track: List[Tuple[np.ndarray, np.ndarray]] = []      # (mean, cov) samples

    def new_ranging(self) -> None:
        """Perception changed how it ranges the cone (it adopted a size): the current track's
        samples were ranged the old way and are dropped (kept places stay: the safe side)."""
        self._track = []

    @property
    def empty(self) -> bool:
        return not self.kept and not self._track

    def observe(self, mean: Optional[np.ndarray], cov: np.ndarray, count: int) -> None:
        """The tracker's current estimate (each tick): sampled once confident. A kept place
        it agrees with (within ``gate_sigma`` of both estimates' noise) is the same cone
        found again, now better known: it is no longer kept."""
        if mean is None or count < self.min_count or not np.all(np.isfinite(mean)):
            return
        self.kept = [k for k in self.kept if not self._agree(np.array(k[:2]) - mean,
                                                             k[2] ** 2 * np.eye(2) + cov)]
        if any(math.hypot(*(m - mean)) < self.spacing for m, _ in self._track):
            return
        self._track.append((np.array(mean, dtype=float), np.array(cov, dtype=float)))

    def end_track(self, mean: Optional[np.ndarray], cov: np.ndarray, count: int) -> None:
        """The tracker drops its estimate: keep it (if confident) and the drag samples."""
        if mean is not None and count >= self.min_count and np.all(np.isfinite(mean)):
            self._keep(mean, cov)
        for m, c in self._disagreeing(mean, cov):
            self._keep(m, c)
        self._track = []

    def _keep(self, m, cov) -> None:
        p = (float(m[0]), float(m[1]), sigma(cov))
        if not any(math.hypot(p[0] - k[0], p[1] - k[1]) < self.spacing for k in self.kept):
            self.kept.append(p)

    def _disagreeing(self, mean: Optional[np.ndarray], cov: np.ndarray) -> list:
        if mean is None:
            return list(self._track)
        # judged by both estimates' noise: a converging track's early, far samples are
        # uncertain and disagree with nothing they are within noise of
        return [(m, c) for m, c in self._track if not self._agree(m - mean, c + cov)]

    def _agree(self, d: np.ndarray, cov: np.ndarray) -> bool:
        """Two estimates ``d`` apart with summed covariance ``cov`` are one place."""
        if math.hypot(*d) <= self.agree:
            return True
        try:
            d2 = float(d @ np.linalg.solve(cov, d))
        except np.linalg.LinAlgError:
            return False
        return d2 <= self.gate_sigma ** 2

    def points(self, mean: Optional[np.ndarray] = None,
               cov: Optional[np.ndarray] = None) -> List[Point]:
        """World positions (x, y, std of that estimate) that are obstacles now, given the
        tracker's current estimate."""
        extra = self._disagreeing(mean, cov if cov is not None else np.zeros((2, 2)))
        return self.kept + [(float(m[0]), float(m[1]), sigma(c)) for m, c in extra]
