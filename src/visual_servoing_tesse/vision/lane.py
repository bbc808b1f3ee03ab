"""Lane-line finding on the camera image (Module 4, vision side).

``LaneFinder.find(image_rgb) -> LaneLine(m, b) | None`` reduces the road's centre
marker (dashed, double, straight or on a bend) to the one image line the
homography node samples for its lookahead point:

1. the mask, from the finder's mask source, in the rows between the far end of the
   fit band and the image bottom. ``LabelMask`` (the seg camera): the lane label's
   exact color (a few units of tolerance: the crosswalk paint 13,18,230 is 48 units
   away from the lane's 22,20,182 on blue), hood pixels dropped. ``vision.paint.
   PaintMask`` (an RGB camera): white or yellow paint of a painted line's width; it
   comes with a ``Corridor``, a tracking gate about the last fit (kerbs and other
   paint far from the lane are dropped);
2. dilate, so dashes and thin far stripes survive, and run ``cv2.HoughLinesP``;
3. seed: points along the Hough segments, on the ground (x forward, y left in
   base_link_gt), fitted by a trimmed least-squares curve ``y = p(x)``;
4. refine: in every image row, the centroid of the lane pixels within
   ``window_m`` (on the ground) of the seed. For a double line that is the middle
   between its two stripes (an image row is one ground depth for a level camera,
   so the pixel midpoint is the ground midpoint); dashes just leave rows empty;
5. fit the row centres on the ground with one circle (Pratt's fit, a line when
   straight; a straight line when they span less than ``curve_min_span_m``), weighted
   toward the lookahead range and trimmed, twice;
6. output the curve's tangent at the point ``tangent_at_m`` from base_link_gt (the
   lookahead distance), mapped back into the image: on a bend the straight
   LaneLine then passes through the centre line exactly where the lookahead needs it.

Never averages raw (m, b) across segments: the near-vertical lane makes m blow up
and a double line's two borders would be mixed. The output convention is
``geometry.homography``'s: y = m x + b with x = u, y = v, large finite |m| for a
vertical line (see ``line_from_u_of_v``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Protocol, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.config import field
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import line_from_u_of_v
from visual_servoing_tesse.vision.cone import label_mask
from visual_servoing_tesse.vision.ground_curve import GroundCurve, fit_line, trimmed_fit

RGB = Tuple[int, int, int]


@dataclass
class LaneFinderParams:
    """Tunables of ``LaneFinder`` (``finder:`` section of params/line_finder.yaml)."""
    color_tolerance: int = field(3, lo=0, hi=8, unit="RGB units")
    sky_margin_px: int = field(2, lo=0, hi=50, unit="px", doc="rows below the horizon ignored")
    fit_far_m: float = field(20.0, lo=3.0, hi=200.0, unit="m",
                             doc="farthest ground point (x in base_link_gt) used")
    dilate_px: int = field(5, lo=1, hi=31, unit="px", doc="dilation kernel before Hough")
    hough_threshold: int = field(12, lo=1, unit="votes")
    hough_min_length_px: int = field(10, lo=1, unit="px")
    hough_max_gap_px: int = field(15, lo=0, unit="px")
    max_heading_deg: float = field(70.0, lo=10.0, hi=90.0, unit="deg",
                                   doc="segments more across the car than this on the ground "
                                       "are not the lane (stop lines, dash ends)")
    window_m: float = field(0.45, lo=0.05, hi=3.0, unit="m",
                            doc="half-width on the ground of the refine window about the seed")
    seed_window_m: float = field(1.0, lo=0.1, hi=5.0, unit="m",
                                 doc="trim distance of the seed fit")
    curve_min_span_m: float = field(5.0, lo=0.5, hi=100.0, unit="m",
                                    doc="points spanning less than this: straight fit")
    max_curvature: float = field(0.1, lo=0.0, hi=10.0, unit="1/m",
                                 doc="a fit curving more (radius < 10 m) is refitted straight")
    tangent_at_m: float = field(6.0, lo=0.5, hi=100.0, unit="m",
                                doc="output the tangent at this range (= the lookahead)")
    fit_sigma_m: float = field(5.0, lo=0.5, hi=1000.0, unit="m",
                               doc="weight of a point: Gaussian of its range - tangent_at_m")
    min_rows: int = field(4, lo=2, unit="rows", doc="fewer lane rows: no line")


@dataclass(frozen=True)
class LaneLine:
    """The course's LaneLine: v = m u + b in image pixels (x = u right, y = v down)."""
    m: float
    b: float

    def u_at(self, v):
        """Column of the line at row(s) v (the by-row convention)."""
        return (np.asarray(v, dtype=float) - self.b) / self.m


