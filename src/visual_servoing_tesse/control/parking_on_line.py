"""The handout's line follower: the parking law chasing the lookahead point as if it were a cone.

The handout's Module 4 follows the lane by publishing a spoofed "cone" on the line a fixed
lookahead distance L ahead (L greater than the parking distance d*) and keeping the
parking controller unchanged: like a donkey chasing a carrot, the car drives toward a
point it never reaches. With the point at range r = L and bearing phi, the parking law
(``parking.parking_law``) asks for speed ``min(max_speed, k_speed (L - d*))``, constant
because L is, and for the curvature ``sin(phi)/L + k_heading phi``, which turns the car
toward the point in proportion to its bearing: the point lies on the line, so the car
turns toward the line. Pure pursuit (``pure_pursuit.line_follow_law``, the package's line
mode) differs only in the curvature: the arc ``2 y / L^2`` = ``2 sin(phi) / L`` through the
point, from the rear axle, plus a cross-track term.

The whole parking law also plans: when its forward plan says the point cannot be reached
facing it before the parking distance (a point off to the side on a bend, with a weak
``k_heading``), it backs up, which a carrot that moves on never needs. ``maneuvers=False``
runs the approach rule alone (``parking._approach``: the same speed and curvature, no
phases).

``ParkingOnLookahead`` has ``line_follow_law``'s signature, so a controller whose mode is
``modes.LineFollowMode(ParkingOnLookahead(params.parking))`` runs it in mode line_follow
(the offline runner's ``EvalConfig.line_law``: "parking", "parking_approach"). It is for
comparison, not a node option.
"""
from __future__ import annotations

import math
from typing import Optional

from ..robot import VehicleParams
from .command import DriveCommand
from .params import LineFollowParams, ParkingParams
from .parking import ParkingState, Phase, _approach, parking_law


class ParkingOnLookahead:
    """``parking_law`` on each lookahead point, its state kept between ticks (the wheels
    are taken to be at the last commanded angle)."""

    def __init__(self, parking: ParkingParams, maneuvers: bool = True):
        self.parking = parking
        self.maneuvers = maneuvers
        self.state = ParkingState(Phase.APPROACH, 0.0)

    def __call__(self, x: float, y: float, vehicle: VehicleParams, params: LineFollowParams,
                 cross_track: Optional[float] = None) -> Optional[DriveCommand]:
        """Command for the lookahead point (x, y) in base_link_gt; None for an unusable point
        (as ``line_follow_law``). ``cross_track`` is not used: the course's law has none."""
        if not (math.isfinite(x) and math.isfinite(y)) or x <= 0.0:
            return None
        if math.hypot(x, y) < params.min_lookahead:
            return None
        if not self.maneuvers:
            d_goal = vehicle.bumper_offset + self.parking.target_gap
            return _approach(math.hypot(x, y), math.atan2(y, x), d_goal, vehicle, self.parking)
        cmd, state = parking_law(x, y, self.state, vehicle, self.parking)
        self.state = ParkingState(state.phase, cmd.steer)
        return cmd
