"""What every control law hands the node: parking, search and line following alike.

``DriveCommand`` becomes an ``ackermann_msgs/AckermannDriveStamped`` (speed,
steering_angle); ``ControlErrors`` becomes the course's ``/parking_error``. Each law's
module says how it fills the errors (``parking.parking_errors``,
``pure_pursuit.line_follow_errors``).
"""
from __future__ import annotations

from dataclasses import dataclass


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
