"""The robot description: ``params/robot.yaml`` -> one set of typed objects.

One place for each fact of the robot, read by everything that needs it:

* ``VehicleParams``: the car's geometry (wheelbase, body centre, bumper, width) and
  actuator limits. The simulator's kinematic bicycle (``sim/vehicle.py``) moves by it,
  the controller's laws and safety envelope (``control/``) plan with it, the evaluation
  measures the parking gap from its bumper.
* ``CameraMount`` (``geometry/camera.py``) per camera, by name (``seg_cam``): where the
  simulator renders from and where the perception's homography looks from.
* ``ConeDims``: the cone the stack expects (perception's prior, the envelope's radius,
  the simulated cone unless a test asks for another).
* ``SafetyFacts``: what the safety envelope and the drive watchdog count on (the braking
  to plan with, the reaction-time floor, the top speed, how long a command may hold).

The nodes get the file in their private namespace ``~robot`` (the launch files load it)
and read it with ``robot_from_mapping``; offline code uses ``load_robot()`` (the
package's file, read once). Every key is required: a missing, unknown or out-of-range
one fails naming it.
"""
from __future__ import annotations

import functools
import math
import os
from dataclasses import dataclass
from typing import Any, Dict, Mapping

from .config import PARAMS_DIR, ConfigError, field, from_mapping, load_yaml
from .geometry.camera import CameraMount

#: The package's robot description.
ROBOT_YAML = os.path.join(PARAMS_DIR, "robot.yaml")

#: The camera the parking and line-following stack sees with.
SEG_CAM = "seg_cam"


@dataclass(frozen=True)
class VehicleParams:
    """The car: geometry about base_link_gt (the body centre on the ground) and limits."""
    wheelbase: float = field(lo=0.5, hi=10.0, unit="m")
    cg_to_rear: float = field(lo=0.0, hi=10.0, unit="m",
                              doc="body centre (base_link_gt) ahead of the rear axle")
    max_steer: float = field(lo=0.05, hi=1.2, unit="rad", doc="front wheel lock")
    max_steer_rate: float = field(lo=0.01, hi=100.0, unit="rad/s", doc="how fast the wheels turn")
    max_accel: float = field(lo=0.01, hi=100.0, unit="m/s^2")
    max_decel: float = field(lo=0.01, hi=100.0, unit="m/s^2", doc="full braking")
    max_speed: float = field(lo=0.0, hi=100.0, unit="m/s")
    max_reverse_speed: float = field(lo=0.0, hi=100.0, unit="m/s")
    bumper_offset: float = field(lo=0.0, hi=10.0, unit="m",
                                 doc="front bumper ahead of base_link_gt (the rear as far behind)")
    half_width: float = field(lo=0.1, hi=5.0, unit="m", doc="half the car's width (footprint)")

    def __post_init__(self):
        if self.cg_to_rear > self.wheelbase:
            raise ConfigError("cg_to_rear must not exceed the wheelbase")

    def slip(self, steer: float) -> float:
        """[rad] angle between base_link_gt's velocity and its x axis at this steering angle."""
        return math.atan(self.cg_to_rear * math.tan(steer) / self.wheelbase)

    def curvature(self, steer: float) -> float:
        """[1/m] curvature of base_link_gt's path (= yaw rate / speed) at this steering angle."""
        return math.cos(self.slip(steer)) * math.tan(steer) / self.wheelbase

    @property
    def max_curvature(self) -> float:
        """[1/m] path curvature of base_link_gt at full steering lock."""
        return self.curvature(self.max_steer)


@dataclass(frozen=True)
class ConeDims:
    """The cone's size [m]: a truncated cone standing on the ground."""
    height: float = field(lo=0.05, hi=5.0, unit="m")
    r_base: float = field(lo=0.01, hi=2.0, unit="m")
    r_top: float = field(lo=0.0, hi=2.0, unit="m")


@dataclass(frozen=True)
class SafetyFacts:
    """What the safety envelope and the drive watchdog may count on: facts of the robot
    and of its drive interface, measured, not tuned (nothing else may override them)."""
    max_decel: float = field(lo=0.5, hi=20.0, unit="m/s^2",
                             doc="braking the envelope plans with (the car's, with margin)")
    reaction_time: float = field(lo=0.05, hi=2.0, unit="s",
                                 doc="floor of the envelope's reaction time (the one measured "
                                     "at run time is used when larger)")
    top_speed: float = field(lo=0.1, hi=30.0, unit="m/s", doc="no command beyond, either way")
    command_hold: float = field(lo=0.05, hi=1.0, unit="s",
                                doc="longest a drive command acts without a newer one: the "
                                    "drive watchdog's timeout (it sends zero after this)")


@dataclass(frozen=True)
class Robot:
    """The whole description: the car, its cameras' mounts by name, the cone, the facts
    the safety envelope counts on."""
    vehicle: VehicleParams
    cameras: Dict[str, CameraMount]
    cone: ConeDims
    safety: SafetyFacts

    def camera(self, name: str = SEG_CAM) -> CameraMount:
        """The mount of camera ``name``; ConfigError naming the known ones."""
        try:
            return self.cameras[name]
        except KeyError:
            raise ConfigError(f"robot description: no camera {name!r}; "
                              f"known: {sorted(self.cameras)}") from None


SECTIONS = ("vehicle", "cameras", "cone", "safety")


def robot_from_mapping(data: Mapping[str, Any], where: str = "robot") -> Robot:
    """A ``Robot`` from robot.yaml's mapping (or a node's ``~robot`` namespace)."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{where}: expected the robot description (params/robot.yaml), "
                          f"got {type(data).__name__}")
    unknown = sorted(set(data) - set(SECTIONS))
    missing = [s for s in SECTIONS if s not in data]
    if unknown or missing:
        raise ConfigError(f"{where}: sections must be {list(SECTIONS)}; unknown {unknown}, "
                          f"missing {missing}")
    cameras = data["cameras"]
    if not isinstance(cameras, Mapping) or not cameras:
        raise ConfigError(f"{where}/cameras: expected camera name -> mount (x, y, z)")
    cone = from_mapping(ConeDims, data["cone"], where=f"{where}/cone")
    if not cone.r_top <= cone.r_base:
        raise ConfigError(f"{where}/cone: r_top = {cone.r_top} m must not exceed "
                          f"r_base = {cone.r_base} m")
    return Robot(
        vehicle=from_mapping(VehicleParams, data["vehicle"], where=f"{where}/vehicle"),
        cameras={str(name): from_mapping(CameraMount, mount, where=f"{where}/cameras/{name}")
                 for name, mount in cameras.items()},
        cone=cone,
        safety=from_mapping(SafetyFacts, data["safety"], where=f"{where}/safety"))


def load_robot(path: str = ROBOT_YAML) -> Robot:
    """The robot description in ``path`` (default: the package's params/robot.yaml)."""
    if os.path.abspath(path) == os.path.abspath(ROBOT_YAML):
        return default_robot()
    return robot_from_mapping(load_yaml(path), where=path)


@functools.lru_cache(maxsize=1)
def default_robot() -> Robot:
    """The package's params/robot.yaml, read once (the objects are frozen)."""
    return robot_from_mapping(load_yaml(ROBOT_YAML), where=ROBOT_YAML)
