"""Typed parameters of the parking / line-following controller.

``params/parking.yaml`` is one flat mapping (flat so dynamic_reconfigure, whose
parameter names are flat, can update the same keys live). ``controller_params``
splits it into one object per concern and fails loudly on a key that belongs to
none of them or a required one that is missing. The car (``vehicle``) and the cone's
base radius (``safety.cone_radius``) are not in it: they are the robot's
(params/robot.yaml, ``robot.Robot``; the node gets it in ``~robot``), nor are the topic
names: params/params_tesse.yaml and params/topics.yaml, which the launch file loads into the
node's namespace too; the node's reader (``controller_params``) reads them into
``node.topics`` (``topics.Topics``, the same object every node reads), offline code
(``load_controller_params``) builds a controller without them (``node.topics`` None).
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Tuple

from ..config import PARAMS_DIR, ConfigError, field, from_mapping, load_yaml
from ..robot import SEG_CAM, Robot, VehicleParams, default_robot, robot_from_mapping
from ..namespace import CAMERA_KEYS, CAMERA_TOPICS
from ..topics import SHARED_KEYS, Topics, read_topics

#: The parking controller's parameter file (line following loads it, then its overrides).
PARKING_YAML = os.path.join(PARAMS_DIR, "parking.yaml")
LINE_FOLLOWER_YAML = os.path.join(PARAMS_DIR, "line_follower.yaml")

MODES = ("parking", "line_follow")


@dataclass
class ParkingParams:
    """Gains, limits and tolerances of the parking law (see control/parking.py)."""
    target_gap: float = field(lo=0.0, hi=5.0, unit="m", doc="cone centre ahead of the bumper")
    max_speed: float = field(lo=0.05, hi=10.0, unit="m/s")
    reverse_speed: float = field(lo=0.05, hi=5.0, unit="m/s", doc="speed of a back-up maneuver")
    min_speed: float = field(lo=0.0, hi=2.0, unit="m/s", doc="floor of the approach speed")
    k_speed: float = field(lo=0.0, hi=20.0, unit="1/s", doc="speed per metre of distance error")
    k_heading: float = field(lo=0.0, hi=20.0, unit="1/m", doc="bearing decay per metre driven")
    heading_slowdown: float = field(lo=0.0, hi=1.0, unit="", doc="speed cut at 90 deg bearing")
    steer_margin: float = field(lo=0.3, hi=1.0, unit="", doc="fraction of lock used in plans")
    gap_tolerance: float = field(lo=0.001, hi=1.0, unit="m", doc="park when |distance err| <")
    angle_tolerance: float = field(lo=0.001, hi=0.5, unit="rad", doc="park when |bearing| <")
    unpark_gap: float = field(lo=0.001, hi=2.0, unit="m", doc="leave parked beyond this")
    unpark_angle: float = field(lo=0.001, hi=1.0, unit="rad", doc="leave parked beyond this")
    maneuver_margin: float = field(lo=0.0, hi=5.0, unit="m",
                                   doc="back up until the forward plan aligns this far out")
    plan_step: float = field(lo=0.01, hi=1.0, unit="m", doc="path step of the forward plan")
    plan_horizon: float = field(lo=1.0, hi=100.0, unit="m", doc="longest forward plan")
    search_speed: float = field(lo=0.0, hi=5.0, unit="m/s", doc="0: stay stopped, no cone")
    search_steer: float = field(lo=-1.2, hi=1.2, unit="rad", doc="steering while searching")

    def goal_distance(self, vehicle: VehicleParams) -> float:
        """[m] the cone centre's wanted distance from base_link_gt: bumper offset + gap."""
        return vehicle.bumper_offset + self.target_gap


@dataclass
class LineFollowParams:
    """Pure pursuit on the lookahead point published by the homography node."""
    line_speed: float = field(lo=0.0, hi=15.0, unit="m/s")
    min_lookahead: float = field(lo=0.1, hi=50.0, unit="m", doc="closer targets are rejected")
    curvature_slowdown: float = field(lo=0.0, hi=100.0, unit="m",
                                      doc="v = line_speed / (1 + this * |curvature|)")
    line_cross_track_gain: float = field(lo=0.0, hi=1.0, unit="1/m^2",
                                         doc="curvature added per metre the car is off the "
                                             "seen line (toward it)")


