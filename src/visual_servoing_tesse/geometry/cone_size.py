"""The cone's size is learned, not trusted.

Up close the hood hides the cone's base and ``ConeLocator`` places the cone from its
visible top and width, which needs the cone's height and radius: a cone other than the
params say (TESSE's course scene shows a squat one) would be placed metres off. Where
the whole cone is in view (base above the hood, no edge on the image border) its box
has four edges for four unknowns, the centre (x0, y0), the height ``h`` and the base
radius ``r`` (the top radius keeps the prior's ratio to the base): ``fit_view`` solves
them by Gauss-Newton on the same silhouette model the locator uses. ``ConeSizeLearner``
collects such fits from views within ``max_range`` (nearer ones have more pixels per
metre), and once ``min_views`` of them agree (their spread below ``2 * tolerance``
relative) weighs their median against the prior (``SizeDecision``).

A learned size must beat the prior by more than the fit's own noise. Each view's fit
carries the uncertainty of its box edges: ``edge_sigma_px`` (1 px) on every edge,
through the fit's Jacobian (``ViewFit.sigma``: metres, smaller for nearer views). A
renderer's edge convention (pixel-centre fill, boundary fill, anti-aliasing, a camera's
blur) moves every edge of every view the same way, so the views' edge errors do not
average out: the median's sigma is the views' median sigma, with the views' scatter
(standard error of the median) added in quadrature. The prior is kept (``confirmed``)
unless height or radius differs from it by more than ``evidence_factor`` (3) sigmas. Why
3: a common shift of ``d`` px on all four edges moves the fit by at most ``2 d / edge_sigma_px``
sigmas (the sigma is the root-sum-square of the same Jacobian row a shift sums up), so the
half pixel between two edge conventions costs at most 1 sigma, and 3 leaves room for 1.5 px
of unknown convention per edge; the cones that are truly other (0.45 / 0.25 m squat, 0.90
/ 0.22 m tall, vs the prior's 0.71 / 0.18) stand 8-40 sigmas off. A kept prior is still
watched: later (nearer) views may still adopt a size, never the other way round.

The same views also tell the renderer's edge convention. A box edge is taken at the last
cone pixel +- the locator's ``edge_offset_px`` (0.5 px: the pixel-centre rule); a renderer
that fills boundary pixels puts the true edge at +0.0, anti-aliased edges seen through
an exact-color detector at about +1.0. With the size decided, each full view's four edges
are three unknowns' worth (the centre and the offset: ``fit_edge_offset``); the views'
median offset replaces the prior offset under the same rule (``EdgeDecision``): beyond
``evidence_factor`` sigmas, the sigma the views' scatter (standard error of the median)
and a floor ``EDGE_MODEL_SIGMA_PX`` (0.1 px: the model's silhouette against a renderer's
polygons; the pixel-centre renderer's own views fit +0.1 px) in quadrature. Up close,
where the base is hidden and the range comes from the top and width, half a pixel is
7 mm of range at the parking target: the offset is what keeps it there on any renderer.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import List, Optional, Tuple, Union

import numpy as np

from .cone_range import ConeDims, ConeLocator


#: heights (times the prior's) a cone of unknown size may have, for the conservative place
PLAUSIBLE_HEIGHT = (1.0, 1.3)

#: [px] uncertainty of a box edge: the renderer's edge convention and the detector's threshold
EDGE_SIGMA_PX = 1.0
#: [-] a learned size is adopted when it differs from the prior by more than this many sigmas
EVIDENCE_FACTOR = 3.0
#: [px] floor of the learned edge offset's sigma: the model's silhouette vs a renderer's
EDGE_MODEL_SIGMA_PX = 0.1
#: [px] the edge offsets a renderer may have (beyond: a broken detector, not a convention)
EDGE_OFFSET_RANGE = (-0.5, 1.5)
#: which way each box edge (left, top, right, bottom) moves for a larger offset
_OUTWARD = np.array([-1.0, -1.0, 1.0, 1.0])


@dataclass(frozen=True)
class ViewFit:
    """One full view's fit: the size, the centre and the size's sigma from the edges' noise."""
    dims: ConeDims
    centre: Tuple[float, float]      # [m] base_link_gt
    sigma: Tuple[float, float]       # [m] of (height, r_base), for ``edge_sigma_px`` per edge


