"""The simulated RGB camera: deterministic, lit by seed, and drawing what detectors must cope
with (an orange cone with white bands and a shaded side, paint, crosswalks, shadows)."""
import math

import cv2
import numpy as np
import pytest

from visual_servoing_tesse import config
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.sim import scene
from visual_servoing_tesse.sim.lighting import (BRIGHT_SEEDS, DARK_SEEDS, PRESETS, RANDOM_RANGES,
                                                Lighting)
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer
from visual_servoing_tesse.sim.rgb_renderer import CONE_BANDS, RgbCameraParams, RgbRenderer
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.sim.scene import GroundPatch, World, rect_polygon
from visual_servoing_tesse.sim.shading import cone_hits
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.sim.tracks import make_track

SMALL = dict(width=320, height=180)


@pytest.fixture(scope="module")
def labels():
    return load_labels()


@pytest.fixture(scope="module")
def parking():
    return make_track("cone_ahead")


@pytest.fixture(scope="module")
def line():
    return make_track("line_follower_flat")


def rgb(track, labels, lighting=None, **params):
    return RgbRenderer(track.world, CameraParams(), RgbCameraParams(**{**SMALL, **params}),
                       labels, lighting)


def hsv(img):
    return cv2.cvtColor(img, cv2.COLOR_RGB2HSV)


# ------------------------------------------------------------------ output and determinism
def test_output_shape_dtype_contiguous(parking, labels):
    r = rgb(parking, labels)
    img = r.render(parking.start)
    assert img.shape == (180, 320, 3) and img.dtype == np.uint8
    assert img.flags["C_CONTIGUOUS"]
    jpeg = rgb(parking, labels, jpeg_quality=40).render(parking.start)
    assert jpeg.shape == img.shape and jpeg.dtype == np.uint8 and jpeg.flags["C_CONTIGUOUS"]
    assert not np.array_equal(jpeg, img)
    assert np.abs(jpeg.astype(int) - img).mean() < 12.0      # artifacts, not another picture


def test_size_defaults_to_the_seg_camera_and_is_settable():
    sim = Simulator("cone_ahead", camera=CameraParams(width=400, height=300))
    assert (sim.rgb_camera.width, sim.rgb_camera.height) == (400, 300)
    np.testing.assert_allclose(sim.rgb_camera.k, sim.camera.k)
    assert sim.render_rgb().shape == (300, 400, 3)
    sim = Simulator("cone_ahead", rgb_camera=RgbCameraParams(width=256, height=144,
                                                             vfov=math.radians(50)))
    assert sim.render_rgb().shape == (144, 256, 3)
    assert sim.rgb_camera.mount == sim.camera.mount
    assert sim.rgb_camera.k[1, 1] == pytest.approx(72.0 / math.tan(math.radians(25)))


def test_params_fail_loudly():
    with pytest.raises(config.ConfigError, match="centre_line"):
        RgbCameraParams(centre_line="red")
    with pytest.raises(config.ConfigError):
        config.from_mapping(RgbCameraParams, {"lighting_seed": -2})
    with pytest.raises(config.ConfigError):
        config.from_mapping(RgbCameraParams, {"jpeg_quality": 101})


def test_same_seed_pose_and_frame_give_the_same_bytes(parking, labels):
    a = rgb(parking, labels, lighting_seed=7).render(parking.start, frame=12)
    b = rgb(parking, labels, lighting_seed=7).render(parking.start, frame=12)
    assert a.tobytes() == b.tobytes()
    c = rgb(parking, labels, lighting_seed=7).render(parking.start, frame=13)
    assert not np.array_equal(a, c)                             # the sensor noise moves
    assert np.abs(a.astype(int) - c).mean() < 6.0               # ... and only the noise


def test_simulator_render_rgb_repeats_for_the_same_time_and_pose():
    sims = [Simulator("cone_left", rgb_camera=RgbCameraParams(**SMALL)) for _ in range(2)]
    for sim in sims:
        sim.set_command(2.0, 0.1)
        sim.step(1.0)
    assert sims[0].render_rgb().tobytes() == sims[1].render_rgb().tobytes()


