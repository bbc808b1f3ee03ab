"""Named tracks and random starts: spawns as specified, lane geometry, ground-truth helpers."""
import math

import numpy as np
import pytest

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.sim import scene
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.sim.scene import Polyline
from visual_servoing_tesse.sim.tracks import (
    TRACK_NAMES, make_track, parking_world, random_parking_start)

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

ROBOT = default_robot()
CAM = PinholeCamera.from_fov(720, 480, math.pi / 3, SEG_MOUNT)
BUMPER, CONE_HEIGHT = ROBOT.vehicle.bumper_offset, ROBOT.cone.height
PARKING_TARGET = (BUMPER + 0.46, BUMPER + 0.61)


def test_all_names_build_and_unknown_fails():
    for name in TRACK_NAMES:
        t = make_track(name)
        assert t.name == name and t.kind in ("parking", "line")
    with pytest.raises(ValueError, match="unknown track"):
        make_track("nope")


def test_big_cone_parking_spawn_like_the_course():
    t = make_track("big_cone_parking")
    x, y = t.cone_in_base(t.start)
    assert 8.0 <= x <= 10.0 and 1.0 <= abs(y) <= 3.5      # ahead, somewhat off-axis
    u, v = CAM.project([[x, y, CONE_HEIGHT / 2]])[0]
    assert 0 < u < 720 and 0 < v < 480


@pytest.mark.parametrize("name,check", [
    ("cone_ahead", lambda x, y: abs(y) < 0.5 and 4 < x < 10),
    ("cone_left", lambda x, y: y > 2.0),
    ("cone_right", lambda x, y: y < -2.0),
    ("cone_near", lambda x, y: x < 5.0),
    ("cone_far", lambda x, y: x > 14.0),
    ("cone_too_close", lambda x, y: x < sum(PARKING_TARGET) / 2 and x > BUMPER + ROBOT.cone.r_base),
])
def test_named_parking_starts(name, check):
    t = make_track(name)
    x, y = t.cone_in_base(t.start)
    assert check(x, y), (x, y)
    u, _ = CAM.project([[x, y, CONE_HEIGHT]])[0]
    assert 0 <= u < 720


def test_random_parking_starts_are_in_range_in_view_and_repeat():
    world = parking_world()
    for seed in range(40):
        pose = random_parking_start(np.random.default_rng(seed), world)
        x, y = world.cone_in_base(pose)
        assert 3.0 <= math.hypot(x, y) <= 18.0
        u, _ = CAM.project([[x, y, CONE_HEIGHT / 2]])[0]
        assert 0 <= u < 720
        cam_xy = pose.to_world([[CAM.mount.x, CAM.mount.y]])[0]
        assert world.line_of_sight_clear(cam_xy, world.cone_xy)
    a = make_track("big_cone_parking", seed=5).start
    b = make_track("big_cone_parking", seed=5).start
    c = make_track("big_cone_parking", seed=6).start
    assert a == b and a != c


def _signed_curvature_radii(lane: Polyline):
    yaw = np.unwrap(lane.yaw)
    k = np.gradient(yaw, lane.s)
    return 1.0 / k[np.abs(k) > 1e-3]


def test_line_follower_flat_road():
    t = make_track("line_follower_flat")
    lane = t.lane
    assert lane.length >= 200.0
    s0 = t.along_track((t.start.x, t.start.y))
    assert lane.length - s0 >= 170.0
    assert abs(t.cross_track_error((t.start.x, t.start.y))) < 1e-6
    # Bends of 25 m and 30 m radius, both ways, in the first 175 m ahead.
    seg = lane.s <= s0 + 175.0
    radii = np.round(_signed_curvature_radii(Polyline(lane.points[seg], lane.yaw[seg])))
    assert {30.0, -25.0, -30.0} <= set(radii.tolist())
    assert 25.0 in set(np.round(_signed_curvature_radii(lane)).tolist())
    # The start is on a dashed centre line: marker paint under and ahead of the car.
    road = t.world.roads[0]
    styles = [m.style for m in road.markings if m.s0 <= s0 <= m.s1]
    assert styles == ["dashed"]
    assert {m.style for m in road.markings} >= {"dashed", "double"}
    assert 0.10 <= road.markings[0].width <= 0.15


def test_cross_track_error_sign_and_along_track():
    t = make_track("line_follower_flat")
    p = t.start
    left = Pose2D(p.x, p.y, p.yaw).to_world([[0.0, 1.0], [3.0, -0.5]])
    np.testing.assert_allclose(t.cross_track_error(left), [1.0, -0.5], atol=1e-6)
    assert t.along_track(left[1]) == pytest.approx(t.along_track((p.x, p.y)) + 3.0, abs=1e-6)


def test_named_line_starts_see_their_paint():
    expect = {"line_double": "double", "line_dashed": "dashed"}
    for name, style in expect.items():
        t = make_track(name)
        s0 = t.along_track((t.start.x, t.start.y))
        road = t.world.roads[0]
        assert [m.style for m in road.markings if m.s0 <= s0 <= m.s1] == [style]
    for name, sign in (("line_bend_left", 1.0), ("line_bend_right", -1.0)):
        t = make_track(name)
        s0 = t.along_track((t.start.x, t.start.y))
        ahead = (t.lane.s > s0) & (t.lane.s < s0 + 20.0)
        turn = np.unwrap(t.lane.yaw[ahead])
        assert np.sign(turn[-1] - turn[0]) == sign


def test_random_line_starts_near_the_centre_line_with_room_ahead():
    for seed in range(20):
        t = make_track("line_follower_flat", seed=seed)
        xy = (t.start.x, t.start.y)
        assert abs(t.cross_track_error(xy)) <= 0.5 + 1e-9
        assert t.lane.length - t.along_track(xy) >= 175.0 - 1e-6


def test_distractors_are_in_the_worlds():
    for name in ("big_cone_parking", "line_follower_flat"):
        w = make_track(name).world
        labels = {s.label for s in w.solids}
        assert {scene.L_GUARD, scene.L_POLE, scene.L_BUILDING} <= labels
        grid = set(np.unique(w.raster.grid[::4, ::4]).tolist())
        assert {scene.L_ROUNDABOUT, scene.L_CROSSWALK, scene.L_LANE, scene.L_CURB,
                scene.L_SIDEWALK, scene.L_ROAD, scene.L_TERRAIN} <= grid


def test_guard_rail_band_height():
    w = make_track("line_follower_flat").world
    rails = [s for s in w.solids if s.label == scene.L_GUARD]
    z = np.concatenate([s.vertices[:, 2] for s in rails])
    assert z.min() == pytest.approx(0.3) and z.max() == pytest.approx(0.8)
