"""Cone detection on the segmentation camera (Module 3, vision side).

The seg camera paints every pixel with its label's exact color, so the cone is the
set of pixels within a few units of the ``model`` label's RGB. Near colors
(``Guard`` 184,249,72; ``sidewalk_roundabout_X`` 189,233,83) are 20+ units away on
some channel and never pass the tolerance. Among the connected blobs left, specks
and shapes no cone can make are dropped and the largest plausible blob wins.

``ConeDetection`` carries the box and what the geometry needs downstream: the
bottom centre of the box (the ground contact, as the course defines
``/relative_cone_px``), the blob's area and centroid, and which box edges are cut by
the hood or the image border (those edges say nothing about the cone's size).

Pixel convention: (u, v), u right, v down, integer values at pixel centres. The box
is inclusive pixel indices; ``bottom_center_px`` lies on the box's lower boundary
(``v_max + 0.5``), i.e. the edge between the last cone row and the row below.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.config import field

RGB = Tuple[int, int, int]


def label_mask(image_rgb: np.ndarray, rgb: RGB, tolerance: int) -> np.ndarray:
    """uint8 0/255 mask of the pixels within ``tolerance`` of ``rgb`` on every channel.

    ValueError unless ``image_rgb`` is an HxWx3 (or x4) uint8 array.
    """
    if image_rgb.ndim != 3 or image_rgb.shape[2] < 3 or image_rgb.dtype != np.uint8:
        raise ValueError(f"expected an HxWx3 uint8 RGB image, got {image_rgb.shape} "
                         f"{image_rgb.dtype}")
    if image_rgb.shape[0] == 0 or image_rgb.shape[1] == 0:
        return np.zeros(image_rgb.shape[:2], np.uint8)   # cv2.inRange rejects empty input
    color = np.array(rgb, dtype=np.int32)
    lo = np.clip(color - tolerance, 0, 255).astype(np.uint8)
    hi = np.clip(color + tolerance, 0, 255).astype(np.uint8)
    return cv2.inRange(image_rgb[:, :, :3], lo, hi)


@dataclass
class ConeDetectorParams:
    """Tunables of ``ConeDetector`` (``detector:`` section of params/cone_detector.yaml)."""
    color_tolerance: int = field(3, lo=0, hi=8, unit="RGB units",
                                 doc="max |channel - label color| counted as the label")
    min_area_px: int = field(6, lo=1, unit="px", doc="smaller blobs are specks")
    min_fill: float = field(0.35, lo=0.0, hi=1.0,
                            doc="blob pixels / box pixels; a cone fills ~0.6 of its box")
    max_width_over_height: float = field(3.0, lo=0.5, hi=50.0,
                                         doc="a whole cone is twice as tall as wide; "
                                             "only a box cut by the hood may be wider")
    edge_margin_px: int = field(1, lo=0, hi=20, unit="px",
                                doc="a box this close to the border or hood touches it")


@dataclass(frozen=True)
class ConeDetection:
    """One detected cone blob. Pixels as in the module docstring."""
    bbox: Tuple[int, int, int, int]           # (u_min, v_min, u_max, v_max), inclusive
    bottom_center_px: Tuple[float, float]     # (u, v): centre of the box's lower boundary
    area_px: int
    centroid_px: Tuple[float, float]          # mean (u, v) of the blob's pixels
    image_size: Tuple[int, int]               # (width, height)
    touches_bottom: bool                      # lower edge at the hood / image bottom
    touches_left: bool
    touches_right: bool
    touches_top: bool
    # The color mask the blob came from, for debug views.
    mask: Optional[np.ndarray] = dataclasses.field(default=None, repr=False, compare=False)

    @property
    def base_visible(self) -> bool:
        return not self.touches_bottom


def detection_problem(det: ConeDetection, width: int, height: int) -> Optional[str]:
    """Why ``det`` cannot come from a ``width`` x ``height`` camera's image, or None."""
    size = (int(det.image_size[0]), int(det.image_size[1]))
    if size != (width, height):
        return f"from a {size[0]}x{size[1]} image, camera_info says {width}x{height}"
    u_min, v_min, u_max, v_max = det.bbox
    if not (0 <= u_min <= u_max < width and 0 <= v_min <= v_max < height):
        return (f"box ({u_min},{v_min})-({u_max},{v_max}) is not inside the "
                f"{width}x{height} image")
    floats = (*det.bottom_center_px, *det.centroid_px)
    if not all(np.isfinite(v) for v in floats):
        return f"non-finite pixel in {floats}"
    return None