@dataclass(frozen=True)
class EdgeDecision:
    """Where the box edges lie: the prior offset kept or the views' adopted, and why."""
    adopted: bool
    offset: float                    # [px] the views' median
    sigma: float                     # [px]
    prior: float                     # [px]
    z: float                         # [-] |offset - prior| / sigma
    views: int

    @property
    def in_use(self) -> float:
        return self.offset if self.adopted else self.prior

    def describe(self) -> str:
        return (f"box edges {self.offset:+.2f} +- {self.sigma:.2f} px from the last cone pixel "
                f"({self.views} views), the prior {self.prior:+.2f} px {self.z:.1f} sigma off: "
                f"{'adopted' if self.adopted else 'kept'}")


@dataclass(frozen=True)
class SizeDecision:
    """The learner's verdict and the figures behind it (for the log)."""
    adopted: bool                    # True: the fit replaces the prior; False: prior kept
    fit: Tuple[float, float]         # [m] median (height, r_base) of the views
    sigma: Tuple[float, float]       # [m] its uncertainty
    prior: Tuple[float, float]       # [m]
    z: Tuple[float, float]           # [-] |fit - prior| / sigma
    views: int
    factor: float                    # [-] the evidence factor it was judged by
    edge: Optional[EdgeDecision] = None

    def describe(self) -> str:
        verdict = "adopted the fit" if self.adopted else "kept the prior"
        text = (f"{verdict} from {self.views} views: fit height {self.fit[0]:.3f} +- "
                f"{self.sigma[0]:.3f} m, base radius {self.fit[1]:.3f} +- {self.sigma[1]:.3f} m;"
                f" prior {self.prior[0]:.3f} / {self.prior[1]:.3f} m is {self.z[0]:.1f} / "
                f"{self.z[1]:.1f} sigma off (adopts beyond {self.factor:g})")
        return text if self.edge is None else f"{text}; {self.edge.describe()}"


@dataclass(frozen=True)
class HiddenEdgeDecision:
    """The edge offset decided from views with the base hidden (no size decided: the
    prior's kept), and why (for the log)."""
    edge: EdgeDecision
    prior: ConeDims
    adopted: bool = False            # the size: the prior's

    def describe(self) -> str:
        return (f"no full view yet: the prior {self.prior.height:.3f} / "
                f"{self.prior.r_base:.3f} m kept; base hidden: {self.edge.describe()}")


def _dims(prior: ConeDims, h: float, r: float) -> ConeDims:
    ratio = prior.r_top / prior.r_base if prior.r_base > 0 else 0.0
    return ConeDims(height=h, r_base=r, r_top=ratio * r)


def full_view(det, min_height_px: float = 12.0) -> bool:
    """Does the box show the whole cone (every edge free, tall enough to measure)?"""
    if det.touches_bottom or det.touches_top or det.touches_left or det.touches_right:
        return False
    return det.bbox[3] - det.bbox[1] + 1 >= min_height_px