class LabelMask:
    """The seg camera's mask source: the lane label's exact color, hood pixels dropped."""

    def __init__(self, rgb_color: RGB, tolerance: int, hood_rgb: Optional[RGB] = None):
        self.rgb = tuple(int(c) for c in rgb_color)
        self.tolerance = int(tolerance)
        self.hood_rgb = None if hood_rgb is None else tuple(int(c) for c in hood_rgb)

    def mask(self, image_rgb: np.ndarray, cam: PinholeCamera, v0: int, v1: int) -> np.ndarray:
        """Lane-color pixels of rows v0..v1-1 (uint8 0/255, full size)."""
        band = image_rgb[v0:v1]
        mask = np.zeros(image_rgb.shape[:2], np.uint8)
        mask[v0:v1] = label_mask(band, self.rgb, self.tolerance)
        if self.hood_rgb is not None:
            mask[v0:v1][label_mask(band, self.hood_rgb, self.tolerance) > 0] = 0
        return mask


class MaskSource(Protocol):
    """What ``LaneFinder`` needs of a mask source (``LabelMask``, ``vision.paint.PaintMask``)."""

    def mask(self, image_rgb: np.ndarray, cam: PinholeCamera, v0: int, v1: int) -> np.ndarray:
        """uint8 0/255 mask (full image size) of the lane's pixels in rows v0..v1-1."""


@dataclass(frozen=True)
class Corridor:
    """Tracking gate of a mask source that is not exact (paint): pixels farther than
    ``half_width_m`` on the ground from the last frame's fitted curve are not the lane;
    with no recent fit (none yet, or none for ``forget_after`` frames), pixels farther
    than ``acquire_m`` to either side of the car's x axis are not (then ``grow`` more
    passes, each about the last pass's fit)."""
    half_width_m: float
    acquire_m: float
    forget_after: int
    grow: int = 2