def pixel_problem(u: float, v: float, width: int, height: int) -> Optional[str]:
    """Why (u, v) cannot be a pixel of a ``width`` x ``height`` image (a pixel's edge,
    -1 .. size, is allowed), or None."""
    if not (np.isfinite(u) and np.isfinite(v)):
        return f"is not finite ({u}, {v})"
    if not (-1.0 <= u <= width and -1.0 <= v <= height):
        return f"({u:.1f}, {v:.1f}) is outside the {width}x{height} image; dropped"
    return None


class BoxPreference:
    """Box or pixel: one detector's cone comes as a box (ConeObservation) and as its ground
    contact pixel, on two connections, in either order; with the cone's base under the
    hood the pixel alone is wrong by metres. So the pixel is used only while no box
    publisher is connected and no box arrived within ``window`` seconds (0: only a
    connection counts). homography_node and the dashboard decide by it."""

    def __init__(self, window: float):
        self.window = window                    # [s]
        self.last: Optional[float] = None       # [s] when the last box arrived

    def box(self, now: float) -> None:
        self.last = now

    def preferred(self, now: float, connected: bool = False) -> bool:
        """Are boxes preferred at ``now`` (``connected``: a box publisher is)?"""
        if connected:
            return True
        return self.last is not None and self.window > 0 and now - self.last < self.window