def fit_view(locator: ConeLocator, det, iterations: int = 15, max_range: float = math.inf,
             edge_sigma_px: float = EDGE_SIGMA_PX) -> Optional[ViewFit]:
    """Size, centre and the size's sigma (``edge_sigma_px`` on each edge, through the
    Jacobian) of the cone from one full view's box, or None when it does not fit (or its
    ground contact is farther than ``max_range``)."""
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
    x_min = locator.camera.mount.x + 0.1

    def jacobian(p):
        pred = locator.predicted_edges(p[0], p[1], dims=_dims(prior, p[2], p[3]))
        if pred is None:
            return None, None
        jac = np.empty((4, 4))
        for j in range(4):
            q = p.copy()
            q[j] += 1e-4
            pj = locator.predicted_edges(q[0], q[1], dims=_dims(prior, q[2], q[3]))
            if pj is None:
                return None, None
            jac[:, j] = (pj - pred) / 1e-4
        return pred, jac
    for _ in range(iterations):
        pred, jac = jacobian(p)
        if pred is None:
            return None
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
    final, jac = jacobian(p)
    if final is None or np.max(np.abs(final - edges)) > 1.0:     # [px] it does not fit
        return None
    try:     # covariance of the parameters for independent edges of edge_sigma_px
        inv = np.linalg.inv(jac)
    except np.linalg.LinAlgError:
        return None
    sigma = edge_sigma_px * np.sqrt(np.sum(inv[2:] ** 2, axis=1))
    if not np.all(np.isfinite(sigma)):
        return None
    return ViewFit(_dims(prior, float(p[2]), float(p[3])), (float(p[0]), float(p[1])),
                   (float(sigma[0]), float(sigma[1])))


def hidden_view(det) -> bool:
    """Does the box show the cone down to the hood, its other three edges free?"""
    return det.touches_bottom and not (det.touches_top or det.touches_left or
                                       det.touches_right)


def fit_edge_offset(locator: ConeLocator, det, dims: Optional[ConeDims] = None,
                    iterations: int = 10) -> Optional[float]:
    """[px] the edge offset (box edge = last cone pixel +- it) with which a cone of ``dims``
    (default the locator's) fits a view (the centre and the offset by least squares), or
    None (no fit). A full view gives four edges; one with the base under the hood
    (``hidden_view``) three (left, top, right of the silhouette clipped at the hood's row):
    three equations for three unknowns, which a cone of another size satisfies as well with
    another offset, near the same range the same place (what the offset is used for)."""
    if full_view(det):
        use, v_occ = np.ones(4, dtype=bool), None
    elif hidden_view(det):
        use, v_occ = np.array([True, True, True, False]), det.bbox[3] + 0.5
    else:
        return None
    b = np.array(det.bbox, dtype=float)
    e0 = locator.edge_offset_px
    start = locator.from_ground_contact((0.5 * (b[0] + b[2]), b[3] + e0)) if v_occ is None \
        else locator.locate(det)
    if start is None:
        return None
    out = _OUTWARD[use]
    p = np.array([start[0], start[1], e0])
    x_min = locator.camera.mount.x + 0.1
    for _ in range(iterations):
        pred = locator.predicted_edges(p[0], p[1], v_occ, dims=dims)
        if pred is None:
            return None
        jac = np.empty((int(use.sum()), 3))
        for j in range(2):
            q = p.copy()
            q[j] += 1e-4
            pj = locator.predicted_edges(q[0], q[1], v_occ, dims=dims)
            if pj is None:
                return None
            jac[:, j] = (pj - pred)[use] / 1e-4
        jac[:, 2] = -out
        dp = np.linalg.lstsq(jac, -(pred[use] - b[use] - out * p[2]), rcond=None)[0]
        limit = np.array([0.5 * (p[0] - locator.camera.mount.x)] * 2 + [1.0])
        p = p + np.clip(dp, -limit, limit)
        p[0] = max(p[0], x_min)
        if np.all(np.abs(dp) < 1e-6):
            break
    final = locator.predicted_edges(p[0], p[1], v_occ, dims=dims)
    if final is None or not np.all(np.isfinite(p)) or \
            np.max(np.abs(final[use] - b[use] - out * p[2])) > 1.0:
        return None
    return float(p[2])