@dataclass
class TrackerParams:
    """World-frame estimate of the (static) cone from measurements and odometry."""
    sigma_range: float = field(lo=0.001, hi=5.0, unit="m", doc="range std at 0 m")
    sigma_range_per_m2: float = field(lo=0.0, hi=1.0, unit="1/m", doc="range std growth r^2")
    sigma_bearing: float = field(lo=0.0001, hi=0.5, unit="rad")
    process_noise: float = field(lo=0.0, hi=10.0, unit="m^2/s", doc="drift of odometry")
    gate_sigma: float = field(lo=1.0, hi=100.0, unit="", doc="reject beyond this many sigma")
    reset_after: int = field(lo=1, hi=1000, unit="", doc="consecutive rejects -> re-init")
    lost_timeout: float = field(lo=0.5, hi=60.0, unit="s",
                                doc="forget the cone after this long without a measurement")
    hidden_range: float = field(lo=0.0, hi=50.0, unit="m",
                                doc="on the course's perception (no heartbeat or no stamped "
                                    "target) a cone estimated this near is kept without "
                                    "measurements (its base under the hood: no ground "
                                    "contact shows)")


@dataclass
class SafetyParams:
    """The envelope under every law (control/safety.py): brake before the cone, always.

    ``max_decel``, ``reaction_time``, ``top_speed`` and ``command_hold`` are the robot's
    facts (params/robot.yaml ``safety:``), ``cone_radius`` its cone's base radius and
    ``camera_x``, ``camera_z`` its seg camera's mount: none of them are keys of
    parking.yaml (``FROM_ROBOT``)."""
    max_decel: float = field(lo=0.5, hi=20.0, unit="m/s^2",
                             doc="braking the envelope plans with (robot.yaml's safety)")
    reaction_time: float = field(lo=0.05, hi=2.0, unit="s",
                                 doc="floor of the measured reaction time (robot.yaml's)")
    min_clearance: float = field(lo=0.1, hi=3.0, unit="m",
                                 doc="footprint to cone surface, never less (live: only up)")
    cone_radius: float = field(lo=0.01, hi=2.0, unit="m",
                               doc="the cone's base radius (robot.yaml's cone, not a key here)")
    top_speed: float = field(lo=0.1, hi=30.0, unit="m/s",
                             doc="no command beyond, either way (robot.yaml's safety)")
    max_cone_range: float = field(lo=5.0, hi=1000.0, unit="m",
                                  doc="farther cone measurements are absurd: dropped")
    camera_vfov: float = field(lo=0.1, hi=3.0, unit="rad",
                               doc="vertical field of view assumed for the blind zone ahead "
                                   "of the bumper (wider = nearer = safer; live: only up)")
    command_hold: float = field(lo=0.05, hi=1.0, unit="s",
                                doc="longest a command acts without a newer one (robot.yaml's)")
    camera_x: float = field(lo=-10.0, hi=10.0, unit="m",
                            doc="the seg camera ahead of base_link_gt (robot.yaml's)")
    camera_z: float = field(lo=0.01, hi=10.0, unit="m",
                            doc="the seg camera above the ground (robot.yaml's)")

    @property
    def nearest_ground(self) -> float:
        """[m] ahead of base_link_gt: the nearest ground the camera sees (the lower edge of
        a level camera's view, ``camera_vfov``); nearer, a cone may be hidden."""
        return self.camera_x + self.camera_z / math.tan(0.5 * self.camera_vfov)


