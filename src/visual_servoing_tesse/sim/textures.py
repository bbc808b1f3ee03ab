"""Textures of the RGB camera's ground, fixed in WORLD coordinates (so they move with the scene).

Three rasters, all sampled per ground pixel at the pixel's ground point (``cv2.remap`` on the
cells ``Renderer.ground_cells`` gives):

* :func:`tile_texture` a periodic tile (``TILE_CELLS`` cells a side, at the world raster's
  resolution) of three noise channels: ``GRAIN`` (asphalt aggregate, a few cm), ``PATCH``
  (stains, ~1 m) and ``WEAR`` (where paint is worn off; uniform in 0-255 so a threshold of
  ``255 * f`` removes the fraction ``f`` of the paint);
* :class:`WorldOverlay` a coarse raster over the whole world (``OVERLAY_CELL``) with the road
  features that follow the roads: ``TYRE`` (darker tyre tracks in each lane), ``REPAIR``
  (asphalt repairs, 128 = none, below darker, above lighter) and ``EDGE`` (grime near the kerbs);
* :class:`ShadowMap` the cone's shadow on the ground for one sun direction (fine cells around
  the cone, 255 = full shadow, soft edge); :func:`solid_shadows` the other solids' shadows
  (buildings, rails, poles) on the overlay's cells, its optional ``SHADOW`` channel.

All are uint8 and deterministic (fixed seeds); built once per world / lighting.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import cv2
import numpy as np

from visual_servoing_tesse.sim.scene import L_CONE, L_ROAD, World, disk_polygon, strip_polygon

# Tile channels and overlay channels.
GRAIN, PATCH, WEAR = 0, 1, 2
TYRE, REPAIR, EDGE, SHADOW = 0, 1, 2, 3

TILE_CELLS = 1024            # [cells] a side of the periodic tile (20.5 m at 0.02 m cells);
                             # a power of two (the renderer wraps cells with a bit mask)
TILE_SEED = 20141            # fixed: the texture is part of the world, not of the lighting
OVERLAY_CELL = 0.10          # [m] cell of the world overlay
OVERLAY_SEED = 5077
TYRE_OFFSET = 0.80           # [m] of each tyre track from its lane's centre
TYRE_WIDTH = 0.45            # [m]
TYRE_BLUR = 0.15             # [m] Gaussian sigma of the tracks' edges
EDGE_WIDTH = 0.6             # [m] of the grime band along each kerb
REPAIR_SPACING = 12.0        # [m] along a road between possible repairs
REPAIR_CHANCE = 0.45         # [-] that a repair is there
REPAIR_LENGTH = (1.0, 4.0)   # [m] range of a repair's length along the road
REPAIR_WIDTH = (0.8, 3.0)    # [m] ... and across it
REPAIR_TONES = (70, 95, 165) # overlay values of repairs: fresh (dark) to faded (light)
STAIN_DENSITY = 0.004        # [1/m^2] oil stains on a lot (road ground patches)
STAIN_RADIUS = (0.2, 0.7)    # [m]
STAIN_TONE = 80              # overlay value of an oil stain (darker than the asphalt)
SHADOW_BLUR = 0.03           # [m] Gaussian sigma of the shadow's edge (penumbra)


def _band_noise(rng: np.random.Generator, n: int, bands) -> np.ndarray:
    """(n, n) float32 periodic noise of unit std: white noise low-passed by a sum of
    Gaussians ``bands`` = ((weight, sigma [cells]), ...), in the Fourier domain (so the
    tile wraps seamlessly)."""
    white = rng.standard_normal((n, n)).astype(np.float32)
    fy = np.fft.fftfreq(n).astype(np.float32)[:, None]
    fx = np.fft.rfftfreq(n).astype(np.float32)[None, :]
    f2 = fx ** 2 + fy ** 2
    gain = sum(w * s * np.exp(-2.0 * (math.pi * s) ** 2 * f2) for w, s in bands)
    out = np.fft.irfft2(np.fft.rfft2(white) * gain, s=(n, n)).astype(np.float32)
    return out / max(float(out.std()), 1e-12)


def _to_u8(z: np.ndarray, spread: float) -> np.ndarray:
    """Unit-std noise -> uint8 around 128 (``spread`` DN per std)."""
    return np.clip(128.0 + spread * z, 0, 255).astype(np.uint8)


def _uniform_u8(z: np.ndarray) -> np.ndarray:
    """Noise -> uint8 by rank: uniform over 0-255 (thresholds then give exact fractions)."""
    ranks = np.empty(z.size, np.float64)
    ranks[np.argsort(z, axis=None, kind="stable")] = np.arange(z.size)
    return (ranks * (256.0 / z.size)).astype(np.uint8).reshape(z.shape)


@functools.lru_cache(maxsize=2)
def tile_texture(cells: int = TILE_CELLS, seed: int = TILE_SEED) -> np.ndarray:
    """(cells, cells, 3) uint8 periodic tile: GRAIN, PATCH, WEAR channels (read-only)."""
    if cells < 2 or cells & (cells - 1):
        raise ValueError(f"tile size {cells} must be a power of two")
    rng = np.random.default_rng(seed)
    # A Gaussian low-pass of sigma s leaves white noise a std ~ 1/s: times s, the weights
    # are the bands' std shares.
    grain = _band_noise(rng, cells, ((0.7, 0.7), (0.5, 2.5)))
    patch = _band_noise(rng, cells, ((1.0, 25.0), (0.6, 80.0)))
    wear = _band_noise(rng, cells, ((0.45, 1.5), (1.0, 10.0)))
    tile = np.dstack([_to_u8(grain, 42.0), _to_u8(patch, 45.0), _uniform_u8(wear)])
    tile.setflags(write=False)
    return tile


@dataclass
class WorldOverlay:
    """A coarse raster of road features over a world; cell (row, col) centred at
    (x0 + (col + 0.5) * cell, y0 + (row + 0.5) * cell)."""
    grid: np.ndarray      # (rows, cols, 3 or 4) uint8: TYRE, REPAIR, EDGE (and SHADOW)
    x0: float             # [m]
    y0: float             # [m]
    cell: float           # [m]


def _fill(img: np.ndarray, poly: np.ndarray, value: int, x0: float, y0: float,
          cell: float) -> None:
    shift = 4
    pts = np.round(((np.asarray(poly, float) - (x0, y0)) / cell - 0.5) * (1 << shift))
    cv2.fillPoly(img, [pts.astype(np.int32)], int(value), lineType=cv2.LINE_AA, shift=shift)


def world_overlay(world: World, x0: float, y0: float, x1: float, y1: float,
                  cell: float = OVERLAY_CELL, seed: int = OVERLAY_SEED) -> WorldOverlay:
    """The overlay of ``world`` over [x0, x1] x [y0, y1] (the world raster's extent)."""
    cols = int(math.ceil((x1 - x0) / cell)) + 1
    rows = int(math.ceil((y1 - y0) / cell)) + 1
    tyre = np.zeros((rows, cols), np.uint8)
    repair = np.full((rows, cols), 128, np.uint8)
    edge = np.zeros((rows, cols), np.uint8)
    rng = np.random.default_rng(seed)
    for road in world.roads:
        path, hw = road.path, road.half_width
        for lane in (-0.5 * hw, 0.5 * hw):
            for d in (lane - TYRE_OFFSET, lane + TYRE_OFFSET):
                _fill(tyre, strip_polygon(path, 0.0, path.length, d - TYRE_WIDTH / 2,
                                          d + TYRE_WIDTH / 2), 255, x0, y0, cell)
        for d0, d1 in ((-hw, -hw + EDGE_WIDTH), (hw - EDGE_WIDTH, hw)):
            _fill(edge, strip_polygon(path, 0.0, path.length, d0, d1), 255, x0, y0, cell)
        for s in np.arange(rng.uniform(0.0, REPAIR_SPACING), path.length, REPAIR_SPACING):
            if rng.uniform() > REPAIR_CHANCE:
                continue
            length = rng.uniform(*REPAIR_LENGTH)
            d0 = rng.uniform(-hw, hw - REPAIR_WIDTH[0])
            width = rng.uniform(REPAIR_WIDTH[0], min(REPAIR_WIDTH[1], hw - d0))
            value = int(rng.choice(REPAIR_TONES))
            _fill(repair, strip_polygon(path, s, s + length, d0, d0 + width), value, x0, y0, cell)
    for patch in world.patches:
        if patch.label != L_ROAD:
            continue
        poly = np.asarray(patch.polygon, float)
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        n = int(STAIN_DENSITY * np.prod(hi - lo))
        for _ in range(n):
            c = rng.uniform(lo, hi)
            _fill(repair, disk_polygon(c, rng.uniform(*STAIN_RADIUS), 16), STAIN_TONE, x0, y0,
                  cell)
    sigma = TYRE_BLUR / cell
    tyre = cv2.GaussianBlur(tyre, (0, 0), sigma)
    edge = cv2.GaussianBlur(edge, (0, 0), 2 * sigma)          # grime fades out more softly
    repair = cv2.GaussianBlur(repair, (0, 0), 0.5)             # [cells] just anti-aliased
    return WorldOverlay(np.dstack([tyre, repair, edge]), x0, y0, cell)


@dataclass
class ShadowMap:
    """The cone's shadow: a fine raster around the cone (255 = full shadow)."""
    grid: np.ndarray      # (rows, cols) uint8
    x0: float             # [m] left edge of the raster
    y0: float             # [m]
    cell: float           # [m]


def cone_shadow(center, height: float, r_base: float, r_top: float, sun_azimuth: float,
                sun_elevation: float, cell: float) -> ShadowMap:
    """The shadow a truncated cone standing at ``center`` casts on flat ground: the hull of
    its base disk and its top disk moved ``height / tan(elevation)`` away from the sun."""
    length = height / math.tan(sun_elevation)
    away = -np.array([math.cos(sun_azimuth), math.sin(sun_azimuth)])
    c = np.asarray(center, float)
    pts = np.vstack([disk_polygon(c, r_base, 48), disk_polygon(c + length * away, r_top, 48)])
    margin = r_base + 4 * SHADOW_BLUR + 2 * cell
    lo, hi = pts.min(axis=0) - margin, pts.max(axis=0) + margin
    cols, rows = (int(math.ceil(v)) for v in (hi - lo) / cell)
    grid = np.zeros((rows, cols), np.uint8)
    hull = cv2.convexHull(pts.astype(np.float32))[:, 0, :]
    _fill(grid, hull, 255, lo[0], lo[1], cell)
    grid = cv2.GaussianBlur(grid, (0, 0), SHADOW_BLUR / cell)
    return ShadowMap(grid, float(lo[0]), float(lo[1]), cell)


def solid_shadows(world: World, overlay: WorldOverlay, sun_azimuth: float,
                  sun_elevation: float, skip_labels=(L_CONE,)) -> np.ndarray:
    """(rows, cols) uint8 on ``overlay``'s cells: 255 where a solid of ``world`` (not in
    ``skip_labels``) shades the ground from the sun. A convex solid's shadow is the hull of
    its vertices projected along the sun's rays onto the ground."""
    rows, cols = overlay.grid.shape[:2]
    out = np.zeros((rows, cols), np.uint8)
    away = -np.array([math.cos(sun_azimuth), math.sin(sun_azimuth)]) / math.tan(sun_elevation)
    for solid in world.solids:
        if solid.label in skip_labels:
            continue
        v = solid.vertices
        pts = v[:, :2] + v[:, 2:3] * away
        hull = cv2.convexHull(pts.astype(np.float32))[:, 0, :]
        if len(hull) >= 3:
            _fill(out, hull, 255, overlay.x0, overlay.y0, overlay.cell)
    return cv2.GaussianBlur(out, (0, 0), SHADOW_BLUR / overlay.cell + 0.5)
