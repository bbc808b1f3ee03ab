"""The drive watchdog's decision, ROS-free: what goes to the vehicle's drive topic.

TESSE executes the last drive command for ever, so a controller that dies (kill -9),
freezes (SIGSTOP) or starves leaves the car driving. ``DriveGate`` sits between the
controller's output and the vehicle (``src/drive_watchdog.py``):

* a fresh command is forwarded as it arrives (no added latency);
* zero speed (the last good steering angle kept) once no good command arrived for
  ``timeout`` s, once the newest one's (nonzero) header stamp is more than ``timeout``
  s old, and at once for a command that is not finite or misdated (stamp more than
  ``timeout`` s old or ahead of the gate's clock);
* after ``release_after`` s of zeros with no command at all the gate lets go of the
  vehicle's topic (``engaged`` false: the node unregisters its publisher), so a teleop
  or the dashboard may drive; the next command takes it back. While bad commands keep
  coming it holds the topic and keeps sending zeros.

A new gate starts engaged and stopping: a watchdog that respawned under a car still
holding the last command of its dead predecessor sends zeros until a command comes.
The clock going back (a restarted simulator) forgets every command.

Times are seconds on the node's clock (ROS time: sim time under /use_sim_time).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Optional

from ..config import ConfigError, field, from_mapping
from ..robot import robot_from_mapping
from ..topics import SHARED_KEYS, read_topics
from .command import DriveCommand

#: Why the gate sends what it sends (``Decision.reason``).
FRESH = "fresh"             # a good command, forwarded
START = "start"             # zeros since start-up, no command yet
TIMEOUT = "timeout"         # no good command for ``timeout``
STALE = "stale"             # the newest command's stamp is older than ``timeout``
AHEAD = "ahead"             # the newest command's stamp is ``timeout`` or more ahead of now
NON_FINITE = "non_finite"   # the newest command's speed or steering angle is NaN or inf
CLOCK_JUMP = "clock_jump"   # the clock went back: every command forgotten
RELEASED = "released"       # zeros sent long enough, no command: the topic let go
STOPPING = "stopping"       # shut down: zero, and nothing forwarded after it


@dataclass
class DriveWatchdogParams:
    """params/drive_watchdog.yaml (its timeout is the robot's: robot.yaml safety.command_hold)."""
    rate: float = field(lo=10.0, hi=1000.0, unit="Hz", doc="how often the timeout is checked")
    release_after: float = field(lo=0.1, hi=10.0, unit="s",
                                 doc="zeros this long with no command, then the drive topic "
                                     "is released (a teleop may drive)")


@dataclass(frozen=True)
class DriveWatchdogSetup:
    """Everything the node is built from: its YAML, the two topics, the robot's timeout."""
    params: DriveWatchdogParams
    input_topic: str        # topics.yaml controller_drive_topic: the controller's commands
    output_topic: str       # params_tesse.yaml drive_topic (or racecar.yaml's): the vehicle's
    timeout: float          # [s] params/robot.yaml safety.command_hold

    def gate(self) -> DriveGate:
        return DriveGate(self.timeout, self.params.release_after)


def watchdog_setup(private: Mapping[str, Any], where: str = "drive_watchdog") -> DriveWatchdogSetup:
    """The node's private namespace (params/drive_watchdog.yaml, the two topic files, the
    robot in ``robot``) -> its setup; ConfigError naming a missing, unknown or bad key.
    The timeout is the robot's ``safety.command_hold`` only: no key here overrides it."""
    data = dict(private)
    robot = data.pop("robot", None)
    if robot is None:
        raise ConfigError(f"{where}: missing 'robot' (params/robot.yaml; the launch file loads "
                          f"it into the node's ~robot)")
    topics = read_topics(data, where)
    for key in ("controller_drive_topic", "drive_topic"):
        if not getattr(topics, key):
            raise ConfigError(f"{where}: topic name '{key}' is empty (params/topics.yaml, "
                              f"params/params_tesse.yaml)")
    params = from_mapping(DriveWatchdogParams, data, where=where, ignore=SHARED_KEYS)
    if topics.controller_drive_topic == topics.drive_topic:
        raise ConfigError(f"{where}: controller_drive_topic and drive_topic are both "
                          f"{topics.drive_topic!r}: the watchdog would forward to itself")
    safety = robot_from_mapping(robot, where=f"{where}/robot").safety
    return DriveWatchdogSetup(params, topics.controller_drive_topic, topics.drive_topic,
                              safety.command_hold)


@dataclass(frozen=True)
class Decision:
    """``command``: what to publish now (None: nothing); ``reason``: why (the constants
    above); ``engaged``: whether the gate holds the vehicle's topic after this."""
    command: Optional[DriveCommand]
    reason: str
    engaged: bool


class DriveGate:
    """See the module docstring. ``on_command`` for every command received (its arrival
    time, header stamp (0 = none), speed, steering angle), ``on_tick`` at the node's rate,
    ``stop`` at shutdown."""

    def __init__(self, timeout: float, release_after: float):
        if not (math.isfinite(timeout) and timeout > 0.0):
            raise ConfigError(f"drive gate: timeout must be > 0 s, got {timeout!r}")
        if not (math.isfinite(release_after) and release_after > 0.0):
            raise ConfigError(f"drive gate: release_after must be > 0 s, got {release_after!r}")
        self.timeout = timeout
        self.release_after = release_after
        self.engaged = True             # holds the vehicle's topic
        self.stopped = False            # stop() ran: nothing is forwarded any more
        self.good_arrival: Optional[float] = None   # the newest good command's arrival ...
        self.good_stamp = 0.0           # ... and its stamp (0: none)
        self.last_arrival: Optional[float] = None   # any command's
        self.steer = 0.0                # [rad] the last good steering angle, kept at zero speed
        self.zero_since: Optional[float] = None     # zeros sent since (None: forwarding)
        self.reason = START

    # --- inputs
    def on_command(self, arrival: float, stamp: float, speed: float, steer: float) -> Decision:
        """A command arrived at ``arrival`` with header stamp ``stamp`` (0: unstamped)."""
        if self.stopped:
            return Decision(None, STOPPING, self.engaged)
        if self.last_arrival is not None and arrival < self.last_arrival:
            self._forget(arrival)
        self.last_arrival = arrival
        self.engaged = True
        verdict = self.judge(arrival, stamp, speed, steer)
        if verdict == FRESH:
            self.good_arrival, self.good_stamp = arrival, stamp
            self.steer = steer
            self.zero_since = None
            self.reason = FRESH
            return Decision(DriveCommand(speed, steer), FRESH, True)
        self.good_arrival = None
        if self.zero_since is None:
            self.zero_since = arrival
        self.reason = verdict
        return Decision(self.zero(), verdict, True)

    def on_tick(self, now: float) -> Decision:
        """The periodic check: zero while stopping, the release, or nothing (forwarding)."""
        if self.stopped:
            return Decision(None, STOPPING, self.engaged)
        if self.last_arrival is not None and now < self.last_arrival:
            self._forget(now)
            self.reason = CLOCK_JUMP
        if not self.engaged:
            return Decision(None, RELEASED, False)
        if self.good_arrival is not None:
            if self.fresh(now):
                return Decision(None, FRESH, True)
            self.reason = STALE if self._stamp_expired(now) and \
                now - self.good_arrival <= self.timeout else TIMEOUT
            self.good_arrival = None
            self.zero_since = now
        if self.zero_since is None or now < self.zero_since:
            self.zero_since = now       # start-up (or the clock went back): stop from here
        quiet_since = max(self.zero_since, self.last_arrival
                          if self.last_arrival is not None else self.zero_since)
        if now - quiet_since > self.release_after:
            self.engaged = False
            return Decision(None, RELEASED, False)
        return Decision(self.zero(), self.reason, True)

    def stop(self) -> Decision:
        """Shut down: a last zero if the gate holds the topic; nothing forwarded after it."""
        self.stopped = True
        return Decision(self.zero() if self.engaged else None, STOPPING, self.engaged)

    # --- queries
    def judge(self, now: float, stamp: float, speed: float, steer: float) -> str:
        """FRESH, or why a command received at ``now`` must not be forwarded."""
        if not (math.isfinite(speed) and math.isfinite(steer) and math.isfinite(stamp)):
            return NON_FINITE
        if stamp != 0.0:
            if now - stamp > self.timeout:
                return STALE
            if stamp - now > self.timeout:
                return AHEAD
        return FRESH

    def fresh(self, now: float) -> bool:
        """Does the newest good command still act at ``now``?"""
        if self.good_arrival is None or now - self.good_arrival > self.timeout:
            return False
        return not self._stamp_expired(now)

    def zero(self) -> DriveCommand:
        return DriveCommand(0.0, self.steer)

    # --- internals
    def _stamp_expired(self, now: float) -> bool:
        return self.good_stamp != 0.0 and now - self.good_stamp > self.timeout

    def _forget(self, now: float) -> None:
        """The clock went back: no command known any more; stop from ``now``."""
        self.good_arrival = None
        self.good_stamp = 0.0
        self.last_arrival = None
        if self.engaged:
            self.zero_since = now
