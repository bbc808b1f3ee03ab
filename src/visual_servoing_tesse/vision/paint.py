"""Road paint in a color image: the lane finder's mask source for an RGB camera.

``PaintMask.mask(image_rgb, cam, v0, v1)`` marks the pixels of white or yellow road
paint that are as narrow as a painted line on the ground, for ``vision.lane.LaneFinder``
(which then runs its Hough and ground fit on them, exactly as on the seg camera's label
mask). Every test is relative or measured on the ground, so exposure, shadows and the
camera's size do not matter:

1. **Local contrast.** The brightness (HSV value, max of R, G, B: white and yellow
   paint are both bright in it) is compared, in each image row, with the asphalt
   around it: a horizontal grey opening ``background_m`` wide on the ground (wider than
   any stripe: it removes them and keeps the asphalt's level, step edges such as a
   shadow's border included). A pixel is paint when it is
   brighter than that background by ``min_contrast`` (a ratio: a shadow darkens paint
   and asphalt alike) and by ``min_contrast_dn`` (sensor noise in dark frames); each
   connected patch of such pixels needs one pixel of ``strong_contrast`` (hysteresis:
   the grain and stains of asphalt seldom reach it, paint does, its worn edges need not).
2. **Color.** White (saturation at most ``white_max_saturation``) or yellow (hue
   between ``yellow_hue_lo_deg`` and ``yellow_hue_hi_deg``, saturation at least
   ``yellow_min_saturation``). Cones, grass and painted cars are neither.
3. **Width on the ground.** A level camera sees one ground depth per image row, so a
   run of paint pixels along a row has a lateral width in metres (``run_px * depth /
   fx``), measured after bridging worn gaps up to ``hole_m``. Runs wider than
   ``max_width_m`` are not a painted line (crosswalk stripes are 0.5 m wide, a double
   line's two stripes and their gap together about 0.4 m); runs
   narrower than ``min_width_m`` (and than one pixel) are noise, and so is a pixel with
   fewer than two paint pixels around it.
4. **Crosswalks.** A crosswalk is many stripes side by side: a row holding more than
   ``crosswalk_paint_m`` of paint within ``crosswalk_window_m`` of the camera (a lane
   line and both kerbs hold well under a metre) crosses one, and none of its paint is
   the lane, however worn its stripes are (worn fragments would pass the width test).

Rows nearer than ``near_m`` (base_link_gt x) are left out: on the built-in simulator
and on TESSE the car's hood covers them, and an RGB camera has no hood label to mask.
Kerbs and other paint far from the lane are the finder's business: its ``Corridor``
keeps only pixels near the last fit (``corridor_m``) or, before the first fit, near the
car's axis (``acquire_m``).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import List, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.config import field
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.vision.lane import Corridor


@dataclass
class PaintMaskParams:
    """Tunables of ``PaintMask`` and its tracking gate (``paint:`` of params/line_finder.yaml)."""
    near_m: float = field(4.5, lo=0.0, hi=50.0, unit="m",
                          doc="nearest ground point used (x in base_link_gt); the hood "
                              "covers nearer rows")
    blur_px: int = field(3, lo=1, hi=15, unit="px", doc="smoothing against sensor noise (odd)")
    background_m: float = field(1.0, lo=0.2, hi=10.0, unit="m",
                                doc="width on the ground of the asphalt background window")
    min_contrast: float = field(0.3, lo=0.0, hi=10.0, unit="-",
                                doc="paint is this much brighter than the background (ratio)")
    strong_contrast: float = field(0.6, lo=0.0, hi=10.0, unit="-",
                                   doc="each patch of paint has a pixel this much brighter")
    min_contrast_dn: int = field(15, lo=0, hi=255, unit="DN",
                                 doc="and at least this many 8-bit units brighter")
    white_max_saturation: float = field(0.30, lo=0.0, hi=1.0, unit="-")
    yellow_hue_lo_deg: float = field(30.0, lo=0.0, hi=360.0, unit="deg")
    yellow_hue_hi_deg: float = field(70.0, lo=0.0, hi=360.0, unit="deg")
    yellow_min_saturation: float = field(0.25, lo=0.0, hi=1.0, unit="-")
    hole_m: float = field(0.12, lo=0.0, hi=1.0, unit="m",
                          doc="worn gaps in a stripe up to this wide are bridged to measure it")
    min_width_m: float = field(0.03, lo=0.0, hi=1.0, unit="m",
                               doc="narrower paint runs are noise")
    max_width_m: float = field(0.42, lo=0.05, hi=5.0, unit="m",
                               doc="wider paint runs are not a painted line (crosswalks)")
    crosswalk_paint_m: float = field(1.5, lo=0.1, hi=50.0, unit="m",
                                     doc="a row with more paint than this (side by side) "
                                         "crosses a crosswalk")
    crosswalk_window_m: float = field(3.5, lo=0.5, hi=50.0, unit="m",
                                      doc="half-width about the camera where that is counted")
    corridor_m: float = field(1.2, lo=0.1, hi=10.0, unit="m",
                              doc="half-width of the tracking gate about the last fit")
    acquire_m: float = field(2.0, lo=0.1, hi=20.0, unit="m",
                             doc="half-width about the car's x axis while no recent fit")
    forget_after: int = field(20, lo=1, hi=10000, unit="frames",
                              doc="frames without a line before the last fit is forgotten")

    def corridor(self) -> Corridor:
        return Corridor(self.corridor_m, self.acquire_m, self.forget_after)


def _check_image(image_rgb: np.ndarray) -> None:
    if image_rgb.ndim != 3 or image_rgb.shape[2] < 3 or image_rgb.dtype != np.uint8:
        raise ValueError(f"expected an HxWx3 uint8 RGB image, got {image_rgb.shape} "
                         f"{image_rgb.dtype}")


def row_groups(lateral_px: np.ndarray, step: float = 1.15) -> List[Tuple[int, int]]:
    """Split rows into runs whose ``lateral_px`` (px per metre) differ by at most ``step``."""
    groups, start = [], 0
    for i in range(1, len(lateral_px) + 1):
        if i == len(lateral_px) or lateral_px[i] > lateral_px[start] * step:
            groups.append((start, i))
            start = i
    return groups


def keep_runs(mask: np.ndarray, lo_px: np.ndarray, hi_px: np.ndarray) -> np.ndarray:
    """Of a bool mask, the horizontal runs whose length in row r is in [lo_px[r], hi_px[r]]."""
    h, w = mask.shape
    padded = np.zeros((h, w + 2), np.int8)
    padded[:, 1:-1] = mask
    d = np.diff(padded, axis=1)          # +1 at a run's first pixel, -1 after its last
    rs, starts = np.nonzero(d == 1)
    _, ends = np.nonzero(d == -1)        # row-major order: pairs with the starts
    length = ends - starts
    ok = (length >= lo_px[rs]) & (length <= hi_px[rs])
    delta = np.zeros((h, w + 1), np.int32)
    np.add.at(delta, (rs[ok], starts[ok]), 1)
    np.add.at(delta, (rs[ok], ends[ok]), -1)
    return np.cumsum(delta, axis=1)[:, :w] > 0


class PaintMask:
    """White / yellow paint of a painted line's width (see the module docstring)."""

    def __init__(self, params: PaintMaskParams):
        self.params = params

    def near_row(self, cam: PinholeCamera) -> int:
        """First image row nearer than ``near_m`` (the rows from it down are left out)."""
        depth = self.params.near_m - cam.mount.x
        if depth <= 0:
            return cam.height
        v = cam.k[1, 2] + cam.k[1, 1] * cam.mount.z / depth
        if not v < cam.height:
            return cam.height
        return int(max(0, math.floor(v) + 1))

    def _crosswalk_rows(self, paint: np.ndarray, cam: PinholeCamera,
                        px_per_m: np.ndarray) -> np.ndarray:
        """Rows (of the band) that cross a crosswalk: more than ``crosswalk_paint_m`` of
        paint within ``crosswalk_window_m`` to either side of the camera, and the rows next
        to them (a stripe's blurred ends)."""
        p = self.params
        half = p.crosswalk_window_m * px_per_m              # [px] per row
        cols = np.arange(paint.shape[1], dtype=float) - cam.k[0, 2]
        inside = np.abs(cols)[None, :] <= half[:, None]
        metres = (paint.astype(bool) & inside).sum(axis=1) / px_per_m
        rows = metres > p.crosswalk_paint_m
        if rows.any():
            grown = cv2.dilate(rows.astype(np.uint8)[:, None], np.ones((5, 1), np.uint8))
            rows = grown[:, 0] > 0
        return rows

    def mask(self, image_rgb: np.ndarray, cam: PinholeCamera, v0: int, v1: int) -> np.ndarray:
        """Paint pixels of rows v0..v1-1 (uint8 0/255, full size); ValueError on a non-image."""
        _check_image(image_rgb)
        p = self.params
        out = np.zeros(image_rgb.shape[:2], np.uint8)
        v0 = max(v0, int(math.floor(cam.k[1, 2])) + 1)   # ground rows only
        v1 = min(v1, self.near_row(cam), image_rgb.shape[0])
        if v1 - v0 < 1 or image_rgb.shape[1] == 0:
            return out
        band = np.ascontiguousarray(image_rgb[v0:v1, :, :3])
        if p.blur_px > 1:
            k = p.blur_px | 1
            band = cv2.GaussianBlur(band, (k, k), 0)
        hsv = cv2.cvtColor(band, cv2.COLOR_RGB2HSV_FULL)   # H, S, V all 0..255
        value = hsv[:, :, 2]
        rows = np.arange(v0, v1, dtype=float)
        # Pixels per metre across the road in each row: fx / depth, depth = fy z / (v - cy).
        px_per_m = cam.k[0, 0] * (rows - cam.k[1, 2]) / (cam.k[1, 1] * cam.mount.z)
        background = np.empty(value.shape, np.float32)
        for a, b in row_groups(px_per_m):
            k = max(3, int(round(p.background_m * px_per_m[b - 1])) | 1)
            kernel = np.ones((1, k), np.uint8)
            background[a:b] = cv2.morphologyEx(value[a:b], cv2.MORPH_OPEN, kernel,
                                               borderType=cv2.BORDER_REPLICATE)
        lift = value.astype(np.float32) - background
        bright = (lift >= p.min_contrast_dn) & (lift >= p.min_contrast * background)
        sat, hue = hsv[:, :, 1].astype(np.float32) / 255.0, hsv[:, :, 0] * (360.0 / 256.0)
        white = sat <= p.white_max_saturation
        yellow = ((hue >= p.yellow_hue_lo_deg) & (hue <= p.yellow_hue_hi_deg)
                  & (sat >= p.yellow_min_saturation))
        paint = (bright & (white | yellow)).astype(np.uint8)
        # Hysteresis: a patch of paint needs a pixel of ``strong_contrast``; asphalt grain
        # and stains rarely get there, paint mostly does (its worn edges need not).
        strong = paint.astype(bool) & (lift >= p.strong_contrast * background)
        if p.strong_contrast > p.min_contrast:
            n, comp = cv2.connectedComponents(paint, connectivity=8)
            seeded = np.zeros(n, bool)
            seeded[comp[strong]] = True
            seeded[0] = False
            paint = seeded[comp].astype(np.uint8)
        paint[self._crosswalk_rows(paint, cam, px_per_m)] = 0
        # Stripe extents: paint runs with worn holes up to hole_m closed.
        closed = paint.copy()
        for a, b in row_groups(px_per_m):
            k = int(round(p.hole_m * px_per_m[b - 1]))
            if k >= 2:
                closed[a:b] = cv2.morphologyEx(paint[a:b], cv2.MORPH_CLOSE,
                                               np.ones((1, k), np.uint8))
        lo = np.maximum(1.0, p.min_width_m * px_per_m)
        hi = p.max_width_m * px_per_m
        # The stripes as painted (worn gaps bridged: a row's centre is the stripe's, not
        # that of its surviving paint), without specks (a painted line's pixel has at
        # least two paint pixels about it).
        kept = keep_runs(closed > 0, lo, hi).astype(np.uint8)
        support = cv2.boxFilter(kept & paint, -1, (3, 3), normalize=False,
                                borderType=cv2.BORDER_CONSTANT)
        out[v0:v1] = ((kept > 0) & (support >= 3)).astype(np.uint8) * 255
        return out
