"""What every control law hands the node: parking, search and line following alike.

``DriveCommand`` becomes an ``ackermann_msgs/AckermannDriveStamped`` (speed,
steering_angle); ``ControlErrors`` becomes the course's ``/parking_error``. Each law's
module says how it fills the errors (``parking.parking_errors``,
``pure_pursuit.line_follow_errors``). ``ControlOutput`` is one controller tick's result,
``Status`` why its command is what it is.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Optional, Tuple


@dataclass(frozen=True)
class DriveCommand:
    speed: float   # [m/s] signed, forward positive
    steer: float   # [rad] positive left


#: Standing still with the wheels straight.
STOP = DriveCommand(0.0, 0.0)


@dataclass(frozen=True)
class ControlErrors:
    """What /parking_error carries [m] (the message keeps its course name in both modes).

    The target is a point (x, y) in base_link_gt: the cone when parking, the lookahead
    point on the lane line when line following.

    * parking: ``x_error`` = x - d* (d* = target_distance from base_link_gt),
      ``y_error`` = y, ``distance_error`` = hypot(x, y) - d* (signed: positive = too far).
    * line_follow: with ld = hypot(x, y) the lookahead distance, ``x_error`` = x - ld
      (<= 0: how far the point lies off the car's axis, along it), ``y_error`` = y (the
      point's lateral offset, positive left), ``distance_error`` = hypot(x - ld, y)
      (the distance from the point straight ahead at ld to the lookahead point, >= 0).
    """
    x_error: float
    y_error: float
    distance_error: float


class Status(str, Enum):
    """Why a tick's command is what it is; the value is the word the logs show."""
    OK = "ok"
    NO_IMAGE = "no_image"                 # no usable camera frame for image_timeout
    NO_TARGET = "no_target"               # no cone / lookahead point to drive to
    CLOCK_JUMP = "clock_jump"             # time went back: everything restarted
    CONTROLLER_STOPPED = "controller_stopped"   # offline loop: the controller is stopped

    def __str__(self) -> str:
        return self.value


@dataclass(frozen=True)
class ControlOutput:
    """One tick's result: the command, the errors to publish and why (for logs/plots)."""
    command: DriveCommand
    errors: Optional[ControlErrors]
    phase: str
    status: Status
    target: Optional[Tuple[float, float]]      # the point the law used, base_link_gt [m]
    speed_limit: float = math.inf              # [m/s] the safety envelope's forward cap
    law_speed: float = 0.0                     # [m/s] what the law asked before the envelope
    reaction_time: float = math.nan            # [s] t_r the envelope used (binding obstacle)
    max_decel: float = math.nan                # [m/s^2] braking it planned with