def fit_scale(locator: ConeLocator, det, iterations: int = 15,
              edge_sigma_px: float = EDGE_SIGMA_PX
              ) -> Optional[Tuple[float, Tuple[float, float], float]]:
    """(scale, centre, the scale's sigma for ``edge_sigma_px`` per edge) of a cone of the
    prior's shape but unknown size from a view with the base hidden: its left, top and
    right edges are three equations for the centre and the scale. None when an edge is cut
    by the border or the fit fails."""
    if not det.touches_bottom or det.touches_top or det.touches_left or det.touches_right:
        return None
    u_min, v_min, u_max, v_max = det.bbox
    e = locator.edge_offset_px
    edges = np.array([u_min - e, v_min - e, u_max + e], dtype=float)
    v_occ = v_max + 0.5
    start = locator.locate(det)
    if start is None:
        return None
    prior = locator.dims
    p = np.array([start[0], start[1], 1.0])
    x_min = locator.camera.mount.x + 0.1

    def model(q):
        d = ConeDims(prior.height * q[2], prior.r_base * q[2], prior.r_top * q[2])
        pred = locator.predicted_edges(q[0], q[1], v_occ, dims=d)
        return None if pred is None else pred[:3]
    for _ in range(iterations):
        pred = model(p)
        if pred is None:
            return None
        jac = np.empty((3, 3))
        for j, step in enumerate((1e-4, 1e-4, 1e-4)):
            q = p.copy()
            q[j] += step
            pj = model(q)
            if pj is None:
                return None
            jac[:, j] = (pj - pred) / step
        try:
            dp = np.linalg.solve(jac, edges - pred)
        except np.linalg.LinAlgError:
            return None
        limit = np.array([0.5 * (p[0] - locator.camera.mount.x)] * 2 + [0.3 * p[2]])
        p = p + np.clip(dp, -limit, limit)
        p[0], p[2] = max(p[0], x_min), min(max(p[2], 0.3), 3.0)
        if np.all(np.abs(dp) < 1e-6):
            break
    final = model(p)
    if final is None or not np.all(np.isfinite(p)) or np.max(np.abs(final - edges)) > 1.0:
        return None
    try:
        sigma = edge_sigma_px * float(np.linalg.norm(np.linalg.inv(jac)[2]))
    except np.linalg.LinAlgError:
        return None
    return float(p[2]), (float(p[0]), float(p[1])), sigma


