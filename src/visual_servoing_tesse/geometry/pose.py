"""A planar pose of base_link_gt in the world (or odometry) frame, and frame changes by it.

One class for the simulator (world geometry, arrays of points) and the controller
(one point at a time, on odometry): the array methods take and give (N, 2) arrays,
the ``point_*`` ones a single (x, y) as floats (no numpy on the control path).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np


@dataclass(frozen=True)
class Pose2D:
    """Position [m] and yaw [rad], CCW from +x, of base_link_gt (x forward, y left)."""
    x: float
    y: float
    yaw: float

    # --- arrays of points (the simulator)
    def to_base(self, xy) -> np.ndarray:
        """(N,2) world points -> (N,2) points in this pose's frame (x forward, y left)."""
        p = np.atleast_2d(np.asarray(xy, dtype=float)) - (self.x, self.y)
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.stack([c * p[:, 0] + s * p[:, 1], -s * p[:, 0] + c * p[:, 1]], axis=1)

    def to_world(self, xy) -> np.ndarray:
        """(N,2) points in this pose's frame -> (N,2) world points."""
        p = np.atleast_2d(np.asarray(xy, dtype=float))
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return np.stack([self.x + c * p[:, 0] - s * p[:, 1],
                         self.y + s * p[:, 0] + c * p[:, 1]], axis=1)

    # --- one point (the controller)
    def point_to_world(self, px: float, py: float) -> Tuple[float, float]:
        """(px, py) in this pose's frame -> (x, y) in the world."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return self.x + c * px - s * py, self.y + s * px + c * py

    def point_to_base(self, wx: float, wy: float) -> Tuple[float, float]:
        """(wx, wy) in the world -> (x, y) in this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = wx - self.x, wy - self.y
        return c * dx + s * dy, -s * dx + c * dy


def as_pose(pose) -> Pose2D:
    """A Pose2D from a Pose2D or an (x, y, yaw) sequence."""
    return pose if isinstance(pose, Pose2D) else Pose2D(*(float(v) for v in pose))


def yaw_from_quaternion(qx: float, qy: float, qz: float, qw: float) -> float:
    """Heading about z of a quaternion (x, y, z, w)."""
    return math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def odometry_pose(x: float, y: float, qx: float, qy: float, qz: float,
                  qw: float) -> Tuple[Optional[Pose2D], Optional[str]]:
    """(pose, None) of an odometry message's position [m] and orientation quaternion, or
    (None, why) when a value is not finite: such a pose is dropped, and the caller warns
    (a NaN odometry must neither move the tracker nor pass unnoticed)."""
    values = {"x": x, "y": y, "qx": qx, "qy": qy, "qz": qz, "qw": qw}
    bad = [f"{k}={v}" for k, v in values.items() if not math.isfinite(v)]
    if bad:
        return None, "non-finite " + ", ".join(bad)
    pose = Pose2D(float(x), float(y), yaw_from_quaternion(qx, qy, qz, qw))
    if not math.isfinite(pose.yaw):     # (finite inputs whose products overflow)
        return None, f"non-finite yaw from the quaternion ({qx}, {qy}, {qz}, {qw})"
    return pose, None
