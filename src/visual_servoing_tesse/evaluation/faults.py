"""Offline fault injection: what goes wrong in a run, said in a few explicit lines.

A ``Faults`` (``EvalConfig.faults``) lists the faults of one run; the event loop
(``loop.closed_loop``) plays them on its one simulated clock, ROS-free, as the deployed
stack would see them:

* ``perception``: homography_node stopped (SIGSTOP for ``duration``) or killed
  (``duration`` inf): no cone measurements reach the controller, while cone_detector's
  heartbeats go on (the camera watchdog stays happy). On resume the one measurement queued
  (its subscriber's queue_size 1) comes out late, with its old stamp.
* ``detector``: cone_detector stopped or killed: neither measurements nor heartbeats
  (on resume the queued image comes out late with its old stamp).
* ``controller``: parking_controller stopped (no steps for ``duration``, then it resumes
  with what was queued: the newest measurement and heartbeat) or killed (no more steps):
  no drive command goes out, and the car does what it does without one.
* ``slow_compute`` k: the nodes get 1/k of the CPU they need (``sim/rate_factor`` k):
  control ticks k times rarer, images processed k times rarer and k times later.
* ``keep_last_command``: the simulated car executes the last command for ever (TESSE's
  behaviour) instead of braking after its ``command_timeout``.
* ``watchdog``: the drive watchdog between controller and car (the deployed stack's
  drive_watchdog node: ``control.drive_gate.DriveGate``, params/drive_watchdog.yaml's
  rate and release_after): it forwards commands and sends zero once no command came for
  the robot's ``safety.command_hold`` (params/robot.yaml).
* ``spoof``: measurements altered on the way: the cone reported ``jump`` m farther at
  once and ``drift`` m/s farther every second since (along its bearing).
* ``params``: a parameter combination set while driving (dynamic_reconfigure's
  ``live_change``: what the node accepts live, refused the same way).

When a fault starts is a ``When``: the first moment (at one of the loop's events) its
conditions all held, plus ``delay``. With no faults (the default) the loop runs exactly
as it did before faults existed: no extra events, the same floats.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, List, Tuple

#: Fault kinds of ``Outage`` lists (``Faults.perception`` ...), for messages.
NODES = ("perception", "detector", "controller")


@dataclass(frozen=True)
class When:
    """A fault's start: the first moment its conditions all hold, plus ``delay``."""
    t: float = 0.0                  # [s] from the run's start, at the earliest
    gap_below: float = math.inf     # [m] true cone centre ahead of the front bumper below
    speed_above: float = -math.inf  # [m/s] true |speed| at least this
    phase: str = ""                 # the controller's phase is this ("" = any)
    delay: float = 0.0              # [s] after the conditions first held

    def holds(self, t: float, gap: float, speed: float, phase: str) -> bool:
        return (t >= self.t and gap < self.gap_below and abs(speed) >= self.speed_above
                and (not self.phase or phase == self.phase))


@dataclass(frozen=True)
class Outage:
    """A node stopped for ``duration`` seconds from ``when`` (inf: killed)."""
    when: When = When()
    duration: float = math.inf      # [s]


@dataclass(frozen=True)
class Spoof:
    """Measurements from ``when`` on (by their image's time) reported farther along their
    bearing: ``jump`` [m] at once plus ``drift`` [m/s] times the time since."""
    when: When = When()
    jump: float = 0.0               # [m]
    drift: float = 0.0              # [m/s]


@dataclass(frozen=True)
class ParamChange:
    """Flat controller keys set live at ``when`` (``ControllerParams.live_change``)."""
    when: When
    values: Tuple[Tuple[str, Any], ...]

    @staticmethod
    def of(when: When, **values: Any) -> ParamChange:
        return ParamChange(when, tuple(sorted(values.items())))


@dataclass(frozen=True)
class Faults:
    """Everything that goes wrong in one run (see the module docstring); hashable and
    picklable, so it travels in an ``EvalConfig`` to a worker process."""
    perception: Tuple[Outage, ...] = ()     # homography_node: measurements stop
    detector: Tuple[Outage, ...] = ()       # cone_detector: measurements and heartbeats stop
    controller: Tuple[Outage, ...] = ()     # parking_controller: no steps
    slow_compute: float = 1.0               # [-] k >= 1: the nodes run k times slower
    keep_last_command: bool = False         # the car keeps the last command (TESSE)
    watchdog: bool = False                  # the drive watchdog (command_hold) is in the loop
    spoof: Tuple[Spoof, ...] = ()
    params: Tuple[ParamChange, ...] = ()

    def __post_init__(self):
        if not (math.isfinite(self.slow_compute) and self.slow_compute >= 1.0):
            raise ValueError(f"slow_compute must be >= 1, got {self.slow_compute!r}")
        for name in NODES:
            for o in getattr(self, name):
                if not o.duration > 0.0:
                    raise ValueError(f"{name} outage duration must be > 0 s, got "
                                     f"{o.duration!r}")

    @property
    def none(self) -> bool:
        """No fault at all (the loop's default path)."""
        return self == Faults()


