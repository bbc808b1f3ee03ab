"""The seg-cam renderer against the pinhole model: ground points, cone silhouette, colors, hood."""
import math

import cv2
import numpy as np
import pytest

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.labels import UNLABELED_RGB, LabelMap, load_labels
from visual_servoing_tesse.sim import raster, scene
from visual_servoing_tesse.sim.raster import fill_convex, span_fills
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer, make_palette
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.sim.scene import (
    GroundPatch, GuardRail, Polyline, World, cone_solid, disk_polygon, rail_solids, rect_polygon)
from visual_servoing_tesse.sim.tracks import make_track

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

NO_HOOD = dict(hood_top=50.0, hood_curve=0.0)

CONE = default_robot().cone          # the cone a World draws unless told otherwise
CONE_HEIGHT, CONE_BASE_RADIUS, CONE_TOP_RADIUS = CONE.height, CONE.r_base, CONE.r_top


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
    pin = PinholeCamera.from_fov(1280, 720, math.radians(45), SEG_MOUNT)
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


def centre_sides(points, shape, margin=1e-6):
    """Brute force: (surely inside, surely outside) masks of the pixel centres (integer u, v)
    against the convex hull of ``points`` [px], by the signed distance to every hull edge;
    centres within ``margin`` [px] of the outline are in neither."""
    pts = np.asarray(points, dtype=float)
    poly = pts[cv2.convexHull(pts.astype(np.float32), returnPoints=False).ravel()]
    nxt = np.roll(poly, -1, axis=0)
    area2 = np.sum(poly[:, 0] * nxt[:, 1] - nxt[:, 0] * poly[:, 1])
    d = nxt - poly
    dist = np.full(shape, -np.inf)
    # Only the hull's bounding box can be inside.
    (u0, v0), (u1, v1) = np.floor(poly.min(axis=0)), np.ceil(poly.max(axis=0))
    u0, v0 = int(max(u0, 0)), int(max(v0, 0))
    u1, v1 = int(min(u1, shape[1] - 1)), int(min(v1, shape[0] - 1))
    if u0 <= u1 and v0 <= v1:
        vv, uu = np.mgrid[v0:v1 + 1, u0:u1 + 1].astype(float)
        box = np.full(vv.shape, np.inf)
        for (ax, ay), (dx, dy) in zip(poly, d):
            length = math.hypot(dx, dy)
            if length > 0:
                side = (dx * (vv - ay) - dy * (uu - ax)) * math.copysign(1.0, area2) / length
                box = np.minimum(box, side)
        dist[v0:v1 + 1, u0:u1 + 1] = box
    return dist > margin, dist < -margin


def cone_placements(n, seed=0):
    """Car poses seeing the world's cone at (0, 0) 4-18 m ahead, up to 1.5 m aside, at
    sub-pixel positions that vary from pose to pose."""
    rng = np.random.default_rng(seed)
    return [Pose2D(-rng.uniform(4.0, 18.0), rng.uniform(-1.5, 1.5), 0.0) for _ in range(n)]


def projected_cone(r, pose):
    """The renderer's cone solid (world origin) projected with the PinholeCamera: (64, 2)."""
    v = cone_solid(0.0, 0.0, CONE_HEIGHT, CONE_BASE_RADIUS, CONE_TOP_RADIUS).vertices
    return r.camera.project(np.column_stack([pose.to_base(v[:, :2]), v[:, 2]]))


