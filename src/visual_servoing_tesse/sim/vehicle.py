"""Kinematic bicycle about the body centre (base_link_gt), with actuator limits.

State: world pose (x, y, yaw), speed along the body axis [m/s] (negative = reverse)
and steering angle [rad] (positive = left, REP 103). Commands are an Ackermann
(speed, steering angle) pair; the car follows them within the acceleration,
deceleration and steering-rate limits, and brakes to a stop when no command came
for ``command_timeout`` seconds of sim time (TESSE keeps the last command; the
timeout is this stand-in's safety net).

With slip angle beta = atan(l_r tan(delta) / L), the body centre moves along
heading yaw + beta at the speed v, and yaw rate = v cos(beta) tan(delta) / L. Each
sub-step integrates that motion exactly (a circular arc at constant v, delta).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

from visual_servoing_tesse import config
from visual_servoing_tesse.robot import VehicleParams, default_robot


@dataclass
class VehicleSimParams:
    """How this stand-in runs the car (``vehicle:`` of params/sim.yaml); the car itself
    (geometry, limits) is the robot's ``robot.VehicleParams`` (params/robot.yaml)."""
    command_timeout: float = config.field(0.5, lo=0.01, hi=1e6, unit="s")
    keep_last_command: bool = False    # TESSE's way: the last command holds forever (no timeout)
    max_substep: float = config.field(0.01, lo=1e-4, hi=0.1, unit="s")


@dataclass(frozen=True)
class VehicleState:
    x: float = 0.0      # [m] world
    y: float = 0.0      # [m] world
    yaw: float = 0.0    # [rad] world, CCW from +x
    speed: float = 0.0  # [m/s] along the body x axis
    steer: float = 0.0  # [rad] front wheel angle, positive left


def _approach(value: float, target: float, up: float, down: float) -> float:
    """Move ``value`` toward ``target`` by at most ``up`` (increasing) or ``down`` (decreasing)."""
    if target > value:
        return min(target, value + up)
    return max(target, value - down)


def slip_angle(steer: float, p: VehicleParams) -> float:
    return math.atan(p.cg_to_rear * math.tan(steer) / p.wheelbase)


def yaw_rate(speed: float, steer: float, p: VehicleParams) -> float:
    return speed * math.cos(slip_angle(steer, p)) * math.tan(steer) / p.wheelbase


def turning_radius(steer: float, p: VehicleParams) -> float:
    """Radius [m] of the circle base_link_gt drives at steering ``steer`` (inf if straight)."""
    if abs(steer) < 1e-12:
        return math.inf
    return abs(p.wheelbase / (math.cos(slip_angle(steer, p)) * math.tan(steer)))


def step_state(state: VehicleState, speed_cmd: float, steer_cmd: float, dt: float,
               p: VehicleParams, max_substep: float = 0.01) -> VehicleState:
    """Advance ``state`` by ``dt`` seconds toward the (speed, steer) command within the
    limits, in sub-steps of at most ``max_substep`` seconds."""
    if dt <= 0:
        return state
    n = max(1, int(math.ceil(dt / max_substep - 1e-9)))
    h = dt / n
    target_v = min(max(speed_cmd, -p.max_reverse_speed), p.max_speed)
    target_d = min(max(steer_cmd, -p.max_steer), p.max_steer)
    x, y, yaw, v, d = state.x, state.y, state.yaw, state.speed, state.steer
    for _ in range(n):
        # Speeding up away from zero uses max_accel; slowing toward zero uses max_decel.
        if v * target_v < 0 or abs(target_v) < abs(v):
            v_new = _approach(v, target_v if v * target_v >= 0 else 0.0,
                              p.max_decel * h, p.max_decel * h)
        else:
            v_new = _approach(v, target_v, p.max_accel * h, p.max_accel * h)
        d_new = _approach(d, target_d, p.max_steer_rate * h, p.max_steer_rate * h)
        v_mid, d_mid = 0.5 * (v + v_new), 0.5 * (d + d_new)
        beta = slip_angle(d_mid, p)
        omega = yaw_rate(v_mid, d_mid, p)
        heading = yaw + beta
        if abs(omega * h) < 1e-9:
            x += v_mid * h * math.cos(heading)
            y += v_mid * h * math.sin(heading)
        else:
            r = v_mid / omega
            x += r * (math.sin(heading + omega * h) - math.sin(heading))
            y -= r * (math.cos(heading + omega * h) - math.cos(heading))
        yaw = math.atan2(math.sin(yaw + omega * h), math.cos(yaw + omega * h))
        v, d = v_new, d_new
    return VehicleState(x, y, yaw, v, d)


class Vehicle:
    """The car: state plus the last command and its sim-time stamp (for the timeout)."""

    def __init__(self, params: Optional[VehicleParams] = None,
                 state: VehicleState = VehicleState(), sim: Optional[VehicleSimParams] = None):
        self.params = params or default_robot().vehicle
        self.sim = sim or VehicleSimParams()
        self.state = state
        self.speed_cmd = 0.0
        self.steer_cmd = 0.0
        self.command_stamp = -math.inf

    def set_command(self, speed: float, steer: float, stamp: float) -> None:
        """Keep (speed [m/s], steer [rad]) as the command, received at sim time ``stamp`` [s]."""
        if not (math.isfinite(speed) and math.isfinite(steer)):
            raise ValueError(f"drive command must be finite, got speed={speed} steer={steer}")
        self.speed_cmd, self.steer_cmd, self.command_stamp = float(speed), float(steer), stamp

    def timed_out(self, now: float) -> bool:
        if self.sim.keep_last_command:
            return False
        return now - self.command_stamp > self.sim.command_timeout

    def step(self, dt: float, now: float) -> VehicleState:
        """Advance by ``dt`` from sim time ``now``; brake to zero speed after the timeout."""
        remaining, t = dt, now
        # Split the step where the command times out so braking starts on time.
        deadline = self.command_stamp + self.sim.command_timeout
        h = self.sim.max_substep
        if t < deadline < t + dt and not self.sim.keep_last_command:
            first = deadline - t
            self.state = step_state(self.state, self.speed_cmd, self.steer_cmd, first,
                                    self.params, h)
            remaining, t = dt - first, deadline
        speed = 0.0 if self.timed_out(t + 1e-12) else self.speed_cmd
        self.state = step_state(self.state, speed, self.steer_cmd, remaining, self.params, h)
        return self.state

    def reset(self, state: VehicleState) -> None:
        self.state = replace(state)
        self.speed_cmd = self.steer_cmd = 0.0
        self.command_stamp = -math.inf
