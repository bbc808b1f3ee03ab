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

    One meaning per field in both modes (msg/parking_error.msg says the same): the target
    T = (x, y) in base_link_gt is the cone when parking and the lookahead point on the
    lane line when line following; the goal G = (d, 0) is where the law wants T, straight
    ahead at d = target_distance (parking: the target gap + the bumper offset) or at the
    lookahead point's own distance hypot(x, y) (line following). Then

    * ``x_error`` = x - d (parking: + = too far, - = too close; line following: <= 0),
    * ``y_error`` = y (+ = the target is left of the car's axis),
    * ``distance_error`` = hypot(x_error, y_error) >= 0, the distance from G to T
      (the handout's "distance (sqrt(x^2 + y^2)) error"); 0 = T where the law wants it.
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
