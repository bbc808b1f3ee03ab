"""Named tracks (a World plus a start pose) and seeded random starts, ROS-free.

``make_track(name, seed=None)`` returns a :class:`Track`. Names (``TRACK_NAMES``):

parking family (one open lot with the cone at world (9.0, -2.2); starts differ):
  ``big_cone_parking``  the course's spawn: cone 9.0 m ahead, 2.2 m to the right
  ``cone_ahead``        cone 7 m straight ahead
  ``cone_left``         cone 8 m ahead, 3.5 m left      ``cone_right``  ... 3.5 m right
  ``cone_near``         cone 4 m ahead (base hidden by the hood)
  ``cone_far``          cone 16 m ahead
  ``cone_too_close``    cone centre 2.6 m ahead of base_link_gt: closer than the parking
                        target (2.66-2.81 m), the car must back off
line family (one 280 m road of straights and 25 m / 30 m arcs, both ways):
  ``line_follower_flat`` the course's spawn: on the dashed centre line, 170+ m of road
                        ahead through a left R30, a right R25 and a right R30 bend
  ``line_dashed``       on a dashed straight      ``line_double``  on a double line
  ``line_bend_left``    7.8 m before a left R25 bend
  ``line_bend_right``   7 m before a right R25 bend, just after a crosswalk

With ``seed`` (an int) the start is drawn from ``np.random.default_rng(seed)``: for
the parking family by :func:`random_parking_start` (cone 3-18 m from base_link_gt,
inside the camera's view, a clear line of sight), for the line family by
:func:`random_line_start` (on the centre line with small offsets, 175 m ahead).
The worlds are cached: tracks of one family share one World (treat it as read-only).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Optional, Tuple, Union

import numpy as np

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.pose import Pose2D, as_pose
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.sim.scene import (
    L_BUILDING, L_CURB, L_ROAD, L_ROUNDABOUT, L_SIDEWALK, GroundPatch, GuardRail, Marking,
    Polyline, Road, World, box_solid, disk_polygon, rail_solids, rect_polygon)

#: [m] the cone in the world: the course's spawn puts it 9.0 m ahead and 2.2 m right of the
#: car (a coordinate of the spawn; the bumper offset is another 2.2, in params/robot.yaml)
PARKING_CONE_XY = (9.0, -2.2)

#: Parking family: cone position in base_link_gt at the start (car yaw 0).
_PARKING_STARTS = {
    "big_cone_parking": (9.0, -2.2),
    "cone_ahead": (7.0, 0.0),
    "cone_left": (8.0, 3.5),
    "cone_right": (8.0, -3.5),
    "cone_near": (4.0, 0.3),
    "cone_far": (16.0, -1.5),
    "cone_too_close": (2.6, 0.0),
}

#: Line family: arc length of the start on the centre line [m].
_LINE_STARTS = {
    "line_follower_flat": 5.0,
    "line_dashed": 188.0,
    "line_double": 131.0,
    "line_bend_left": 200.0,
    "line_bend_right": 85.0,
}

TRACK_NAMES: Tuple[str, ...] = tuple(_PARKING_STARTS) + tuple(_LINE_STARTS)
PARKING_TRACK_NAMES: Tuple[str, ...] = tuple(_PARKING_STARTS)
LINE_TRACK_NAMES: Tuple[str, ...] = tuple(_LINE_STARTS)

# The line-follower road: (kind, length) or (kind, radius, signed angle); s at the right.
LINE_SEGMENTS = (
    ("straight", 25.0),                       # 0 - 25
    ("arc", 30.0, math.radians(90)),          # 25 - 72.1    left R30
    ("straight", 20.0),                       # 72.1 - 92.1  (crosswalk at 82.5)
    ("arc", 25.0, -math.radians(90)),         # 92.1 - 131.4 right R25
    ("straight", 25.0),                       # 131.4 - 156.4
    ("arc", 30.0, -math.radians(60)),         # 156.4 - 187.8 right R30
    ("straight", 20.0),                       # 187.8 - 207.8
    ("arc", 25.0, math.radians(75)),          # 207.8 - 240.5 left R25
    ("straight", 40.0),                       # 240.5 - 280.5
)
LINE_CROSSWALK_S = 82.5
LINE_DOUBLE = (115.0, 160.0)


@dataclass
class Track:
    """A world, a start pose and, for line tracks, the lane centre line to follow."""
    name: str
    kind: str                   # "parking" or "line"
    world: World
    start: Pose2D
    lane: Optional[Polyline] = None
    seed: Optional[int] = None

    @property
    def lane_centerline(self) -> Optional[np.ndarray]:
        """(N,2) world polyline of the lane centre line (the painted centre marking), or None."""
        return None if self.lane is None else self.lane.points

    @property
    def cone_xy(self) -> Optional[Tuple[float, float]]:
        return self.world.cone_xy

    def cone_in_base(self, pose) -> np.ndarray:
        """Cone centre on the ground in base_link_gt of ``pose`` [m] (see World.cone_in_base)."""
        return self.world.cone_in_base(pose)

    def lane_coordinates(self, xy):
        """(arc length along the lane [m], signed distance to its centre line [m], + = left)
        of world point(s), from one projection onto the lane."""
        if self.lane is None:
            raise ValueError(f"track {self.name!r} has no lane")
        arr = np.asarray(xy, dtype=float)
        s, d = self.lane.project(arr.reshape(-1, 2))
        return (float(s[0]), float(d[0])) if arr.ndim == 1 else (s, d)

    def cross_track_error(self, xy) -> Union[np.ndarray, float]:
        """Signed distance [m] of world point(s) to the lane centre line, positive = left of it."""
        return self.lane_coordinates(xy)[1]

    def along_track(self, xy) -> Union[np.ndarray, float]:
        """Arc length [m] along the lane of the nearest centre-line point to world point(s)."""
        return self.lane_coordinates(xy)[0]


# ----------------------------------------------------------------------------- worlds
def _buildings_along(path: Polyline, rng, s_values, clearance: float, roads) -> list:
    solids = []
    for s in s_values:
        for side in (-1.0, 1.0):
            size = (rng.uniform(8, 16), rng.uniform(8, 14))
            offset = side * (clearance + size[1] / 2 + rng.uniform(0, 6))
            p, yaw = path.interp(s)
            n = np.array([-math.sin(yaw[0]), math.cos(yaw[0])])
            c = p[0] + offset * n
            radius = 0.5 * math.hypot(*size)
            if any(np.min(np.abs(r.path.project(c[None])[1])) < clearance + radius * 0.9
                   for r in roads):
                continue   # too near a road (e.g. inside a bend): skip
            solids.append(box_solid(L_BUILDING, c, size, float(yaw[0]), 0.0, rng.uniform(6, 20)))
    return solids


@functools.lru_cache(maxsize=None)
def parking_world(resolution: float = 0.02) -> World:
    """An open lot beside a straight road, the cone at PARKING_CONE_XY, distractors around."""
    side = 3.5 + 0.3 + 2.0
    road_a = Road(Polyline.from_segments((-60.0, 1.75), 0.0, [("straight", 140.0)]),
                  markings=[Marking("dashed", 0.0, 61.5), Marking("dashed", 67.5, 140.0)],
                  crosswalks=[64.5])
    road_b = Road(Polyline.from_segments((62.0, -60.0), math.pi / 2, [("straight", 120.0)]),
                  markings=[Marking("double", 0.0, 120.0)])
    lot = (-25.0, -28.0, 48.0, 1.75 - 3.5)
    patches = [
        GroundPatch(L_SIDEWALK, rect_polygon(lot[0] - 2.3, lot[1] - 2.3, lot[2] + 2.3, lot[3])),
        GroundPatch(L_CURB, rect_polygon(lot[0] - 0.3, lot[1] - 0.3, lot[2] + 0.3, lot[3])),
        GroundPatch(L_ROAD, rect_polygon(*lot)),
        GroundPatch(L_ROUNDABOUT, disk_polygon((18.0, -10.0), 2.5)),
        GroundPatch(L_ROUNDABOUT, disk_polygon((-12.0, -16.0), 2.0)),
    ]
    solids = []
    # Guard rails: along the lot's far side, and across the road on its north side.
    far_edge = Polyline.from_segments((lot[0] + 3.0, lot[1] + 1.0), 0.0, [("straight", 60.0)])
    solids += rail_solids(far_edge, GuardRail(0.0, 60.0, 0.0))
    solids += rail_solids(road_a.path, GuardRail(45.0, 100.0, side + 0.3))
    rng = np.random.default_rng(7)
    for x in np.arange(-40.0, 60.0, 18.0):
        solids.append(box_solid(L_BUILDING, (x, 26.0 + rng.uniform(0, 6)),
                                (rng.uniform(10, 16), rng.uniform(8, 12)), 0.0, 0.0,
                                rng.uniform(8, 22)))
        solids.append(box_solid(L_BUILDING, (x + 7.0, -40.0 - rng.uniform(0, 6)),
                                (rng.uniform(10, 16), rng.uniform(8, 12)), 0.0, 0.0,
                                rng.uniform(8, 22)))
    for y in np.arange(-30.0, 30.0, 16.0):
        solids.append(box_solid(L_BUILDING, (76.0 + rng.uniform(0, 4), y),
                                (rng.uniform(8, 12), rng.uniform(10, 14)), 0.0, 0.0,
                                rng.uniform(8, 22)))
    return World([road_a, road_b], patches, solids, cone_xy=PARKING_CONE_XY,
                 resolution=resolution)


@functools.lru_cache(maxsize=None)
def line_world(resolution: float = 0.02) -> World:
    """The line-follower road: 280 m of straights and 25/30 m arcs, dashed and double paint."""
    path = Polyline.from_segments((0.0, 0.0), 0.0, LINE_SEGMENTS)
    cw0, cw1 = LINE_CROSSWALK_S - 2.5, LINE_CROSSWALK_S + 2.5
    markings = [Marking("dashed", 0.0, cw0), Marking("dashed", cw1, LINE_DOUBLE[0]),
                Marking("double", *LINE_DOUBLE), Marking("dashed", LINE_DOUBLE[1], path.length)]
    out = 3.5 + 0.3 + 2.0 + 0.3
    rails = [GuardRail(20.0, 77.0, -out), GuardRail(88.0, 136.0, out),
             GuardRail(152.0, 192.0, out), GuardRail(204.0, 245.0, -out)]
    road = Road(path, markings=markings, crosswalks=[LINE_CROSSWALK_S], rails=rails)
    p, yaw = path.interp(140.0)
    n = np.array([-math.sin(yaw[0]), math.cos(yaw[0])])
    patches = [GroundPatch(L_ROUNDABOUT, disk_polygon(p[0] + 11.0 * n, 3.0))]
    rng = np.random.default_rng(11)
    solids = _buildings_along(path, rng, np.arange(10.0, path.length, 22.0), 12.0, [road])
    return World([road], patches, solids, cone_xy=None, resolution=resolution)


# ----------------------------------------------------------------------------- starts
def _default_camera() -> PinholeCamera:
    """The camera random starts are chosen for: the seg camera of the simulator's default
    robot (params/robot.yaml), 720x480 at 60 deg."""
    return PinholeCamera.from_fov(720, 480, math.pi / 3, default_robot().camera())


def random_parking_start(rng: np.random.Generator, world: Optional[World] = None,
                         distance: Tuple[float, float] = (3.0, 18.0),
                         camera: Optional[PinholeCamera] = None, margin_px: float = 20.0,
                         max_tries: int = 1000) -> Pose2D:
    """A car pose with the world's cone ``distance`` m from base_link_gt, inside the camera
    image (cone axis at mid-height at least ``margin_px`` from the left/right edges), any
    heading, and no solid on the ground line between camera and cone or at the car."""
    world = world or parking_world()
    camera = camera or _default_camera()
    cone = np.array(world.cone_xy)
    for _ in range(max_tries):
        d = rng.uniform(*distance)
        bearing = rng.uniform(-math.pi / 2, math.pi / 2)
        rel = np.array([d * math.cos(bearing), d * math.sin(bearing)])
        uv = camera.project([[rel[0], rel[1], world.cone_shape[0] / 2]])[0]
        if not np.all(np.isfinite(uv)) or not margin_px <= uv[0] <= camera.width - 1 - margin_px:
            continue
        yaw = rng.uniform(-math.pi, math.pi)
        c, s = math.cos(yaw), math.sin(yaw)
        car = cone - np.array([c * rel[0] - s * rel[1], s * rel[0] + c * rel[1]])
        pose = Pose2D(float(car[0]), float(car[1]), float(yaw))
        cam_xy = pose.to_world([[camera.mount.x, camera.mount.y]])[0]
        if not world.line_of_sight_clear(cam_xy, cone):
            continue
        body = pose.to_world([[-2.4, 0.0], [2.4, 0.0]])
        if not world.line_of_sight_clear(body[0], body[1], step=0.2):
            continue   # the car would stand in a rail or building
        return pose
    raise RuntimeError("no valid random parking start found")


def random_line_start(rng: np.random.Generator, lane: Polyline, ahead: float = 175.0,
                      lateral: float = 0.5, heading: float = 0.15) -> Pose2D:
    """A pose near the centre line with at least ``ahead`` m of lane in front: lateral offset
    within +-``lateral`` m, heading error within +-``heading`` rad."""
    s_max = max(0.0, lane.length - ahead)
    s = rng.uniform(min(3.0, s_max), s_max)
    p, yaw = lane.interp(s)
    d = rng.uniform(-lateral, lateral)
    n = np.array([-math.sin(yaw[0]), math.cos(yaw[0])])
    xy = p[0] + d * n
    return Pose2D(float(xy[0]), float(xy[1]), float(yaw[0] + rng.uniform(-heading, heading)))


def make_track(name: str, seed: Optional[int] = None, resolution: float = 0.02) -> Track:
    """The named track (see ``TRACK_NAMES``); a ``seed`` randomises its start."""
    if name in _PARKING_STARTS:
        world = parking_world(resolution)
        if seed is None:
            rel = _PARKING_STARTS[name]
            cone = world.cone_xy
            start = Pose2D(cone[0] - rel[0], cone[1] - rel[1], 0.0)
        else:
            start = random_parking_start(np.random.default_rng(seed), world)
        return Track(name, "parking", world, start, None, seed)
    if name in _LINE_STARTS:
        world = line_world(resolution)
        lane = world.roads[0].path
        if seed is None:
            p, yaw = lane.interp(_LINE_STARTS[name])
            start = Pose2D(float(p[0, 0]), float(p[0, 1]), float(yaw[0]))
        else:
            start = random_line_start(np.random.default_rng(seed), lane)
        return Track(name, "line", world, start, lane, seed)
    raise ValueError(f"unknown track {name!r}; known: {', '.join(TRACK_NAMES)}")


__all__ = ["TRACK_NAMES", "PARKING_TRACK_NAMES", "LINE_TRACK_NAMES", "Track", "make_track",
           "random_parking_start", "random_line_start",
           "parking_world", "line_world", "as_pose"]