@dataclass
class NodeParams:
    """Wiring, rates and watchdogs of the parking_controller node and the runner."""
    mode: str = field(doc="parking | line_follow")
    rate: float = field(lo=1.0, hi=200.0, unit="Hz")
    image_timeout: float = field(lo=0.1, hi=2.0, unit="s",
                                 doc="stop when no usable camera frame this long")
    target_timeout: float = field(lo=0.05, hi=2.0, unit="s",
                                  doc="line follow: stop when no lookahead point this long")
    odom_timeout: float = field(lo=0.0, hi=10.0, unit="s", doc="odometry older -> raw targets")
    measurement_latency: float = field(lo=0.0, hi=1.0, unit="s",
                                       doc="image-to-measurement delay assumed when a stamp is "
                                           "not usable")
    max_stamp_age: float = field(lo=0.0, hi=10.0, unit="s",
                                 doc="a stamp older than this (or ahead of now) is not used")
    frame_id: str = field(doc="frame of the drive command header")
    drive_watchdog: bool = field(False, doc="true (the launch files): publish on "
                                            "controller_drive_topic, drive_watchdog.py "
                                            "forwards to drive_topic; false: drive_topic")
    camera_topics: str = field("seg_cam", doc="seg_cam | rgb_cam: whose image (camera file)")
    #: the topic names of the node's namespace (``topics.read_topics``); None offline
    topics: Optional[Topics] = None

    def __post_init__(self):
        if self.mode not in MODES:
            raise ConfigError(f"mode must be one of {MODES}, got {self.mode!r}")
        if self.camera_topics not in CAMERA_TOPICS:
            raise ConfigError(f"camera_topics must be one of {CAMERA_TOPICS}, got "
                              f"{self.camera_topics!r}")

    # The topics the node's roles use (of ``topics``): the camera's image (its arrivals are
    # the camera watchdog while no heartbeat was ever seen: a student's perception node
    # publishes none), the target, the commands' and the heartbeat's.
    @property
    def image_topic(self) -> str:
        """The camera's image topic (``camera_topics``' key)."""
        return getattr(self.topics, f"{self.camera_topics}_topic")

    @property
    def target_topic(self) -> str:
        """geometry_msgs/PointStamped in base_link_gt, header stamp = the image's."""
        return self.topics.cone_stamped_topic

    @property
    def command_topic(self) -> str:
        """Where the node publishes its commands: the watchdog's input, or the vehicle's."""
        t = self.topics
        return t.controller_drive_topic if self.drive_watchdog else t.drive_topic

    @property
    def error_topic(self) -> str:
        return self.topics.parking_error_topic

    @property
    def heartbeat_topic(self) -> str:
        """The camera watchdog's: the mode's perception node (cone_detector's when parking,
        line_finder's when following the line)."""
        t = self.topics
        return t.cone_heartbeat_topic if self.mode == "parking" else t.lane_heartbeat_topic


@dataclass
class ControllerParams:
    """Every parameter of the controller, one object per concern (``vehicle``: the robot's)."""
    node: NodeParams
    vehicle: VehicleParams
    parking: ParkingParams
    line: LineFollowParams
    tracker: TrackerParams
    safety: SafetyParams

    def __post_init__(self):
        problems = cross_param_problems(self)
        if problems:
            raise ConfigError("; ".join(problems))

    @property
    def target_distance(self) -> float:
        """[m] wanted cone distance from base_link_gt (``ParkingParams.goal_distance``)."""
        return self.parking.goal_distance(self.vehicle)

    def as_flat(self) -> dict:
        """The flat mapping ``controller_params`` reads (the YAML / dynamic_reconfigure view:
        without the robot's facts)."""
        out: dict = {}
        for name, _ in _PARTS:
            part = getattr(self, name)
            out.update({f.name: getattr(part, f.name) for f in dataclasses.fields(part)})
        for key in FROM_ROBOT | {"topics"}:
            out.pop(key, None)
        return out

    def replace(self, **flat: Any) -> ControllerParams:
        """A copy with some flat keys changed (validated like the YAML), the same robot."""
        data = self.as_flat()
        unknown = sorted(set(flat) - set(data))
        if unknown:
            robot = sorted(set(unknown) & FROM_ROBOT)
            note = f" ({robot}: the robot's, params/robot.yaml)" if robot else ""
            raise ConfigError(f"unknown controller parameter(s) {unknown}{note}")
        data.update(flat)
        facts = {k: getattr(self.safety, k) for k in SAFETY_FROM_ROBOT}
        return _build(data, "replace", (), self.vehicle, facts, self.node.topics)

    def with_robot(self, robot: Robot) -> ControllerParams:
        """The same params for another robot (its car, cone, camera and safety facts)."""
        return _build(self.as_flat(), "with_robot", (), robot.vehicle, robot_safety(robot),
                      self.node.topics)

    def live_change(self, start: ControllerParams, **flat: Any) -> ControllerParams:
        """``replace`` for a change made while the car drives (dynamic_reconfigure).

        Refused (ConfigError naming the key) beyond what ``replace`` refuses: any change
        of a robot fact (``FROM_ROBOT``: measured, not tuned), and a safety floor
        (``LIVE_FLOORS``) lowered below its value in ``start`` (what the node started with).
        """
        facts = sorted(k for k in flat if k in FROM_ROBOT)
        if facts:
            raise ConfigError(f"{', '.join(facts)}: a fact of the robot, not a tuning knob "
                              f"(change it in the YAML (params/robot.yaml for the car and the "
                              f"cone) and restart)")
        floors = start.as_flat()
        for key in sorted(k for k in flat if k in LIVE_FLOORS):
            floor = floors[key]
            try:
                lowered = float(flat[key]) < floor
            except (TypeError, ValueError):
                lowered = False      # replace() names the bad type
            if lowered:
                raise ConfigError(f"{key} = {flat[key]!r} is below its start-up value {floor} "
                                  f"(a safety floor: it may only be raised while driving)")
        return self.replace(**flat)


