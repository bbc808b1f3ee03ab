"""Pure pursuit on a lookahead point: the line-following law.

The homography node places a point on the lane line ``lookahead_distance`` ahead
(launch/line_follower.launch scales that distance with the speed); the car drives
the circular arc through the car's origin, tangent to its heading, that passes
through the point: curvature 2 y / (x^2 + y^2). The arc is drawn from the rear
axle (``cg_to_rear`` behind base_link_gt), the point of the bicycle whose velocity is
along the car's axis, so on a circle of radius R the car settles on the circle
itself (base_link_gt l_r^2 / 2R outside it) instead of cutting the bend.

Where the road's curvature steps (a straight into an arc) the arc through a point L
ahead turns early and cuts the bend by about L^2 / 8R; the lookahead cannot be made
short enough to hide that at speed (the safety envelope needs the lookahead point as
free road to brake in). ``line_cross_track_gain`` feeds the car's own distance to the
line it has seen (``line_errors.SeenLane``, positive left) back into the curvature:
on a steady arc that distance is zero and the term is silent, on a bend's entry it
pulls the car back onto the line.
"""
from __future__ import annotations

import math
from typing import Optional

from ..robot import VehicleParams
from .params import LineFollowParams
from .command import ControlErrors, DriveCommand


def pursuit_curvature(x: float, y: float) -> float:
    """Curvature [1/m] of the arc from the origin, tangent to +x, through (x, y)."""
    d2 = x * x + y * y
    if d2 < 1e-9:
        return 0.0
    return 2.0 * y / d2


def line_follow_law(x: float, y: float, vehicle: VehicleParams,
                    params: LineFollowParams, cross_track: Optional[float] = None
                    ) -> Optional[DriveCommand]:
    """Command chasing the lookahead point (x, y) in base_link_gt, corrected by the car's
    ``cross_track`` distance [m] to the seen line (positive left; None or not finite: no
    correction); None for an unusable point (not finite, behind the car or nearer than
    ``min_lookahead``)."""
    if not (math.isfinite(x) and math.isfinite(y)) or x <= 0.0:
        return None
    if math.hypot(x, y) < params.min_lookahead:
        return None
    k_rear = pursuit_curvature(x + vehicle.cg_to_rear, y)
    if cross_track is not None and math.isfinite(cross_track):
        k_rear -= params.line_cross_track_gain * cross_track
    steer = math.atan(vehicle.wheelbase * k_rear)
    steer = max(-vehicle.max_steer, min(vehicle.max_steer, steer))
    speed = params.line_speed / (1.0 + params.curvature_slowdown * abs(k_rear))
    return DriveCommand(speed, steer)


def line_follow_errors(x: float, y: float) -> ControlErrors:
    """Errors of the lookahead point (x, y) against the goal straight ahead at its distance
    (``ControlErrors``: the point minus the goal, and that vector's length)."""
    ld = math.hypot(x, y)
    return ControlErrors(x - ld, y, math.hypot(x - ld, y))
