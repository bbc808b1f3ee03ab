"""The seg-cam renderer against the pinhole model: ground points, cone silhouette, colors, hood."""
import math

import numpy as np
import pytest

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.labels import UNLABELED_RGB, LabelMap, load_labels
from visual_servoing_tesse.sim import scene
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer, make_palette
from visual_servoing_tesse.sim.scene import (
    CONE_BASE_RADIUS, CONE_HEIGHT, CONE_TOP_RADIUS, GroundPatch, GuardRail, Polyline, Pose2D,
    World, disk_polygon, rail_solids, rect_polygon)
from visual_servoing_tesse.sim.tracks import make_track

NO_HOOD = dict(hood_top=50.0, hood_curve=0.0)


@pytest.fixture(scope="module")
def labels():
    return load_labels()


def square(cx, cy, half=0.1):
    return rect_polygon(cx - half, cy - half, cx + half, cy + half)


def label_centroid(img, label):
    vs, us = np.nonzero(img == label)
    assert len(us), f"label {label} not in the image"
    return np.array([us.mean(), vs.mean()])


@pytest.mark.parametrize("pose", [Pose2D(0.0, 0.0, 0.0), Pose2D(3.0, -2.0, 0.7),
                                  Pose2D(-5.0, 4.0, -2.5)])
@pytest.mark.parametrize("rel", [(6.0, 0.0), (9.0, 2.5), (14.0, -4.0), (4.2, -0.8)])
def test_ground_point_lands_where_the_pinhole_model_says(labels, pose, rel):
    target = pose.to_world([rel])[0]
    patch = disk_polygon(target, 0.3, 720)
    world = World(patches=[GroundPatch(scene.L_LANE, patch)], resolution=0.004, margin=2.0)
    r = Renderer(world, CameraParams(**NO_HOOD), labels)
    img = r.render_labels(pose)
    expect = r.camera.project([[rel[0], rel[1], 0.0]])[0]
    u, v = np.round(expect).astype(int)
    assert img[v, u] == scene.L_LANE
    # Every pixel whose ray meets the ground inside the disk shows it, and no other pixel
    # does, except where the ray's ground point is within a raster cell of the disk's edge.
    h, w = img.shape
    vv, uu = np.mgrid[0:h, 0:w]
    ground = r.camera.intersect_plane(np.stack([uu.ravel(), vv.ravel()], 1).astype(float))
    ok = np.isfinite(ground[:, 0])
    dist = np.full(len(ground), np.inf)
    dist[ok] = np.hypot(*(pose.to_world(ground[ok, :2]) - target).T)
    inside = dist < 0.3
    shown = img.ravel() == scene.L_LANE
    assert inside.sum() > 20
    wrong = inside != shown
    assert np.all(np.abs(dist[wrong] - 0.3) < 1.5 * world.resolution)


@pytest.mark.parametrize("name", ["big_cone_parking", "line_follower_flat", "line_bend_left"])
def test_every_ground_pixel_shows_the_world_where_its_ray_meets_the_ground(labels, name):
    track = make_track(name)
    r = Renderer(track.world, CameraParams(**NO_HOOD), labels)
    pose = track.start
    img = r.render_labels(pose)
    h, w = img.shape
    vv, uu = np.mgrid[0:h, 0:w]
    pix = np.stack([uu.ravel(), vv.ravel()], axis=1).astype(float)
    ground = r.camera.intersect_plane(pix)
    ok = np.isfinite(ground[:, 0]) & (ground[:, 0] < 60.0)
    world_xy = pose.to_world(ground[ok, :2])
    expect = track.world.raster.lookup(world_xy)
    got = img.ravel()[ok]
    is_ground = np.isin(got, [scene.L_ROAD, scene.L_CURB, scene.L_SIDEWALK, scene.L_TERRAIN,
                              scene.L_LANE, scene.L_ROUNDABOUT, scene.L_CROSSWALK])
    # Solids cover some ground; elsewhere the label is the raster's at the ray's ground point
    # (up to float32 rounding at cell borders).
    assert np.mean(got[is_ground] == expect[is_ground]) > 0.999


def test_ground_projection_other_size_and_fov(labels):
    cam = CameraParams(width=1280, height=720, vfov=math.radians(45), **NO_HOOD)
    world = World(patches=[GroundPatch(scene.L_CROSSWALK, square(12.0, 1.5))], resolution=0.01)
    r = Renderer(world, cam, labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.0))
    pin = PinholeCamera.from_fov(1280, 720, math.radians(45))
    np.testing.assert_allclose(label_centroid(img, scene.L_CROSSWALK),
                               pin.project([[12.0, 1.5, 0.0]])[0], atol=1.0)


@pytest.mark.parametrize("distance", [4.0, 6.0, 9.0, 13.0, 18.0])
def test_cone_silhouette_matches_its_distance(labels, distance):
    world = World(cone_xy=(distance, 0.0))
    r = Renderer(world, CameraParams(**NO_HOOD), labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.0))
    vs, us = np.nonzero(img == scene.L_CONE)
    cam = r.camera
    # Seen from above its top, the cone's image spans from the far top rim to the near base.
    top = cam.project([[distance + CONE_TOP_RADIUS, 0.0, CONE_HEIGHT]])[0][1]
    bottom = cam.project([[distance - CONE_BASE_RADIUS, 0.0, 0.0]])[0][1]
    assert vs.min() == pytest.approx(top, abs=1.0)
    assert vs.max() == pytest.approx(bottom, abs=1.0)
    # Base width: the base circle's tangents from the camera.
    width_px = us.max() - us.min() + 1
    expect_w = 2 * CONE_BASE_RADIUS * cam.k[0, 0] / (distance - cam.mount.x)
    assert width_px == pytest.approx(expect_w, rel=0.1, abs=2.0)
    # The cone axis sits at the column of its centre (0.05 m right of the camera).
    assert us.mean() == pytest.approx(cam.project([[distance, 0.0, 0.3]])[0][0], abs=1.0)


