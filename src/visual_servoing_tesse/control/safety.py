"""The safety envelope under every control law: never faster than the car can stop.

Whatever the gains say, the commanded forward speed is capped so that the car can
brake, at the deceleration the robot allows (``SafetyParams.max_decel``: robot.yaml's,
or a weaker one the controller saw in odometry), after a reaction time measured as the
controller runs, before its footprint comes within ``min_clearance`` of the cone's surface:

    free  = (clearance(cone) - min_clearance - margin) / turn_factor(steer)
    t_r   = max(reaction_time, age + period + command_hold)
    v_max = -a t_r + sqrt((a t_r)^2 + 2 a free)      (v t_r + v^2 / 2a = free)

``clearance`` is the distance from the cone's centre to the car's footprint (a
rectangle from the rear to the front bumper, ``half_width`` either side of the axis)
minus the cone's base radius: the number the tests and the evaluation check against
ground truth. ``age`` is how old the hypothesis' relative position is (``Timing``,
``stopping_speed``: a car that was faster before counts the distance it drove since),
``margin`` the hypothesis' own uncertainty, ``turn_factor`` how much faster than
base_link_gt a corner sweeps while turning. The envelope is a pure function of the
obstacle hypotheses the controller holds (``Controller._obstacles``: the nearest counts),
so no gain, target or tolerance inside the bounds can take the car into the cone. In
line following the free road is the distance to the lookahead point (the lane is known
up to there). Reversing is not limited by the cone (it is ahead).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Optional, Tuple

from ..robot import VehicleParams
from .params import SafetyParams


def footprint_distance(x: float, y: float, vehicle: VehicleParams,
                       safety: SafetyParams) -> float:
    """[m] distance from (x, y) in base_link_gt to the car's footprint (0 inside it)."""
    front, rear = vehicle.bumper_offset, -vehicle.bumper_offset
    dx = max(rear - x, 0.0, x - front)
    dy = max(abs(y) - vehicle.half_width, 0.0)
    return math.hypot(dx, dy)


def cone_clearance(x: float, y: float, vehicle: VehicleParams, safety: SafetyParams) -> float:
    """[m] gap between the car's footprint and the surface of a cone centred at (x, y)
    (negative: the cone is inside the car)."""
    d = footprint_distance(x, y, vehicle, safety)
    if d == 0.0:
        # inside the footprint: how deep, as a negative gap
        depth = min(vehicle.bumper_offset - abs(x), vehicle.half_width - abs(y))
        return -depth - safety.cone_radius
    return d - safety.cone_radius


def braking_speed(free: float, safety: SafetyParams,
                  reaction_time: Optional[float] = None) -> float:
    """[m/s] the highest speed from which the car stops within ``free`` metres, braking at
    ``safety.max_decel`` after ``reaction_time`` (default: the floor, safety's)."""
    if not free > 0.0:
        return 0.0
    a = safety.max_decel
    tr = safety.reaction_time if reaction_time is None else reaction_time
    return max(0.0, -a * tr + math.sqrt((a * tr) ** 2 + 2.0 * a * free))


@dataclass(frozen=True)
class Timing:
    """What the envelope's reaction time is made of, measured as the controller runs.

    ``ahead``: the control period observed plus the vehicle's command hold (how long the
    command sent now may act before a newer one, or the drive watchdog's zero, replaces
    it). ``v_past``: the fastest the car may have driven lately (commands, odometry),
    for an obstacle seen ``age`` seconds ago."""
    ahead: float            # [s]
    v_past: float = 0.0     # [m/s]


def stopping_speed(free: float, age: float, timing: Timing, safety: SafetyParams
                   ) -> Tuple[float, float]:
    """([m/s] cap, [s] reaction time t_r) for an obstacle ``free`` metres away as of
    ``age`` seconds ago: t_r = max(floor, age + timing.ahead), and the car must stop within
    ``free`` counting the distance it drove since. That is v t_r + v^2/2a <= free when the
    car was no faster before (v >= v_past); when it was (it is slowing down), the distance
    since is age * v_past: v ahead' + v^2/2a <= free - age v_past."""
    t_r = max(safety.reaction_time, age + timing.ahead)
    v = braking_speed(free, safety, t_r)
    if age > 0.0 and v < timing.v_past:
        v = braking_speed(free - age * timing.v_past, safety, t_r - age)
    return v, t_r


def turn_factor(steer: float, vehicle: VehicleParams) -> float:
    """[-] how much faster than base_link_gt a point of the footprint may move at this
    steering angle: 1 + |curvature| x the farthest corner's distance (yaw rate = v x
    curvature). Turning, a corner sweeps toward a cone beside the path faster than the
    car drives, so the envelope divides the free distance by this."""
    corner = math.hypot(vehicle.bumper_offset, vehicle.half_width)
    return 1.0 + abs(vehicle.curvature(max(-vehicle.max_steer, min(vehicle.max_steer, steer))))\
        * corner


def envelope_limit(obstacles: Iterable[tuple], vehicle: VehicleParams,
                   safety: SafetyParams, timing: Timing, free_road: Optional[float] = None,
                   road_age: float = 0.0, steer: float = 0.0) -> Tuple[float, float]:
    """([m/s] forward speed cap, [s] the binding reaction time) for cone hypotheses
    (x, y in base_link_gt now, age [s] of that relative position, optionally a margin [m]
    for the hypothesis' own uncertainty) and, in line following,
    ``free_road`` metres of known road ahead (``road_age`` old); ``steer`` [rad]: the
    largest steering angle the car has or was told (``turn_factor``)."""
    limit, t_binding = safety.top_speed, max(safety.reaction_time, timing.ahead)
    factor = turn_factor(steer, vehicle) if math.isfinite(steer) else math.inf
    for x, y, age, *margin in obstacles:
        pad = margin[0] if margin else 0.0
        if not all(math.isfinite(v) for v in (x, y, age, pad)):
            return 0.0, t_binding
        free = (cone_clearance(x, y, vehicle, safety) - safety.min_clearance - pad) / factor
        v, t_r = stopping_speed(free, max(0.0, age), timing, safety)
        if v < limit:
            limit, t_binding = v, t_r
    if free_road is not None:
        v, t_r = stopping_speed(free_road, max(0.0, road_age), timing, safety)
        if v < limit:
            limit, t_binding = v, t_r
    return limit, t_binding


def speed_limit(obstacles: Iterable[Tuple[float, float]], vehicle: VehicleParams,
                safety: SafetyParams, free_road: Optional[float] = None) -> float:
    """[m/s] forward speed cap for cone hypotheses ``obstacles`` ((x, y) in base_link_gt)
    and, in line following, ``free_road`` metres of known road ahead."""
    limit = safety.top_speed
    for x, y in obstacles:
        if not (math.isfinite(x) and math.isfinite(y)):
            return 0.0
        free = cone_clearance(x, y, vehicle, safety) - safety.min_clearance
        limit = min(limit, braking_speed(free, safety))
    if free_road is not None:
        limit = min(limit, braking_speed(free_road, safety))
    return limit


def limit_speed(speed: float, limit: float, safety: SafetyParams) -> float:
    """The commanded (signed) speed inside the envelope: forward capped at ``limit``,
    reverse at ``safety.top_speed``."""
    if not math.isfinite(speed):
        return 0.0
    return max(-safety.top_speed, min(speed, limit))
