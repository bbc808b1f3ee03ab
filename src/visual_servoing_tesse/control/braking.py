"""Braking the car shows in odometry, checked against the braking the envelope plans with.

``max_decel`` (params/robot.yaml ``safety:``) is what the envelope counts on. The car
proves it whenever the controller asks for less speed than the car has by more than
``margin``: then the car brakes as hard as it can, and its speed, differentiated from
odometry, falls at the car's real deceleration. Each such episode (long enough, a large
enough drop) gives a least-squares deceleration and its standard error; when it beats
the planned one by more than ``noise_sigma`` standard errors, the monitor adopts it (the
smaller braking: a slower, safer envelope) and says so once with the figures. Braking
faster than planned is never adopted (the plan keeps its margin).
"""
from __future__ import annotations

import math
from typing import List, Optional, Tuple

import numpy as np

from ..geometry.pose import Pose2D


class BrakingMonitor:
    """Observed braking from odometry while the command is below the car's speed."""

    def __init__(self, planned_decel: float, margin: float = 0.3, min_drop: float = 0.5,
                 min_duration: float = 0.3, settle: float = 0.1, sample_dt: float = 0.05,
                 noise_sigma: float = 3.0, command_age: float = 0.25):
        self.planned = planned_decel       # [m/s^2] the robot's max_decel
        self.margin = margin               # [m/s] command this far below the speed = braking
        self.min_drop = min_drop           # [m/s] an episode must lose this much speed ...
        self.min_duration = min_duration   # [s] ... over at least this long
        self.settle = settle               # [s] skipped at an episode's start (command delay)
        self.sample_dt = sample_dt         # [s] speed from poses at least this far apart
        self.noise_sigma = noise_sigma     # [-] evidence must beat the plan by this many SE
        self.command_age = command_age     # [s] only while the controller commands (not
                                           #     paused, another driver on the car)
        self.adopted: Optional[float] = None   # [m/s^2] observed, smaller than planned
        self.note: Optional[str] = None        # the warning to log (once per adoption)
        self.restart()

    def restart(self) -> None:
        """Forget the time-dependent state (the clock jumped); an adoption stays."""
        self._last: Optional[Tuple[float, Pose2D]] = None
        self.speed: Optional[float] = None      # [m/s] latest observed (signed, forward +)
        self.speed_time: Optional[float] = None
        self._command: Optional[float] = None
        self._command_time = -math.inf
        self._episode: List[Tuple[float, float]] = []

    @property
    def decel(self) -> float:
        """[m/s^2] the braking to plan with: the planned one, or a smaller observed one."""
        return self.planned if self.adopted is None else min(self.planned, self.adopted)

    def on_command(self, t: float, speed: float) -> None:
        self._command, self._command_time = speed, t

    def on_odometry(self, t: float, pose: Pose2D) -> None:
        if self._last is None or t < self._last[0]:
            self._last = (t, pose)
            return
        t0, p0 = self._last
        dt = t - t0
        if dt < self.sample_dt:
            return
        v = ((pose.x - p0.x) * math.cos(pose.yaw) + (pose.y - p0.y) * math.sin(pose.yaw)) / dt
        self._last = (t, pose)
        if not math.isfinite(v):
            return
        self.speed, self.speed_time = v, t0 + 0.5 * dt
        braking = (self._command is not None and v > self.margin
                   and self._command < v - self.margin
                   and 0.0 <= t - self._command_time <= self.command_age)
        if braking:
            self._episode.append((self.speed_time, v))
        elif self._episode:
            self._judge(self._episode)
            self._episode = []

    def _judge(self, samples: List[Tuple[float, float]]) -> None:
        t_start = samples[0][0] + self.settle
        pts = np.array([s for s in samples if s[0] >= t_start])
        if len(pts) < 5:
            return
        t, v = pts[:, 0], pts[:, 1]
        duration, drop = t[-1] - t[0], v[0] - v[-1]
        if duration < self.min_duration or drop < self.min_drop:
            return
        a, b = np.polyfit(t - t[0], v, 1)
        decel = -float(a)
        resid = v - (a * (t - t[0]) + b)
        sxx = float(np.sum((t - t.mean()) ** 2))
        se = math.sqrt(float(np.sum(resid ** 2)) / max(len(t) - 2, 1) / sxx) if sxx > 0 else 0.0
        if not (decel > 0.0 and decel + self.noise_sigma * se < self.decel):
            return
        before = self.decel
        self.adopted = decel
        self.note = (f"observed braking {decel:.2f} +- {se:.2f} m/s^2 over {duration:.2f} s "
                     f"({v[0]:.2f} -> {v[-1]:.2f} m/s, {len(t)} odometry samples) is below the "
                     f"{before:.2f} m/s^2 planned (robot.yaml safety max_decel "
                     f"{self.planned:.2f}): the envelope plans with {decel:.2f} m/s^2 now")

    def take_note(self) -> Optional[str]:
        """The adoption's warning, once."""
        note, self.note = self.note, None
        return note