def stopped(duration: float, **when: Any) -> Outage:
    """A node stopped (SIGSTOP) for ``duration`` s from ``When(**when)``."""
    return Outage(When(**when), duration)


def killed(**when: Any) -> Outage:
    """A node killed (kill -9, not respawned) at ``When(**when)``."""
    return Outage(When(**when), math.inf)


class FaultClock:
    """A run's faults on the loop's clock: triggers fired from the ground truth seen at
    the loop's events, the intervals they open, spoofed measurements, param changes due."""

    def __init__(self, faults: Faults, t0: float):
        self.faults = faults
        self.t0 = t0
        whens = [o.when for name in NODES for o in getattr(faults, name)]
        whens += [s.when for s in faults.spoof] + [p.when for p in faults.params]
        self._whens = tuple(dict.fromkeys(whens))   # equal conditions fire together
        self.start: Dict[When, float] = {}          # absolute start [s] of each fired When
        self._applied: set = set()

    def observe(self, now: float, gap: float, speed: float, phase: str) -> None:
        """Fire every trigger whose conditions hold now (ground truth, the last phase)."""
        for w in self._whens:
            if w not in self.start and w.holds(now - self.t0, gap, speed, phase):
                self.start[w] = now + w.delay

    @property
    def pending(self) -> bool:
        """Some trigger has not fired yet (the loop keeps feeding ``observe``)."""
        return len(self.start) < len(self._whens)

    def _intervals(self, name: str) -> List[Tuple[float, float]]:
        return [(self.start[o.when], self.start[o.when] + o.duration)
                for o in getattr(self.faults, name) if o.when in self.start]

    def blocked(self, name: str, t: float, eps: float = 1e-6) -> bool:
        """Is node ``name`` stopped or dead at ``t``?"""
        return any(a - eps <= t < b - eps for a, b in self._intervals(name))

    def dead(self, name: str, t: float, eps: float = 1e-6) -> bool:
        """Is node ``name`` stopped for good at ``t``?"""
        return any(a - eps <= t and math.isinf(b) for a, b in self._intervals(name))

    def boundaries(self, after: float, eps: float = 1e-6) -> float:
        """The next start or end of a known interval after ``after`` (inf: none)."""
        times = [t for name in NODES for iv in self._intervals(name) for t in iv]
        times += list(self.start.values())
        later = [t for t in times if t > after + eps and math.isfinite(t)]
        return min(later) if later else math.inf

    def happened(self) -> List[Tuple[str, float, float]]:
        """(node, start, end) [s from t0] of every fault that fired, in time order."""
        out = [(name, a - self.t0, b - self.t0) for name in NODES
               for a, b in self._intervals(name)]
        out += [(kind, self.start[x.when] - self.t0, self.start[x.when] - self.t0)
                for kind, xs in (("spoof", self.faults.spoof), ("params", self.faults.params))
                for x in xs if x.when in self.start]
        return sorted(out, key=lambda e: e[1])

    def spoof(self, t_img: float, xy: Tuple[float, float]) -> Tuple[float, float]:
        """``xy`` (a measurement of an image taken at ``t_img``) as the spoofs make it."""
        x, y = xy
        for s in self.faults.spoof:
            start = self.start.get(s.when)
            if start is None or t_img < start:
                continue
            r = math.hypot(x, y)
            if r <= 0.0:
                continue
            farther = s.jump + s.drift * (t_img - start)
            x, y = x * (r + farther) / r, y * (r + farther) / r
        return x, y

    def param_changes(self, now: float, eps: float = 1e-6) -> List[Dict[str, Any]]:
        """The param changes due by ``now`` not applied yet (each returned once)."""
        out = []
        for k, p in enumerate(self.faults.params):
            start = self.start.get(p.when)
            if k not in self._applied and start is not None and start <= now + eps:
                self._applied.add(k)
                out.append(dict(p.values))
        return out
