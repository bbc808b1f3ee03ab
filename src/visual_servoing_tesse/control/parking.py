"""The parking law: cone position in base_link_gt -> (speed, steering), with phases.

The problem is two-dimensional: with the cone at (x, y) in the car frame, range
r and bearing phi, driving a signed distance ds on a path of curvature k gives

    dr = -cos(phi - beta) ds,        dphi = (sin(phi - beta) / r - k) ds,

where beta = asin(cg_to_rear * k) is the slip angle of base_link_gt (the body
centre, not the rear axle, is the reference point of the bicycle).

The goal is r = d* (bumper offset + target gap), phi = 0. Distance and angle are
coupled through the turning radius: the bearing can only be removed while the car
moves, so the law chooses the direction of travel from a short forward plan.

* APPROACH: speed ~ k_speed * (r - d*) (either sign), curvature
  ``sin(phi)/r + sign(v) k_heading phi`` which makes the bearing decay
  exponentially with the distance driven (length scale 1/k_heading).
* BACKUP: when the plan says that approaching from here cannot remove the bearing
  before r reaches d* (cone near and off to the side, or nearer than the target),
  reverse with the opposite lock: the range grows and the nose swings toward the
  cone. Stop backing up once the plan aligns ``maneuver_margin`` before d*.
* TURN: the cone behind the car (|phi| > 90 deg): creep forward at full lock.
* PARKED: stopped; leave only beyond the (wider) unpark tolerances: no dithering.

Before each move the law waits for the wheels: speed is scaled down while the
(rate-limited) steering angle is still far from the one the law wants.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import Enum
from typing import Tuple

from .command import STOP, ControlErrors, DriveCommand
from ..robot import VehicleParams
from .params import ParkingParams

#: The forward plan must end with |bearing| below this fraction of angle_tolerance.
PLAN_ALIGN_FRACTION = 0.7
#: Bearing beyond which the cone counts as behind (enter TURN) and the one to leave it.
TURN_ENTER = math.radians(95.0)
TURN_EXIT = math.radians(80.0)
#: Steering error [rad] at which the speed has dropped to zero while the wheels turn.
STEER_WAIT_BAND = 0.35


class Phase(Enum):
    IDLE = "idle"          # no target
    SEARCH = "search"      # no target, searching (search_speed > 0)
    APPROACH = "approach"
    BACKUP = "backup"
    TURN = "turn"
    PARKED = "parked"


def parking_errors(x: float, y: float, target_distance: float) -> ControlErrors:
    """Errors of the cone at (x, y) in base_link_gt against the goal (target_distance, 0)
    (``ControlErrors``: the cone minus the goal, and that vector's length)."""
    dx = x - target_distance
    return ControlErrors(dx, y, math.hypot(dx, y))



def steer_for_curvature(curvature: float, vehicle: VehicleParams) -> float:
    """Steering angle giving base_link_gt's path this curvature, clipped to the lock.

    Inverts k = cos(beta) tan(delta) / L with tan(beta) = l_r tan(delta) / L.
    """
    lr_k = max(-0.99, min(0.99, vehicle.cg_to_rear * curvature))
    steer = math.atan(vehicle.wheelbase * curvature / math.sqrt(1.0 - lr_k * lr_k))
    return max(-vehicle.max_steer, min(vehicle.max_steer, steer))


def approach_curvature(r: float, phi: float, direction: float, k_heading: float,
                       k_max: float, cg_to_rear: float = 0.0) -> float:
    """Curvature making dphi/ds = -k_heading * phi while moving in ``direction`` (+1/-1).

    From dphi/ds = sin(phi - beta)/r - k, linearised in the slip beta = asin(l_r k).
    """
    r = max(r, 1e-3)
    k = (math.sin(phi) / r + direction * k_heading * phi) / (1.0 + cg_to_rear * math.cos(phi) / r)
    return max(-k_max, min(k_max, k))


def _move(x: float, y: float, s: float, k: float, cg_to_rear: float) -> Tuple[float, float]:
    """Cone position after base_link_gt drives signed distance s on a path of curvature k."""
    beta = math.asin(max(-0.99, min(0.99, cg_to_rear * k)))
    dth = k * s
    if abs(dth) < 1e-9:
        dx, dy = s * math.cos(beta), s * math.sin(beta)
    else:
        dx = (math.sin(beta + dth) - math.sin(beta)) / k
        dy = (math.cos(beta) - math.cos(beta + dth)) / k
    px, py = x - dx, y - dy
    c, sn = math.cos(dth), math.sin(dth)
    return c * px + sn * py, -sn * px + c * py


def plan_aligns(x: float, y: float, goal_range: float, vehicle: VehicleParams,
                params: ParkingParams) -> bool:
    """Whether the APPROACH law, run from the cone at (x, y), faces the cone on reaching
    ``goal_range`` (|bearing| < PLAN_ALIGN_FRACTION * angle_tolerance).

    Integrated on the relative kinematics in path steps of ``plan_step`` with the
    lock reduced by ``steer_margin`` (the real wheels lag the plan).
    """
    tol = PLAN_ALIGN_FRACTION * params.angle_tolerance
    k_max = params.steer_margin * vehicle.max_curvature
    r, phi = math.hypot(x, y), math.atan2(y, x)
    direction = 1.0 if r > goal_range else -1.0
    travelled = 0.0
    while travelled < params.plan_horizon:
        if abs(phi) > math.pi / 2:
            return False
        if (r - goal_range) * direction <= 0.0:
            return abs(phi) < tol
        k = approach_curvature(r, phi, direction, params.k_heading, k_max, vehicle.cg_to_rear)
        step = min(params.plan_step, max(abs(r - goal_range), 0.2 * params.plan_step))
        x, y = _move(x, y, direction * step, k, vehicle.cg_to_rear)
        r, phi = math.hypot(x, y), math.atan2(y, x)
        travelled += step
    return False


@dataclass(frozen=True)
class ParkingState:
    """What the law remembers between ticks."""
    phase: Phase = Phase.IDLE
    steer_now: float = 0.0   # [rad] best guess of the wheels' angle (rate-limited command)


def _wait_for_wheels(speed: float, steer: float, steer_now: float) -> float:
    """Scale speed down while the wheels still have far to turn."""
    lag = abs(steer - steer_now)
    return speed * max(0.0, 1.0 - lag / STEER_WAIT_BAND)


def _approach(r: float, phi: float, d_goal: float, vehicle: VehicleParams,
              params: ParkingParams) -> DriveCommand:
    err = r - d_goal
    direction = 1.0 if err >= 0.0 else -1.0
    cap = params.max_speed if direction > 0 else params.reverse_speed
    cap *= 1.0 - params.heading_slowdown * min(1.0, abs(phi) / (math.pi / 2))
    speed = min(cap, max(params.min_speed, params.k_speed * abs(err)))
    k = approach_curvature(r, phi, direction, params.k_heading, vehicle.max_curvature,
                           vehicle.cg_to_rear)
    return DriveCommand(direction * speed, steer_for_curvature(k, vehicle))


def _backup(r: float, phi: float, vehicle: VehicleParams, params: ParkingParams) -> DriveCommand:
    k = approach_curvature(r, phi, -1.0, params.k_heading, vehicle.max_curvature,
                           vehicle.cg_to_rear)
    return DriveCommand(-params.reverse_speed, steer_for_curvature(k, vehicle))


def _turn(r: float, phi: float, vehicle: VehicleParams, params: ParkingParams) -> DriveCommand:
    side = 1.0 if phi > 0 else -1.0
    if r * vehicle.max_curvature < abs(math.sin(phi)):
        side = -side   # the cone is inside the turning circle: swing away first
    return DriveCommand(params.reverse_speed, side * vehicle.max_steer)


def parking_law(x: float, y: float, state: ParkingState, vehicle: VehicleParams,
                params: ParkingParams) -> Tuple[DriveCommand, ParkingState]:
    """One tick of the parking law for the cone at (x, y) in base_link_gt.

    Returns the command and the next state (its ``steer_now`` is the caller's to
    update, see control.controller).
    """
    if not (math.isfinite(x) and math.isfinite(y)):
        return STOP, ParkingState(Phase.IDLE, state.steer_now)
    d_goal = params.goal_distance(vehicle)
    r, phi = math.hypot(x, y), math.atan2(y, x)
    err = r - d_goal
    phase = state.phase

    def done(cmd: DriveCommand, ph: Phase) -> Tuple[DriveCommand, ParkingState]:
        speed = _wait_for_wheels(cmd.speed, cmd.steer, state.steer_now)
        return DriveCommand(speed, cmd.steer), ParkingState(ph, state.steer_now)

    if phase == Phase.PARKED:
        if abs(err) <= params.unpark_gap and abs(phi) <= params.unpark_angle:
            return DriveCommand(0.0, state.steer_now), state
        phase = Phase.APPROACH
    if abs(phi) > TURN_ENTER or (phase == Phase.TURN and abs(phi) > TURN_EXIT):
        return done(_turn(r, phi, vehicle, params), Phase.TURN)
    if abs(err) < params.gap_tolerance and abs(phi) < params.angle_tolerance:
        return DriveCommand(0.0, state.steer_now), ParkingState(Phase.PARKED, state.steer_now)
    if phase == Phase.BACKUP:
        give_up = r > d_goal + params.maneuver_margin + params.plan_horizon
        if give_up or plan_aligns(x, y, d_goal + params.maneuver_margin, vehicle, params):
            phase = Phase.APPROACH
        else:
            return done(_backup(r, phi, vehicle, params), Phase.BACKUP)
    if not plan_aligns(x, y, d_goal, vehicle, params):
        return done(_backup(r, phi, vehicle, params), Phase.BACKUP)
    return done(_approach(r, phi, d_goal, vehicle, params), Phase.APPROACH)


def search_command(params: ParkingParams) -> DriveCommand:
    """No cone yet: stay stopped, or drive a slow circle when search_speed > 0."""
    if params.search_speed <= 0.0:
        return STOP
    return DriveCommand(params.search_speed, params.search_steer)