def test_seg_render_is_unchanged_by_the_rgb_camera(labels):
    """The seg image stays the label path's colours, byte for byte, RGB camera or not."""
    sim = Simulator("big_cone_parking", rgb_camera=RgbCameraParams(**SMALL))
    plain = Renderer(sim.track.world, CameraParams(), labels)
    st = sim.track.start
    for i, pose in enumerate([st, Pose2D(st.x + 3.0, st.y - 1.0, -0.3),
                              Pose2D(st.x + 6.5, st.y - 2.0, -0.2), Pose2D(0.0, -8.0, 2.0)]):
        sim.reset(pose)
        if i % 2:
            sim.render_rgb()
        seg = sim.render()
        np.testing.assert_array_equal(seg, plain.palette[plain.render_labels(pose)])
        np.testing.assert_array_equal(seg, plain.render(pose))
        sim.render_rgb()
        np.testing.assert_array_equal(sim.render(), seg)


# ------------------------------------------------------------------ lighting
def test_lighting_seeds_bright_dark_and_random():
    assert BRIGHT_SEEDS and DARK_SEEDS and not set(BRIGHT_SEEDS) & set(DARK_SEEDS)
    for s in BRIGHT_SEEDS:
        assert Lighting.from_seed(s).kind == "bright"
    for s in DARK_SEEDS:
        assert Lighting.from_seed(s).kind == "dark"
    assert Lighting.from_seed(99) == Lighting.from_seed(99)
    lo, hi = RANDOM_RANGES["exposure"]
    seen = {Lighting.from_seed(s).sun_azimuth for s in range(len(PRESETS), len(PRESETS) + 20)}
    assert len(seen) == 20
    for s in range(len(PRESETS), len(PRESETS) + 20):
        lt = Lighting.from_seed(s)
        assert lo <= lt.exposure <= hi
        assert RANDOM_RANGES["sun_elevation"][0] <= lt.sun_elevation <= \
            RANDOM_RANGES["sun_elevation"][1]
    with pytest.raises(ValueError):
        Lighting.from_seed(-1)


def test_two_lighting_seeds_differ_and_dark_is_darker(parking, labels):
    bright = rgb(parking, labels, lighting_seed=BRIGHT_SEEDS[0]).render(parking.start)
    dark = rgb(parking, labels, lighting_seed=DARK_SEEDS[-1]).render(parking.start)
    other = rgb(parking, labels, lighting_seed=1).render(parking.start)
    assert np.abs(bright.astype(int) - other).mean() > 5.0
    lab = rgb(parking, labels).render_labels(parking.start)
    road = lab == scene.L_ROAD
    assert hsv(bright)[..., 2][road].mean() > 1.5 * hsv(dark)[..., 2][road].mean()


# ------------------------------------------------------------------ what is drawn
@pytest.mark.parametrize("seed", [BRIGHT_SEEDS[0], DARK_SEEDS[-1], 2])
def test_cone_is_orange_with_a_white_band(labels, seed):
    track = make_track("cone_ahead")
    r = rgb(track, labels, lighting_seed=seed, width=640, height=360, noise=0.0)
    pose = Pose2D(track.start.x + 2.5, track.start.y, 0.0)     # cone 4.5 m ahead
    img = r.render(pose)
    lab = r.render_labels(pose)
    cone = lab == scene.L_CONE
    assert cone.sum() > 400
    h, s, v = (hsv(img)[..., i] for i in range(3))
    orange = cone & (h >= 3) & (h <= 22) & (s >= 150) & (v >= 50)
    white = cone & (s <= 60)
    assert orange.sum() > 0.45 * cone.sum()
    assert white.sum() > 0.15 * cone.sum()
    # A white band: a row of the cone that is almost all white, between orange rows.
    rows = np.nonzero(cone.sum(axis=1) >= 5)[0]
    white_rows = [r_ for r_ in rows if white[r_].sum() >= 0.8 * cone[r_].sum()]
    orange_rows = [r_ for r_ in rows if orange[r_].sum() >= 0.8 * cone[r_].sum()]
    assert white_rows and orange_rows
    assert min(orange_rows) < min(white_rows) < max(orange_rows)   # orange above and below
    assert max(orange_rows) == max(rows) or max(orange_rows) >= max(rows) - 1  # orange foot


