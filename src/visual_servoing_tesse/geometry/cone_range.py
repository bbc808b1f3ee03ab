"""Where the cone stands, from its box in the seg image: far (base seen) and close (base hidden).

The cone is a truncated cone standing on the ground: height ``h``, base radius
``r_base``, top radius ``r_top``. With the camera level each box edge is a function of
the cone centre (x0, y0) in base_link_gt (depth X = x0 - camera x, bearings from the
camera); with the camera above the cone's top (so for the robot.yaml camera and cone):

* bottom edge: the base circle's nearest point, depth X - r_base, on the ground;
* top edge: the top circle's farthest point, depth X + r_top, at height h;
* left/right edges: the rays tangent to the base circle (u does not depend on height).

The model (the projected silhouette's box) holds for any cone, also one taller than
the camera (its top above the horizon): only the closed-form first guess from the top
edge needs the top below the camera, and is skipped otherwise.

When the hood (or the image bottom) hides the base, the visible part is the
cone's image clipped at the occlusion row, and its left/right edges come from the
clipped silhouette. ``ConeLocator.locate`` starts from the course's estimate (the
box's bottom centre through the ground homography, moved back by ``r_base`` to the
centre) or, with the base hidden, from the top edge's depth, then refines (x0, y0)
by Gauss-Newton so the model's box edges match every edge the image really shows.
Edges on the image border or hood carry no information and are left out.

Pixel edges: a box edge of inclusive pixel index ``k`` is taken at ``k +- edge_offset_px``.
The default 0.5 is the boundary between the last cone pixel and the first other one,
right for a renderer that fills the pixels whose centres are inside (GPUs, TESSE); a
rasteriser that also fills every pixel an edge touches draws solids half a pixel
fatter on each side, and 0.0 matches it; anti-aliased edges seen through an exact-color
mask about 1.0. ``geometry.cone_size`` learns it from the full views.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography
from visual_servoing_tesse.robot import ConeDims, default_robot

XY = Tuple[float, float]


def _clip_below(poly: np.ndarray, v_occ: float) -> np.ndarray:
    """Part of convex polygon ``poly`` (N, 2) with v <= v_occ (Sutherland-Hodgman, one edge),
    vectorised: each vertex inside is kept, and each edge that crosses the row adds its
    crossing right after its first vertex."""
    a = np.asarray(poly, dtype=float).reshape(-1, 2)
    b = np.roll(a, -1, axis=0)
    a_in, b_in = a[:, 1] <= v_occ, b[:, 1] <= v_occ
    cross = a_in != b_in
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (v_occ - a[cross, 1]) / (b[cross, 1] - a[cross, 1])
    hits = a[cross] + t[:, None] * (b[cross] - a[cross])
    # the output in the loop's order: per vertex i, a_i (if inside), then edge i's crossing
    slots = np.empty((len(a), 2, 2))
    slots[:, 0] = a
    slots[cross, 1] = hits
    keep = np.column_stack([a_in, cross]).ravel()
    return slots.reshape(-1, 2)[keep]


class ConeLocator:
    """``locate(detection) -> (x, y)``: the cone's centre on the ground, base_link_gt [m]."""

    def __init__(self, camera: PinholeCamera, dims: Optional[ConeDims] = None,
                 hood_v: Optional[float] = None, refine: bool = True,
                 homography: Optional[GroundHomography] = None, circle_points: int = 96,
                 edge_offset_px: float = 0.5):
        self.camera = camera
        self.dims = dims if dims is not None else default_robot().cone   # robot.yaml's prior
        self.hood_v = hood_v
        self.refine = refine
        self.edge_offset_px = float(edge_offset_px)
        self.homography = homography or GroundHomography(camera)
        phi = np.linspace(0.0, 2.0 * math.pi, circle_points, endpoint=False)
        self._circle = np.column_stack([np.cos(phi), np.sin(phi)])

    # --- the model -------------------------------------------------------------------------
    def with_dims(self, dims: ConeDims, edge_offset_px: Optional[float] = None) -> ConeLocator:
        """The same locator for a cone of another size (a learned one), and another edge
        offset when given (a learned one)."""
        e = self.edge_offset_px if edge_offset_px is None else edge_offset_px
        return ConeLocator(self.camera, dims, hood_v=self.hood_v, refine=self.refine,
                           homography=self.homography, circle_points=len(self._circle),
                           edge_offset_px=e)

    def silhouette(self, x0: float, y0: float, dims: Optional[ConeDims] = None) -> np.ndarray:
        """Convex polygon (N, 2) [px] of the cone standing at (x0, y0), unoccluded."""
        d = dims or self.dims
        n, c = len(self._circle), self._circle
        rim = np.zeros((2 * n, 3))          # the base circle, then the top circle
        rim[:n, 0] = x0 + d.r_base * c[:, 0]
        rim[:n, 1] = y0 + d.r_base * c[:, 1]
        rim[n:, 0] = x0 + d.r_top * c[:, 0]
        rim[n:, 1] = y0 + d.r_top * c[:, 1]
        rim[n:, 2] = d.height
        uv = self.camera.project(rim)
        hull = cv2.convexHull(uv.astype(np.float32)).reshape(-1, 2)
        return hull.astype(np.float64)

    def predicted_edges(self, x0: float, y0: float, v_occ: Optional[float] = None,
                        dims: Optional[ConeDims] = None) -> Optional[np.ndarray]:
        """(left, top, right, bottom) edges [px] of the cone's image, clipped at row ``v_occ``."""
        poly = self.silhouette(x0, y0, dims)
        if not np.all(np.isfinite(poly)):
            return None
        if v_occ is not None:
            poly = _clip_below(poly, v_occ)
            if len(poly) < 3:
                return None
        return np.array([poly[:, 0].min(), poly[:, 1].min(), poly[:, 0].max(), poly[:, 1].max()])

    # --- estimates -------------------------------------------------------------------------
    def from_ground_contact(self, bottom_center_px) -> Optional[XY]:
        """The course's way: the box's bottom centre through the homography, then back by r_base.

        The bottom edge is the base circle's nearest point (depth X - r_base), so the
        centre lies on the same bearing, r_base deeper.
        """
        contact = self.homography.pixel_to_ground(bottom_center_px)
        if contact is None:
            return None
        cam = self.camera.center_base[:2]
        rel = np.asarray(contact) - cam
        depth = rel[0]
        if depth <= 1e-6:
            return None
        x, y = cam + rel * (depth + self.dims.r_base) / depth
        return float(x), float(y)

    def from_top_edge(self, top_edge_v: float, center_u: float) -> Optional[XY]:
        """Depth from the top circle's far point (height h); bearing from the box's centre."""
        cam = self.camera
        k = cam.k
        dv = top_edge_v - k[1, 2]
        if dv <= 1e-6 or cam.mount.z <= self.dims.height:
            return None     # the top at/above the horizon: no depth from it
        depth_far = k[1, 1] * (cam.mount.z - self.dims.height) / dv
        depth = depth_far - self.dims.r_top
        if depth <= self.dims.r_base:
            return None
        lateral = -(center_u - k[0, 2]) * depth / k[0, 0]
        return float(cam.mount.x + depth), float(cam.mount.y + lateral)

    def from_width(self, left_edge_u: float, right_edge_u: float) -> Optional[XY]:
        """Rough: depth from the box width as the base diameter (when top and bottom are cut)."""
        k = self.camera.k
        width = right_edge_u - left_edge_u
        if width <= 1e-6:
            return None
        depth = k[0, 0] * 2.0 * self.dims.r_base / width
        lateral = -(0.5 * (left_edge_u + right_edge_u) - k[0, 2]) * depth / k[0, 0]
        return float(self.camera.mount.x + depth), float(self.camera.mount.y + lateral)

    def locate(self, det) -> Optional[XY]:
        """The cone's centre (x, y) [m] in base_link_gt from a ``ConeDetection``, or None."""
        width, height = det.image_size
        if (width, height) != (self.camera.width, self.camera.height):
            raise ValueError(f"detection on a {width}x{height} image, camera is "
                             f"{self.camera.width}x{self.camera.height}")
        u_min, v_min, u_max, v_max = det.bbox
        e = self.edge_offset_px
        edges = np.array([u_min - e, v_min - e, u_max + e, v_max + e])
        hidden_base = det.touches_bottom or (
            self.hood_v is not None and v_max + e >= self.hood_v - 1.0)
        use = np.array([not det.touches_left, not det.touches_top,
                        not det.touches_right, not hidden_base])
        # The hood is painted over the cone pixel-exactly: it starts right below v_max.
        v_occ = v_max + 0.5 if hidden_base else None

        guess = None
        if not hidden_base:
            guess = self.from_ground_contact((0.5 * (edges[0] + edges[2]), edges[3]))
        if guess is None and use[1]:
            guess = self.from_top_edge(edges[1], 0.5 * (edges[0] + edges[2]))
        if guess is None:
            guess = self.from_width(edges[0], edges[2])
        if guess is None or not self.refine or use.sum() < 2:
            return guess
        return self._refine(np.array(guess), edges, use, v_occ)

    def _refine(self, x: np.ndarray, edges: np.ndarray, use: np.ndarray,
                v_occ: Optional[float], iterations: int = 12) -> Optional[XY]:
        """Gauss-Newton on (x0, y0): model box edges = observed box edges (those in ``use``)."""
        step = 1e-4   # [m] for the numeric Jacobian
        x_min = self.camera.mount.x + self.dims.r_base + 0.05
        for _ in range(iterations):
            pred = self.predicted_edges(x[0], x[1], v_occ)
            if pred is None:
                return None
            r = (pred - edges)[use]
            jac = np.empty((int(use.sum()), 2))
            for j in range(2):
                xp = x.copy()
                xp[j] += step
                pj = self.predicted_edges(xp[0], xp[1], v_occ)
                if pj is None:
                    return None
                jac[:, j] = (pj - pred)[use] / step
            dx = np.linalg.lstsq(jac, -r, rcond=None)[0]
            # Damp: never move more than half the current depth in one step.
            depth = x[0] - self.camera.mount.x
            scale = min(1.0, 0.5 * depth / max(1e-9, float(np.hypot(*dx))))
            x = x + scale * dx
            x[0] = max(x[0], x_min)
            if float(np.hypot(*dx)) < 1e-6:
                break
        if not np.all(np.isfinite(x)):
            return None
        return float(x[0]), float(x[1])