def live_bounds() -> Dict[str, Tuple[float, float]]:
    """(lo, hi) of every numeric parameter that may change while driving (not the robot's
    facts): what a slider may offer (the cfg declares no bounds to dynamic_reconfigure)."""
    out = {}
    for _, cls in _PARTS:
        for f in dataclasses.fields(cls):
            lo, hi = f.metadata.get("lo"), f.metadata.get("hi")
            if lo is not None and hi is not None and f.name not in FROM_ROBOT:
                out[f.name] = (float(lo), float(hi))
    return out


#: The robot's abilities the envelope counts on (params/robot.yaml ``safety:``,
#: ``robot.SafetyFacts``): measured, not tuned.
ROBOT_FACTS = frozenset({"max_decel", "reaction_time", "top_speed", "command_hold"})
#: SafetyParams' fields that are the robot's: its safety facts, its cone's base radius,
#: its seg camera's mount (for the blind zone).
SAFETY_FROM_ROBOT = ROBOT_FACTS.union({"cone_radius", "camera_x", "camera_z"})
#: The robot description's facts the controller uses (params/robot.yaml: the car's
#: geometry and steering, the cone's base radius, the safety facts, the camera's mount):
#: not keys of parking.yaml (an unknown-key error names robot.yaml), never changed while
#: driving. (The car's own max_speed and max_decel are the simulator's; robot.yaml's
#: ``safety: max_decel`` is the braking the envelope plans with.)
FROM_ROBOT = frozenset({"wheelbase", "cg_to_rear", "max_steer", "max_steer_rate", "bumper_offset",
                        "half_width"}).union(SAFETY_FROM_ROBOT)
#: Safety margins that may be raised live but never lowered below their start-up value.
LIVE_FLOORS = frozenset({"min_clearance", "camera_vfov"})


def robot_safety(robot: Robot) -> Dict[str, float]:
    """SafetyParams' robot-given fields (``SAFETY_FROM_ROBOT``) from a robot description."""
    cam = robot.camera(SEG_CAM)
    f = robot.safety
    return {"max_decel": f.max_decel, "reaction_time": f.reaction_time,
            "top_speed": f.top_speed, "command_hold": f.command_hold,
            "cone_radius": robot.cone.r_base, "camera_x": cam.x, "camera_z": cam.z}


def cross_param_problems(p: ControllerParams) -> list:
    """Rules between parameters (single values are bounded by their fields)."""
    out = []
    period = 1.0 / p.node.rate
    pk, s = p.parking, p.safety
    if pk.min_speed * period >= pk.gap_tolerance:
        out.append(f"min_speed x control period ({pk.min_speed} m/s x {period:.3f} s) must be "
                   f"below gap_tolerance ({pk.gap_tolerance} m), or the car steps over the "
                   f"stop band")
    if pk.unpark_gap <= pk.gap_tolerance:
        out.append(f"unpark_gap ({pk.unpark_gap} m) must be wider than gap_tolerance "
                   f"({pk.gap_tolerance} m), or the car dithers")
    if pk.unpark_angle <= pk.angle_tolerance:
        out.append(f"unpark_angle ({pk.unpark_angle} rad) must be wider than angle_tolerance "
                   f"({pk.angle_tolerance} rad), or the car dithers")
    if pk.target_gap - s.cone_radius < s.min_clearance:
        out.append(f"target_gap ({pk.target_gap} m) minus cone_radius ({s.cone_radius} m) must "
                   f"leave min_clearance ({s.min_clearance} m) between bumper and cone")
    for name, v in (("max_speed", pk.max_speed), ("reverse_speed", pk.reverse_speed),
                    ("line_speed", p.line.line_speed)):
        if v > s.top_speed:
            out.append(f"{name} ({v} m/s) exceeds top_speed ({s.top_speed} m/s)")
    n = p.node
    if n.image_timeout < 2.0 * period:
        out.append(f"image_timeout ({n.image_timeout} s) must span two control ticks "
                   f"({2.0 * period:.3f} s)")
    # measurements must be dated by their stamps: an assumed age is a guess
    if n.max_stamp_age < 2.0 * period:
        out.append(f"max_stamp_age ({n.max_stamp_age} s) must span two control ticks "
                   f"({2.0 * period:.3f} s), or no measurement is dated by its stamp")
    if n.measurement_latency > n.max_stamp_age:
        out.append(f"measurement_latency ({n.measurement_latency} s) must not exceed "
                   f"max_stamp_age ({n.max_stamp_age} s): an assumed age beyond the oldest "
                   f"usable stamp misdates every measurement")
    if n.odom_timeout < 2.0 * period:
        out.append(f"odom_timeout ({n.odom_timeout} s) must span two control ticks "
                   f"({2.0 * period:.3f} s), or odometry never counts and every measurement "
                   f"is used uncorrected")
    return out