def test_cone_side_toward_the_sun_is_brighter(labels):
    track = make_track("cone_ahead")
    pose = Pose2D(track.start.x + 2.5, track.start.y, 0.0)
    for side in (1.0, -1.0):         # sun from the left (+y), then from the right
        lt = PRESETS[0].with_(sun_azimuth=side * math.pi / 2, sun_elevation=math.radians(30))
        r = rgb(track, labels, lighting=lt, width=640, height=360, noise=0.0)
        img = hsv(r.render(pose))[..., 2].astype(float)
        lab = r.render_labels(pose)
        cone = lab == scene.L_CONE
        orange = cone & (hsv(r.render(pose))[..., 1] > 150)
        vs, us = np.nonzero(orange)
        mid = np.median(us)
        on_left, on_right = us < mid - 2, us > mid + 2
        left, right = img[vs[on_left], us[on_left]], img[vs[on_right], us[on_right]]
        lit, dim = (left, right) if side > 0 else (right, left)
        assert lit.mean() > 1.25 * dim.mean()


def test_cone_hits_height_and_normal():
    """A cone of given dims (the 28-inch one, set here on purpose: a unit test of cone_hits)."""
    center = np.array([0.0, 0.0, 1.0])
    axis = np.array([5.0, 0.0])
    # Straight at the cone's side at height 0.355: distance 5 - r(0.355).
    target = np.array([5.0 - 0.11, 0.0, 0.355])
    ray = (target - center) / np.linalg.norm(target - center)
    z, n, cap = cone_hits(ray[None], center, axis, 0.71, 0.18, 0.04)
    assert z[0] == pytest.approx(0.355, abs=1e-3)
    assert n[0, 0] < -0.95 and n[0, 2] > 0 and not cap[0]
    # Down onto the top cap.
    ray = np.array([5.0, 0.0, 0.71]) - center
    z, n, cap = cone_hits((ray / np.linalg.norm(ray))[None], center, axis, 0.71, 0.18, 0.04)
    assert cap[0] and z[0] == pytest.approx(0.71)
    np.testing.assert_allclose(n[0], [0.0, 0.0, 1.0])


def test_cone_bands_are_the_documented_fractions():
    for lo, hi in CONE_BANDS:
        assert 0.3 < lo < hi < 0.95


@pytest.mark.parametrize("seed", [BRIGHT_SEEDS[0], DARK_SEEDS[-1]])
def test_lane_paint_and_crosswalk_are_brighter_than_asphalt(line, labels, seed):
    r = rgb(line, labels, lighting_seed=seed, width=640, height=360, noise=0.0, paint_wear=0.0)
    lane = line.lane
    s0 = 82.5 - 9.0                                  # the crosswalk 9 m ahead
    p, yaw = lane.interp(s0)
    pose = Pose2D(float(p[0, 0]), float(p[0, 1]), float(yaw[0]))
    img = r.render(pose)
    lab = r.render_labels(pose)
    v = hsv(img)[..., 2].astype(float)
    s = hsv(img)[..., 1].astype(float)
    road, paint, cross = (lab == scene.L_ROAD), (lab == scene.L_LANE), (lab == scene.L_CROSSWALK)
    assert paint.sum() > 30 and cross.sum() > 200
    assert v[paint].mean() > v[road].mean() + 35 * Lighting.from_seed(seed).brightness
    assert v[cross].mean() > v[road].mean() + 50 * Lighting.from_seed(seed).brightness
    assert s[cross].mean() < 60                      # white, not tinted


