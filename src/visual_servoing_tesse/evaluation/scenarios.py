"""Scenarios of the offline evaluation: what a run depends on besides its loop.

``EvalConfig`` (camera, camera_mode seg|rgb, controller params, rates, latency, limits,
the run's faults: ``evaluation/faults.py``),
``ParkingStart`` (a named start, a seeded random one, or the cone placed in base_link_gt)
and ``parking_starts``; ``lookahead_for_speed`` is the lookahead law of line following,
with the two numbers of params/lookahead.yaml (``lookahead_law``), which line_follower.launch
passes to the nodes. What ``EvalConfig`` leaves unset (the controller, the parking criteria,
the law) it reads from its ``params_dir`` when built.
The runner (``evaluation/runner.py``) plays them through ``evaluation/loop.py``.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import os
from dataclasses import dataclass, field
from typing import Any, List, Mapping, Optional, Tuple

from visual_servoing_tesse.config import PARAMS_DIR, from_mapping, load_yaml
from visual_servoing_tesse.config import field as config_field
from visual_servoing_tesse.control.params import ControllerParams, load_controller_params
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.labels import LabelMap
from visual_servoing_tesse.robot import VehicleParams
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.sim.tracks import Track, make_track
from visual_servoing_tesse.sim.vehicle import VehicleSimParams

from .faults import Faults
from .metrics import ParkingCriteria

#: The named parking starts, by the kind of start they test.
NAMED_PARKING = ("big_cone_parking", "cone_ahead", "cone_left", "cone_right", "cone_near",
                 "cone_far", "cone_too_close")

#: EvalConfig.camera_mode values
CAMERA_MODES = ("seg", "rgb")

#: EvalConfig.line_law values
LINE_LAWS = ("pure_pursuit", "parking", "parking_approach")


#: the lookahead law's file in a params folder
LOOKAHEAD_YAML = "lookahead.yaml"
#: the controller's files in a params folder: parking.yaml, and line following's overrides
PARKING_YAML, LINE_FOLLOWER_YAML = "parking.yaml", "line_follower.yaml"


@dataclass(frozen=True)
class LookaheadLaw:
    """lookahead = base + per_speed * speed (params/lookahead.yaml)."""
    lookahead_base: float = config_field(lo=0.1, hi=100.0, unit="m")
    lookahead_per_speed: float = config_field(lo=0.0, hi=10.0, unit="s")


@functools.lru_cache(maxsize=None)
def lookahead_law(params_dir: str = PARAMS_DIR) -> Tuple[float, float]:
    """``(base [m], per_speed [s])`` of ``params_dir``'s lookahead.yaml (lookahead = base +
    per_speed * v): the numbers line_follower.launch gives the nodes."""
    path = os.path.join(params_dir, LOOKAHEAD_YAML)
    law = from_mapping(LookaheadLaw, load_yaml(path), where=path)
    return law.lookahead_base, law.lookahead_per_speed


def lookahead_for_speed(speed: float, base: Optional[float] = None,
                        per_speed: Optional[float] = None) -> float:
    """[m] lookahead distance for a line-following speed (what line_follower.launch computes;
    ``base`` and ``per_speed`` default to params/lookahead.yaml's)."""
    law_base, law_per_speed = lookahead_law()
    base = law_base if base is None else base
    per_speed = law_per_speed if per_speed is None else per_speed
    return base + per_speed * max(0.0, speed)


@dataclass
class EvalConfig:
    """Everything a run depends on besides its start."""
    camera: CameraParams = field(default_factory=CameraParams)
    camera_mode: str = "seg"        # "seg" | "rgb": the camera perception sees (launch camera:=)
    rgb_camera: RgbCameraParams = field(default_factory=RgbCameraParams)   # camera_mode rgb
    controller: Optional[ControllerParams] = None    # None: params_dir's parking.yaml
    vehicle: Optional[VehicleParams] = None          # the simulated car; None: robot.yaml's
    image_rate: float = 20.0        # [Hz] seg images (TESSE bridge: ~20)
    control_rate: float = 20.0      # [Hz] drive commands (the node's rospy.Timer)
    latency: float = 0.05           # [s] image -> measurement at the controller
    control_phase: float = 0.025    # [s] control ticks are offset from the images by this
    t_max: float = 40.0             # [s] a parking run ends here at the latest
    hold: float = 1.0               # [s] parked and stopped this long ends a parking run
    #: None: the parking controller's (its target gap, its car's bumper)
    criteria: Optional[ParkingCriteria] = None
    outages: Tuple[Tuple[float, float], ...] = ()   # (start, duration) [s] without images
    stamp_error: float = 0.0        # [s] added to the measurement times the controller is told
    # line following: lookahead = base + per_speed * v (None: params_dir's lookahead.yaml)
    lookahead_base: Optional[float] = None          # [m]
    lookahead_per_speed: Optional[float] = None     # [s]
    params_dir: str = PARAMS_DIR
    cone_shape: Optional[Tuple[float, float, float]] = None   # [m] h, r_base, r_top of the
                                                              # simulated cone (None: default)
    #: what goes wrong in the run (evaluation/faults.py; default: nothing)
    faults: Faults = field(default_factory=Faults)
    #: [s] image -> cone_detector's heartbeat at the controller (None: ``latency``; 0: the
    #: detector answers within one /clock tick, the measurement comes ``latency`` later)
    heartbeat_latency: Optional[float] = None
    #: [Hz] odometry reaches the controller at this rate (None: the true pose at every
    #: event, as the runner always did; 50: params/sim.yaml's odom_rate)
    odom_rate: Optional[float] = None
    #: flat controller keys over the YAML files in both modes (a gains overlay,
    #: ``evaluation/tuning.py load_gains``: what launch's ``gains_file:=`` loads last)
    gains: Mapping[str, Any] = field(default_factory=dict)
    #: mode line_follow's law: "pure_pursuit" (the node's), "parking" (the handout's: the
    #: parking law on the lookahead point, ``control.parking_on_line``) or
    #: "parking_approach" (its approach rule alone, no back-up maneuvers)
    line_law: str = "pure_pursuit"

    def __post_init__(self):
        if self.camera_mode not in CAMERA_MODES:
            raise ValueError(f"camera_mode must be one of {CAMERA_MODES}, "
                             f"got {self.camera_mode!r}")
        base, per_speed = lookahead_law(self.params_dir)
        if self.lookahead_base is None:
            self.lookahead_base = base
        if self.lookahead_per_speed is None:
            self.lookahead_per_speed = per_speed
        if self.criteria is None:
            self.criteria = ParkingCriteria.for_controller(self._controller())
        if self.line_law not in LINE_LAWS:
            raise ValueError(f"line_law must be one of {LINE_LAWS}, got {self.line_law!r}")

    def make_sim(self, track: Track, labels: LabelMap) -> Simulator:
        vehicle_sim = VehicleSimParams(keep_last_command=True) \
            if self.faults.keep_last_command else None
        return Simulator(track, camera=self.camera, vehicle=self.vehicle, labels=labels,
                         rgb_camera=self.rgb_camera, vehicle_sim=vehicle_sim)

    def controller_params(self, mode: str = "parking") -> ControllerParams:
        """The controller of a run in ``mode`` (parking | line_follow), as
        parking_controller.launch loads it: ``controller`` (default: parking.yaml), in
        line_follow with line_follower.yaml's keys over it, then ``gains``."""
        params = self._controller()
        if mode != "parking":
            params = params.replace(**_line_follower_keys(self.params_dir))
        return params.replace(**self.gains) if self.gains else params

    def _controller(self) -> ControllerParams:
        return self.controller or load_controller_params(
            os.path.join(self.params_dir, PARKING_YAML))


@functools.lru_cache(maxsize=None)
def _line_follower_keys(params_dir: str) -> Mapping[str, Any]:
    """line_follower.yaml's keys (what parking_controller.launch loads over parking.yaml in
    mode line_follow)."""
    return load_yaml(os.path.join(params_dir, LINE_FOLLOWER_YAML))


@dataclass(frozen=True)
class ParkingStart:
    """A parking scenario: a named track start, a random one of the parking lot (``seed``),
    or the car placed so the cone is at ``cone_in_base`` (x, y in base_link_gt) with the
    car's heading ``yaw`` in the world."""
    name: str                   # row label, e.g. "cone_near" or "random_017"
    track: str = "big_cone_parking"
    seed: Optional[int] = None  # random start when not None
    cone_in_base: Optional[Tuple[float, float]] = None
    yaw: float = 0.0

    def make(self) -> Track:
        track = make_track(self.track, seed=self.seed)
        if self.cone_in_base is None:
            return track
        cx, cy = track.world.cone_xy
        rx, ry = self.cone_in_base
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        start = Pose2D(cx - (c * rx - s * ry), cy - (s * rx + c * ry), self.yaw)
        return dataclasses.replace(track, name=self.name, start=start)


def parking_starts(n: int, seed: int = 0, named: bool = True) -> List[ParkingStart]:
    """The named starts (optionally) plus ``n`` random ones with seeds seed .. seed+n-1."""
    out = [ParkingStart(name, name) for name in NAMED_PARKING] if named else []
    out += [ParkingStart(f"random_{seed + i:03d}", "big_cone_parking", seed + i)
            for i in range(n)]
    return out
