"""Semantic-segmentation renderer: a World and a car pose -> TESSE-like seg-cam image.

Every pixel gets its label's exact color (no anti-aliasing). The camera is rigid on
the car and the ground is flat, so what does not depend on the pose is computed
once in ``Renderer.__init__``:

* each pixel below the horizon and above the hood has a fixed ground point in
  base_link_gt (the pinhole ray met with z = 0; ``PinholeCamera.intersect_plane``);
* the hood mask (label ``body``: a curved silhouette over the bottom ~19% rows);
* the sky (white) above the horizon.

Per frame (``render_labels``): the ground points are moved by the pose and looked up
in the world raster (one gather), then the solids (cone, guard rails, poles,
buildings) are projected, clipped at a near plane and filled far-to-near as convex
polygons, then the hood is laid over. ``render`` maps label indices to colors with
one lookup table. Use ``PinholeCamera`` for any projection so the renderer and the
perception agree.

Solids are filled as a GPU (and TESSE/Unity) rasterises: a pixel takes a solid's
label iff its centre lies inside the solid's projection. The scanline fill that does it
is ``sim/raster.py``; ``Renderer._front_fills`` is its batched form for all the solids
in front of the camera at once.

Other renderers draw edges otherwise, and perception must not depend on which
(``CameraParams.edges``, sim.yaml ``camera/edges``):

* ``centre`` (the default): the pixel-centre rule above; every pixel one exact label color.
* ``inclusive``: every pixel a solid's projection touches takes its label (a rasteriser
  that fills a polygon's boundary pixels: solids half a pixel fatter on every side). The
  pixel squares that touch a convex polygon are those whose centres lie in the polygon
  grown by the pixel square (its Minkowski sum: the hull of the vertices moved to the
  square's four corners), so it is the centre rule on that grown polygon. Exact colors.
* ``antialiased``: each pixel the mean color of ``AA_SAMPLES`` x ``AA_SAMPLES``
  pixel-centre samples (a supersampled render box-filtered down): edge pixels blend a
  solid's color with what is behind it (the ground's label edges and the hood's too),
  the rest stays exact. ``render_labels`` gives the pixel-centre labels.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

import cv2
import numpy as np

from visual_servoing_tesse import config
from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.labels import UNLABELED_RGB, LabelMap
from visual_servoing_tesse.sim.raster import (CENTRE_EPS, downward_edges, face_witnesses,
                                              fill_convex, grow_by_pixel, paint, span_fills)
from visual_servoing_tesse.sim.scene import L_HOOD, L_SKY, LABEL_NAMES, World, as_pose

ENCODINGS = ("rgb8", "bgr8")
#: CameraParams.edges values (see the module's docstring)
EDGE_MODES = ("centre", "inclusive", "antialiased")
#: samples per pixel side of the ``antialiased`` edges
AA_SAMPLES = 4


@dataclass
class CameraParams:
    """The seg camera: size, FOV, hood silhouette, output encoding (its mount on the car is
    the robot's, params/robot.yaml)."""
    width: int = config.field(720, lo=16, hi=4096, unit="px")
    height: int = config.field(480, lo=16, hi=4096, unit="px")
    vfov: float = config.field(math.pi / 3, lo=0.1, hi=3.0, unit="rad")
    # Hood top edge, in normalised image coordinates (tan of the angle below the optical
    # axis): y_n = hood_top + hood_curve * x_n**2. The defaults give TESSE's look: 19% of
    # the rows at the centre column, ~15% at the image sides, for 720x480 / 60 deg.
    hood_top: float = config.field(0.3592, lo=0.0, hi=10.0, unit="-")
    hood_curve: float = config.field(0.061, lo=-1.0, hi=1.0, unit="-")
    encoding: str = "rgb8"
    edges: str = "centre"          # how solids' edges are drawn: centre, inclusive, antialiased

    def __post_init__(self):
        if self.encoding not in ENCODINGS:
            raise config.ConfigError(f"camera encoding must be one of {ENCODINGS}, "
                                     f"not {self.encoding!r}")
        if self.edges not in EDGE_MODES:
            raise config.ConfigError(f"camera edges must be one of {EDGE_MODES}, "
                                     f"not {self.edges!r}")

    def pinhole(self, mount: CameraMount) -> PinholeCamera:
        """This camera at ``mount``."""
        return PinholeCamera.from_fov(self.width, self.height, self.vfov, mount)


def make_palette(labels: LabelMap) -> np.ndarray:
    """(256, 3) uint8 RGB per label index; index 0 (and unused ones) = the sky's white."""
    palette = np.tile(np.array(UNLABELED_RGB, np.uint8), (256, 1))
    for index, name in LABEL_NAMES.items():
        palette[index] = labels.rgb(name)
    return palette


class Renderer:
    """Draws label images (uint8 indices) and color images of a World from a car pose."""

    NEAR = 0.05   # [m] near clipping plane in front of the camera

    def __init__(self, world: World, camera: CameraParams, labels: LabelMap,
                 mount: Optional[CameraMount] = None):
        self.world = world
        self.params = camera
        # the simulator's default robot (params/robot.yaml) unless the caller gives a mount
        self.camera = camera.pinhole(mount or default_robot().camera())
        self.width, self.height = camera.width, camera.height
        self.palette = make_palette(labels)
        # Colorizing = one gather of 4-byte colors (channel order chosen once for the
        # encoding) then dropping the 4th byte: faster than cv2.LUT on 3 channels.
        lut = self.palette if camera.encoding == "rgb8" else self.palette[:, ::-1]
        lut4 = np.zeros((256, 4), np.uint8)
        lut4[:, :3] = lut
        self._lut32 = lut4.view(np.uint32).ravel()
        self._rgba = np.empty((camera.height, camera.width), np.uint32)
        self.raster = world.raster
        self.edges = camera.edges
        self._fine: Optional[Renderer] = None
        if self.edges == "antialiased":    # the supersampled camera: K scales exactly so
            n = AA_SAMPLES
            self._fine = Renderer(world, replace(camera, width=n * camera.width,
                                                 height=n * camera.height, edges="centre"),
                                  labels, mount)
        self._precompute()
        self._prepare_solids()

    # ---------------------------------------------------------------- fixed per camera
    def _precompute(self) -> None:
        w, h, k = self.width, self.height, self.camera.k
        u = np.arange(w, dtype=float)
        v = np.arange(h, dtype=float)
        xn = (u - k[0, 2]) / k[0, 0]
        yn = (v - k[1, 2]) / k[1, 1]
        hood = yn[:, None] >= self.params.hood_top + self.params.hood_curve * xn[None, :] ** 2
        self.hood_mask = hood
        ground_rows = np.nonzero(yn > 1e-9)[0]             # rays that go down
        rows_with_view = np.nonzero(~hood.all(axis=1))[0]
        self.v0 = int(ground_rows[0]) if len(ground_rows) else h
        self.v1 = int(rows_with_view[-1]) + 1 if len(rows_with_view) else 0
        self.v1 = max(self.v1, self.v0)
        hood_rows = np.nonzero(hood.any(axis=1))[0]
        self.h0 = int(hood_rows[0]) if len(hood_rows) else h
        self._hood_sub = np.ascontiguousarray(hood[self.h0:])
        # Ground points (base frame) of the rows v0..v1, all columns.
        vv, uu = np.mgrid[self.v0:self.v1, 0:w]
        pix = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(float)
        g = self.camera.intersect_plane(pix, 0.0) if len(pix) else np.zeros((0, 3))
        far = 1e5   # rays grazing the horizon: a far point (the raster's border label)
        g = np.where(np.isfinite(g), g, far)
        n_rows = self.v1 - self.v0
        # In raster cells, float32 (what cv2.remap takes); far points saturate harmlessly.
        inv = 1.0 / self.raster.resolution
        self._gx = np.clip(g[:, 0] * inv, -1e7, 1e7).reshape(n_rows, w).astype(np.float32)
        self._gy = np.clip(g[:, 1] * inv, -1e7, 1e7).reshape(n_rows, w).astype(np.float32)
        # cv2.remap addresses sources below 32767 cells a side.
        self._use_remap = max(self.raster.grid.shape) < 32767
        self._background = np.full((h, w), L_SKY, np.uint8)

    def _prepare_solids(self) -> None:
        solids = self.world.solids
        self._solids = solids
        self._verts = np.vstack([s.vertices for s in solids]) if solids else np.zeros((0, 3))
        counts = np.array([len(s.vertices) for s in solids], dtype=np.intp)
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.intp)
        self._centers = np.array([s.center for s in solids]).reshape(-1, 3)
        # All edges as global vertex indices, solid after solid.
        n_edges = np.array([len(s.edges) for s in solids], dtype=np.intp)
        edges = [s.edges + a for s, a in zip(solids, self._starts)]
        edges = np.vstack(edges).astype(np.intp) if edges else np.zeros((0, 2), np.intp)
        self._edge_a, self._edge_b = edges[:, 0].copy(), edges[:, 1].copy()
        self._edge_solid = np.repeat(np.arange(len(solids)), n_edges)
        # Per edge, a vertex off it on each of its two faces (global indices).
        wit = [face_witnesses(s.vertices, s.edges) + a for s, a in zip(solids, self._starts)]
        wit = np.vstack(wit) if wit else np.zeros((0, 2), np.intp)
        self._wit_a, self._wit_b = wit[:, 0].copy(), wit[:, 1].copy()
        # Python lists: scalar access in the per-solid loop is much cheaper than numpy's.
        self._slices = [(int(a), int(a + c)) for a, c in zip(self._starts, counts)]
        self._labels = [int(s.label) for s in solids]

    # ---------------------------------------------------------------- per frame
    def world_to_optical(self, pose) -> np.ndarray:
        """3x4 matrix taking world points to the optical frame for car ``pose``."""
        p = as_pose(pose)
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        r_bw = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])   # world -> base rotation
        t_bw = -r_bw @ np.array([p.x, p.y, 0.0])
        e = self.camera.extrinsic
        r = e[:, :3] @ r_bw
        return np.hstack([r, (e[:, :3] @ t_bw + e[:, 3])[:, None]])

    def render_labels(self, pose, out: Optional[np.ndarray] = None) -> np.ndarray:
        """(H, W) uint8 label indices (see ``scene.L_*``) seen from ``pose``."""
        p = as_pose(pose)
        labels = out if out is not None else np.empty((self.height, self.width), np.uint8)
        np.copyto(labels, self._background)
        if self.v1 > self.v0:
            labels[self.v0:self.v1] = self._ground_labels(p)
        self._draw_solids(labels, p)
        np.copyto(labels[self.h0:], L_HOOD, where=self._hood_sub)
        return labels

    def render(self, pose) -> np.ndarray:
        """(H, W, 3) uint8 image in the configured encoding (rgb8 or bgr8)."""
        if self._fine is not None:      # antialiased: the mean of the samples of each pixel
            return cv2.resize(self._fine.render(pose), (self.width, self.height),
                              interpolation=cv2.INTER_AREA)
        return self.colorize(self.render_labels(pose))

    def colorize(self, labels: np.ndarray) -> np.ndarray:
        """Label indices -> (H, W, 3) colors in the configured encoding (a new array)."""
        self._lut32.take(labels, mode="wrap", out=self._rgba)
        four = self._rgba.view(np.uint8).reshape(self.height, self.width, 4)
        return cv2.cvtColor(four, cv2.COLOR_RGBA2RGB)

    def ground_cells(self, pose, x0: Optional[float] = None, y0: Optional[float] = None,
                     cell: Optional[float] = None) -> tuple:
        """(col, row) float32 arrays (rows v0..v1, all columns): each ground pixel's ground
        point for car ``pose`` as cells of a grid with origin (x0, y0) [m] and ``cell`` [m]
        (cell centres at integers; default: the world raster). For texturing in world
        coordinates (``sim.rgb_renderer``) the same fixed ground points the labels use."""
        p = as_pose(pose)
        r = self.raster
        x0 = r.x0 if x0 is None else x0
        y0 = r.y0 if y0 is None else y0
        cell = r.resolution if cell is None else cell
        c, s = math.cos(p.yaw), math.sin(p.yaw)
        k = r.resolution / cell          # _gx, _gy are in world raster cells
        # Grid column/row (cell centres at integers) are affine in the base-frame point.
        tx = (p.x - x0) / cell - 0.5
        ty = (p.y - y0) / cell - 0.5
        col = cv2.addWeighted(self._gx, c * k, self._gy, -s * k, tx)
        row = cv2.addWeighted(self._gx, s * k, self._gy, c * k, ty)
        return col, row

    def _ground_labels(self, p) -> np.ndarray:
        """Labels of the ground rows v0..v1: the fixed ground points moved by the pose, looked
        up in the world raster (nearest cell; outside it, the raster's border label)."""
        r = self.raster
        col, row = self.ground_cells(p)
        if self._use_remap:
            return cv2.remap(r.grid, col, row, cv2.INTER_NEAREST,
                             borderMode=cv2.BORDER_REPLICATE)
        rows, cols = r.grid.shape
        ci = np.clip(np.rint(col), 0, cols - 1).astype(np.intp)
        ri = np.clip(np.rint(row), 0, rows - 1).astype(np.intp)
        return r.grid[ri, ci]

    def _draw_solids(self, labels: np.ndarray, p) -> None:
        """Fill the solids' silhouettes far to near: a pixel takes a solid's label when its
        centre lies inside the solid's projection (as a GPU rasterises), with ``inclusive``
        edges when its square touches the projection."""
        if not len(self._verts):
            return
        m = self.world_to_optical(p)
        cam = self._verts @ m[:, :3].T + m[:, 3]
        z = cam[:, 2]
        starts = self._starts
        zmax = np.maximum.reduceat(z, starts)
        zmin = np.minimum.reduceat(z, starts)
        k = self.camera.k
        fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
        # Cull a convex solid when all its vertices lie outside one plane of the view
        # frustum (exact in 3-D, so also right for solids that straddle the near plane).
        x, y = cam[:, 0], cam[:, 1]
        out_left = np.maximum.reduceat(fx * x + (cx + 1.0) * z, starts) < 0
        out_right = np.minimum.reduceat(fx * x - (self.width - cx) * z, starts) > 0
        out_top = np.maximum.reduceat(fy * y + (cy + 1.0) * z, starts) < 0
        out_bottom = np.minimum.reduceat(fy * y - (self.height - cy) * z, starts) > 0
        keep = (zmax > self.NEAR) & ~(out_left | out_right | out_top | out_bottom)
        idx = np.nonzero(keep)[0]
        if not len(idx):
            return
        # Solids wholly in front of the near plane: their outlines, batched.
        front = keep & (zmin >= self.NEAR)
        zc = np.maximum(z, self.NEAR)
        u, v = fx * x / zc + cx, fy * y / zc + cy
        cc = self._centers[idx] @ m[:, :3].T + m[:, 3]
        order = idx[np.argsort(-np.einsum("ij,ij->i", cc, cc), kind="stable")]   # far to near
        slices, lab, fill = self._slices, self._labels, cv2.fillConvexPoly
        if self.edges == "inclusive":
            self._draw_grown(labels, order, cam, u, v, front)
            return
        fills = self._front_fills(u, v, front)
        for i in order.tolist():
            f = fills.get(i)
            if type(f) is np.ndarray:
                fill(labels, f, lab[i], cv2.LINE_8, 0)      # see span_fills
            elif f is not None:
                paint(labels, f, lab[i])
            elif not front[i]:
                a, b = slices[i]
                uv = self._clip_project(cam[a:b], self._solids[i].edges)
                if uv is not None:
                    fill_convex(labels, uv, lab[i])

    def _draw_grown(self, labels: np.ndarray, order: np.ndarray, cam: np.ndarray,
                    u: np.ndarray, v: np.ndarray, front: np.ndarray) -> None:
        """``inclusive`` edges: each solid (far to near) filled by the pixel-centre rule on its
        projection grown by the pixel square."""
        for i in order.tolist():
            a, b = self._slices[i]
            if front[i]:
                uv = np.column_stack([u[a:b], v[a:b]])
            else:
                uv = self._clip_project(cam[a:b], self._solids[i].edges)
                if uv is None:
                    continue
            fill_convex(labels, grow_by_pixel(uv), self._labels[i])

    def _front_fills(self, u: np.ndarray, v: np.ndarray, front: np.ndarray) -> dict:
        """{solid: fill (see ``span_fills``)} for the ``front`` solids that cover a pixel
        centre, from the projected vertices (u, v), all solids at once.

        A convex solid projects to a convex polygon outlined by some of its projected
        edges, those with the whole solid on one side. An outline edge with the solid on
        its right bounds the rows' runs on the left, and the other way round; each row of
        a solid meets one edge of each kind (two, equal, at a vertex on the row)."""
        eps, h = CENTRE_EPS, self.height
        starts = self._starts
        r0 = np.maximum(np.ceil(np.minimum.reduceat(v, starts) - eps), 0.0)
        r1 = np.minimum(np.floor(np.maximum.reduceat(v, starts) + eps), h - 1.0)
        n_rows = np.where(front & (r1 >= r0), r1 - r0 + 1.0, 0.0).astype(np.intp)
        drawn = np.nonzero(n_rows)[0]
        if not len(drawn):
            return {}
        top_u, top_v, bottom_v, slope = downward_edges(u[self._edge_a], v[self._edge_a],
                                                  u[self._edge_b], v[self._edge_b])
        dv = bottom_v - top_v
        du = slope * dv
        # An edge outlines the projection iff its two faces project to the same side of
        # it (one faces the camera, one faces away); side < 0: to the right of the edge.
        wa, wb = self._wit_a, self._wit_b
        side_a = du * (v[wa] - top_v) - dv * (u[wa] - top_u)
        side_b = du * (v[wb] - top_v) - dv * (u[wb] - top_u)
        tol = 1e-6 * np.hypot(du, dv)       # [px] times the edge's length
        left = np.maximum(side_a, side_b) <= tol
        right = np.minimum(side_a, side_b) >= -tol
        es = self._edge_solid
        e_r0 = np.maximum(np.ceil(top_v - eps), r0[es])
        e_r1 = np.minimum(np.floor(bottom_v + eps), r1[es])
        used = np.nonzero((left | right) & (dv > 0) & (n_rows[es] > 0) & (e_r1 >= e_r0))[0]
        # One sample per (outline edge, row it crosses).
        n = (e_r1[used] - e_r0[used]).astype(np.intp) + 1
        e = np.repeat(used, n)
        r = np.arange(n.sum()) + np.repeat(e_r0[used].astype(np.intp) - (np.cumsum(n) - n), n)
        at = top_u[e] + (r - top_v[e]) * slope[e]
        first_row = np.cumsum(n_rows) - n_rows          # of each solid, in the run arrays
        pos = first_row[es[e]] + r - r0[es[e]].astype(np.intp)
        lo = np.full(int(n_rows.sum()), np.inf)
        hi = np.full(len(lo), -np.inf)
        is_left = left[e]
        lo[pos[is_left]] = at[is_left]
        hi[pos[~is_left]] = at[~is_left]
        counts = n_rows[drawn]
        rows = np.arange(len(lo)) + np.repeat(r0[drawn].astype(np.intp) - first_row[drawn], counts)
        fills = span_fills(rows, np.ceil(lo - eps), np.floor(hi + eps), counts, self.width)
        return {i: f for i, f in zip(drawn.tolist(), fills) if f is not None}

    def _clip_project(self, cam: np.ndarray, edges: np.ndarray):
        """Vertices of the solid cut at the near plane, projected; None if nothing is left."""
        near = self.NEAR
        inside = cam[:, 2] >= near
        pa, pb = cam[edges[:, 0]], cam[edges[:, 1]]
        cross = inside[edges[:, 0]] != inside[edges[:, 1]]
        t = (near - pa[cross, 2]) / (pb[cross, 2] - pa[cross, 2])
        pts = np.vstack([cam[inside], pa[cross] + t[:, None] * (pb[cross] - pa[cross])])
        if len(pts) < 3:
            return None
        k = self.camera.k
        return np.stack([k[0, 0] * pts[:, 0] / pts[:, 2] + k[0, 2],
                         k[1, 1] * pts[:, 1] / pts[:, 2] + k[1, 2]], axis=1)