def test_centre_line_colour_by_seed_or_param(line, labels):
    pose = line.start

    def paint_hue(**kw):
        r = rgb(line, labels, width=640, height=360, noise=0.0, paint_wear=0.0, **kw)
        img = hsv(r.render(pose))
        lab = r.render_labels(pose)
        paint = lab == scene.L_LANE
        return np.median(img[..., 0][paint]), np.median(img[..., 1][paint])

    h, s = paint_hue(centre_line="yellow")
    assert 15 <= h <= 35 and s > 100
    h, s = paint_hue(centre_line="white")
    assert s < 60
    assert RgbCameraParams(lighting_seed=2).centre_line_yellow()
    assert not RgbCameraParams(lighting_seed=3).centre_line_yellow()


def test_worn_paint_shows_asphalt(line, labels):
    pose = line.start
    fresh = rgb(line, labels, width=640, height=360, noise=0.0, paint_wear=0.0)
    worn = rgb(line, labels, width=640, height=360, noise=0.0, paint_wear=0.6)
    lab = fresh.render_labels(pose).copy()
    paint = lab == scene.L_LANE
    road_v = hsv(fresh.render(pose))[..., 2][lab == scene.L_ROAD].mean()
    v_fresh = hsv(fresh.render(pose))[..., 2][paint].astype(float)
    v_worn = hsv(worn.render(pose))[..., 2][paint].astype(float)
    gone = v_worn < 0.5 * (road_v + v_fresh.mean())
    assert 0.3 < gone.mean() < 0.9
    assert (v_fresh < 0.5 * (road_v + v_fresh.mean())).mean() < 0.1


def test_cone_shadow_darkens_the_road_away_from_the_sun(labels):
    """On an asphalt lot with the sun ahead, the road between the car and the cone (the
    sun's far side) is darker inside the cone's shadow than beside it, and the sun's side
    of the cone has no shadow."""
    cone = (7.0, 0.0)
    world = World(patches=[GroundPatch(scene.L_ROAD, rect_polygon(-5, -15, 30, 15))],
                  solids=[], cone_xy=cone, margin=3.0)
    track = type(make_track("cone_ahead"))("lot", "parking", world, Pose2D(0.0, 0.0, 0.0))
    lt = PRESETS[0].with_(sun_azimuth=0.0, sun_elevation=math.radians(25.0), noise_sigma=0.0)
    r = rgb(track, labels, lighting=lt, width=640, height=360)
    pose = Pose2D(0.0, 0.0, 0.0)
    img = hsv(r.render(pose))[..., 2].astype(float)
    cam = r.camera
    length = world.cone_shape[0] / math.tan(lt.sun_elevation)   # 1.5 m, toward the car

    def patch_mean(x, y):
        u, v = np.round(cam.project([[x, y, 0.0]])[0]).astype(int)
        return img[v - 1:v + 2, u - 2:u + 3].mean()

    x = cone[0] - 0.5 * length
    shadow = patch_mean(x, cone[1])
    beside = [patch_mean(x, cone[1] + dy) for dy in (-0.8, 0.8)]
    assert shadow < 0.7 * min(beside)
    expected = lt.ambient / lt.ground_irradiance
    assert shadow / np.mean(beside) == pytest.approx(expected, abs=0.12)
    assert patch_mean(cone[0] - 1.3 * length, cone[1]) > 0.85 * min(beside)   # past its tip


def test_sky_gradient_and_dark_hood(parking, labels):
    r = rgb(parking, labels, width=640, height=360, noise=0.0)
    img = r.render(parking.start)
    lab = r.render_labels(parking.start)
    sky = lab == scene.L_SKY
    top = img[0][sky[0]].astype(float).mean(axis=0)
    low_row = max(np.nonzero(sky.any(axis=1))[0]) - 2
    low = img[low_row][sky[low_row]].astype(float).mean(axis=0)
    assert top[2] > top[0] + 40                      # a blue zenith
    assert low.sum() > top.sum() + 60                # a paler horizon
    hood = lab == scene.L_HOOD
    v = hsv(img)[..., 2]
    assert np.median(v[hood]) < 90
    assert v[hood].max() > np.median(v[hood]) + 25   # a highlight


