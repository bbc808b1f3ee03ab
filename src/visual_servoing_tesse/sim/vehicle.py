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

from visual_servoing_tesse import config

#: Front bumper ahead of base_link_gt (this project's contract) [m].
FRONT_BUMPER = 2.2


@dataclass
class VehicleParams:
    wheelbase: float = config.field(2.7, lo=0.5, hi=10.0, unit="m")
    cg_to_rear: float = config.field(1.35, lo=0.0, hi=10.0, unit="m",
                                     doc="body centre (base_link_gt) ahead of the rear axle")
    max_steer: float = config.field(2 * math.pi / 9, lo=0.01, hi=1.5, unit="rad")
    max_steer_rate: float = config.field(3.0, lo=0.01, hi=100.0, unit="rad/s")
    max_accel: float = config.field(4.0, lo=0.01, hi=100.0, unit="m/s^2")
    max_decel: float = config.field(8.0, lo=0.01, hi=100.0, unit="m/s^2")
    max_speed: float = config.field(15.0, lo=0.0, hi=100.0, unit="m/s")
    max_reverse_speed: float = config.field(5.0, lo=0.0, hi=100.0, unit="m/s")
    command_timeout: float = config.field(0.5, lo=0.01, hi=1e6, unit="s")
    keep_last_command: bool = False    # TESSE's way: the last command holds forever (no timeout)
    max_substep: float = config.field(0.01, lo=1e-4, hi=0.1, unit="s")

    def __post_init__(self):
        if self.cg_to_rear > self.wheelbase:
            raise config.ConfigError("cg_to_rear must not exceed the wheelbase")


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
               p: VehicleParams) -> VehicleState:
    """Advance ``state`` by ``dt`` seconds toward the (speed, steer) command within the limits."""
    if dt <= 0:
        return state
    n = max(1, int(math.ceil(dt / p.max_substep - 1e-9)))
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

    def __init__(self, params: VehicleParams, state: VehicleState = VehicleState()):
        self.params = params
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
        if self.params.keep_last_command:
            return False
        return now - self.command_stamp > self.params.command_timeout

    def step(self, dt: float, now: float) -> VehicleState:
        """Advance by ``dt`` from sim time ``now``; brake to zero speed after the timeout."""
        remaining, t = dt, now
        # Split the step where the command times out so braking starts on time.
        deadline = self.command_stamp + self.params.command_timeout
        if t < deadline < t + dt and not self.params.keep_last_command:
            first = deadline - t
            self.state = step_state(self.state, self.speed_cmd, self.steer_cmd, first, self.params)
            remaining, t = dt - first, deadline
        speed = 0.0 if self.timed_out(t + 1e-12) else self.speed_cmd
        self.state = step_state(self.state, speed, self.steer_cmd, remaining, self.params)
        return self.state

    def reset(self, state: VehicleState) -> None:
        self.state = replace(state)
        self.speed_cmd = self.steer_cmd = 0.0
        self.command_stamp = -math.inf