@pytest.mark.parametrize("size", [(720, 480), (640, 360)])
def test_cone_box_edges_match_the_projection_with_pixel_centre_fill(labels, size):
    # The box of the cone's pixels, taken to the pixel edges (first column - 0.5, last
    # column + 0.5, rows likewise), against the projection's exact extremes. A pixel is the
    # cone's iff its centre is inside, as in TESSE/Unity: no edge lies outward by more than
    # half a pixel, and over many sub-pixel placements the edges are right on average (a
    # fill that also takes the pixels an edge only touches is half a pixel out, on average).
    r = Renderer(World(cone_xy=(0.0, 0.0)), CameraParams(*size, **NO_HOOD), labels)
    outward = []
    for pose in cone_placements(40):
        vs, us = np.nonzero(r.render_labels(pose) == scene.L_CONE)
        uv = projected_cone(r, pose)
        outward.append([uv[:, 0].min() - (us.min() - 0.5), (us.max() + 0.5) - uv[:, 0].max(),
                        uv[:, 1].min() - (vs.min() - 0.5), (vs.max() + 0.5) - uv[:, 1].max()])
    outward = np.array(outward)            # [px] left, right, top, bottom
    assert np.all(outward <= 0.5 + 1e-6)
    np.testing.assert_allclose(outward.mean(axis=0), 0.0, atol=0.15)
    assert np.abs(outward).mean() < 0.35   # spread over the whole half-pixel range, not stuck


def test_cone_silhouette_is_exactly_the_pixel_centres_inside_its_projection(labels):
    r = Renderer(World(cone_xy=(0.0, 0.0)), CameraParams(**NO_HOOD), labels)
    for pose in cone_placements(12, seed=1):
        cone = r.render_labels(pose) == scene.L_CONE
        inside, outside = centre_sides(projected_cone(r, pose), cone.shape)
        assert inside.sum() > 50
        assert cone[inside].all() and not cone[outside].any()


def test_fill_convex_labels_exactly_the_pixel_centres_inside(monkeypatch):
    # Random convex polygons: big, small, slivers, partly or wholly off the image.
    forms = []

    def recording_span_fills(*args):
        out = span_fills(*args)
        forms.extend(type(f).__name__ for f in out)
        return out

    monkeypatch.setattr(raster, "span_fills", recording_span_fills)
    rng = np.random.default_rng(2)
    h, w = 60, 80
    for _ in range(400):
        centre = rng.uniform([-10.0, -10.0], [w + 10.0, h + 10.0])
        spread = rng.choice([0.3, 2.0, 10.0, 40.0]) * rng.uniform(0.02, 1.0, size=2)
        pts = centre + rng.normal(size=(int(rng.integers(3, 9)), 2)) * spread
        img = np.zeros((h, w), np.uint8)
        fill_convex(img, pts, 5)
        inside, outside = centre_sides(pts, (h, w))
        assert (img[inside] == 5).all() and not img[outside].any()
    # Both drawing forms ran: the staircase polygon and, for slivers, the run mask.
    assert {"ndarray", "tuple"} <= set(forms)


def test_touching_solids_leave_no_seam(labels):
    # A guard rail of 0.5 m band pieces across the view: along a row through the band,
    # its pixels form one unbroken run (shared edges are inside for both neighbours).
    line = Polyline.from_segments((8.0, 4.0), -math.pi / 2, [("straight", 8.0)])
    rail = rail_solids(line, GuardRail(0.0, 8.0, 0.0, piece=0.5, pole_spacing=100.0))
    r = Renderer(World(solids=rail), CameraParams(**NO_HOOD), labels)
    img = r.render_labels(Pose2D(0.0, 0.0, 0.05))
    for z in (0.4, 0.55, 0.7):
        v = int(round(r.camera.project([[8.0, 0.0, z]])[0][1]))
        cols = np.nonzero(img[v] == scene.L_GUARD)[0]
        assert len(cols) > 100
        assert np.all(np.diff(cols) == 1)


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
    far = r.camera.project([[14.0, -1.5, 0.55]])[0]   # inside the band (its end is at 15 m)
    assert img[int(round(far[1])), int(round(far[0]))] == scene.L_GUARD


def test_rendering_is_deterministic(labels):
    track = make_track("line_follower_flat")
    r = Renderer(track.world, CameraParams(), labels)
    np.testing.assert_array_equal(r.render(track.start), r.render(track.start))
