"""Cone detection on a color camera: Module 1's color segmentation as a ``ConeDetector``.

``ColorConeDetector.detect(image_rgb)`` runs ``vision.cone_color.segment`` (the code behind
the course's ``cd_color_segmentation``) on an rgb8 frame and returns the same
``ConeDetection`` the seg detector does, so homography_node, the close-range locator and the
size learner take it unchanged:

* the search is limited to pieces reaching below the horizon row (``horizon_v``, from K): a
  cone stands on the ground, an orange sign or building above the horizon is no cone;
* the box is the cone's own-colored pixels' extent (inclusive), grown by ``box_grow_px``
  on every side (0: the pixels, as the seg detector's box);
* ``touches_bottom`` says the base is hidden: the lowest row is at the image bottom, or
  right above the ego car's hood, which a color camera cannot tell by a label color: the
  hood's top edge is a curve in normalised image coordinates, ``y_n = hood_top +
  hood_curve * x_n**2`` (as the simulator draws it; a camera that sees no hood sets
  ``hood_top`` beyond the image, e.g. 10), placed with the camera's K. A white reflective
  band between the lowest orange row and the hood is the cone too (``_band_above_hood``):
  the box then reaches down to the hood and takes the band's width, and the base is hidden.
  So does a box shorter than a ``min_cone_height`` cone standing on its lowest row would be
  (``_too_short``: that row is a band's edge, not the base), when the hood is near below it;
* ``touches_left/right/top``: the box within ``edge_margin_px`` of the border.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from visual_servoing_tesse.config import field

from ..geometry.camera import PinholeCamera
from .cone import ConeDetection
from .cone_color import (BAND_WHITE, GROW_HUE_TOL, SAT_GAP_ORANGE, SAT_WHITE, VAL_WHITE_FRAC,
                         segment, to_hsv)


#: a band's run of white ends where a pixel is darker than this fraction of its centre's
BAND_RUN_FRAC = 0.6
#: [px per row] how fast the band may widen below the orange above it (a cone's side)
BAND_SPREAD = 0.5
#: a too-short box is cut by the hood when the hood is at most this many box heights below
HIDDEN_RATIO = 2.0


@dataclass
class ColorConeParams:
    """Tunables of ``ColorConeDetector`` (``color_detector:`` of params/cone_detector.yaml)."""
    hood_top: float = field(0.3592, lo=0.0, hi=10.0, unit="-",
                            doc="hood edge at the centre column, tan below the optical axis; "
                                "beyond the image (e.g. 10) = no hood in view")
    hood_curve: float = field(0.061, lo=-1.0, hi=1.0, unit="-",
                              doc="hood edge curvature: y_n = hood_top + hood_curve * x_n^2")
    edge_margin_px: int = field(1, lo=0, hi=20, unit="px",
                                doc="a box this close to the border or hood touches it")
    min_cone_height: float = field(0.6, lo=0.0, hi=5.0, unit="m",
                                   doc="a box shorter than a cone this tall standing on its "
                                       "lowest row is cut there (by the hood); 0 = no check")
    box_grow_px: int = field(0, lo=-2, hi=4, unit="px",
                             doc="added to the cone pixels' extent on every side")
    downscale: int = field(1, lo=1, hi=4, unit="-",
                           doc="look for the cone at 1/downscale of the frame (photos: 2)")
    min_area_frac: float = field(5e-5, lo=0.0, hi=0.1, unit="-",
                                 doc="smallest cone, fraction of the (downscaled) frame's pixels")
    seed_top_px: int = field(24, lo=0, hi=10000, unit="px",
                             doc="the lit face's value is that of at least this many of the "
                                 "brightest orange pixels (not a sunlit cap's few)")
    seed_top: float = field(0.5, lo=0.0, hi=1.0, unit="-",
                            doc="... and of this top fraction of them (0.5: the median; a "
                                "cone lit from behind shows only a sunlit rim)")


class ColorConeDetector:
    """Finds the orange cone by color: ``detect(image_rgb) -> ConeDetection | None``.

    ``camera`` (K and mount), when given, places the hood curve and checks a box's height
    against a cone standing on its lowest row; ``horizon_v`` (a row) limits the search to
    pieces reaching below it. ``rgb=False`` takes BGR frames instead.
    """

    def __init__(self, params: ColorConeParams, horizon_v: Optional[float] = None,
                 camera: Optional[PinholeCamera] = None, rgb: bool = True):
        self.params = params
        self.horizon_v = horizon_v
        self.camera = camera
        self.k = None if camera is None else np.asarray(camera.k, float)
        self.rgb = rgb
        self.mask: Optional[np.ndarray] = None
        self._hood_rows: Optional[np.ndarray] = None
        self._hood_size = None

    def hood_rows(self, width: int, height: int) -> Optional[np.ndarray]:
        """Per column, the first row of the hood (``height`` where none); None without K."""
        if self.k is None:
            return None
        if self._hood_size != (width, height):
            k, p = self.k, self.params
            xn = (np.arange(width) - k[0, 2]) / k[0, 0]
            yn = p.hood_top + p.hood_curve * xn ** 2
            rows = np.ceil(k[1, 2] + k[1, 1] * yn)       # first row centre at or below the edge
            self._hood_rows = np.clip(rows, 0, height).astype(np.int64)
            self._hood_size = (width, height)
        return self._hood_rows

    def detect(self, image_rgb: np.ndarray) -> Optional[ConeDetection]:
        """The cone in an RGB frame, or None. The cone's pixels stay on ``self.mask``."""
        if image_rgb.ndim != 3 or image_rgb.shape[2] < 3 or image_rgb.dtype != np.uint8:
            raise ValueError(f"expected an HxWx3 uint8 RGB image, got {image_rgb.shape} "
                             f"{image_rgb.dtype}")
        height, width = image_rgb.shape[:2]
        v0 = 0 if self.horizon_v is None else int(min(height, max(0, self.horizon_v)))
        self.mask = None
        p = self.params
        found = segment(image_rgb, rgb=self.rgb, min_bottom=v0, scale=p.downscale,
                        min_area_frac=p.min_area_frac, seed_top_px=p.seed_top_px,
                        seed_top=p.seed_top)
        if found is None:
            return None
        x0, y0, x1, y1 = found.roi
        piece = found.mask
        area = int(np.count_nonzero(piece))
        if area == 0:
            return None
        mask = np.zeros((height, width), np.uint8)
        mask[y0:y1, x0:x1] = piece
        self.mask = mask
        vs, us = np.nonzero(piece)
        bottom_cols = np.nonzero(piece[-1])[0] + x0
        v_last = y1 - 1
        touches = self._touches_bottom(bottom_cols, v_last, width, height)
        u_first, u_last = x0, x1 - 1
        if not touches:
            band = self._band_above_hood(image_rgb, piece, (x0, y0, x1, y1))
            if band is not None:
                v_last, touches = band[0], True
                u_first, u_last = min(u_first, band[1]), max(u_last, band[2])
        hood = self.hood_rows(width, height)
        if not touches and hood is not None and bottom_cols.size \
                and self._too_short(x0, y0, x1, y1):
            # the rest is hidden down to the hood: the part of a cone below its upper band is
            # at most ~1.4 times the part above, so a hood farther below is no such cut
            end = int(np.min(hood[bottom_cols]))
            if end - y1 <= HIDDEN_RATIO * (y1 - y0):
                v_last, touches = max(v_last, end - 1), True
        g, m = p.box_grow_px, p.edge_margin_px
        u_min, v_min = max(0, u_first - g), max(0, y0 - g)
        u_max, v_max = min(width - 1, u_last + g), min(height - 1, v_last + g)
        return ConeDetection(
            bbox=(u_min, v_min, u_max, v_max),
            bottom_center_px=(0.5 * (u_min + u_max), v_max + 0.5),
            area_px=area,
            centroid_px=(float(us.mean()) + x0, float(vs.mean()) + y0),
            image_size=(width, height),
            touches_bottom=touches,
            touches_left=u_min <= m,
            touches_right=u_max >= width - 1 - m,
            touches_top=v_min <= m,
            mask=mask,
        )

    def _touches_bottom(self, bottom_cols: np.ndarray, v_last: int, width: int,
                        height: int) -> bool:
        """Is the lowest cone row at the image bottom or right above the hood?"""
        m = self.params.edge_margin_px
        if v_last >= height - 1 - m:
            return True
        hood = self.hood_rows(width, height)
        if hood is None or bottom_cols.size == 0:
            return False
        return bool(np.mean(v_last + 1 >= hood[bottom_cols] - m) > 0.5)

    def _too_short(self, x0: int, y0: int, x1: int, y1: int) -> bool:
        """Is the box (x0, y0, x1, y1, max exclusive) shorter than a ``min_cone_height`` cone
        standing on the ground at its lowest row? Then that row is no base: the cone goes on
        behind something (the hood), its lower band unseen."""
        h_min = self.params.min_cone_height
        if self.camera is None or h_min <= 0:
            return False
        ground = self.camera.intersect_plane(np.array([[0.5 * (x0 + x1 - 1), float(y1)]]), 0.0)
        if not np.all(np.isfinite(ground)):
            return False
        top = self.camera.project(np.array([[ground[0, 0], ground[0, 1], h_min]]))
        if not np.all(np.isfinite(top)):
            return False
        return (y1 - y0) < y1 - float(top[0, 1])

    def _band_above_hood(self, image_rgb: np.ndarray, piece: np.ndarray, roi):
        """(last row, first column, last column) of the cone when a white reflective band
        lies between its lowest orange row and the hood (the band rests on the hood), else
        None.

        Per row between the two, the run of white (or cone-orange) pixels through the cone's
        centre must end on both sides within a window a little wider than the cone (a band
        has the cone's width; pale asphalt or concrete runs on past it), in most rows.
        """
        height, width = image_rgb.shape[:2]
        hood = self.hood_rows(width, height)
        if hood is None:
            return None
        x0, y0, x1, y1 = roi
        cols = np.nonzero(piece[-1])[0] + x0
        if cols.size == 0:
            return None
        end = int(np.min(hood[cols]))           # the hood's first row under the cone
        # the orange's width at its bottom: its lowest rows (a band's edge is a curve)
        low = np.nonzero(piece[-max(2, piece.shape[0] // 4):].any(axis=0))[0] + x0
        ref0, ref1 = int(low.min()), int(low.max())
        # a band is about a fifth of a cone: at most as tall as the orange seen above it
        if end <= y1 or end - y1 > (y1 - y0) + 1:
            return None
        pad = max(4, end - y1)                  # the cone widens downward
        wx0, wx1 = max(0, x0 - pad), min(width, x1 + pad)
        hsv = to_hsv(image_rgb[y0:end, wx0:wx1], self.rgb).astype(np.int16)
        own = hsv[:y1 - y0, x0 - wx0:x1 - wx0][piece > 0]
        # white as lit as the cone's shaded side (the band is shaded like the orange is)
        hue, val = np.median(own[:, 0]), np.percentile(own[:, 2], 10)
        gap = hsv[y1 - y0:]
        sat, value = gap[..., 1], gap[..., 2]
        orange = (np.abs(gap[..., 0] - hue) <= GROW_HUE_TOL) & (sat >= SAT_GAP_ORANGE)
        centre = int(round(0.5 * (cols.min() + cols.max()))) - wx0
        lo, hi = [], []
        white_rows = 0
        for r in range(len(gap)):
            c = int(np.median(value[r, max(0, centre - 1):centre + 2]))
            if sat[r, centre] > SAT_WHITE or c < VAL_WHITE_FRAC * val:
                continue                        # not white where the cone is
            white_rows += 1
            # the band's run: as bright as its centre (asphalt beside it is darker)
            run = ((sat[r] <= SAT_WHITE) & (value[r] >= BAND_RUN_FRAC * c)) | orange[r]
            run[1:-1] |= run[:-2] & run[2:]     # one noisy pixel does not end it
            left = np.flatnonzero(~run[:centre])
            right = np.flatnonzero(~run[centre:])
            if left.size == 0 or right.size == 0:
                continue                        # runs on to the window's edge: no band
            first, last = left[-1] + 1, centre + right[0] - 1
            # a cone's sides spread slowly: wider runs are the band plus paint beside it
            spread = 1 + BAND_SPREAD * (r + 1)
            if first < ref0 - wx0 - spread or last > ref1 - wx0 + spread:
                continue
            lo.append(first)
            hi.append(last)
        if white_rows < BAND_WHITE * len(gap):
            return None
        run = np.array(hi) - np.array(lo) + 1 if lo else np.zeros(0)
        if len(lo) < 0.7 * len(gap) or np.median(run) < 0.7 * (ref1 - ref0 + 1):
            return None
        return end - 1, wx0 + int(np.min(lo)), wx0 + int(np.max(hi))
