"""What the page shows, with named fields: ``Scene`` keeps the latest of each topic the
dashboard takes (its callbacks hand it plain values; thread-safe), ``Scene.snapshot`` a
consistent copy, and ``state_json`` the state a page receives five times a second, built
from a snapshot and the node's own status (pages, controller, teleop). ROS-free: times
are seconds, ``received`` the wall clock at arrival, ``stamp`` the message's header."""
from __future__ import annotations

import math
import threading
from collections import deque
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Tuple

from ..geometry.homography import GroundHomography
from ..vision.cone import BoxPreference
from .overlay import base_to_world, lane_on_ground

Point = Tuple[float, float]

CONE_SHOWN_FOR = 2.0     # [s] the estimated cone stays on the top-down view this long
DRIVE_SHOWN_FOR = 2.0    # [s] the last drive command stays in the header this long
LANE_SHOWN_FOR = 1.0     # [s] the estimated lane line stays on the top-down view this long
TRAIL_EVERY = 0.25       # [s] one trail point this often
TRAIL_POINTS = 400       # the trail's length, points
LANE_GT_POINTS = 5000    # the true lane's points sent, at most
FPS_WINDOW = 3.0         # [s] the camera stream's frame rate over this long
FPS_FRAMES = 30          # frames kept for it


def finite(v: Optional[float]) -> Optional[float]:
    """``v``, or None for NaN and infinities (JSON has neither)."""
    return v if v is None or math.isfinite(v) else None


def xy(p: Optional[Sequence[float]]) -> Optional[List[Optional[float]]]:
    return None if p is None else [finite(float(p[0])), finite(float(p[1]))]


@dataclass(frozen=True)
class CarPose:
    x: float             # [m] world
    y: float             # [m]
    yaw: float           # [rad]


@dataclass(frozen=True)
class ConeSighting:
    """The detector's cone in an image: its box and ground contact, or the pixel alone."""
    stamp: float                                    # [s] the image's
    box: Optional[Tuple[int, int, int, int]]        # u_min, v_min, u_max, v_max [px]; None: pixel
    ground_px: Point                                # [px] the ground contact
    received: float                                 # [s]


@dataclass(frozen=True)
class LaneSighting:
    """The line finder's lane line in an image: v = m u + b [px]."""
    stamp: float
    m: float
    b: float
    received: float


@dataclass(frozen=True)
class ConeEstimate:
    """homography_node's cone: in base_link_gt, and in the world by the pose it met."""
    base: Point                  # [m]
    world: Optional[Point]       # [m]; None: no pose yet
    received: float


@dataclass(frozen=True)
class DriveSeen:
    """The last command on the drive topic and who sent it."""
    speed: Optional[float]       # [m/s]
    steer: Optional[float]       # [rad]
    sender: str                  # the publishing node's name
    received: float


@dataclass(frozen=True)
class Snapshot:
    """A consistent copy of a ``Scene``."""
    pose: Optional[CarPose]
    trail: List[Point]
    cone: Optional[ConeEstimate]
    cone_gt: Optional[Point]                 # [m] world
    sighting: Optional[ConeSighting]
    lane: Optional[LaneSighting]
    lane_gt: Optional[List[Point]]           # [m] world
    drive: Optional[DriveSeen]
    phase: Optional[str]
    rtf: Optional[float]
    camera_fps: float                        # [1/s] frames sent to pages
    homography: Optional[GroundHomography]   # the camera the gate adopted, and its ground map


