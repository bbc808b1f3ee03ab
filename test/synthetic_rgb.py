"""Synthetic color-camera frames for the color cone detector's tests (independent of the
simulator's RGB renderer): noisy grey asphalt, a sky, an orange cone (ray-cast as in
synthetic_seg) with a white reflective band and a shaded side, a hood whose top edge is the
curve ``y_n = hood_top + hood_curve * x_n**2``, optional orange distractors. Test-only."""
from __future__ import annotations

from typing import Optional, Tuple

import numpy as np

from synthetic_seg import cone_mask, ground_xy
from visual_servoing_tesse.geometry.camera import PinholeCamera

ORANGE = np.array((255, 100, 10), float)    # RGB, fluorescent cone orange (lit face)
HOOD_TOP, HOOD_CURVE = 0.3592, 0.061        # the simulator's default hood


def hood_mask(camera: PinholeCamera, top: float = HOOD_TOP, curve: float = HOOD_CURVE):
    k = camera.k
    v, u = np.mgrid[0:camera.height, 0:camera.width].astype(float)
    xn, yn = (u - k[0, 2]) / k[0, 0], (v - k[1, 2]) / k[1, 1]
    return yn >= top + curve * xn ** 2


def render(camera: PinholeCamera, cone: Optional[Tuple[float, float]] = None,
           brightness: float = 1.0, sign: bool = False, hood: bool = True,
           seed: int = 0) -> np.ndarray:
    """An rgb8 frame; ``cone`` = (x, y) [m] of the cone's centre in base_link_gt."""
    rng = np.random.default_rng(seed)
    h, w = camera.height, camera.width
    img = np.empty((h, w, 3), float)
    rows = np.linspace(0.0, 1.0, h)[:, None, None]
    img[:] = (120 + 60 * rows) * np.array([0.55, 0.7, 1.0])        # sky gradient
    gx, _ = ground_xy(camera)
    ground = np.isfinite(gx)
    img[ground] = 95 + rng.normal(0, 8, (int(ground.sum()), 1))     # asphalt
    if sign:    # an orange board above the horizon: no cone
        hv = int(camera.horizon_v())
        img[max(0, hv - 60):hv - 20, w // 8:w // 8 + 25] = ORANGE
    if cone is not None:
        m = cone_mask(camera, *cone)
        vs, us = np.nonzero(m)
        if len(vs):
            top, bottom = vs.min(), vs.max()
            rel = (vs - top) / max(1, bottom - top)
            mid = 0.5 * (us.min() + us.max())
            shade = np.where(us > mid, 0.55, 1.0)[:, None]           # shaded right side
            color = ORANGE * shade
            band = (rel > 0.35) & (rel < 0.5)
            color[band] = 235 * shade[band]                          # white band
            img[vs, us] = color
    if hood:
        img[hood_mask(camera)] = (40, 42, 48)
    img = img * brightness + rng.normal(0, 2.0, img.shape)
    return np.clip(img, 0, 255).astype(np.uint8)