class LaneFinder:
    """A lane mask -> one LaneLine on the road's centre marker (see the module docstring).

    ``source``: a mask source, or the lane label's RGB color (then ``LabelMask`` with
    ``params.color_tolerance`` and ``hood_rgb``). ``corridor``: a tracking gate (None:
    every frame on its own, as for the exact label mask).
    """

    def __init__(self, source, params: LaneFinderParams,
                 camera: Optional[PinholeCamera] = None, hood_rgb: Optional[RGB] = None,
                 corridor: Optional[Corridor] = None):
        if not hasattr(source, "mask"):
            source = LabelMask(source, params.color_tolerance, hood_rgb)
        self.source = source
        self.params = params
        self.camera = camera
        self.corridor = corridor
        self.mask: Optional[np.ndarray] = None       # last dilated mask, for debug views
        self.segments: Optional[np.ndarray] = None   # last Hough segments (N, 4)
        self.curve: Optional[GroundCurve] = None     # last fitted centre line (ground)
        self.misses = 0                              # frames since the last fit
        self.kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE,
                                                (params.dilate_px, params.dilate_px))

    def _camera_for(self, width: int, height: int) -> PinholeCamera:
        cam = self.camera
        if cam is None or (cam.width, cam.height) != (width, height):
            if cam is not None:
                raise ValueError(f"image is {width}x{height}, camera is {cam.width}x{cam.height}")
            raise ValueError("LaneFinder needs a camera (K, size and mount)")
        return cam

    def band_rows(self, cam: PinholeCamera) -> Tuple[int, int]:
        """First and last+1 image row of the fit band: from ``fit_far_m`` to the image bottom."""
        p = self.params
        k = cam.k
        depth = p.fit_far_m - cam.mount.x
        v_far = k[1, 2] + p.sky_margin_px
        if depth > 0:
            v_far = max(v_far, k[1, 2] + k[1, 1] * cam.mount.z / depth)
        return int(min(cam.height, max(0, math.ceil(v_far)))), cam.height

    def lane_mask(self, image_rgb: np.ndarray, cam: PinholeCamera) -> np.ndarray:
        """The source's lane pixels of the fit band (uint8 0/255, full size)."""
        v0, v1 = self.band_rows(cam)
        return self.source.mask(image_rgb, cam, v0, v1)

    def _gated(self, mask: np.ndarray, cam: PinholeCamera,
               curve: Optional[GroundCurve]) -> np.ndarray:
        """The mask without its pixels outside the corridor about ``curve`` (None: about
        the car's x axis, ``acquire_m``); see ``Corridor``."""
        c = self.corridor
        out = mask.copy()
        vs, us = np.nonzero(mask)
        if len(vs) == 0:
            return out
        gx, gy = self._to_ground(cam, us.astype(float), vs.astype(float))
        with np.errstate(invalid="ignore"):
            if curve is not None:
                drop = ~(np.abs(curve.distance(gx, gy)) <= c.half_width_m)
            else:
                drop = ~(np.abs(gy) <= c.acquire_m)
        out[vs[drop], us[drop]] = 0
        return out

    def find(self, image_rgb: np.ndarray) -> Optional[LaneLine]:
        """One LaneLine on the centre marker of an RGB image, or None when none is seen.

        With a corridor: about the last fit while tracking; else (acquiring) about the
        car's axis, then ``Corridor.grow`` more passes about each new fit, so a lane that
        bends out of the first corridor is followed out to ``fit_far_m``.
        """
        height, width = image_rgb.shape[:2]
        cam = self._camera_for(width, height)
        mask = self.lane_mask(image_rgb, cam)
        c = self.corridor
        if c is None:
            return self._find(mask, cam)
        tracking = self.curve is not None and self.misses < c.forget_after
        line = self._find(self._gated(mask, cam, self.curve if tracking else None), cam)
        if not tracking:
            for _ in range(c.grow if line is not None else 0):
                last = (line, self.curve, self.mask, self.segments)
                line = self._find(self._gated(mask, cam, self.curve), cam)
                if line is None:
                    line, self.curve, self.mask, self.segments = last
                    break
        self.misses = 0 if line is not None else self.misses + 1
        return line

    def _find(self, mask: np.ndarray, cam: PinholeCamera) -> Optional[LaneLine]:
        p = self.params
        dilated = cv2.dilate(mask, self.kernel)
        self.mask = dilated
        segs = cv2.HoughLinesP(dilated, 1.0, math.pi / 180.0, p.hough_threshold,
                               minLineLength=p.hough_min_length_px,
                               maxLineGap=p.hough_max_gap_px)
        self.segments = None if segs is None else segs.reshape(-1, 4)
        if segs is None:
            return None
        curve = self._seed(self.segments, cam)
        if curve is None:
            return None
        vs, us = np.nonzero(mask)
        gx, gy = self._to_ground(cam, us.astype(float), vs.astype(float))
        pixels = (vs, us, gx, gy)
        centres = None
        for window in (p.seed_window_m, p.window_m, p.window_m):
            refined = self._refine(pixels, cam, curve, window)
            if refined is None:
                return None
            curve, centres = refined
        self.curve = curve
        return self._tangent_line(cam, curve, centres)

    # --- steps ----------------------------------------------------------------------------
    def _to_ground(self, cam: PinholeCamera, u: np.ndarray, v: np.ndarray):
        pts = cam.intersect_plane(np.column_stack([u, v]))
        return pts[:, 0], pts[:, 1]

    def _fit(self, x: np.ndarray, y: np.ndarray, trim: float) -> Optional[GroundCurve]:
        """Trimmed fit of ground points, weighted toward the lookahead range.

        Points nearer ``tangent_at_m`` count most (a Gaussian of ``fit_sigma_m`` in range,
        floored at 5 %), so where a bend meets a straight the curve follows the part the
        lookahead needs; short spans get a straight line.
        """
        p = self.params
        rng = np.hypot(x, y)
        w = np.maximum(np.exp(-0.5 * ((rng - p.tangent_at_m) / p.fit_sigma_m) ** 2), 0.05)
        if float(np.hypot(np.ptp(x), np.ptp(y))) < p.curve_min_span_m:
            line = fit_line(x, y, w)
            if line is None:
                return None
            for _ in range(2):
                keep = np.abs(line.distance(x, y)) <= trim
                if keep.sum() < 2:
                    break
                line = fit_line(x[keep], y[keep], w[keep])
            return line
        return trimmed_fit(x, y, trim, max_curvature=p.max_curvature, w=w)

    def _seed(self, segs: np.ndarray, cam: PinholeCamera) -> Optional[GroundCurve]:
        """Trimmed ground fit of points sampled along the segments that run along the road."""
        p = self.params
        segs = segs.astype(float)
        x0, y0 = self._to_ground(cam, segs[:, 0], segs[:, 1])
        x1, y1 = self._to_ground(cam, segs[:, 2], segs[:, 3])
        with np.errstate(invalid="ignore"):
            heading = np.degrees(np.arctan2(np.abs(y1 - y0), np.abs(x1 - x0)))
            ok = np.isfinite(heading) & (heading <= p.max_heading_deg)
        if not ok.any():
            return None
        segs = segs[ok]
        length = np.hypot(segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1])
        n = (length / 4.0).astype(int) + 2   # a sample every ~4 px
        t = np.concatenate([np.linspace(0.0, 1.0, k) for k in n])
        idx = np.repeat(np.arange(len(segs)), n)
        u = segs[idx, 0] + t * (segs[idx, 2] - segs[idx, 0])
        v = segs[idx, 1] + t * (segs[idx, 3] - segs[idx, 1])
        x, y = self._to_ground(cam, u, v)
        good = np.isfinite(x)
        if good.sum() < 3:
            return None
        return self._fit(x[good], y[good], p.seed_window_m)

    def _refine(self, pixels, cam: PinholeCamera, curve: GroundCurve,
                window_m: float) -> Optional[Tuple[GroundCurve, np.ndarray]]:
        """Per-row centroids of the lane pixels within ``window_m`` of ``curve``, refitted.

        ``pixels`` = (v, u, x, y) of the band's lane pixels. Returns the new curve and the
        row centres' ground points (2, N).
        """
        vs, us, gx, gy = pixels
        near = np.abs(curve.distance(gx, gy)) <= window_m
        if not near.any():
            return None
        rows = vs[near]
        count = np.bincount(rows, minlength=cam.height)
        usum = np.bincount(rows, weights=us[near].astype(float), minlength=cam.height)
        have = np.nonzero(count)[0]
        if len(have) < self.params.min_rows:
            return None
        x, y = self._to_ground(cam, usum[have] / count[have], have.astype(float))
        good = np.isfinite(x)
        if good.sum() < self.params.min_rows:
            return None
        x, y = x[good], y[good]
        fit = self._fit(x, y, window_m)
        return None if fit is None else (fit, np.vstack([x, y]))

    def _tangent_line(self, cam: PinholeCamera, curve: GroundCurve,
                      centres: np.ndarray) -> Optional[LaneLine]:
        """The curve's tangent at range ``tangent_at_m`` from base_link_gt, as an image line.

        Where the curve does not reach that range ahead, the tangent at its point
        nearest the car.
        """
        near = centres[:, int(np.argmin(centres[0]))]
        hit = curve.meet_range(self.params.tangent_at_m, near)
        if hit is None:
            hit = curve.closest_to_origin()
        point, tangent = hit
        # Two points of the tangent well ahead of the camera, into the image.
        s0 = max(0.0, (cam.mount.x + 1.0 - point[0]) / max(tangent[0], 1e-3))
        pts = np.array([[*(point + s0 * tangent), 0.0], [*(point + (s0 + 5.0) * tangent), 0.0]])
        uv = cam.project(pts)
        if not np.all(np.isfinite(uv)) or abs(uv[1, 1] - uv[0, 1]) < 1e-9:
            return None
        a = (uv[1, 0] - uv[0, 0]) / (uv[1, 1] - uv[0, 1])
        c = uv[0, 0] - a * uv[0, 1]
        m, b = line_from_u_of_v(a, c)
        return LaneLine(m, b)
