"""What the controller's two modes do differently: one small object per mode.

``Controller`` (control/controller.py) holds the state both share (odometry, the camera
watchdog, the raw measurement, the tracker, the envelope's timing) and asks its mode
(``mode_of(params.node.mode)``) for what differs: where a measurement goes, the target
from the inputs, the law and its errors, what bounds the envelope, and the words the logs
use. The modes keep no state of their own, so one instance of each serves every
controller.
"""
from __future__ import annotations

import math
from typing import Optional, Tuple

from .command import ControlErrors, ControlOutput, DriveCommand, Status
from .params import MODES, ControllerParams
from .parking import Phase, ParkingState, parking_errors, parking_law, search_command
from .pure_pursuit import line_follow_errors, line_follow_law
from .safety import envelope_limit

XY = Tuple[float, float]


def ground_contact_to_centre(x: float, y: float, r_base: float) -> XY:
    """The course's /relative_cone is the cone's ground contact (the pixel where it meets
    the ground, through the homography): its centre lies ``r_base`` farther along the ray."""
    r = math.hypot(x, y)
    if not (math.isfinite(r) and r > 1e-6):
        return x, y
    k = (r + r_base) / r
    return x * k, y * k


class ParkingMode:
    """Park in front of the cone: the tracker holds it on odometry, the parking law drives
    to it, the envelope keeps clear of every place it may be."""
    name = "parking"
    target_word = "cone"
    follows_lane = False       # no cross-track estimate, no lane's end

    def measure(self, ctl, t: float, x: float, y: float, pose) -> bool:
        """A plausible cone measurement at ``t`` (``pose``: the car's then, or None)."""
        if pose is None:
            return True
        tr = ctl.tracker
        before = (tr.inits, tr.mean, tr.cov, tr.count)
        ok = tr.update(t, pose, x, y)
        if tr.inits != before[0] and before[1] is not None:
            ctl.memory.end_track(*before[1:])     # re-initialised: the old track ends
        return ok

    def drops_course_target(self, ctl, x: float, y: float) -> bool:
        """With ``hold_hidden`` a course target within ``hidden_range`` is the hood's edge,
        not the cone's ground contact (``Controller.on_course_target``)."""
        return ctl.hold_hidden and math.hypot(x, y) <= ctl.params.tracker.hidden_range

    def course_point(self, x: float, y: float, params: ControllerParams) -> XY:
        """A course converter maps the cone's ground contact: its centre is a base radius
        (robot.yaml) farther along the ray."""
        return ground_contact_to_centre(x, y, params.safety.cone_radius)

    def target(self, ctl, now: float) -> Optional[XY]:
        """The tracker's cone in the car's frame now; without odometry only a fresh raw
        measurement; a lost track ends."""
        pose = ctl._pose_at(now)
        tr = ctl.tracker
        if pose is not None and not ctl._lost(now, pose):
            return tr.relative(pose)
        if tr.has_estimate and ctl._lost(now, pose):
            ctl._end_track()
            tr.reset()
        raw = ctl._raw
        if raw is not None and now - raw[0] <= ctl.params.node.target_timeout:
            return raw[1], raw[2]
        return None

    def errors(self, target: XY, params: ControllerParams) -> ControlErrors:
        return parking_errors(target[0], target[1], params.target_distance)

    def law(self, ctl, target: Optional[XY], errors, now: float) -> ControlOutput:
        """The parking law on ``target``; search (or stand) without a cone."""
        p = ctl.params
        if target is None:
            cmd = search_command(p.parking)
            phase = Phase.SEARCH if cmd.speed != 0.0 else Phase.IDLE
            ctl.state = ParkingState(phase, ctl.state.steer_now)
            return ControlOutput(cmd, None, phase.value, Status.NO_TARGET, None)
        if ctl.state.phase in (Phase.IDLE, Phase.SEARCH):
            ctl.state = ParkingState(Phase.APPROACH, ctl.state.steer_now)
        cmd, ctl.state = parking_law(target[0], target[1], ctl.state, p.vehicle, p.parking)
        return ControlOutput(cmd, errors, ctl.state.phase.value, Status.OK, target)

    def envelope(self, ctl, now: float, target: Optional[XY], steer: float
                 ) -> Tuple[float, float]:
        """Brake before the nearest place the cone may be (``Controller._obstacles``)."""
        obstacles = ctl._obstacles(now, target)
        oldest = max((o[2] for o in obstacles), default=0.0)
        return envelope_limit(obstacles, ctl.params.vehicle, ctl.safety,
                              ctl.timing(oldest, now), steer=steer)

    def start_line(self, p: ControllerParams) -> str:
        """parking_controller's start-up INFO: rate and what it aims at."""
        node = p.node
        return (f"mode {self.name}, {node.rate:.0f} Hz, target: cone "
                f"{p.parking.target_gap:.2f} m ahead of the front bumper (target_gap), "
                f"{p.target_distance:.2f} m from base_link_gt; never nearer than "
                f"{p.safety.min_clearance:.2f} m to the cone, braking at "
                f"{p.safety.max_decel:.1f} m/s^2 after at least "
                f"{p.safety.reaction_time:.2f} s (robot.yaml)")


