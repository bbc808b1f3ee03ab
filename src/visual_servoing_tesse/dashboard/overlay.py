"""The camera view the page shows: the camera image (the perception node's preview, or the
raw camera topic when no perception node runs) with what perception found drawn on it,
encoded as JPEG. Drawn in the dashboard's own process from the perception topics (the
detector's box and ground point, the lane line, the target)."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Sequence, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography, lane_points_image
from visual_servoing_tesse.preview import encode_jpeg, shrink  # noqa: F401 (the page's too)

RED = (255, 40, 40)
CYAN = (0, 230, 255)
MAGENTA = (255, 0, 255)
YELLOW = (255, 230, 0)


@dataclass
class Overlay:
    box: Optional[Tuple[int, int, int, int]] = None          # u_min, v_min, u_max, v_max [px]
    ground_px: Optional[Tuple[float, float]] = None          # the cone's ground contact [px]
    lane: Optional[Tuple[float, float]] = None               # (m, b): v = m u + b [px]
    target_px: Optional[Tuple[float, float]] = None          # the controller's target [px]

    def scaled(self, s: float) -> Overlay:
        """The same overlay on the image resized by ``s`` (pixel (u, v) -> (s u, s v); the
        lane v = m u + b keeps its slope m and gets s b)."""
        def pt(p):
            return None if p is None else (p[0] * s, p[1] * s)
        return Overlay(
            box=None if self.box is None else tuple(int(round(x * s)) for x in self.box),
            ground_px=pt(self.ground_px),
            lane=None if self.lane is None else (self.lane[0], self.lane[1] * s),
            target_px=pt(self.target_px))


def lane_segment(m: float, b: float, width: int, height: int,
                 top_v: float) -> Optional[Tuple[Tuple[int, int], Tuple[int, int]]]:
    """The part of ``v = m u + b`` between row ``top_v`` and the image bottom."""
    if not (math.isfinite(m) and math.isfinite(b)) or abs(m) < 1e-9:
        return None
    v0, v1 = max(0.0, top_v), height - 1.0
    u0, u1 = (v0 - b) / m, (v1 - b) / m
    pts = np.array([[u0, v0], [u1, v1]])
    if not np.all(np.isfinite(pts)) or np.all(pts[:, 0] < -width) or np.all(pts[:, 0] > 2 * width):
        return None
    pts[:, 0] = np.clip(pts[:, 0], -4 * width, 5 * width)
    return (int(round(pts[0, 0])), int(round(pts[0, 1]))), (int(round(pts[1, 0])),
                                                             int(round(pts[1, 1])))


def draw_overlay(rgb: np.ndarray, ov: Overlay, horizon_v: Optional[float] = None) -> np.ndarray:
    """A copy of the RGB image with the overlay drawn on it (the dot and the cross sized for
    the image's width, never too small to see on a downscaled stream)."""
    out = np.ascontiguousarray(rgb).copy()
    h, w = out.shape[:2]
    dot = max(3, int(round(w / 144.0)))          # 5 px at 720 px wide
    cross = max(10, int(round(w / 40.0)))        # 18 px at 720 px wide
    if ov.lane is not None:
        seg = lane_segment(ov.lane[0], ov.lane[1], w, h, (horizon_v or 0.0) + 2.0)
        if seg is not None:
            cv2.line(out, seg[0], seg[1], MAGENTA, 2, cv2.LINE_AA)
    if ov.box is not None:
        u0, v0, u1, v1 = (int(x) for x in ov.box)
        cv2.rectangle(out, (u0, v0), (u1, v1), RED, 2)
    if ov.ground_px is not None and all(math.isfinite(x) for x in ov.ground_px):
        centre = (int(round(ov.ground_px[0])), int(round(ov.ground_px[1])))
        cv2.circle(out, centre, dot, CYAN, -1)
    if ov.target_px is not None and all(math.isfinite(x) for x in ov.target_px):
        u, v = int(round(ov.target_px[0])), int(round(ov.target_px[1]))
        if -w < u < 2 * w and -h < v < 2 * h:
            cv2.drawMarker(out, (u, v), YELLOW, cv2.MARKER_CROSS, cross, 2)
    return out


def base_to_world(pose: Sequence[float], xy: Sequence[float]) -> Tuple[float, float]:
    """A base_link_gt point -> world, with the car's pose (x, y, yaw)."""
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    return x + c * xy[0] - s * xy[1], y + s * xy[0] + c * xy[1]


def target_pixel(camera: PinholeCamera, xy: Sequence[float]) -> Optional[Tuple[float, float]]:
    """A ground point in base_link_gt -> its pixel (None behind the camera)."""
    uv = camera.project([[float(xy[0]), float(xy[1]), 0.0]])[0]
    return (float(uv[0]), float(uv[1])) if np.all(np.isfinite(uv)) else None


def lane_on_ground(camera: PinholeCamera, homography: GroundHomography, m: float, b: float,
                   near: float = 3.0, far: float = 20.0):
    """The image lane line on the ground (base_link_gt): two points at x = near and far [m]."""
    pts = lane_points_image(camera, m, b)
    if pts is None:
        return None
    g = homography.pixels_to_ground(pts)
    if not np.all(np.isfinite(g)):
        return None
    (x0, y0), (x1, y1) = g[0], g[1]
    if abs(x1 - x0) < 1e-6:
        return None
    slope = (y1 - y0) / (x1 - x0)
    return [(near, y0 + slope * (near - x0)), (far, y0 + slope * (far - x0))]


MATCH_STAMP = 0.3   # [s] a box or lane line is drawn on a frame whose stamp is this close
SHOWN_FOR = 1.0     # [s] and for this long after it arrived (the target too)


def draw_frame(rgb: np.ndarray, size: Tuple[int, int], stamp: float, now: float,
               snap) -> np.ndarray:
    """The frame ``rgb`` of the image stamped ``stamp`` (a camera of ``size`` (width,
    height) pixels, shrunk or not) with ``snap``'s (``state.Snapshot``) sightings of that
    image drawn on it; the target and the horizon only while the adopted camera_info has
    that size."""
    s = rgb.shape[1] / size[0]
    ov = Overlay()
    sight, lane, cone = snap.sighting, snap.lane, snap.cone
    if sight is not None and abs(sight.stamp - stamp) < MATCH_STAMP and \
            now - sight.received < SHOWN_FOR:
        ov.box, ov.ground_px = sight.box, sight.ground_px
    if lane is not None and abs(lane.stamp - stamp) < MATCH_STAMP and \
            now - lane.received < SHOWN_FOR:
        ov.lane = (lane.m, lane.b)
    camera = None if snap.homography is None else snap.homography.camera
    horizon = None
    if camera is not None and (camera.width, camera.height) == tuple(size):
        horizon = camera.horizon_v() * s
        if cone is not None and now - cone.received < SHOWN_FOR:
            ov.target_px = target_pixel(camera, cone.base)
    return draw_overlay(rgb, ov.scaled(s), horizon)
