"""The drive command every control law returns: parking, search and line following alike.

The nodes turn it into an ``ackermann_msgs/AckermannDriveStamped`` (speed, steering_angle).
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DriveCommand:
    speed: float   # [m/s] signed, forward positive
    steer: float   # [rad] positive left


#: Standing still with the wheels straight.
STOP = DriveCommand(0.0, 0.0)