class LineFollowMode:
    """Follow the lane: pure pursuit on the lookahead point, held in the world on odometry;
    the envelope brakes within the free road up to that point.

    ``law`` has ``line_follow_law``'s signature; the offline runner gives its controller a
    mode of its own with another (``parking_on_line.ParkingOnLookahead``, which keeps state:
    that instance then serves that controller only)."""
    name = "line_follow"
    target_word = "lane point"
    follows_lane = True        # the cross-track estimate; a lane that stays unseen has ended

    def __init__(self, law=line_follow_law):
        self.line_law = law

    def measure(self, ctl, t: float, x: float, y: float, pose) -> bool:
        """A plausible lookahead point at ``t``, placed in the world when ``pose`` is known."""
        if pose is not None:
            wx, wy = pose.point_to_world(x, y)
            ctl._line_world = (t, wx, wy)
        return True

    def drops_course_target(self, ctl, x: float, y: float) -> bool:
        """Every plausible lookahead point counts."""
        return False

    def course_point(self, x: float, y: float, params: ControllerParams) -> XY:
        """The course's lookahead point, as it is."""
        return x, y

    def target(self, ctl, now: float) -> Optional[XY]:
        """The latest lookahead point (while fresh) in the car's frame now."""
        raw, world = ctl._raw, ctl._line_world
        if raw is None or now - raw[0] > ctl.params.node.target_timeout:
            return None
        pose = ctl._pose_at(now)
        if pose is not None and world is not None:
            return pose.point_to_base(world[1], world[2])
        return raw[1], raw[2]

    def errors(self, target: XY, params: ControllerParams) -> ControlErrors:
        return line_follow_errors(target[0], target[1])

    def law(self, ctl, target: Optional[XY], errors, now: float) -> ControlOutput:
        """Pure pursuit on ``target``, with the car's distance to the seen line once it
        drives where that line was seen; stand without a usable point."""
        p = ctl.params
        offset = ctl.cross_track(now)
        if not ctl.seen_lane.covers(ctl._pose_at(now)):
            offset = None
        cmd = None if target is None else self.line_law(
            target[0], target[1], p.vehicle, p.line, offset)
        if cmd is None:
            return ControlOutput(DriveCommand(0.0, ctl.state.steer_now), errors, "idle",
                                 Status.NO_TARGET, target)
        return ControlOutput(cmd, errors, "follow", Status.OK, target)

    def envelope(self, ctl, now: float, target: Optional[XY], steer: float
                 ) -> Tuple[float, float]:
        """Stop within the free road up to the lookahead point, as old as the pose that
        carries it (or the measurement, without odometry)."""
        free = math.hypot(*target) if target is not None else 0.0
        age = 0.0
        if ctl._raw is not None:
            latest = ctl.odometry.latest()
            age = now - (latest[0] if latest is not None and ctl._line_world is not None
                         else ctl._raw[0])
        age = max(0.0, age)
        return envelope_limit((), ctl.params.vehicle, ctl.safety, ctl.timing(age, now),
                              free_road=free, road_age=age)

    def start_line(self, p: ControllerParams) -> str:
        """parking_controller's start-up INFO: rate and speed."""
        return f"mode {self.name}, {p.node.rate:.0f} Hz, speed {p.line.line_speed:.1f} m/s"


_MODES = {m.name: m for m in (ParkingMode(), LineFollowMode())}
assert tuple(_MODES) == MODES


def mode_of(name: str):
    """The mode object of ``NodeParams.mode`` (validated there: one of ``MODES``)."""
    return _MODES[name]
