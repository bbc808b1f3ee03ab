"""The simulated RGB camera (TESSE's left_cam): a photo-like image of the same World.

Built on the label :class:`~visual_servoing_tesse.sim.renderer.Renderer` (its label image and
its fixed per-pixel ground points; nothing is projected twice). Per frame, vectorised:

1. labels of the RGB camera (its own size) from ``Renderer.render_labels``;
2. ground pixels: the world-fixed textures (``sim.textures``) sampled at each pixel's ground
   point (``Renderer.ground_cells`` + ``cv2.remap``): asphalt grain and stains (faded with
   the pixel's ground footprint, so far road does not sparkle), tyre tracks, repairs, grime
   at the kerbs, worn paint (paint pixels whose wear value is under the threshold show the
   asphalt), the cone's shadow;
3. the cone: each cone pixel's ray met with the cone's surface gives its height (white
   reflective bands at ``CONE_BANDS``) and its normal (Lambert shading by the sun: a lit and a
   shaded side), the top cap lit from above;
4. buildings: each visible wall drawn with its own colour and sun shading;
5. irradiance per label (sun and sky), vignetting, exposure and white balance, the sky
   gradient, the car's hood (dark paint, a sky highlight that follows the sun), sensor noise
   (a seeded noise field shifted per frame) and optional JPEG artifacts;
6. a lens's blur (``blur``: a Gaussian of that sigma in px, before the sensor noise). The
   labels follow the seg camera's ``edges`` (``centre`` or ``inclusive``); its
   ``antialiased`` is the pixel-centre rule here: a photo's soft edges are the blur's.

Same lighting seed, pose and frame key -> the same bytes.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

import cv2
import numpy as np

from visual_servoing_tesse import config
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.labels import LabelMap
from visual_servoing_tesse.sim import textures
from visual_servoing_tesse.sim.lighting import Lighting
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer
from visual_servoing_tesse.sim.shading import BuildingWalls, cone_hits
from visual_servoing_tesse.sim.scene import (
    L_BUILDING, L_CONE, L_CROSSWALK, L_CURB, L_GUARD, L_LANE, L_POLE, L_ROAD,
    L_ROUNDABOUT, L_SIDEWALK, L_SKY, L_TERRAIN, World, as_pose)

CENTRE_LINE_COLOURS = ("auto", "white", "yellow")


@dataclass
class RgbCameraParams:
    """The RGB camera (``rgb_camera:`` section of params/sim.yaml). It sits on the seg
    camera's mount with its hood; size and FOV default to the seg camera's."""
    width: int = config.field(0, lo=0, hi=4096, unit="px", doc="0 = the seg camera's")
    height: int = config.field(0, lo=0, hi=4096, unit="px", doc="0 = the seg camera's")
    vfov: float = config.field(0.0, lo=0.0, hi=3.0, unit="rad", doc="0 = the seg camera's")
    lighting_seed: int = config.field(0, lo=0, hi=2**31 - 1, unit="-",
                                      doc="0-5 named presets (sim/lighting.py), else random")
    centre_line: str = "auto"      # auto (yellow for even lighting seeds), white or yellow
    paint_wear: float = config.field(0.25, lo=0.0, hi=0.95, unit="-",
                                     doc="fraction of the lane paint worn away")
    paint_contrast: float = config.field(0.8, lo=0.1, hi=1.0, unit="-",
                                         doc="paint's contrast over asphalt, 1 = fresh")
    noise: float = config.field(1.0, lo=0.0, hi=10.0, unit="-",
                                doc="scale of the lighting's sensor noise; 0 = none")
    jpeg_quality: int = config.field(0, lo=0, hi=100, unit="-",
                                     doc="JPEG round trip at this quality; 0 = off")
    solid_shadows: bool = False    # buildings, rails and poles shade the ground too (harder)
    blur: float = config.field(0.0, lo=0.0, hi=5.0, unit="px",
                               doc="Gaussian sigma of the lens's blur; 0 = none")

    def __post_init__(self):
        if self.centre_line not in CENTRE_LINE_COLOURS:
            raise config.ConfigError(f"rgb_camera centre_line must be one of "
                                     f"{CENTRE_LINE_COLOURS}, not {self.centre_line!r}")

    def camera_params(self, seg: CameraParams) -> CameraParams:
        """The label renderer's params for this camera: the seg camera's mount, hood and
        edges (``antialiased`` ones drawn by the pixel-centre rule: the blur softens them)."""
        edges = "centre" if seg.edges == "antialiased" else seg.edges
        return replace(seg, width=self.width or seg.width, height=self.height or seg.height,
                       vfov=self.vfov or seg.vfov, encoding="rgb8", edges=edges)

    def centre_line_yellow(self) -> bool:
        if self.centre_line == "auto":
            return self.lighting_seed % 2 == 0
        return self.centre_line == "yellow"


# ------------------------------------------------------------------ looks (display 0-255)
#: Albedo of each label at irradiance 1, before exposure and white balance.
ALBEDO = {
    L_ROAD: (92, 92, 96), L_CURB: (178, 175, 168), L_SIDEWALK: (160, 156, 148),
    L_TERRAIN: (86, 100, 58), L_BUILDING: (150, 128, 110), L_CONE: (255, 92, 20),
    L_GUARD: (172, 175, 178), L_POLE: (118, 108, 98), L_ROUNDABOUT: (146, 132, 114),
    L_LANE: (232, 232, 226), L_CROSSWALK: (236, 236, 230),
}
YELLOW_PAINT = (232, 180, 38)
CONE_BAND = (246, 246, 242)          # retroreflective white collar
#: Bands of the cone as fractions of its height (a 28-inch cone's 4-inch and 6-inch collars).
CONE_BANDS = ((0.44, 0.58), (0.66, 0.86))
BUILDING_COLOURS = ((158, 120, 96), (182, 172, 150), (128, 128, 132), (170, 150, 120),
                    (110, 92, 80), (196, 190, 180))
HOOD_PAINT = (26, 30, 38)            # dark blue-grey
HOOD_HIGHLIGHT = (190, 200, 215)     # colour of the sky's reflection on the hood
#: Texture contrast per label: (grain, stains, tyre tracks, repairs, kerb grime), [-].
TEXTURE = {
    L_ROAD: (0.16, 0.14, 0.22, 0.30, 0.16), L_LANE: (0.06, 0.04, 0.15, 0.0, 0.0),
    L_CROSSWALK: (0.06, 0.04, 0.15, 0.0, 0.0), L_SIDEWALK: (0.10, 0.08, 0.0, 0.0, 0.0),
    L_CURB: (0.08, 0.06, 0.0, 0.0, 0.0), L_ROUNDABOUT: (0.12, 0.08, 0.0, 0.0, 0.0),
    L_TERRAIN: (0.22, 0.30, 0.0, 0.0, 0.0),
}
GROUND_LABELS = tuple(TEXTURE)
CROSSWALK_WEAR = 0.4       # [-] a crosswalk wears this fraction as fast as the lane paint
SHADOW_DEPTH = 1.0         # [-] fraction of the direct sun a shadow takes away
GROUND_BOUNCE = 0.25       # [-] light reflected by the ground onto vertical surfaces
GRAIN_SCALE = 0.05         # [m] ground footprint of a pixel at which grain fades to 1/sqrt 2
STAIN_SCALE = 1.2          # [m] ... stains fade
VIGNETTE = 0.25            # [-] light lost at the image corners
NOISE_PAD = 64             # [px] of slack in the noise field for the per-frame shift
HOOD_EDGE_GLOW = 0.035     # [-] normalised rows over which the hood's edge highlight fades
HOOD_LEVELS = 32           # hood images cached per frame-dependent highlight strength
HOOD_SHEEN = (0.5, 0.45, 0.06, 0.05)   # [-] the hood's middle highlight: strength, half width,
                                       # rows below the edge and half height (normalised image)
HOOD_SKY = 0.6             # [-] share of the ambient light the hood's paint reflects as sheen
HOOD_SUN = 0.5             # [-] share of the sun it reflects with the sun straight ahead
HOOD_LIT = 0.4             # [-] the hood paint's share of direct ground irradiance (it tilts)
CROSSWALK_FADE = 0.5       # [-] crosswalks lose contrast this much slower than lane paint
SKY_VIEW_VERTICAL = 0.5    # [-] share of the sky a vertical surface sees


def _lut(values: dict, default, dtype) -> np.ndarray:
    lut = np.full((256,) + np.shape(default), default, dtype=dtype)
    for k, v in values.items():
        lut[k] = v
    return lut


class RgbRenderer:
    """Draws RGB images of a World from a car pose (one camera, one lighting)."""

    def __init__(self, world: World, seg_camera: CameraParams, params: RgbCameraParams,
                 labels: LabelMap, lighting: Optional[Lighting] = None):
        self.params = params
        self.lighting = lighting or Lighting.from_seed(params.lighting_seed)
        self.world = world
        self.base = Renderer(world, params.camera_params(seg_camera), labels)
        self.camera: PinholeCamera = self.base.camera
        self.width, self.height = self.base.width, self.base.height
        self._labels = np.empty((self.height, self.width), np.uint8)
        self._wall_ids = np.empty((self.height, self.width), np.uint8)
        raster = world.raster
        tile = textures.tile_texture()
        self._tile = np.concatenate([tile, tile[:1]], axis=0)
        self._tile = np.ascontiguousarray(np.concatenate([self._tile, self._tile[:, :1]], axis=1))
        self._tile_mask = np.int16(len(tile) - 1)
        ny, nx = raster.grid.shape
        self._overlay = textures.world_overlay(world, raster.x0, raster.y0,
                                               raster.x0 + nx * raster.resolution,
                                               raster.y0 + ny * raster.resolution)
        lt = self.lighting
        self._cone_in_shade = False
        if params.solid_shadows and lt.sun > 0:
            ov = self._overlay
            shade = textures.solid_shadows(world, ov, lt.sun_azimuth, lt.sun_elevation)
            self._overlay = replace(ov, grid=np.ascontiguousarray(np.dstack([ov.grid, shade])))
            if world.cone_xy is not None:
                col, row = ((np.array(world.cone_xy) - (ov.x0, ov.y0)) / ov.cell - 0.5)
                r_, c_ = int(round(row)), int(round(col))
                inside = 0 <= r_ < shade.shape[0] and 0 <= c_ < shade.shape[1]
                self._cone_in_shade = inside and shade[r_, c_] >= 128
        self._shadow = None
        if world.cone_xy is not None and lt.sun > 0:
            h, r0, r1 = world.cone_shape
            self._shadow = textures.cone_shadow(world.cone_xy, h, r0, r1, lt.sun_azimuth,
                                                lt.sun_elevation, raster.resolution)
        self._walls = BuildingWalls(world.solids, BUILDING_COLOURS, lt.sun_direction,
                                    lt.ambient, GROUND_BOUNCE * lt.ground_irradiance, lt.sun)
        self._precompute_pixels()
        self._precompute_looks()

    # ---------------------------------------------------------------- fixed per camera
    def _precompute_pixels(self) -> None:
        cam, b = self.camera, self.base
        h, w = self.height, self.width
        vv, uu = np.mgrid[0:h, 0:w]
        pix = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(float)
        rays = cam.rays_base(pix)
        self._rays = (rays / np.linalg.norm(rays, axis=1, keepdims=True)).astype(np.float32)
        # Ground footprint of each ground pixel along the view [m]: how much texture it spans.
        f, zc = cam.k[1, 1], cam.center_base[2]
        gx = b._gx.astype(np.float64) * b.raster.resolution - cam.center_base[0]
        gy = b._gy.astype(np.float64) * b.raster.resolution - cam.center_base[1]
        foot = (gx ** 2 + gy ** 2 + zc ** 2) / (f * zc)
        self._fade_grain = (1.0 / np.sqrt(1.0 + (foot / GRAIN_SCALE) ** 2)).astype(np.float32)
        self._fade_stain = (1.0 / np.sqrt(1.0 + (foot / STAIN_SCALE) ** 2)).astype(np.float32)
        # Elevation of each ray (sky gradient), vignetting.
        xn = (np.arange(w) - cam.k[0, 2]) / cam.k[0, 0]
        yn = (np.arange(h) - cam.k[1, 2]) / cam.k[1, 1]
        self._elevation = np.arctan2(-yn[:, None], np.sqrt(1.0 + xn[None, :] ** 2))
        r2 = (xn[None, :] ** 2 + yn[:, None] ** 2) / (xn[0] ** 2 + yn[0] ** 2)
        self._vignette = (1.0 - VIGNETTE * r2 ** 2).astype(np.float32)
        # Hood: dark paint, brighter toward its edge (grazing reflection of the sky) and a
        # broad highlight across the middle.
        hp = b.params
        edge = hp.hood_top + hp.hood_curve * xn[None, :] ** 2
        below = np.maximum(yn[b.h0:, None] - edge, 0.0)
        glow = np.exp(-below / HOOD_EDGE_GLOW)
        k, half_w, drop, half_h = HOOD_SHEEN
        glow += k * np.exp(-((xn[None, :] / half_w) ** 2) - ((below - drop) / half_h) ** 2)
        self._hood_glow = glow.astype(np.float32)
        self._hood_mask = b._hood_sub.astype(np.uint8)
        self._hood_cache: dict = {}

    def _precompute_looks(self) -> None:
        lt, p = self.lighting, self.params
        self._gain = (lt.exposure * np.array(lt.white_balance)).astype(np.float32)
        albedo = dict(ALBEDO)
        asphalt = np.array(ALBEDO[L_ROAD], float)
        lane = np.array(YELLOW_PAINT if p.centre_line_yellow() else ALBEDO[L_LANE], float)
        albedo[L_LANE] = tuple(asphalt + p.paint_contrast * (lane - asphalt))
        cross_contrast = 1.0 - CROSSWALK_FADE * (1.0 - p.paint_contrast)
        albedo[L_CROSSWALK] = tuple(asphalt + cross_contrast *
                                    (np.array(ALBEDO[L_CROSSWALK], float) - asphalt))
        lut = _lut({k: np.round(v) for k, v in albedo.items()}, (0, 0, 0), np.uint8)
        self._albedo_lut = lut.reshape(256, 1, 3)
        # Irradiance per label: the ground in the sun; vertical things get sky, bounce and
        # (on average over their faces) half the sun's horizontal component.
        e_ground = lt.ground_irradiance
        e_vert = (SKY_VIEW_VERTICAL * lt.ambient + GROUND_BOUNCE * e_ground
                  + SKY_VIEW_VERTICAL * lt.sun * math.cos(lt.sun_elevation))
        irr = {k: e_ground for k in GROUND_LABELS}
        irr.update({L_GUARD: e_vert, L_POLE: e_vert, L_BUILDING: e_vert, L_CONE: e_vert})
        self._irr_lut = _lut(irr, 0.0, np.float32)
        tex = np.zeros((256, 5), np.float32)
        for k, v in TEXTURE.items():
            tex[k] = v
        self._tex_luts = [np.ascontiguousarray(tex[:, i]) for i in range(5)]
        thr = np.zeros(256, np.uint8)
        thr[L_LANE] = round(255 * p.paint_wear)
        thr[L_CROSSWALK] = round(255 * p.paint_wear * CROSSWALK_WEAR)
        self._wear_lut = thr
        direct = SHADOW_DEPTH * lt.sun * math.sin(lt.sun_elevation) / max(e_ground, 1e-6)
        self._shadowable = _lut({k: direct for k in GROUND_LABELS}, 0.0, np.float32)
        # Sky gradient, exposed and white balanced.
        t = np.sqrt(np.clip(self._elevation / (math.pi / 2), 0.0, 1.0))[..., None]
        sky = (np.array(lt.sky_horizon) * (1 - t) + np.array(lt.sky_zenith) * t) * self._gain
        self._sky = np.clip(np.round(sky), 0, 255).astype(np.uint8)
        self._sun = lt.sun_direction
        # Sensor noise: one seeded field (int16 DN), shifted per frame.
        rng = np.random.default_rng([0x5EED, p.lighting_seed])
        self._noise_sigma = lt.noise_sigma * p.noise
        noise = rng.standard_normal((self.height + NOISE_PAD, self.width + NOISE_PAD, 3))
        self._noise = np.round(noise * self._noise_sigma).astype(np.int16)

    # ---------------------------------------------------------------- per frame
    def render_labels(self, pose) -> np.ndarray:
        """The RGB camera's label image (an internal buffer: copy it to keep it)."""
        return self.base.render_labels(pose, out=self._labels)

    def render(self, pose, frame: int = 0) -> np.ndarray:
        """(H, W, 3) uint8 rgb8 image from car ``pose``; ``frame`` keys the sensor noise."""
        p = as_pose(pose)
        b = self.base
        lab = self.base.render_labels(p, out=self._labels)
        v0, v1 = b.v0, b.v1
        ground = self._ground_shade(p, lab[v0:v1]) if v1 > v0 else None   # wears the paint
        albedo = cv2.LUT(cv2.merge([lab, lab, lab]), self._albedo_lut)
        shade = cv2.LUT(lab, self._irr_lut)
        if ground is not None:
            shade[v0:v1] *= ground
        self._shade_walls(p, lab, albedo, shade)
        self._shade_cone(p, lab, albedo, shade)
        shade *= self._vignette
        g = self._gain
        img = cv2.multiply(albedo, cv2.merge([shade * g[0], shade * g[1], shade * g[2]]),
                           dtype=cv2.CV_8U)
        cv2.copyTo(self._sky, (lab == L_SKY).view(np.uint8), img)
        cv2.copyTo(self._hood(p), self._hood_mask, img[b.h0:])
        if self.params.blur > 0:
            img = cv2.GaussianBlur(img, (0, 0), self.params.blur)
        if self._noise_sigma > 0:
            rng = np.random.default_rng([0x0F1E, int(frame) & 0xFFFFFFFF])
            dy, dx = (int(v) for v in rng.integers(0, NOISE_PAD, size=2))
            img = cv2.add(img, self._noise[dy:dy + self.height, dx:dx + self.width],
                          dtype=cv2.CV_8U)
        q = self.params.jpeg_quality
        if q > 0:
            ok, buf = cv2.imencode(".jpg", cv2.cvtColor(img, cv2.COLOR_RGB2BGR),
                                   [cv2.IMWRITE_JPEG_QUALITY, int(q)])
            img = cv2.cvtColor(cv2.imdecode(buf, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        return img

    def _ground_shade(self, p, g: np.ndarray) -> np.ndarray:
        """Texture and shadow factor (n, W) of the ground rows; paint worn off in ``g``."""
        b = self.base
        m1, m2 = cv2.convertMaps(*b.ground_cells(p), cv2.CV_16SC2)
        # Wrapped here (two's complement: & keeps a power-of-two period for negative cells
        # too) into the tile padded by one cell: remap's own BORDER_WRAP is 5x slower.
        np.bitwise_and(m1, self._tile_mask, out=m1)
        tex = cv2.remap(self._tile, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        ov = self._overlay
        m1, m2 = cv2.convertMaps(*b.ground_cells(p, ov.x0, ov.y0, ov.cell), cv2.CV_16SC2)
        over = cv2.remap(ov.grid, m1, m2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=(0, 128, 0, 0))
        worn = tex[:, :, textures.WEAR] < cv2.LUT(g, self._wear_lut)
        np.copyto(g, L_ROAD, where=worn)
        t = self._tex_luts
        f = np.float32
        grain = tex[:, :, textures.GRAIN].astype(f)
        grain -= 128.0
        grain *= self._fade_grain
        stain = tex[:, :, textures.PATCH].astype(f)
        stain -= 128.0
        stain *= self._fade_stain
        repair = over[:, :, textures.REPAIR].astype(f)
        repair -= 128.0
        out = cv2.LUT(g, t[0] * (1 / 128)) * grain
        out += cv2.LUT(g, t[1] * (1 / 128)) * stain
        out -= cv2.LUT(g, t[2] * (1 / 255)) * over[:, :, textures.TYRE]
        out += cv2.LUT(g, t[3] * (1 / 128)) * repair
        out -= cv2.LUT(g, t[4] * (1 / 255)) * over[:, :, textures.EDGE]
        out += 1.0
        sh = self._shadow
        shadow = None
        if sh is not None:
            m1, m2 = cv2.convertMaps(*b.ground_cells(p, sh.x0, sh.y0, sh.cell), cv2.CV_16SC2)
            shadow = cv2.remap(sh.grid, m1, m2, cv2.INTER_LINEAR,
                               borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        if over.shape[2] > textures.SHADOW:
            solid = over[:, :, textures.SHADOW]
            shadow = solid if shadow is None else np.maximum(shadow, solid)
        if shadow is not None:
            out *= 1.0 - cv2.LUT(g, self._shadowable * (1 / 255)) * shadow
        return out

    def _shade_cone(self, p, lab: np.ndarray, albedo: np.ndarray, shade: np.ndarray) -> None:
        """Cone pixels: white bands by height on the cone, Lambert shading by the normal."""
        if self.world.cone_xy is None:
            return
        idx = np.flatnonzero(lab == L_CONE)
        if not len(idx):
            return
        h, r0, r1 = self.world.cone_shape
        axis = p.to_base([self.world.cone_xy])[0]
        z, n, cap = cone_hits(self._rays[idx], self.camera.center_base, axis, h, r0, r1)
        cy, sy = math.cos(p.yaw), math.sin(p.yaw)
        s = self._sun                                    # world -> base frame
        sun = np.array([cy * s[0] + sy * s[1], -sy * s[0] + cy * s[1], s[2]])
        lt = self.lighting
        lit = lt.sun * np.maximum(n @ sun, 0.0) * (0.0 if self._cone_in_shade else 1.0)
        up = n[:, 2]
        # Sky seen by a surface tilted up by asin(up): (1 + up) / 2; the ground: the rest.
        shade.ravel()[idx] = (lt.ambient * (0.5 + 0.5 * up)
                              + GROUND_BOUNCE * lt.ground_irradiance * (0.5 - 0.5 * up) + lit)
        frac = z / h
        band = np.zeros(len(idx), bool)
        for lo, hi in CONE_BANDS:
            band |= (frac >= lo) & (frac <= hi)
        albedo.reshape(-1, 3)[idx[band & ~cap]] = CONE_BAND

    def _shade_walls(self, p, lab: np.ndarray, albedo: np.ndarray, shade: np.ndarray) -> None:
        """Building pixels: the colour and sun of the wall they show."""
        walls = self._walls
        if not len(walls):
            return
        mask = (lab == L_BUILDING).view(np.uint8)
        rows = np.flatnonzero(mask.any(axis=1))
        if not len(rows):
            return
        cam_xy = p.to_world([self.camera.center_base[:2]])[0]
        shown = walls.draw(self.base.world_to_optical(p), self.camera.k, self.width,
                           self.height, cam_xy, self._wall_ids)
        n = len(shown) + 1
        colour = np.zeros((256, 1, 3), np.uint8)
        colour[0, 0] = ALBEDO[L_BUILDING]           # an edge pixel no wall covers
        colour[1:n, 0] = walls.albedo[shown]
        irr = np.zeros(256, np.float32)
        irr[0] = self._irr_lut[L_BUILDING]
        irr[1:n] = walls.irradiance[shown]
        r0, r1 = int(rows[0]), int(rows[-1]) + 1    # only the rows with buildings
        ids, m = self._wall_ids[r0:r1], mask[r0:r1]
        cv2.copyTo(cv2.LUT(cv2.merge([ids, ids, ids]), colour), m, albedo[r0:r1])
        cv2.copyTo(cv2.LUT(ids, irr), m, shade[r0:r1])

    def _hood(self, p) -> np.ndarray:
        """The hood's image: dark paint plus the sky's reflection, stronger with the sun
        ahead (strength quantised to HOOD_LEVELS, images cached)."""
        lt = self.lighting
        rel = lt.sun_azimuth - p.yaw
        # The sun's share: most with the sun ahead and low (a grazing reflection).
        strength = HOOD_SKY * lt.ambient + HOOD_SUN * lt.sun * 0.5 * (1.0 + math.cos(rel)) * (
            1.0 - 0.5 * math.sin(lt.sun_elevation))
        level = int(round(strength * HOOD_LEVELS))
        hood = self._hood_cache.get(level)
        if hood is None:
            e = (1.0 - HOOD_LIT) * lt.ambient + HOOD_LIT * lt.ground_irradiance
            base = np.array(HOOD_PAINT, np.float32) * e
            hl = np.array(HOOD_HIGHLIGHT, np.float32) * (level / HOOD_LEVELS)
            hood = (base + self._hood_glow[:, :, None] * hl) * self._gain
            hood = np.clip(np.round(hood), 0, 255).astype(np.uint8)
            self._hood_cache[level] = hood
        return hood
