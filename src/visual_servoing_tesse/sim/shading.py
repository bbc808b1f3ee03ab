"""Surface geometry for the RGB camera's shading: where a pixel's ray meets the cone, and
which building wall a pixel shows.

The label image says *what* a pixel shows; the shading needs *where on it*: the cone's
height there (its white bands) and its surface normal (sun shading), or the wall (each wall
of a building faces its own way, so each gets its own share of the sun).
"""
from __future__ import annotations

import math
from typing import Sequence, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.sim.scene import L_BUILDING, Solid

#: [m] walls are cut at this distance in front of the camera (as the label renderer's solids)
NEAR = 0.05
#: at most this many walls are drawn per frame (the nearest; ids are uint8, 0 = none)
MAX_WALLS = 254


def cone_hits(rays: np.ndarray, center: np.ndarray, axis_xy: np.ndarray, height: float,
              r_base: float, r_top: float) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Where rays from ``center`` (3,) along unit ``rays`` (N, 3) meet a truncated cone
    standing on the ground (z = 0) at ``axis_xy`` (all in one frame, z up).

    Returns (z (N,) height of the hit [m], normal (N, 3) unit, cap (N,) bool: the top disk).
    Rays that miss (pixels at the rasterised silhouette's edge) take their closest approach
    to the axis, so every cone pixel gets a sensible height and a side normal.
    """
    d = np.asarray(rays, float)
    c = np.asarray(center, float)
    o = c[:2] - np.asarray(axis_xy, float)
    k = (r_top - r_base) / height                 # radius change per metre of height
    rc = r_base + k * c[2]                        # the (extended) radius at the camera height
    # |o + t d_xy| = r_base + k (c_z + t d_z): a quadratic in t.
    qa = d[:, 0] ** 2 + d[:, 1] ** 2 - (k * d[:, 2]) ** 2
    qb = 2.0 * (d[:, :2] @ o - k * d[:, 2] * rc)
    qc = float(o @ o) - rc ** 2
    sq = np.sqrt(np.maximum(qb ** 2 - 4.0 * qa * qc, 0.0))
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (-qb - sq) / (2.0 * qa)
        t2 = (-qb + sq) / (2.0 * qa)
        z1, z2 = c[2] + t1 * d[:, 2], c[2] + t2 * d[:, 2]
        ok1 = (t1 > 0) & (z1 >= 0) & (z1 <= height)
        ok2 = (t2 > 0) & (z2 >= 0) & (z2 <= height)
        t0 = -(d[:, :2] @ o) / np.maximum(d[:, 0] ** 2 + d[:, 1] ** 2, 1e-12)
        t = np.where(ok1, t1, np.where(ok2, t2, t0))
        tcap = (height - c[2]) / d[:, 2]
    pc = o + tcap[:, None] * d[:, :2]
    cap = (tcap > 0) & (np.einsum("ij,ij->i", pc, pc) <= r_top ** 2) & ~(ok1 & (t1 < tcap))
    t = np.where(cap, tcap, t)
    pt = c + t[:, None] * d
    z = np.clip(pt[:, 2], 0.0, height)
    rel = pt[:, :2] - axis_xy
    rel /= np.maximum(np.linalg.norm(rel, axis=1, keepdims=True), 1e-9)
    slope = (r_base - r_top) / height            # outward tilt of the side's normal
    normal = np.column_stack([rel, np.full(len(rel), slope)]) / math.hypot(1.0, slope)
    normal[cap] = (0.0, 0.0, 1.0)
    return z, normal, cap


class BuildingWalls:
    """The four walls of every box-shaped building: world quads, outward normals, a colour
    per building (from ``colours``, drawn by a fixed seed) and each wall's irradiance."""

    def __init__(self, solids: Sequence[Solid], colours: Sequence[Tuple[int, int, int]],
                 sun_direction: np.ndarray, ambient: float, bounce: float, sun: float,
                 seed: int = 1234):
        rng = np.random.default_rng(seed)
        quads, normals, albedo = [], [], []
        for solid in solids:
            if solid.label != L_BUILDING or len(solid.vertices) != 8:
                continue
            v = solid.vertices
            colour = colours[int(rng.integers(len(colours)))]
            centre = v[:4, :2].mean(axis=0)
            for i in range(4):
                j = (i + 1) % 4
                quads.append(v[[i, j, j + 4, i + 4]])
                n = 0.5 * (v[i, :2] + v[j, :2]) - centre
                normals.append(np.array([n[0], n[1], 0.0]) / max(math.hypot(*n), 1e-9))
                albedo.append(colour)
        self.quads = np.array(quads, float).reshape(-1, 4, 3)
        self.normals = np.array(normals, float).reshape(-1, 3)
        self.centres = self.quads.mean(axis=1)
        self.albedo = np.array(albedo, np.uint8).reshape(-1, 3)
        lit = np.maximum(self.normals @ np.asarray(sun_direction, float), 0.0)
        sky_view = 0.5                                   # [-] of the sky a wall sees
        self.irradiance = (sky_view * ambient + bounce + sun * lit).astype(np.float32)

    def __len__(self) -> int:
        return len(self.quads)

    def draw(self, world_to_optical: np.ndarray, k: np.ndarray, width: int, height: int,
             camera_xy: np.ndarray, ids: np.ndarray) -> np.ndarray:
        """Fill ``ids`` (H, W) uint8 with 1 + the index (into the returned array) of the wall
        each pixel shows (far to near), 0 elsewhere; returns the drawn walls' indices."""
        ids.fill(0)
        if not len(self):
            return np.zeros(0, np.intp)
        facing = np.einsum("ij,ij->i", camera_xy - self.centres[:, :2], self.normals[:, :2]) > 0
        m = world_to_optical
        cam = self.quads @ m[:, :3].T + m[:, 3]                    # (N, 4, 3) optical
        x, y, z = cam[..., 0], cam[..., 1], cam[..., 2]
        fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
        inside = ((z.max(axis=1) > NEAR)
                  & ~((fx * x + (cx + 1.0) * z).max(axis=1) < 0)
                  & ~((fx * x - (width - cx) * z).min(axis=1) > 0)
                  & ~((fy * y + (cy + 1.0) * z).max(axis=1) < 0)
                  & ~((fy * y - (height - cy) * z).min(axis=1) > 0))
        shown = np.nonzero(facing & inside)[0]
        if not len(shown):
            return shown
        dist = np.einsum("ij,ij->i", cam[shown].mean(axis=1), cam[shown].mean(axis=1))
        shown = shown[np.argsort(-dist, kind="stable")][-MAX_WALLS:]     # far to near
        for n, i in enumerate(shown.tolist(), start=1):
            q = cam[i]
            if q[:, 2].min() < NEAR:
                q = clip_near(q, NEAR)
            uv = np.stack([fx * q[:, 0] / q[:, 2] + cx, fy * q[:, 1] / q[:, 2] + cy], axis=1)
            uv = np.clip(uv, -4.0 * width, 4.0 * width)
            cv2.fillConvexPoly(ids, np.round(uv * 16).astype(np.int32), n, cv2.LINE_8, 4)
        return shown


def clip_near(cam: np.ndarray, near: float) -> np.ndarray:
    """A convex polygon (K, 3) in the optical frame cut to z >= near (Sutherland-Hodgman)."""
    out = []
    n = len(cam)
    for i in range(n):
        a, b = cam[i], cam[(i + 1) % n]
        ina, inb = a[2] >= near, b[2] >= near
        if ina:
            out.append(a)
        if ina != inb:
            t = (near - a[2]) / (b[2] - a[2])
            out.append(a + t * (b - a))
    return np.array(out)
