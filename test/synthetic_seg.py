"""Synthetic TESSE-like seg images for the perception tests (independent of the simulator).

Ground labels come from intersecting each pixel's ray with the ground; the cone
is ray-cast against the truncated-cone solid (not drawn from its projected hull,
so the tests do not share the locator's model). Vectorised numpy, test-only.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.robot import default_robot

ROBOT_CONE = default_robot().cone       # the cone the stack expects (params/robot.yaml)

CONE = (194, 253, 94)
GUARD = (184, 249, 72)
SIDEWALK_X = (189, 233, 83)
LANE = (22, 20, 182)
CROSSWALK = (13, 18, 230)
HOOD = (222, 210, 168)
ROAD = (151, 90, 180)
SKY = (255, 255, 255)


@dataclass
class Lane:
    """Centre marker starting at (0, y0) heading +x; curves left for radius > 0, right < 0."""
    y0: float = 0.0            # [m]
    radius: float = math.inf   # [m]
    double: bool = False
    dashed: bool = False
    width: float = 0.12        # [m] one painted stripe
    separation: float = 0.30   # [m] between the stripes' centres of a double line
    dash: float = 3.0          # [m]
    gap: float = 6.0           # [m]
    dash_phase: float = 0.0    # [m]

    def offset_and_s(self, x: np.ndarray, y: np.ndarray):
        """Signed lateral offset from the centre curve (left +) and arc length along it."""
        if math.isinf(self.radius):
            return y - self.y0, x
        c = np.array([0.0, self.y0 + self.radius])
        rx, ry = x - c[0], y - c[1]
        dist = np.hypot(rx, ry)
        off = abs(self.radius) - dist
        if self.radius < 0:
            off = -off
        ang = np.arctan2(rx, -ry if self.radius > 0 else ry)
        return off, abs(self.radius) * ang

    def center_point(self, s: float) -> Tuple[float, float]:
        if math.isinf(self.radius):
            return s, self.y0
        ang = s / self.radius
        return self.radius * math.sin(ang), self.y0 + self.radius * (1 - math.cos(ang))

    def point_at_range(self, dist: float) -> Tuple[float, float]:
        """The centre-curve point at Euclidean distance ``dist`` from the origin (forward)."""
        lo, hi = 0.0, 3.0 * dist + 10.0
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            x, y = self.center_point(mid)
            if math.hypot(x, y) < dist:
                lo = mid
            else:
                hi = mid
        return self.center_point(0.5 * (lo + hi))

    def paint(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        off, s = self.offset_and_s(x, y)
        if self.double:
            on = np.abs(np.abs(off) - self.separation / 2) <= self.width / 2
        else:
            on = np.abs(off) <= self.width / 2
        if self.dashed:
            on &= np.mod(s + self.dash_phase, self.dash + self.gap) < self.dash
        return on & (s > -5.0)


def ground_xy(camera: PinholeCamera):
    """Per-pixel ground (x, y) [m] (NaN at/above the horizon), arrays of shape (H, W)."""
    v, u = np.mgrid[0:camera.height, 0:camera.width].astype(float)
    pts = camera.intersect_plane(np.column_stack([u.ravel(), v.ravel()]))
    return pts[:, 0].reshape(u.shape), pts[:, 1].reshape(u.shape)


def cone_mask(camera: PinholeCamera, x0: float, y0: float, h: float = ROBOT_CONE.height,
              r_base: float = ROBOT_CONE.r_base, r_top: float = ROBOT_CONE.r_top) -> np.ndarray:
    """Bool (H, W): pixel centres whose ray hits the truncated cone at (x0, y0) (default:
    robot.yaml's cone)."""
    mask = np.zeros((camera.height, camera.width), bool)
    # Candidate window: projections of a bounding box of the solid, plus a margin.
    corners = np.array([[x0 + dx, y0 + dy, z] for dx in (-r_base, r_base)
                        for dy in (-r_base, r_base) for z in (0.0, h)])
    uv = camera.project(corners)
    if not np.all(np.isfinite(uv)):
        return mask
    u0 = max(0, int(math.floor(uv[:, 0].min())) - 2)
    u1 = min(camera.width - 1, int(math.ceil(uv[:, 0].max())) + 2)
    v0 = max(0, int(math.floor(uv[:, 1].min())) - 2)
    v1 = min(camera.height - 1, int(math.ceil(uv[:, 1].max())) + 2)
    if u0 > u1 or v0 > v1:
        return mask
    vv, uu = np.mgrid[v0:v1 + 1, u0:u1 + 1].astype(float)
    rays = camera.rays_base(np.column_stack([uu.ravel(), vv.ravel()]))
    c = camera.center_base
    dz = rays[:, 2]
    ok = dz < -1e-12
    # t range where 0 <= z <= h (the ray goes down).
    with np.errstate(divide="ignore", invalid="ignore"):
        t_top = (h - c[2]) / dz
        t_bot = (0.0 - c[2]) / dz
    lo, hi = np.where(ok, t_top, 0.0), np.where(ok, t_bot, 0.0)

    def gap(t):   # radial distance minus the radius at that height: convex in t
        px = c[0] + t * rays[:, 0] - x0
        py = c[1] + t * rays[:, 1] - y0
        z = c[2] + t * dz
        return np.hypot(px, py) - (r_base - (r_base - r_top) * z / h)

    for _ in range(60):   # ternary search of the convex gap on [lo, hi]
        m1 = lo + (hi - lo) / 3
        m2 = hi - (hi - lo) / 3
        left = gap(m1) < gap(m2)
        hi = np.where(left, m2, hi)
        lo = np.where(left, lo, m1)
    hit = ok & (gap(0.5 * (lo + hi)) <= 0.0)
    mask[v0:v1 + 1, u0:u1 + 1] = hit.reshape(uu.shape)
    return mask


def render(camera: PinholeCamera, cone: Optional[Tuple[float, float]] = None,
           lane: Optional[Lane] = None, hood_fraction: float = 0.19,
           crosswalk: Optional[Tuple[float, float]] = None, lookalikes: bool = False,
           specks: int = 0, seed: int = 0) -> np.ndarray:
    """An RGB seg image: sky, road, optional lane, crosswalk (x range), look-alikes, cone, hood."""
    img = np.empty((camera.height, camera.width, 3), np.uint8)
    img[:] = SKY
    gx, gy = ground_xy(camera)
    ground = np.isfinite(gx)
    img[ground] = ROAD
    if lookalikes:
        # A sidewalk patch beside the road, and a guard rail above the horizon.
        patch = ground & (gy > 3.0) & (gy < 5.0) & (gx > 6) & (gx < 12)
        img[patch] = SIDEWALK_X
        hv = int(camera.horizon_v())
        img[max(0, hv - 20):hv - 5, : camera.width // 3] = GUARD
        img[hv + 2:hv + 6, camera.width // 2:] = GUARD
    if crosswalk is not None:
        stripes = ground & (gx > crosswalk[0]) & (gx < crosswalk[1]) & (
            np.mod(gy, 1.0) < 0.5) & (np.abs(gy) < 6)
        img[stripes] = CROSSWALK
    if lane is not None:
        with np.errstate(invalid="ignore"):
            paint = ground & lane.paint(np.where(ground, gx, 0), np.where(ground, gy, 0))
        img[paint] = LANE
    if specks:
        rng = np.random.default_rng(seed)
        us = rng.integers(0, camera.width, specks)
        vs = rng.integers(0, camera.height, specks)
        img[vs, us] = CONE
    if cone is not None:
        img[cone_mask(camera, *cone)] = CONE
    hood_v = int(round(camera.height * (1.0 - hood_fraction)))
    img[hood_v:] = HOOD
    return img