#: The flat mapping's parts (the vehicle is the robot's).
_PARTS = (("node", NodeParams), ("parking", ParkingParams), ("line", LineFollowParams),
          ("tracker", TrackerParams), ("safety", SafetyParams))


def controller_params(data: Mapping[str, Any], where: str = "parking_controller",
                      ignore: tuple = (), robot: Optional[Robot] = None,
                      topics: bool = True) -> ControllerParams:
    """Split one flat mapping into ControllerParams; ConfigError on unknown/missing keys.

    The robot: ``robot``, else ``data['robot']`` (the node's ``~robot``, params/robot.yaml
    as the launch file loads it); one of them is required. The topic names (``topics``,
    the node's namespace): params_tesse.yaml's and topics.yaml's keys in ``data``, each
    required, into ``node.topics`` (``topics=False``: none, ``node.topics`` None).
    """
    data = dict(data)
    robot_data = data.pop("robot", None)
    if robot is None:
        if robot_data is None:
            raise ConfigError(f"{where}: missing 'robot' (params/robot.yaml; the launch file "
                              f"loads it into the node's ~robot)")
        robot = robot_from_mapping(robot_data, where=f"{where}/robot")
    names = read_topics(data, where) if topics else None
    return _build(data, where, ignore, robot.vehicle, robot_safety(robot), names)


def _build(data: Mapping[str, Any], where: str, ignore: tuple, vehicle: VehicleParams,
           facts: Mapping[str, float], topics: Optional[Topics]) -> ControllerParams:
    names = {}
    for part, cls in _PARTS:
        for f in dataclasses.fields(cls):
            if f.name not in FROM_ROBOT and f.name != "topics":
                names[f.name] = part
    unknown = sorted(set(data) - set(names) - set(ignore) - set(SHARED_KEYS)
                     - set(CAMERA_KEYS))
    if unknown:
        robot = sorted(set(unknown) & FROM_ROBOT)
        note = f" ({robot}: the robot's, in params/robot.yaml)" if robot else ""
        raise ConfigError(f"{where}: unknown parameter(s) {unknown}{note}; "
                          f"known: {sorted(names)}")
    built: Dict[str, Any] = {"vehicle": vehicle}
    for part, cls in _PARTS:
        own = {k: v for k, v in data.items() if names.get(k) == part}
        if part == "safety":
            own.update(facts)
        built[part] = from_mapping(cls, own, where=where)
    built["node"].topics = topics
    return ControllerParams(**built)


def load_controller_params(*paths: str, **overrides: Any) -> ControllerParams:
    """Controller params from YAML files merged in order (later files override), then
    overrides, for the package's robot (params/robot.yaml), without topic names (offline:
    ``node.topics`` None).

    With no path: params/parking.yaml. ``load_controller_params(PARKING_YAML,
    LINE_FOLLOWER_YAML)`` is what launch/line_follower.launch loads.
    """
    paths = paths or (PARKING_YAML,)
    data: dict = {}
    for path in paths:
        data.update(load_yaml(path))
    data.update(overrides)
    return controller_params(data, where=" + ".join(paths), robot=default_robot(),
                             topics=False)


def reconfigured(params: ControllerParams, start: ControllerParams, config: dict
                 ) -> Tuple[Optional[ControllerParams], dict, Optional[str]]:
    """dynamic_reconfigure's ``config`` against the live ``params`` (``start``: those the
    node started with): (the new params, or None when nothing changed or the change is
    refused; the changed keys and values; why refused, or None). A refused change writes
    the live values back into ``config``; its ``refused`` field gets the reason ("" after
    an accepted change)."""
    flat = params.as_flat()
    changes = {k: config[k] for k in flat if k in config and config[k] != flat[k]}
    if not changes:
        return None, changes, None
    try:
        new = params.live_change(start, **changes)
    except ConfigError as exc:
        why = f"{changes} refused: {exc}"
        for k in changes:
            config[k] = flat[k]
        if "refused" in config:
            config["refused"] = why
        return None, changes, why
    if "refused" in config:
        config["refused"] = ""
    return new, changes, None

