"""Synthetic color frames of a road for the lane paint tests (independent of the simulator).

Drawn on the ground plane through each pixel's ray (2x supersampled, then averaged, so
edges are blended as in a real camera): grey noisy asphalt with darker patches, worn
dashed (or solid, or double) white or yellow centre paint from ``synthetic_seg.Lane``,
white crosswalk stripes (0.5 m wide, 1.1 m apart, along the road), light concrete
kerbs and sidewalks, a sky gradient, the hood; an exposure factor, an optional shadow
on the ground and sensor noise. Vectorised numpy, test-only, deterministic per seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import cv2
import numpy as np
import synthetic_seg as ss

from visual_servoing_tesse.geometry.camera import PinholeCamera

ASPHALT = 92.0
YELLOW = (222, 176, 38)
WHITE = (228, 228, 222)
KERB = (178, 176, 170)
SIDEWALK = (150, 146, 140)
HOOD = (205, 196, 160)


@dataclass
class Scene:
    lane: Optional[ss.Lane] = None
    paint: str = "yellow"                                   # or "white"
    wear: float = 0.25                                      # fraction of the paint worn off
    crosswalk: Optional[Tuple[float, float]] = None         # x range [m] of its stripes
    kerb_y: Tuple[float, ...] = (-3.5, 3.5)                 # road edges [m] (y, base_link_gt)
    exposure: float = 1.0
    shadow: Optional[Tuple[float, float, float, float]] = None   # x0, x1, y0, y1 [m]: dark
    shadow_gain: float = 0.4
    noise: float = 3.0                                      # [DN] sensor noise sigma
    hood_fraction: float = 0.19
    seed: int = 0


def _value_noise(rng, x, y, cell: float, amp: float) -> np.ndarray:
    """Smooth random field on the ground: bilinear interpolation of a random grid."""
    gx, gy = np.floor(x / cell), np.floor(y / cell)
    fx, fy = x / cell - gx, y / cell - gy
    table = rng.standard_normal((257, 257))
    ix = (gx.astype(np.int64) % 256)
    iy = (gy.astype(np.int64) % 256)
    a, b = table[ix, iy], table[ix + 1, iy]
    c, d = table[ix, iy + 1], table[ix + 1, iy + 1]
    return amp * ((a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy)


def render(camera: PinholeCamera, scene: Scene) -> np.ndarray:
    """(H, W, 3) uint8 rgb8 frame of ``scene`` seen by ``camera``."""
    rng = np.random.default_rng(scene.seed)
    big = PinholeCamera(camera.k.copy(), camera.width * 2, camera.height * 2, camera.mount)
    big.k[:2, :] *= 2.0
    big.k[:2, 2] += 0.5
    big = PinholeCamera(big.k, big.width, big.height, camera.mount)
    gx, gy = ss.ground_xy(big)
    ground = np.isfinite(gx)
    x, y = np.where(ground, gx, 0.0), np.where(ground, gy, 0.0)
    img = np.zeros(gx.shape + (3,), np.float32)
    # Sky: a vertical gradient, light blue.
    v = np.arange(big.height, dtype=np.float32)[:, None] / big.height
    sky = np.stack([150 + 60 * v, 185 + 40 * v, 235 + 0 * v], axis=-1)
    img[:] = np.broadcast_to(sky, img.shape)
    # Ground: asphalt with texture and darker patches; kerbs and sidewalks outside.
    tex = ASPHALT + _value_noise(rng, x, y, 0.05, 6.0) + _value_noise(rng, x, y, 1.5, 5.0)
    patches = _value_noise(rng, x + 100.0, y, 2.5, 1.0) > 0.9
    tex = np.where(patches, tex * 0.8, tex)
    for c in range(3):
        img[..., c] = np.where(ground, tex, img[..., c])
    lo, hi = min(scene.kerb_y), max(scene.kerb_y)
    kerb = ground & (((y < lo) & (y >= lo - 0.3)) | ((y > hi) & (y <= hi + 0.3)))
    walk = ground & ((y < lo - 0.3) | (y > hi + 0.3))
    img[walk] = SIDEWALK
    img[kerb] = KERB
    worn = _value_noise(rng, x, y * 4.0, 0.15, 1.0) < (scene.wear - 0.5) * 2.0
    if scene.crosswalk is not None:
        x0, x1 = scene.crosswalk
        d = y - (lo + 0.3)
        stripes = ground & (x > x0) & (x < x1) & (np.mod(d, 1.1) < 0.5) & (y < hi - 0.3) & (d > 0)
        img[stripes & ~worn] = WHITE
    if scene.lane is not None:
        paint = ground & scene.lane.paint(x, y) & ~worn
        img[paint] = YELLOW if scene.paint == "yellow" else WHITE
    if scene.shadow is not None:
        x0, x1, y0, y1 = scene.shadow
        dark = ground & (x > x0) & (x < x1) & (y > y0) & (y < y1)
        img[dark] *= scene.shadow_gain
    hood_v = int(round(big.height * (1.0 - scene.hood_fraction)))
    shade = np.linspace(1.0, 0.7, big.height - hood_v, dtype=np.float32)[:, None, None]
    img[hood_v:] = np.array(HOOD, np.float32) * shade
    img *= scene.exposure
    small = cv2.resize(img, (camera.width, camera.height), interpolation=cv2.INTER_AREA)
    small += rng.normal(0.0, scene.noise, small.shape).astype(np.float32)
    return np.clip(small, 0, 255).astype(np.uint8)


def lane_offset_at(lane: ss.Lane, point) -> float:
    """|lateral offset| [m] of a ground point from the lane's centre curve."""
    off, _ = lane.offset_and_s(np.array([point[0]]), np.array([point[1]]))
    return abs(float(off[0]))


HALF_PI = math.pi / 2