class ConeSizeLearner:
    """Median of agreeing single-view fits, adopted only when it beats the prior by more
    than ``evidence_factor`` sigmas; ``observe`` returns the size the first time it is
    decided (the prior when kept) and again when a kept prior is later replaced."""

    def __init__(self, prior: ConeDims, min_views: int = 10, max_range: float = 10.0,
                 tolerance: float = 0.05, window: int = 30,
                 edge_sigma_px: float = EDGE_SIGMA_PX, evidence_factor: float = EVIDENCE_FACTOR):
        self.prior = prior
        self.min_views = min_views
        self.max_range = max_range
        self.tolerance = tolerance
        self.window = window
        self.edge_sigma_px = edge_sigma_px
        self.evidence_factor = evidence_factor
        self.learned: Optional[ConeDims] = None     # the size in use once decided
        self.confirmed = False      # the evidence does not beat the prior: it is kept
        self.decision: Optional[Union[SizeDecision, HiddenEdgeDecision]] = None
        self.decisions = 0          # how many times the size in use was decided
        self.edge_prior: Optional[float] = None     # [px] the locator's offset at the start
        self.edge_offset: Optional[float] = None    # [px] the offset in use once decided
        self._fits: List[Tuple[float, float, float, float]] = []   # (h, r_base, sigmas)
        self._dets: list = []       # the detections of those fits
        self._hidden: list = []     # distinct views with the base hidden, nothing decided
        self._hidden_offsets: List[float] = []     # [px] their edge offsets (prior size)
        self.hidden_edge: Optional[EdgeDecision] = None    # the offset they decided

    @property
    def watching(self) -> bool:
        """Still looking at full views: nothing decided yet, or the prior kept for now."""
        return self.learned is None or self.confirmed

    def weigh(self, fits) -> SizeDecision:
        """The verdict on ``fits`` (N, 4): rows (height, r_base, sigma_h, sigma_r) [m]."""
        fits = np.asarray(fits, dtype=float)
        med = np.median(fits[:, :2], axis=0)
        edge = np.median(fits[:, 2:], axis=0)            # common to all views: no averaging
        n = len(fits)
        scatter = 1.2533 * fits[:, :2].std(axis=0, ddof=1) / math.sqrt(n) if n > 1 else 0.0
        sigma = np.sqrt(edge ** 2 + scatter ** 2)
        prior = np.array([self.prior.height, self.prior.r_base])
        z = np.abs(med - prior) / np.maximum(sigma, 1e-9)
        return SizeDecision(bool(np.any(z > self.evidence_factor)), tuple(map(float, med)),
                            tuple(map(float, sigma)), tuple(map(float, prior)),
                            tuple(map(float, z)), n, self.evidence_factor)

    def weigh_edges(self, locator: ConeLocator, dims: ConeDims, dets) -> Optional[EdgeDecision]:
        """The verdict on the edge offset of a cone of ``dims`` in the views ``dets``."""
        offsets = [fit_edge_offset(locator, d, dims) for d in dets]
        offsets = [e for e in offsets if e is not None]
        if len(offsets) < max(3, len(dets) // 2):
            return None
        return self.weigh_offsets(offsets)

    def weigh_offsets(self, offsets) -> EdgeDecision:
        """The verdict on the views' fitted edge offsets [px] against the prior offset."""
        offsets = np.asarray(offsets, dtype=float)
        med = float(np.median(offsets))
        scatter = 1.2533 * float(offsets.std(ddof=1)) / math.sqrt(len(offsets))
        sigma = math.hypot(EDGE_MODEL_SIGMA_PX, scatter)
        prior = float(self.edge_prior)
        z = abs(med - prior) / sigma
        plausible = EDGE_OFFSET_RANGE[0] <= med <= EDGE_OFFSET_RANGE[1]
        return EdgeDecision(bool(plausible and z > self.evidence_factor), med, sigma, prior, z,
                            len(offsets))

    def observe(self, locator: ConeLocator, det) -> Optional[ConeDims]:
        """Feed one detection; the size when newly decided (the prior when kept), else None.
        The edge offset decided with it: ``edge_offset``. With the prior kept, every new
        view re-weighs the offset over the window's views; a changed verdict (adopted, or
        the adopted value moved by more than its sigma) is a new decision too."""
        if not self.watching:
            return None
        if self.edge_prior is None:
            self.edge_prior = locator.edge_offset_px
        if self.learned is None and hidden_view(det):
            return self._observe_hidden(locator, det)
        if any(d.bbox == det.bbox for d in self._dets):
            return None     # the same box again (the car at rest): the same pixels' error
        fit = fit_view(locator, det, max_range=self.max_range,
                       edge_sigma_px=self.edge_sigma_px)
        if fit is None:
            return None
        row = (fit.dims.height, fit.dims.r_base) + fit.sigma
        self._fits = (self._fits + [row])[-self.window:]
        self._dets = (self._dets + [det])[-self.window:]
        if len(self._fits) < self.min_views:
            return None
        recent = np.array(self._fits[-self.min_views:])
        med = np.median(recent[:, :2], axis=0)
        spread = (recent[:, :2].max(axis=0) - recent[:, :2].min(axis=0)) / med
        if not np.all(spread <= 2 * self.tolerance):
            return None
        decision = self.weigh(recent)
        if not decision.adopted and self.confirmed:
            return self._reweigh_edges(locator)     # the prior size stays; its edges?
        dims = self.prior if not decision.adopted else _dims(self.prior, *decision.fit)
        edge = self.weigh_edges(locator, dims, self._dets)
        self.decision = replace(decision, edge=edge)
        self.decisions += 1
        self.confirmed = not decision.adopted
        self.learned = dims
        self.edge_offset = locator.edge_offset_px if edge is None else edge.in_use
        return self.learned

    def _observe_hidden(self, locator: ConeLocator, det) -> Optional[ConeDims]:
        """No size decided yet and the base under the hood (a start too near for a full
        view): the edge offset of a cone of the prior's size over the window's distinct
        hidden views, the same rule as the full views' (``weigh_offsets``; kept, adopted
        beyond ``evidence_factor`` sigmas, an adopted one following the views). The prior's
        size when the offset in use changes (or on the first verdict), else None."""
        if any(d.bbox == det.bbox for d in self._hidden):
            return None
        offset = fit_edge_offset(locator, det, self.prior)
        if offset is None:
            return None
        self._hidden = (self._hidden + [det])[-self.window:]
        self._hidden_offsets = (self._hidden_offsets + [offset])[-self.window:]
        if len(self._hidden_offsets) < self.min_views:
            return None
        edge = self.weigh_offsets(self._hidden_offsets)
        last = self.hidden_edge
        if last is not None:
            if last.adopted and EDGE_OFFSET_RANGE[0] <= edge.offset <= EDGE_OFFSET_RANGE[1]:
                edge = replace(edge, adopted=True)
            if edge.adopted == last.adopted and \
                    (not edge.adopted or abs(edge.offset - last.offset) <= edge.sigma):
                return None
        self.hidden_edge = edge
        self.decision = HiddenEdgeDecision(edge, self.prior)
        self.decisions += 1
        self.edge_offset = edge.in_use
        return self.prior

    def _reweigh_edges(self, locator: ConeLocator) -> Optional[ConeDims]:
        """The prior size kept: the edge offset over the window's views (nearer, more of
        them); the prior's size again when the offset in use changes, else None. An adopted
        offset stays adopted (its value follows the views); a kept one is adopted once the
        views beat it by ``evidence_factor`` sigmas."""
        edge = self.weigh_edges(locator, self.prior, self._dets)
        last = self.decision.edge if self.decision is not None else None
        if edge is None:
            return None
        if last is not None and last.adopted and not edge.adopted and \
                EDGE_OFFSET_RANGE[0] <= edge.offset <= EDGE_OFFSET_RANGE[1]:
            edge = replace(edge, adopted=True)
        if last is not None and edge.adopted == last.adopted and \
                (not edge.adopted or abs(edge.offset - last.offset) <= edge.sigma):
            return None
        self.decision = replace(self.decision, edge=edge)
        self.decisions += 1
        self.edge_offset = edge.in_use
        return self.learned

    def locate(self, locator: ConeLocator, det) -> Optional[Tuple[float, float]]:
        """``locator.locate`` that does not trust an unlearned size where it matters: with
        the base hidden and no size learned yet, the nearer of the prior's place and the
        place of a cone of the prior's shape at the size the box fits (``fit_scale``, when
        that scale is more than ``evidence_factor`` of its sigmas from 1: a renderer's
        half pixel is not a bigger cone; when the box cannot say, a cone
        ``PLAUSIBLE_HEIGHT`` times the prior's height). A cone nearer than thought makes
        the car back up, which brings the base into view, and the size is learned; a cone
        that is the prior gets the prior's place."""
        prior_xy = locator.locate(det)
        if self.learned is not None or not det.touches_bottom:
            return prior_xy
        scaled = fit_scale(locator, det, edge_sigma_px=self.edge_sigma_px)
        if scaled is not None:
            scale, xy, sigma = scaled
            others = [xy] if abs(scale - 1.0) > self.evidence_factor * sigma else []
        else:
            others = [locator.with_dims(ConeDims(locator.dims.height * f, locator.dims.r_base,
                                                 locator.dims.r_top)).locate(det)
                      for f in PLAUSIBLE_HEIGHT if f != 1.0]
        best = prior_xy
        for xy in others:
            if xy is not None and (best is None or math.hypot(*xy) < math.hypot(*best)):
                best = xy
        return best

    def adapt(self, locator: ConeLocator, det) -> Optional[ConeLocator]:
        """``observe``; a locator for the learned size when it was just adopted, else None."""
        dims = self.observe(locator, det)
        return None if dims is None else locator.with_dims(dims, self.edge_offset)