def test_cone_occludes_what_is_behind_and_is_occluded_by_what_is_in_front(labels):
    line = Polyline.from_segments((9.0, 3.0), -math.pi / 2, [("straight", 6.0)])
    behind = rail_solids(line, GuardRail(0.0, 6.0, 0.0, z0=0.0, z1=1.0, pole_spacing=100.0))
    r = Renderer(World(solids=behind, cone_xy=(7.0, 0.0)), CameraParams(**NO_HOOD), labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.0))
    u, v = np.round(r.camera.project([[7.0, 0.0, 0.4]])[0]).astype(int)
    assert img[v, u] == scene.L_CONE
    assert (img == scene.L_GUARD).any()
    line = Polyline.from_segments((5.0, 3.0), -math.pi / 2, [("straight", 6.0)])
    front = rail_solids(line, GuardRail(0.0, 6.0, 0.0, z0=0.0, z1=1.0, pole_spacing=100.0))
    r = Renderer(World(solids=front, cone_xy=(7.0, 0.0)), CameraParams(**NO_HOOD), labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.0))
    assert not (img == scene.L_CONE).any()


def test_hood_covers_the_bottom_rows_as_in_tesse(labels):
    track = make_track("big_cone_parking")
    r = Renderer(track.world, CameraParams(), labels)
    img = r.render_labels(track.start)
    h, w = img.shape
    assert (img[-1] == scene.L_HOOD).all()
    centre = img[:, w // 2] == scene.L_HOOD
    first = int(np.argmax(centre))
    assert centre[first:].all()
    assert 0.18 <= (h - first) / h <= 0.20
    # Curved: the sides are covered less than the centre, but still some 15%.
    side = int(np.argmax(img[:, 0] == scene.L_HOOD))
    assert first < side < h * 0.88
    # Above the hood at the centre column: ground, no hood.
    assert not (img[: first, :] == scene.L_HOOD).any()


def test_sky_is_white_above_the_horizon(labels):
    r = Renderer(World(), CameraParams(**NO_HOOD), labels)
    rgb = r.render(Pose2D(0.0, 0.0, 0.0))
    horizon = int(math.floor(r.camera.horizon_v()))
    assert (rgb[: horizon + 1] == UNLABELED_RGB).all()
    assert (rgb[horizon + 1:] == labels.rgb("Cliff_5x14_V01_LOD1")).all()


def _colors(img):
    return {tuple(c) for c in np.unique(img.reshape(-1, 3), axis=0)}


@pytest.mark.parametrize("name", ["big_cone_parking", "line_follower_flat"])
def test_every_pixel_has_an_exact_label_color(labels, name):
    track = make_track(name)
    r = Renderer(track.world, CameraParams(), labels)
    rgb = r.render(track.start)
    allowed = {labels.rgb(n) for n in scene.LABEL_NAMES.values()} | {UNLABELED_RGB}
    seen = _colors(rgb)
    assert seen <= allowed
    assert labels.rgb("body") in seen
    expect = "model" if name == "big_cone_parking" else "Decal_Road_Border_left(Clone)"
    assert labels.rgb(expect) in seen


def test_bgr8_swaps_channels(labels):
    track = make_track("big_cone_parking")
    rgb = Renderer(track.world, CameraParams(), labels).render(track.start)
    bgr = Renderer(track.world, CameraParams(encoding="bgr8"), labels).render(track.start)
    np.testing.assert_array_equal(rgb[:, :, ::-1], bgr)


def test_course_mapping_csv_renders_the_same_colors(shared_dir, labels):
    full = LabelMap.from_csv(f"{shared_dir}/reference/tesse_windridge_city_scene_segmentation"
                             "_mapping.csv")
    np.testing.assert_array_equal(make_palette(full), make_palette(labels))


def test_solids_straddling_the_near_plane_are_clipped_not_dropped(labels):
    # A rail running from behind the car to ahead of it, right beside the camera.
    line = Polyline.from_segments((-5.0, -1.5), 0.0, [("straight", 20.0)])
    rail = rail_solids(line, GuardRail(0.0, 20.0, 0.0, piece=20.0, pole_spacing=100.0))
    r = Renderer(World(solids=rail), CameraParams(**NO_HOOD), labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.0))
    # The band fills the lower right corner region and reaches the right image edge.
    cols = np.nonzero((img == scene.L_GUARD).any(axis=0))[0]
    assert cols.max() == img.shape[1] - 1
    far = r.camera.project([[15.0, -1.5, 0.55]])[0]
    assert img[int(round(far[1])), int(round(far[0]))] == scene.L_GUARD


def test_rendering_is_deterministic(labels):
    track = make_track("line_follower_flat")
    r = Renderer(track.world, CameraParams(), labels)
    np.testing.assert_array_equal(r.render(track.start), r.render(track.start))
