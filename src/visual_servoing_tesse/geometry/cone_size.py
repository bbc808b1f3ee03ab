"""The cone's size is learned, not trusted.

Up close the hood hides the cone's base and ``ConeLocator`` places the cone from its
visible top and width, which needs the cone's height and radius: a cone other than the
params say (TESSE's course scene shows a squat one) would be placed metres off. Where
the whole cone is in view (base above the hood, no edge on the image border) its box
has four edges for four unknowns, the centre (x0, y0), the height ``h`` and the base
radius ``r`` (the top radius keeps the prior's ratio to the base): ``fit_view`` solves
them by Gauss-Newton on the same silhouette model the locator uses. ``ConeSizeLearner``
collects such fits from views within ``max_range`` (nearer ones have more pixels per
metre), and once ``min_views`` of them agree (their spread below ``tolerance``
relative) adopts the median as the cone's size, or keeps the prior when the median
agrees with it within ``tolerance`` (``confirmed``): the prior is only the starting point.
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

from .cone_range import ConeDims, ConeLocator


#: heights (times the prior's) a cone of unknown size may have, for the conservative place
PLAUSIBLE_HEIGHT = (1.0, 1.3)


def _dims(prior: ConeDims, h: float, r: float) -> ConeDims:
    ratio = prior.r_top / prior.r_base if prior.r_base > 0 else 0.0
    return ConeDims(height=h, r_base=r, r_top=ratio * r)


def full_view(det, min_height_px: float = 12.0) -> bool:
    """Does the box show the whole cone (every edge free, tall enough to measure)?"""
    if det.touches_bottom or det.touches_top or det.touches_left or det.touches_right:
        return False
    return det.bbox[3] - det.bbox[1] + 1 >= min_height_px


def fit_view(locator: ConeLocator, det, iterations: int = 15, max_range: float = math.inf
             ) -> Optional[Tuple[ConeDims, Tuple[float, float]]]:
    """(size, centre) of the cone from one full view's box, or None when it does not fit
    (or its ground contact is farther than ``max_range``)."""
    if not full_view(det):
        return None
    u_min, v_min, u_max, v_max = det.bbox
    e = locator.edge_offset_px
    edges = np.array([u_min - e, v_min - e, u_max + e, v_max + e], dtype=float)
    start = locator.from_ground_contact((0.5 * (edges[0] + edges[2]), edges[3]))
    if start is None or math.hypot(*start) > max_range:
        return None
    prior = locator.dims
    p = np.array([start[0], start[1], prior.height, prior.r_base], dtype=float)
    scale = np.array([1e-4, 1e-4, 1e-4, 1e-4])
    x_min = locator.camera.mount.x + 0.1
    for _ in range(iterations):
        pred = locator.predicted_edges(p[0], p[1], dims=_dims(prior, p[2], p[3]))
        if pred is None:
            return None
        jac = np.empty((4, 4))
        for j in range(4):
            q = p.copy()
            q[j] += scale[j]
            pj = locator.predicted_edges(q[0], q[1], dims=_dims(prior, q[2], q[3]))
            if pj is None:
                return None
            jac[:, j] = (pj - pred) / scale[j]
        try:
            dp = np.linalg.solve(jac, edges - pred)
        except np.linalg.LinAlgError:
            return None
        # damped: at most half the depth, half the height and radius per step
        limit = np.array([0.5 * (p[0] - locator.camera.mount.x)] * 2 + [0.5 * p[2], 0.5 * p[3]])
        dp = np.clip(dp, -limit, limit)
        p = p + dp
        p[0] = max(p[0], x_min)
        p[2:] = np.maximum(p[2:], 0.02)
        if np.all(np.abs(dp) < 1e-6):
            break
    if not np.all(np.isfinite(p)):
        return None
    final = locator.predicted_edges(p[0], p[1], dims=_dims(prior, p[2], p[3]))
    if final is None or np.max(np.abs(final - edges)) > 1.0:     # [px] it does not fit
        return None
    return _dims(prior, float(p[2]), float(p[3])), (float(p[0]), float(p[1]))


class ConeSizeLearner:
    """Median of agreeing single-view fits; ``observe`` returns the size once adopted."""

    def __init__(self, prior: ConeDims, min_views: int = 10, max_range: float = 10.0,
                 tolerance: float = 0.05, window: int = 30):
        self.prior = prior
        self.min_views = min_views
        self.max_range = max_range
        self.tolerance = tolerance
        self.window = window
        self.learned: Optional[ConeDims] = None
        self.confirmed = False      # the views agree with the prior: it is kept
        self._fits: List[Tuple[float, float]] = []     # (height, r_base)

    def observe(self, locator: ConeLocator, det) -> Optional[ConeDims]:
        """Feed one detection; the learned size the first time it is adopted, else None."""
        if self.learned is not None:
            return None
        fit = fit_view(locator, det, max_range=self.max_range)
        if fit is None:
            return None
        dims, _ = fit
        self._fits = (self._fits + [(dims.height, dims.r_base)])[-self.window:]
        if len(self._fits) < self.min_views:
            return None
        recent = np.array(self._fits[-self.min_views:])
        med = np.median(recent, axis=0)
        spread = (recent.max(axis=0) - recent.min(axis=0)) / med
        if np.all(spread <= 2 * self.tolerance):
            prior = np.array([self.prior.height, self.prior.r_base])
            self.confirmed = bool(np.all(np.abs(med / prior - 1.0) <= self.tolerance))
            self.learned = (self.prior if self.confirmed
                            else _dims(self.prior, float(med[0]), float(med[1])))
            return self.learned
        return None

    def locate(self, locator: ConeLocator, det) -> Optional[Tuple[float, float]]:
        """``locator.locate`` that does not trust an unlearned size where it matters: with
        the base hidden and no size learned yet, the nearest of the places that plausible
        sizes (``PLAUSIBLE_HEIGHT`` times the prior's) give. A cone nearer than thought
        makes the car back up, which brings the base into view, and the size is learned."""
        if self.learned is not None or not det.touches_bottom:
            return locator.locate(det)
        best = None
        for factor in PLAUSIBLE_HEIGHT:
            d = locator.dims
            xy = locator.with_dims(ConeDims(d.height * factor, d.r_base, d.r_top)).locate(det)
            if xy is not None and (best is None or math.hypot(*xy) < math.hypot(*best)):
                best = xy
        return best

    def adapt(self, locator: ConeLocator, det) -> Optional[ConeLocator]:
        """``observe``; a locator for the learned size when it was just adopted, else None."""
        dims = self.observe(locator, det)
        return None if dims is None else locator.with_dims(dims)
