"""The simulated world: flat ground regions, lane paint, the cone and vertical distractors.

Everything lives in the ``world`` frame (x, y on the ground, z up, metres). A
:class:`World` holds

* roads: a centre :class:`Polyline` (straights + circular arcs), asphalt, curbs,
  sidewalks, centre-line :class:`Marking` s (dashed / double / solid), crosswalks
  and guard rails;
* ground patches (any label painted on the ground, e.g. ``sidewalk_roundabout_X``);
* solids: convex polyhedra drawn by projection (the cone, guard-rail bands and
  poles, buildings), each a :class:`Solid` with vertices, edges and a label index;
* a :class:`WorldRaster`: the ground labels rasterised once (a few cm per cell) so
  the renderer classifies a ground point with one array lookup.

Labels are small integers (the ``L_*`` constants); ``LABEL_NAMES`` maps them to
the mapping-CSV names and the renderer turns them into colors.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

from visual_servoing_tesse.geometry.pose import Pose2D, as_pose
from visual_servoing_tesse.robot import ConeDims, default_robot

# Label indices of the label image (0 = no label = sky, drawn white).
L_SKY = 0
L_ROAD = 1
L_CURB = 2
L_SIDEWALK = 3
L_TERRAIN = 4
L_BUILDING = 5
L_CONE = 6
L_HOOD = 7
L_LANE = 8
L_GUARD = 9
L_POLE = 10
L_ROUNDABOUT = 11
L_CROSSWALK = 12

#: label index -> label name in the mapping CSV (L_SKY has none: UNLABELED_RGB).
LABEL_NAMES = {
    L_ROAD: "NM_Asphalt_No_Lines",
    L_CURB: "road_curb",
    L_SIDEWALK: "SideWalkThing1",
    L_TERRAIN: "Cliff_5x14_V01_LOD1",
    L_BUILDING: "building-3-B",
    L_CONE: "model",
    L_HOOD: "body",
    L_LANE: "Decal_Road_Border_left(Clone)",
    L_GUARD: "Guard",
    L_POLE: "guardrail_pole_1",
    L_ROUNDABOUT: "sidewalk_roundabout_X",
    L_CROSSWALK: "Asphalt_Lines_ER_OX_Sidewalks_v2",
}

# ----------------------------------------------------------------------------- paths
class Polyline:
    """A densely sampled 2-D path: ``points`` (N,2), arc length ``s`` (N,), heading ``yaw`` (N,)."""

    def __init__(self, points, yaw=None):
        pts = np.asarray(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or len(pts) < 2:
            raise ValueError(f"a polyline needs (N>=2, 2) points, got shape {pts.shape}")
        self.points = pts
        seg = np.diff(pts, axis=0)
        self.seg_len = np.hypot(seg[:, 0], seg[:, 1])
        self.s = np.concatenate([[0.0], np.cumsum(self.seg_len)])
        if yaw is None:
            g = np.gradient(pts, axis=0)
            yaw = np.arctan2(g[:, 1], g[:, 0])
        self.yaw = np.asarray(yaw, dtype=float)

    @property
    def length(self) -> float:
        return float(self.s[-1])

    @classmethod
    def from_segments(cls, start=(0.0, 0.0), yaw: float = 0.0, segments=(),
                      step: float = 0.25) -> Polyline:
        """Chain ``("straight", length)`` and ``("arc", radius, angle)`` pieces.

        ``angle`` [rad] is signed: positive turns left (CCW). Points every ``step`` m.
        """
        x, y, th = float(start[0]), float(start[1]), float(yaw)
        pts, yaws = [(x, y)], [th]
        for seg in segments:
            kind = seg[0]
            if kind == "straight":
                length = float(seg[1])
                n = max(1, int(math.ceil(length / step)))
                for i in range(1, n + 1):
                    d = length * i / n
                    pts.append((x + d * math.cos(th), y + d * math.sin(th)))
                    yaws.append(th)
                x, y = pts[-1]
            elif kind == "arc":
                radius, angle = float(seg[1]), float(seg[2])
                if radius <= 0:
                    raise ValueError(f"arc radius must be > 0, got {radius}")
                side = 1.0 if angle > 0 else -1.0
                cx, cy = x - side * radius * math.sin(th), y + side * radius * math.cos(th)
                n = max(1, int(math.ceil(radius * abs(angle) / step)))
                for i in range(1, n + 1):
                    t = th + angle * i / n
                    pts.append((cx + side * radius * math.sin(t), cy - side * radius * math.cos(t)))
                    yaws.append(t)
                x, y = pts[-1]
                th = th + angle
            else:
                raise ValueError(f"unknown path segment {seg!r}")
        return cls(np.array(pts), np.array(yaws))

    def interp(self, s) -> Tuple[np.ndarray, np.ndarray]:
        """Points (M,2) and headings (M,) at arc lengths ``s`` (clamped to the path)."""
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, self.length)
        x = np.interp(s, self.s, self.points[:, 0])
        y = np.interp(s, self.s, self.points[:, 1])
        yaw = np.interp(s, self.s, np.unwrap(self.yaw))
        return np.stack([x, y], axis=1), yaw

    def section(self, s0: float, s1: float) -> Tuple[np.ndarray, np.ndarray]:
        """Points and headings from ``s0`` to ``s1`` (interpolated ends + interior vertices)."""
        s0, s1 = max(0.0, s0), min(self.length, s1)
        inner = self.s[(self.s > s0) & (self.s < s1)]
        return self.interp(np.concatenate([[s0], inner, [s1]]))

    def project(self, xy) -> Tuple[np.ndarray, np.ndarray]:
        """Nearest point on the path of each (M,2) query: arc length s and signed lateral
        offset (positive = left of the direction of travel). Vectorised, chunked."""
        q = np.atleast_2d(np.asarray(xy, dtype=float))
        a = self.points[:-1]
        ab = np.diff(self.points, axis=0)
        len2 = np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-12)
        s_out = np.empty(len(q))
        d_out = np.empty(len(q))
        for i0 in range(0, len(q), 1024):
            p = q[i0:i0 + 1024]
            ap = p[:, None, :] - a[None, :, :]
            t = np.clip(np.einsum("mnk,nk->mn", ap, ab) / len2, 0.0, 1.0)
            diff = ap - t[:, :, None] * ab[None, :, :]
            dist2 = np.einsum("mnk,mnk->mn", diff, diff)
            k = np.argmin(dist2, axis=1)
            rows = np.arange(len(p))
            cross = ab[k, 0] * ap[rows, k, 1] - ab[k, 1] * ap[rows, k, 0]
            s_out[i0:i0 + 1024] = self.s[k] + t[rows, k] * self.seg_len[k]
            d_out[i0:i0 + 1024] = np.copysign(np.sqrt(dist2[rows, k]), cross)
        return s_out, d_out


def strip_polygon(path: Polyline, s0: float, s1: float, d0: float, d1: float) -> np.ndarray:
    """Outline (K,2) of the band between lateral offsets d0 < d1 for s in [s0, s1]."""
    pts, yaw = path.section(s0, s1)
    normal = np.stack([-np.sin(yaw), np.cos(yaw)], axis=1)
    left = pts + d1 * normal
    right = pts + d0 * normal
    return np.vstack([left, right[::-1]])


def disk_polygon(center, radius: float, n: int = 48) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    return np.stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)], axis=1)


def rect_polygon(x0: float, y0: float, x1: float, y1: float) -> np.ndarray:
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


# ----------------------------------------------------------------------------- roads
@dataclass
class Marking:
    """Centre-line paint from ``s0`` to ``s1``: ``dashed``, ``double`` or ``solid``."""
    style: str
    s0: float
    s1: float
    width: float = 0.12      # [m] of one painted line (TESSE: 0.10-0.15)
    dash: float = 3.0        # [m] painted length of a dash
    gap: float = 4.5         # [m] unpainted length between dashes
    double_gap: float = 0.15  # [m] between the two lines of a double line
    offset: float = 0.0      # [m] lateral offset of the marking from the road centre line

    def __post_init__(self):
        if self.style not in ("dashed", "double", "solid"):
            raise ValueError(f"marking style must be dashed, double or solid, not {self.style!r}")

    def polygons(self, path: Polyline) -> List[np.ndarray]:
        w, o = self.width, self.offset
        if self.style == "solid":
            return [strip_polygon(path, self.s0, self.s1, o - w / 2, o + w / 2)]
        if self.style == "double":
            h = self.double_gap / 2
            return [strip_polygon(path, self.s0, self.s1, o + h, o + h + w),
                    strip_polygon(path, self.s0, self.s1, o - h - w, o - h)]
        polys = []
        s = self.s0
        while s < self.s1:
            polys.append(strip_polygon(path, s, min(s + self.dash, self.s1), o - w / 2, o + w / 2))
            s += self.dash + self.gap
        return polys


@dataclass
class GuardRail:
    """A guard rail along a road: a vertical band (label Guard) plus poles, beside the road."""
    s0: float
    s1: float
    offset: float               # [m] lateral offset from the centre line (negative = right)
    z0: float = 0.30            # [m] bottom of the band
    z1: float = 0.80            # [m] top of the band
    piece: float = 2.0          # [m] length of one flat band piece (bends are polygonised)
    pole_spacing: float = 4.0   # [m]
    pole_size: float = 0.10     # [m] square section
    pole_height: float = 0.85   # [m]


@dataclass
class Road:
    """A road about a centre line: asphalt, curbs, sidewalks, paint, crosswalks, rails."""
    path: Polyline
    half_width: float = 3.5       # [m] asphalt each side of the centre line (one lane)
    curb_width: float = 0.30      # [m]
    sidewalk_width: float = 2.0   # [m] (0 = none)
    markings: List[Marking] = field(default_factory=list)
    crosswalks: List[float] = field(default_factory=list)   # arc lengths [m] of zebra crossings
    rails: List[GuardRail] = field(default_factory=list)

    def crosswalk_polygons(self, s: float, stripe: float = 0.5, spacing: float = 1.1,
                           length: float = 3.0) -> List[np.ndarray]:
        """Zebra stripes across the asphalt, each parallel to the road, ``length`` m long."""
        polys = []
        d = -self.half_width + 0.3
        while d + stripe <= self.half_width - 0.3 + 1e-9:
            polys.append(strip_polygon(self.path, s - length / 2, s + length / 2, d, d + stripe))
            d += spacing
        return polys


@dataclass
class GroundPatch:
    """A polygon (K,2) of one label painted on the ground after the roads."""
    label: int
    polygon: np.ndarray


# ----------------------------------------------------------------------------- solids
@dataclass
class Solid:
    """A convex polyhedron (or planar convex polygon): world vertices (K,3), edges (E,2)."""
    label: int
    vertices: np.ndarray
    edges: np.ndarray

    @property
    def center(self) -> np.ndarray:
        return self.vertices.mean(axis=0)


def cone_solid(x: float, y: float, height: float, r0: float, r1: float, n: int = 32) -> Solid:
    """A truncated cone standing on the ground at (x, y), ``height`` tall, base and top
    radii ``r0``, ``r1`` [m], as two n-gon rims."""
    t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    c, s = np.cos(t), np.sin(t)
    bottom = np.stack([x + r0 * c, y + r0 * s, np.zeros(n)], axis=1)
    top = np.stack([x + r1 * c, y + r1 * s, np.full(n, height)], axis=1)
    i = np.arange(n)
    edges = np.concatenate([np.stack([i, (i + 1) % n], 1), np.stack([n + i, n + (i + 1) % n], 1),
                            np.stack([i, n + i], 1)])
    return Solid(L_CONE, np.vstack([bottom, top]), edges)


_BOX_EDGES = np.array([[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4],
                       [0, 4], [1, 5], [2, 6], [3, 7]])


def box_solid(label: int, center, size, yaw: float = 0.0, z0: float = 0.0,
              z1: float = 1.0) -> Solid:
    """An upright box: footprint centre (x, y), size (length, width) [m], yaw, z0..z1."""
    hx, hy = size[0] / 2, size[1] / 2
    corners = [[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]]
    foot = Pose2D(center[0], center[1], yaw).to_world(corners)
    v = np.vstack([np.column_stack([foot, np.full(4, z0)]),
                   np.column_stack([foot, np.full(4, z1)])])
    return Solid(label, v, _BOX_EDGES.copy())


def band_solid(label: int, p0, p1, z0: float, z1: float) -> Solid:
    """A vertical planar quad from ground point p0 to p1 between heights z0 and z1."""
    v = np.array([[p0[0], p0[1], z0], [p1[0], p1[1], z0], [p1[0], p1[1], z1], [p0[0], p0[1], z1]])
    return Solid(label, v, np.array([[0, 1], [1, 2], [2, 3], [3, 0]]))


def rail_solids(path: Polyline, rail: GuardRail) -> List[Solid]:
    """Band pieces and poles of a guard rail along ``path`` (a road's centre line or any line)."""
    n = max(1, int(math.ceil((rail.s1 - rail.s0) / rail.piece)))
    pts, yaw = path.interp(np.linspace(rail.s0, rail.s1, n + 1))
    normal = np.stack([-np.sin(yaw), np.cos(yaw)], axis=1)
    line = pts + rail.offset * normal
    out = [band_solid(L_GUARD, line[i], line[i + 1], rail.z0, rail.z1) for i in range(n)]
    m = int((rail.s1 - rail.s0) // rail.pole_spacing) + 1
    ppts, pyaw = path.interp(rail.s0 + rail.pole_spacing * np.arange(m))
    pn = np.stack([-np.sin(pyaw), np.cos(pyaw)], axis=1)
    # Poles stand just behind the band (away from the road).
    behind = np.sign(rail.offset) * (rail.pole_size / 2 + 0.02)
    for p, yw in zip(ppts + (rail.offset + behind) * pn, pyaw):
        out.append(box_solid(L_POLE, p, (rail.pole_size, rail.pole_size), yw, 0.0,
                             rail.pole_height))
    return out


# ----------------------------------------------------------------------------- raster
class WorldRaster:
    """Ground labels on a regular grid: cell (row, col) covers
    x in [x0 + col*res, x0 + (col+1)*res), y likewise with rows. The outermost cells
    hold the default ground label, so clamping an index gives the right answer outside."""

    def __init__(self, grid: np.ndarray, x0: float, y0: float, resolution: float):
        self.grid = grid
        self.x0, self.y0, self.resolution = float(x0), float(y0), float(resolution)

    @property
    def shape(self):
        return self.grid.shape

    def lookup(self, xy) -> np.ndarray:
        """Labels (M,) of world points (M,2)."""
        xy = np.atleast_2d(np.asarray(xy, dtype=float))
        rows, cols = self.grid.shape
        c = np.clip(np.floor((xy[:, 0] - self.x0) / self.resolution), 0, cols - 1).astype(np.intp)
        r = np.clip(np.floor((xy[:, 1] - self.y0) / self.resolution), 0, rows - 1).astype(np.intp)
        return self.grid[r, c]


def inset_polygon(poly: np.ndarray, e: float) -> np.ndarray:
    """The polygon with every edge moved inward by ``e`` (miter joins); for small ``e``."""
    p = np.asarray(poly, dtype=float)
    area2 = np.sum(p[:, 0] * np.roll(p[:, 1], -1) - np.roll(p[:, 0], -1) * p[:, 1])
    d = np.roll(p, -1, axis=0) - p                       # edge i: p[i] -> p[i+1]
    length = np.maximum(np.hypot(d[:, 0], d[:, 1]), 1e-12)
    n = np.stack([-d[:, 1], d[:, 0]], axis=1) / length[:, None]   # left normals
    if area2 < 0:
        n = -n                                           # make them point inward
    n_prev = np.roll(n, 1, axis=0)                       # edge i-1 ends at vertex i
    bis = n + n_prev
    denom = np.maximum(1.0 + np.einsum("ij,ij->i", n, n_prev), 0.2)
    return p + e * bis / denom[:, None]


def _fill(grid: np.ndarray, polys: Sequence[np.ndarray], label: int, x0: float, y0: float,
          res: float) -> None:
    """Paint polygons (world coordinates) into the grid, one call each: overlapping polygons
    in one fillPoly call would cancel out. OpenCV fills a polygon with vertices rounded to
    the nearest cell and both borders included, i.e. half a cell too wide on each side on
    average; insetting by half a cell makes the painted cells those whose centres are inside."""
    shift = 4
    for p in polys:
        q = inset_polygon(p, 0.5 * res)
        pts = np.round(((q - (x0, y0)) / res - 0.5) * (1 << shift)).astype(np.int32)
        cv2.fillPoly(grid, [pts], int(label), lineType=cv2.LINE_8, shift=shift)


# ----------------------------------------------------------------------------- world
class World:
    """Roads, patches and solids; the ground raster is built on first use."""

    def __init__(self, roads: Sequence[Road] = (), patches: Sequence[GroundPatch] = (),
                 solids: Sequence[Solid] = (), cone_xy: Optional[Tuple[float, float]] = None,
                 ground_label: int = L_TERRAIN, resolution: float = 0.02, margin: float = 15.0,
                 cone: Optional[ConeDims] = None):
        self.roads = list(roads)
        self.patches = list(patches)
        self.ground_label = int(ground_label)
        self.resolution = float(resolution)
        self.margin = float(margin)
        self.cone_xy = None if cone_xy is None else (float(cone_xy[0]), float(cone_xy[1]))
        self.solids: List[Solid] = list(solids)
        for road in self.roads:
            for rail in road.rails:
                self.solids.extend(rail_solids(road.path, rail))
        cone = cone or default_robot().cone      # robot.yaml's cone unless told otherwise
        self.cone_shape = (cone.height, cone.r_base, cone.r_top)   # [m] h, r0, r1
        if self.cone_xy is not None:
            self.solids.append(cone_solid(*self.cone_xy, *self.cone_shape))
        self._raster: Optional[WorldRaster] = None

    def set_cone_shape(self, height: float, r_base: float, r_top: float) -> None:
        """Give the cone another size (before a Renderer is built on this world): tests of
        perception that must not assume the params' cone."""
        if not (height > 0 and r_base > 0 and 0 <= r_top <= r_base):
            raise ValueError(f"cone shape height={height} r_base={r_base} r_top={r_top} m: "
                             f"need height > 0 and 0 <= r_top <= r_base > 0")
        self.cone_shape = (float(height), float(r_base), float(r_top))
        if self.cone_xy is None:
            return
        self.solids = [s for s in self.solids if s.label != L_CONE]
        self.solids.append(cone_solid(*self.cone_xy, height=height, r0=r_base, r1=r_top))

    # --- ground truth
    def cone_in_base(self, pose) -> np.ndarray:
        """The cone's centre on the ground, (x, y) in base_link_gt of ``pose`` [m]."""
        if self.cone_xy is None:
            raise ValueError("this world has no cone")
        return as_pose(pose).to_base([self.cone_xy])[0]

    def line_of_sight_clear(self, p, q, ignore_labels=(L_CONE,), step: float = 0.1) -> bool:
        """Whether no solid's footprint (its bounding circle) touches the ground segment p-q."""
        p, q = np.asarray(p, float), np.asarray(q, float)
        n = max(2, int(np.hypot(*(q - p)) / step) + 1)
        samples = p + np.linspace(0.0, 1.0, n)[:, None] * (q - p)
        for solid in self.solids:
            if solid.label in ignore_labels:
                continue
            c = solid.vertices[:, :2].mean(axis=0)
            r = np.max(np.hypot(*(solid.vertices[:, :2] - c).T))
            if np.min(np.hypot(*(samples - c).T)) <= r:
                return False
        return True

    # --- ground raster
    def ground_polygons(self):
        """(label, polygon) in painting order: later ones cover earlier ones."""
        layers = {k: [] for k in ("sidewalk", "curb", "road", "patch", "paint")}
        for road in self.roads:
            p, hw, cw, sw = road.path, road.half_width, road.curb_width, road.sidewalk_width
            outer = hw + cw + sw
            if sw > 0:
                band = strip_polygon(p, 0, p.length, -outer, outer)
                layers["sidewalk"].append((L_SIDEWALK, band))
            if cw > 0:
                layers["curb"].append((L_CURB, strip_polygon(p, 0, p.length, -hw - cw, hw + cw)))
            layers["road"].append((L_ROAD, strip_polygon(p, 0, p.length, -hw, hw)))
            for m in road.markings:
                layers["paint"].extend((L_LANE, poly) for poly in m.polygons(p))
            for s in road.crosswalks:
                layers["paint"].extend((L_CROSSWALK, poly) for poly in road.crosswalk_polygons(s))
        for patch in self.patches:
            layers["patch"].append((patch.label, np.asarray(patch.polygon, float)))
        order = ("sidewalk", "curb", "road", "patch", "paint")
        return [item for k in order for item in layers[k]]

    def bounds(self) -> Tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of all ground polygons and solids, plus the margin."""
        pts = [poly for _, poly in self.ground_polygons()]
        pts += [s.vertices[:, :2] for s in self.solids]
        if self.cone_xy is not None:
            pts.append(np.array([self.cone_xy]))
        allp = np.vstack(pts) if pts else np.zeros((1, 2))
        lo, hi = allp.min(axis=0) - self.margin, allp.max(axis=0) + self.margin
        return float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])

    @property
    def raster(self) -> WorldRaster:
        if self._raster is None:
            self._raster = self.rasterize()
        return self._raster

    def rasterize(self) -> WorldRaster:
        res = self.resolution
        xmin, ymin, xmax, ymax = self.bounds()
        cols = int(math.ceil((xmax - xmin) / res)) + 2
        rows = int(math.ceil((ymax - ymin) / res)) + 2
        if rows * cols > 400e6:
            raise ValueError(f"world raster of {rows}x{cols} cells is too large; raise resolution")
        x0, y0 = xmin - res, ymin - res
        grid = np.full((rows, cols), self.ground_label, dtype=np.uint8)
        for label, poly in self.ground_polygons():
            _fill(grid, [poly], label, x0, y0, res)
        grid[0, :] = grid[-1, :] = grid[:, 0] = grid[:, -1] = self.ground_label
        return WorldRaster(grid, x0, y0, res)