class ConeDetector:
    """Finds the cone by its label color: ``detect(image_rgb) -> ConeDetection | None``.

    ``hood_rgb`` (the ``body`` label's color), when given, lets the detector see that
    the blob's lower edge is cut by the ego car's hood; ``hood_v`` (a row) does the
    same for a hood given as a line. Without either, only the image bottom counts.
    ``horizon_v`` (the camera's horizon row, from K) limits the search to the rows
    below it, where the cone must be.
    """

    def __init__(self, rgb_color: RGB, params: ConeDetectorParams,
                 hood_rgb: Optional[RGB] = None, hood_v: Optional[float] = None,
                 horizon_v: Optional[float] = None):
        self.rgb = tuple(int(c) for c in rgb_color)
        self.params = params
        self.hood_rgb = None if hood_rgb is None else tuple(int(c) for c in hood_rgb)
        self.hood_v = hood_v
        self.horizon_v = horizon_v
        self.mask: Optional[np.ndarray] = None

    def color_mask(self, image_rgb: np.ndarray) -> np.ndarray:
        """uint8 0/255 mask of the cone's color (within ``color_tolerance``)."""
        return label_mask(image_rgb, self.rgb, self.params.color_tolerance)

    def _horizon_row(self, height: int) -> int:
        return 0 if self.horizon_v is None else int(min(height, max(0, self.horizon_v)))

    def search_mask(self, image_rgb: np.ndarray) -> np.ndarray:
        """The cone color mask, full size, searched only below ``horizon_v`` when known.

        The cone stands on the ground, so part of it is below the horizon; a blob entirely
        above it (a guard rail, a far building) cannot be the cone. (A cone taller than the
        camera reaches above the horizon: ``detect`` then looks again at the whole image.)
        """
        height = image_rgb.shape[0]
        v0 = self._horizon_row(height)
        if v0 == 0:
            return self.color_mask(image_rgb)
        mask = np.zeros(image_rgb.shape[:2], np.uint8)
        mask[v0:] = self.color_mask(image_rgb[v0:])
        return mask

    def detect(self, image_rgb: np.ndarray) -> Optional[ConeDetection]:
        """The largest plausible cone blob in an RGB seg image, or None.

        The color mask of this call stays on ``self.mask`` (and ``detection.mask``).
        """
        det = self._detect(self.search_mask(image_rgb), image_rgb)
        v0 = self._horizon_row(image_rgb.shape[0])
        if det is not None and 0 < v0 and det.bbox[1] <= v0:
            # cut at the horizon: a cone taller than the camera; the blob that reaches below
            # the horizon, whole
            det = self._detect(self.color_mask(image_rgb), image_rgb, min_bottom=v0)
        return det

    def _detect(self, mask: np.ndarray, image_rgb: np.ndarray,
                min_bottom: int = 0) -> Optional[ConeDetection]:
        """The largest plausible blob of ``mask`` whose lowest row is at least ``min_bottom``."""
        self.mask = mask
        # Label only the part of the image that has cone-colored pixels at all.
        x0, y0, cw, ch = cv2.boundingRect(mask)
        if cw == 0 or ch == 0:
            return None
        n, labels, stats, centroids = cv2.connectedComponentsWithStats(
            mask[y0:y0 + ch, x0:x0 + cw], connectivity=8)
        height, width = mask.shape
        p = self.params
        # Largest first; the first plausible blob wins.
        for i in 1 + np.argsort(-stats[1:, cv2.CC_STAT_AREA], kind="stable"):
            x, y, w, h, area = (int(s) for s in stats[i])
            if area < p.min_area_px:
                return None
            if area < p.min_fill * w * h or y + y0 + h - 1 < min_bottom:
                continue
            bottom_cols = np.nonzero(labels[y + h - 1, x:x + w] == i)[0] + x + x0
            u_min, v_min, u_max, v_max = x + x0, y + y0, x + x0 + w - 1, y + y0 + h - 1
            bottom = self._touches_bottom(image_rgb, bottom_cols, v_max, height)
            if not bottom and w > p.max_width_over_height * h:
                continue
            m = p.edge_margin_px
            return ConeDetection(
                bbox=(u_min, v_min, u_max, v_max),
                bottom_center_px=(0.5 * (u_min + u_max), v_max + 0.5),
                area_px=area,
                centroid_px=(float(centroids[i][0]) + x0, float(centroids[i][1]) + y0),
                image_size=(width, height),
                touches_bottom=bottom,
                touches_left=u_min <= m,
                touches_right=u_max >= width - 1 - m,
                touches_top=v_min <= m,
                mask=mask,
            )
        return None

    def _touches_bottom(self, image_rgb: np.ndarray, bottom_cols: np.ndarray, v_max: int,
                        height: int) -> bool:
        """Is the blob's lowest row cut by the image bottom or the hood (so its base is hidden)?"""
        m = self.params.edge_margin_px
        if v_max >= height - 1 - m:
            return True
        if self.hood_v is not None and v_max + 1 >= self.hood_v - m:
            return True
        if self.hood_rgb is None or bottom_cols.size == 0:
            return False
        # Hood right under the blob's lowest pixels: look m + 1 rows below each of them.
        below = image_rgb[v_max + 1:min(height, v_max + 2 + m), bottom_cols, :3]
        tol = self.params.color_tolerance
        diff = np.abs(below.astype(np.int16) - np.array(self.hood_rgb, np.int16))
        hood = np.all(diff <= tol, axis=2)
        return bool(hood.any(axis=0).mean() > 0.5)


def draw_debug(image_rgb: np.ndarray, det: Optional[ConeDetection],
               mask: Optional[np.ndarray] = None) -> np.ndarray:
    """RGB debug view: the image dimmed outside the mask, the box and the ground-contact point."""
    out = image_rgb[:, :, :3].copy()
    if mask is not None:
        out[mask == 0] //= 3
    if det is not None:
        u0, v0, u1, v1 = det.bbox
        color = (255, 0, 0) if det.touches_bottom else (0, 255, 0)
        cv2.rectangle(out, (u0, v0), (u1, v1), color, 1)
        u, v = det.bottom_center_px
        cv2.circle(out, (int(round(u)), int(round(v))), 4, (255, 0, 255), -1)
    return out