def test_ground_texture_stays_on_the_ground(labels):
    """The asphalt's texture is fixed in the world: a ground point looks the same from two
    poses with the camera in the same place (vignetting divided out)."""
    world = World(patches=[GroundPatch(scene.L_ROAD, rect_polygon(-5, -15, 30, 15))],
                  margin=3.0)
    track = type(make_track("cone_ahead"))("lot", "parking", world, Pose2D(0.0, 0.0, 0.0))
    lt = PRESETS[2].with_(noise_sigma=0.0)
    r = rgb(track, labels, lighting=lt, width=640, height=360)
    a = Pose2D(0.0, 0.0, 0.0)
    yaw = math.radians(8.0)
    mx = r.camera.mount.x
    b = Pose2D(mx - mx * math.cos(yaw), -mx * math.sin(yaw), yaw)   # camera at the same spot
    ia, ib = (r.render(p).astype(np.float32).mean(axis=2) / r._vignette for p in (a, b))
    diffs, means = [], []
    for gx, gy in [(6.5, 0.3), (5.0, -0.4), (6.0, 0.0), (8.0, 0.6), (5.5, 1.2), (7.0, -1.0)]:
        vals = []
        for pose, img in ((a, ia), (b, ib)):
            rel = pose.to_base([(gx, gy)])[0]
            uv = r.camera.project([[rel[0], rel[1], 0.0]])[0]
            vals.append(cv2.getRectSubPix(img, (9, 5), (float(uv[0]), float(uv[1]))).mean())
        diffs.append(abs(vals[0] - vals[1]))
        means.append(vals[0])
    assert np.ptp(means) > 2.0                       # the points differ: there is texture
    assert max(diffs) < 0.25 * np.ptp(means)         # ... which stays with each point


def test_solid_shadows_shade_the_ground_behind_a_building(labels):
    """With ``solid_shadows`` a building shades the ground away from the sun (and the cone
    standing there loses its direct sun); without it, nothing but the cone casts shadows."""
    building = scene.box_solid(scene.L_BUILDING, (10.0, 5.0), (4.0, 4.0), 0.0, 0.0, 6.0)
    world = World(patches=[GroundPatch(scene.L_ROAD, rect_polygon(-5, -15, 40, 15))],
                  solids=[building], cone_xy=(11.0, -1.0), margin=3.0)
    track = type(make_track("cone_ahead"))("lot", "parking", world, Pose2D(0.0, 0.0, 0.0))
    lt = PRESETS[0].with_(sun_azimuth=math.pi / 2, sun_elevation=math.radians(30.0),
                          noise_sigma=0.0)          # sun from +y: the shadow reaches y = -7.4
    pose = Pose2D(0.0, 0.0, 0.0)
    plain, shaded = (rgb(track, labels, lighting=lt, width=640, height=360, solid_shadows=on)
                     for on in (False, True))
    a, b = (hsv(r.render(pose))[..., 2].astype(float) for r in (plain, shaded))

    def at(img, x, y):
        u, v = np.round(plain.camera.project([[x, y, 0.0]])[0]).astype(int)
        return img[v - 1:v + 2, u - 2:u + 3].mean()

    assert at(b, 9.0, 0.5) < 0.7 * at(a, 9.0, 0.5)              # in the building's shadow
    assert at(b, 20.0, 0.0) == pytest.approx(at(a, 20.0, 0.0), abs=1.0)   # in the sun
    assert shaded._cone_in_shade and not plain._cone_in_shade
    cone = plain.render_labels(pose) == scene.L_CONE
    assert b[cone].mean() < 0.8 * a[cone].mean()