class Scene:
    """The latest of everything the page shows. ``box_window`` [s]: homography_node's
    ``box_preferred_for``: a box this recent hides the bare pixel (``BoxPreference``)."""

    def __init__(self, box_window: float):
        self.lock = threading.Lock()
        self.box_pref = BoxPreference(box_window)
        self.pose: Optional[CarPose] = None
        self.trail: deque = deque(maxlen=TRAIL_POINTS)
        self.trail_at = -math.inf
        self.cone: Optional[ConeEstimate] = None
        self.cone_gt: Optional[Point] = None
        self.sighting: Optional[ConeSighting] = None
        self.lane: Optional[LaneSighting] = None
        self.lane_gt: Optional[List[Point]] = None
        self.drive: Optional[DriveSeen] = None
        self.phase: Optional[str] = None
        self.rtf: Optional[float] = None
        self.frames: deque = deque(maxlen=FPS_FRAMES)
        self.homography: Optional[GroundHomography] = None

    def _world(self, base: Point) -> Optional[Point]:
        p = self.pose
        return None if p is None else base_to_world((p.x, p.y, p.yaw), base)

    def set_pose(self, pose: CarPose, now: float) -> None:
        with self.lock:
            self.pose = pose
            if now - self.trail_at > TRAIL_EVERY:
                self.trail.append((round(pose.x, 3), round(pose.y, 3)))
                self.trail_at = now

    def set_cone(self, base: Point, now: float) -> None:
        if not all(math.isfinite(v) for v in base):
            return
        with self.lock:
            self.cone = ConeEstimate(base, self._world(base), now)

    def set_cone_box(self, stamp: float, box: Tuple[int, int, int, int], ground_px: Point,
                     now: float) -> None:
        with self.lock:
            self.box_pref.box(now)
            self.sighting = ConeSighting(stamp, box, ground_px, now)

    def set_cone_pixel(self, stamp: float, ground_px: Point, now: float) -> None:
        with self.lock:
            if self.box_pref.preferred(now):
                return      # boxes arrive: they carry the same point
            self.sighting = ConeSighting(stamp, None, ground_px, now)

    def set_lane(self, stamp: float, m: float, b: float, now: float) -> None:
        with self.lock:
            self.lane = LaneSighting(stamp, m, b, now)

    def set_cone_truth(self, base: Point) -> None:
        with self.lock:
            world = self._world(base)
            if world is not None:
                self.cone_gt = world

    def set_lane_truth(self, points: Sequence[Point]) -> None:
        with self.lock:
            self.lane_gt = [(round(x, 2), round(y, 2)) for x, y in points[:LANE_GT_POINTS]]

    def set_drive(self, speed: float, steer: float, sender: str, now: float) -> None:
        with self.lock:
            self.drive = DriveSeen(finite(speed), finite(steer), sender, now)

    def set_phase(self, phase: str) -> None:
        with self.lock:
            self.phase = phase

    def set_rtf(self, rtf: float) -> None:
        with self.lock:
            self.rtf = finite(float(rtf))

    def set_homography(self, homography: GroundHomography) -> None:
        with self.lock:
            self.homography = homography

    def frame_sent(self, now: float) -> None:
        with self.lock:
            self.frames.append(now)

    def snapshot(self, now: float) -> Snapshot:
        with self.lock:
            times = [t for t in self.frames if now - t < FPS_WINDOW]
            fps = 0.0 if len(times) < 2 else round(
                (len(times) - 1) / (times[-1] - times[0] + 1e-9), 1)
            return Snapshot(self.pose, list(self.trail), self.cone, self.cone_gt, self.sighting,
                            self.lane, self.lane_gt, self.drive, self.phase, self.rtf, fps,
                            self.homography)


@dataclass(frozen=True)
class ControllerStatus:
    running: bool            # it (or its watchdog) publishes the drive command
    node: str
    paused: bool             # up, not driving (dynamic_reconfigure enabled false)
    started_here: bool       # the dashboard's child roslaunch runs
    mode: str                # parking | line_follow: what Start launches
    params: bool             # its dynamic_reconfigure server is connected


@dataclass(frozen=True)
class TeleopStatus:
    active: bool
    speed: float             # [m/s]
    steer: float             # [rad]
    paused_by: Optional[str]  # the node that drives instead


@dataclass(frozen=True)
class PageStatus:
    """The node's side of a state push."""
    wall: float                      # [s]
    ros_time: Optional[float]        # [s] None: sim time without a /clock tick yet
    pages: int
    viewers: int                     # camera streams
    controller: ControllerStatus
    teleop: TeleopStatus


def lane_estimate(snap: Snapshot, now: float) -> Optional[List[Any]]:
    """The fresh lane line on the ground, in the world: two points, or None."""
    lane, hom, pose = snap.lane, snap.homography, snap.pose
    if lane is None or hom is None or pose is None or now - lane.received >= LANE_SHOWN_FOR:
        return None
    seg = lane_on_ground(hom.camera, hom, lane.m, lane.b)
    if seg is None:
        return None
    return [xy(base_to_world((pose.x, pose.y, pose.yaw), p)) for p in seg]


def state_json(snap: Snapshot, status: PageStatus, now: float, full: bool = True,
               car: Optional[Dict[str, float]] = None, default_series: Sequence[str] = (),
               samples: Optional[Dict[str, List[List[float]]]] = None) -> Dict[str, Any]:
    """The state a page receives; ``full``: with what rarely changes (the true lane, the
    car's outline, the default plots), which every push need not repeat."""
    c, t = status.controller, status.teleop
    cone, drive = snap.cone, snap.drive
    return {
        "wall": status.wall, "ros_time": status.ros_time, "pages": status.pages,
        "viewers": status.viewers, "rtf": snap.rtf, "phase": snap.phase,
        "camera_fps": snap.camera_fps,
        "controller": {"running": c.running, "node": c.node, "paused": c.paused,
                       "started_here": c.started_here, "mode": c.mode, "params": c.params},
        "teleop": {"active": t.active, "speed": t.speed, "steer": t.steer,
                   "paused_by": t.paused_by},
        "pose": None if snap.pose is None else [finite(v) for v in (snap.pose.x, snap.pose.y,
                                                                     snap.pose.yaw)],
        "trail": snap.trail,
        "cone_est": xy(cone.world) if cone is not None and cone.world is not None
        and now - cone.received < CONE_SHOWN_FOR else None,
        "cone_gt": xy(snap.cone_gt),
        "lane_gt": snap.lane_gt if full else None,
        "car": car if full else None,
        "default_series": list(default_series) if full else None,
        "lane_est": lane_estimate(snap, now),
        "drive": None if drive is None or now - drive.received > DRIVE_SHOWN_FOR else {
            "speed": drive.speed, "steer": drive.steer, "from": drive.sender},
        "samples": samples or {},
    }
