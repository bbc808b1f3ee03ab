"""Ground-plane homography (Module 2) and the lane line's lookahead point (Module 4).

``GroundHomography`` is built the handout's way: pick ground points (z = 0) in
``base_link_gt``, project them into the image with K and the base -> optical
extrinsic, and let ``cv2.findHomography`` fit the 3x3 matrix mapping pixels
(u, v) to ground (x, y). Its inverse maps ground points back to pixels.

Pixels at or above the horizon see no ground: ``pixel_to_ground`` returns None
for them (and for non-finite input), rather than a point far behind the car.

Lane-line convention (``lane_lookahead``): a ``LaneLine`` is ``y = m x + b`` in
image pixels (x = u right, y = v down). The lane the car drives on is nearly
vertical in the image, so the line is evaluated by image ROW, ``u = (v - b) / m``;
a vertical line is published with a large finite slope (``|m| = LANE_SLOPE_MAX``,
``b = -m u0``), which float32 carries to well under a pixel. Only an exactly
horizontal line is evaluated by column.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.geometry.camera import PinholeCamera

#: |m| used for a vertical image line (u = u0): y = m x + b with b = -m u0.
LANE_SLOPE_MAX = 1.0e4

XY = Tuple[float, float]


def ground_calibration_points(camera: PinholeCamera) -> np.ndarray:
    """(N, 3) ground points in base_link_gt, all in front of the camera, for the fit.

    A 4 x 3 grid from 2 m to 30 m ahead of the camera and +-5 m to the sides: well
    spread, so the fit is well conditioned; they need not fall inside the image.
    """
    xs = camera.mount.x + np.array([2.0, 5.0, 12.0, 30.0])   # [m]
    ys = camera.mount.y + np.array([-5.0, 0.0, 5.0])         # [m]
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    return np.column_stack([gx.ravel(), gy.ravel(), np.zeros(gx.size)])


def _fits(h: np.ndarray, pixels: np.ndarray, ground_xy: np.ndarray) -> bool:
    """Does ``h`` send every calibration pixel to its ground point (within 1e-6 of the span)?"""
    p = np.column_stack([pixels, np.ones(len(pixels))]) @ h.T
    with np.errstate(divide="ignore", invalid="ignore"):
        xy = p[:, :2] / p[:, 2:3]
    span = float(np.ptp(ground_xy, axis=0).max())
    return bool(np.all(np.isfinite(xy)) and np.abs(xy - ground_xy).max() <= 1e-6 * span)


class GroundHomography:
    """Pixel <-> ground-plane point for a camera fixed on the car (the handout's homography)."""

    def __init__(self, camera: PinholeCamera, horizon_margin_px: float = 0.5):
        self.camera = camera
        self.horizon_margin_px = float(horizon_margin_px)
        ground = ground_calibration_points(camera)
        pixels = camera.project(ground)
        if not np.all(np.isfinite(pixels)):
            raise ValueError("calibration ground points must all be in front of the camera")
        h, _ = cv2.findHomography(pixels.astype(np.float64), ground[:, :2].astype(np.float64))
        if h is None or not np.all(np.isfinite(h)) or not _fits(h, pixels, ground[:, :2]):
            # The fit can fail where the pixel origin lies on the horizon (OpenCV 4.8 returns
            # 1e16 entries for a principal point on row 0): the camera model's own matrix,
            # (K [r1 r2 t])^-1, is the same map without a fit.
            h = np.linalg.inv(camera.k @ camera.extrinsic[:, [0, 1, 3]])
            if not np.all(np.isfinite(h)) or not _fits(h, pixels, ground[:, :2]):
                raise ValueError("no homography maps the projected ground points back")
        # scaled to unit norm, not by h[2, 2]: that entry is 0 when pixel (0, 0) is on the horizon
        self.matrix = h / np.linalg.norm(h)              # pixel -> ground
        self.inverse = np.linalg.inv(self.matrix)       # ground -> pixel
        self.inverse /= np.linalg.norm(self.inverse)
        # The horizon is the image line the homography sends to infinity: w(u, v) = 0.
        # Ground pixels are on the side of it where the calibration pixels are.
        w = self._w(pixels)
        self._ground_sign = float(np.sign(np.median(w)))
        row = self.matrix[2]
        self._w_per_px = math.hypot(row[0], row[1])     # |grad w|: w / this = distance [px]

    def _w(self, uv: np.ndarray) -> np.ndarray:
        row = self.matrix[2]
        return uv[:, 0] * row[0] + uv[:, 1] * row[1] + row[2]

    def below_horizon(self, uv) -> np.ndarray:
        """Bool per pixel: finite and more than ``horizon_margin_px`` below the horizon."""
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        with np.errstate(invalid="ignore"):
            dist = self._ground_sign * self._w(uv) / self._w_per_px
            return np.isfinite(dist) & (dist > self.horizon_margin_px)

    def pixels_to_ground(self, uv) -> np.ndarray:
        """(N, 2) pixels -> (N, 2) ground (x, y) [m]; NaN rows for NaN input or at/above horizon."""
        uv = np.atleast_2d(np.asarray(uv, dtype=float))
        ok = self.below_horizon(uv)
        out = np.full((len(uv), 2), np.nan)
        if np.any(ok):
            p = np.column_stack([uv[ok], np.ones(int(ok.sum()))]) @ self.matrix.T
            out[ok] = p[:, :2] / p[:, 2:3]
        return out

    def pixel_to_ground(self, uv) -> Optional[XY]:
        """One pixel (u, v) -> ground (x, y) [m] in base_link_gt, or None at/above the horizon."""
        xy = self.pixels_to_ground(np.asarray(uv, dtype=float).reshape(1, 2))[0]
        if not np.all(np.isfinite(xy)):
            return None
        return float(xy[0]), float(xy[1])

    def grounds_to_pixel(self, xy) -> np.ndarray:
        """(N, 2) ground points -> (N, 2) pixels; NaN for points behind the camera."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        p = np.column_stack([xy, np.ones(len(xy))]) @ self.inverse.T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = p[:, :2] / p[:, 2:3]
        # Behind the camera the homography still returns a (mirrored) pixel: reject it.
        ahead = (xy[:, 0] - self.camera.mount.x) > 1e-9
        uv[~ahead] = np.nan
        return uv

    def ground_to_pixel(self, xy) -> Optional[XY]:
        """One ground point (x, y) [m] -> pixel (u, v), or None when it is behind the camera."""
        uv = self.grounds_to_pixel(np.asarray(xy, dtype=float).reshape(1, 2))[0]
        if not np.all(np.isfinite(uv)):
            return None
        return float(uv[0]), float(uv[1])


def line_from_u_of_v(a: float, c: float) -> Tuple[float, float]:
    """Image line ``u = a v + c`` -> LaneLine ``(m, b)`` of ``v = m u + b``.

    A vertical line (a = 0) gets ``|m| = LANE_SLOPE_MAX``; the sign of m follows a
    (positive for a = 0).
    """
    if abs(a) < 1.0 / LANE_SLOPE_MAX:
        a = math.copysign(1.0 / LANE_SLOPE_MAX, a) if a != 0.0 else 1.0 / LANE_SLOPE_MAX
    m = 1.0 / a
    return m, -c / a


def lane_points_image(camera: PinholeCamera, m: float, b: float) -> Optional[np.ndarray]:
    """Two distinct pixels on the line ``v = m u + b``, for mapping it to the ground.

    Sampled by ROW, ``u = (v - b) / m``, at the bottom row and halfway between it and
    the horizon: both rows see the ground, whatever the slope, and u may fall outside
    the image (the line is infinite). Only an exactly horizontal line (|m| < 1e-9) is
    sampled by column. Returns None for non-finite (m, b).
    """
    if not (math.isfinite(m) and math.isfinite(b)):
        return None
    if abs(m) >= 1e-9:
        bottom = camera.height - 1.0
        vs = np.array([0.5 * (camera.horizon_v() + bottom), bottom])
        return np.column_stack([(vs - b) / m, vs])
    us = np.array([0.0, camera.width - 1.0])
    return np.column_stack([us, np.full(2, b)])


def lane_lookahead(homography: GroundHomography, camera: PinholeCamera, m: float, b: float,
                   lookahead_m: float) -> Optional[XY]:
    """The ground point of image line ``v = m u + b`` at ``lookahead_m`` from base_link_gt.

    The image line maps to a ground line (a homography keeps lines straight); the
    result is where that ground line meets the circle of radius ``lookahead_m``
    around the base_link_gt origin, the forward one of the two. None when the line is
    degenerate, lies entirely at/above the horizon, or does not reach that circle ahead.
    """
    if not (lookahead_m > 0.0 and math.isfinite(lookahead_m)):
        return None
    pts = lane_points_image(camera, m, b)
    if pts is None:
        return None
    ground = homography.pixels_to_ground(pts)
    if not np.all(np.isfinite(ground)):
        return None     # a (nearly horizontal) line at or above the horizon
    p0, p1 = ground[0], ground[1]
    d = p1 - p0
    norm = float(np.hypot(d[0], d[1]))
    if norm < 1e-9:
        return None
    d = d / norm
    if d[0] < 0.0:      # point the direction forward, so the later root is the forward one
        d = -d
    # |p0 + t d|^2 = L^2
    pb = float(p0 @ d)
    disc = pb * pb - (float(p0 @ p0) - lookahead_m ** 2)
    if disc < 0.0:
        return None
    t = -pb + math.sqrt(disc)
    x, y = p0 + t * d
    if x <= 0.0:
        return None
    return float(x), float(y)