class ContactCarry:
    """The cone's place from its ground contact, measured while the base was in view and
    carried in the odometry frame to where the hood hides it: a check on the place the
    cone's top and width give there (which rests on the cone's height).

    ``observe(pose, xy, depth)`` takes one view's ground-contact centre (``from_ground_contact``,
    base_link_gt) at the car's ``pose`` (odometry) and the camera depth [m] of the base's
    nearest point; ``place(pose)`` is the inverse-variance mean of the last ``window``
    views in the car's frame at ``pose`` with its sigma, each view's sigma its range for
    ``edge_sigma_px`` of the bottom edge (``depth^2 / (fy * camera height)``: 45 mm at 4.5 m
    on the 720x480 / 60 deg camera at 1.03 m). ``check(pose, xy)`` compares a hidden-base
    place with it: (range difference [m], in sigmas)."""

    def __init__(self, camera: PinholeCamera, window: int = 30, edge_sigma_px: float = 1.0):
        self.camera = camera
        self.window = window
        self.edge_sigma_px = edge_sigma_px
        self._points: list = []     # (world x, world y, sigma [m])

    def observe(self, pose, xy: XY, depth: float) -> None:
        if not (depth > 0.0 and all(math.isfinite(v) for v in xy)):
            return
        sigma = self.edge_sigma_px * depth ** 2 / (self.camera.k[1, 1] * self.camera.mount.z)
        wx, wy = pose.point_to_world(*xy)
        self._points = (self._points + [(wx, wy, sigma)])[-self.window:]

    @property
    def views(self) -> int:
        return len(self._points)

    def place(self, pose) -> Optional[Tuple[float, float, float]]:
        """(x, y, sigma) [m] of the carried contact in the frame of ``pose``, or None."""
        if not self._points:
            return None
        p = np.array(self._points)
        w = 1.0 / p[:, 2] ** 2
        wx, wy = float(np.sum(w * p[:, 0]) / w.sum()), float(np.sum(w * p[:, 1]) / w.sum())
        x, y = pose.point_to_base(wx, wy)
        return x, y, float(1.0 / math.sqrt(w.sum()))

    def check(self, pose, xy: XY) -> Optional[Tuple[float, float]]:
        """(range of ``xy`` - the carried contact's range [m], that in the carried sigmas)."""
        carried = self.place(pose)
        if carried is None:
            return None
        diff = math.hypot(*xy) - math.hypot(carried[0], carried[1])
        return diff, diff / max(carried[2], 1e-9)
