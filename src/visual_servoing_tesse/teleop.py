"""Keyboard teleoperation, ROS-free: keys -> a drive command (speed, steering angle).

Shared by the terminal teleop (``scripts/teleop.py``) and the dashboard's teleop
(``dashboard/``), so both step, clamp and stop the same way. Keys are names, not raw
bytes: ``up down left right`` (arrows), ``w a s d``, ``space`` (stop), ``c`` (centre
the steering), ``q`` (quit; the terminal teleop only).

Who drives: a teleop yields to the controller. ``yielding_to`` tells from the
master's publisher list whether a node a teleop must yield to (``YIELD_TO``: the
controller, and the drive watchdog that forwards its commands to the vehicle and holds
the topic with zeros for a moment after they stop) publishes the drive topic; while one
does, the teleop publishes nothing (the controller is the only publisher; the simulator
brakes 0.5 s after the last command if nobody publishes).
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Iterable, List, Mapping, Optional, Sequence, Tuple

from .config import ConfigError, field

#: key name -> action; the only keys a teleop accepts.
KEYS = {
    "up": "faster", "w": "faster",
    "down": "slower", "s": "slower",
    "left": "left", "a": "left",
    "right": "right", "d": "right",
    "space": "stop",
    "c": "centre",
    "q": "quit",
}

#: the nodes a teleop yields to while they publish the drive topic: the controller (run
#: without the watchdog) and the drive watchdog (launch/parking_controller.launch)
DRIVE_WATCHDOG = "/drive_watchdog"
YIELD_TO = ("/parking_controller", DRIVE_WATCHDOG)

#: terminal escape sequences of the arrow keys (normal and application cursor mode)
ARROWS = {
    "\x1b[A": "up", "\x1b[B": "down", "\x1b[C": "right", "\x1b[D": "left",
    "\x1bOA": "up", "\x1bOB": "down", "\x1bOC": "right", "\x1bOD": "left",
}


@dataclass(frozen=True)
class TeleopParams:
    """What a key does, for both teleops: teleop.py's ``~`` (teleop.launch sets the keys a
    launch argument names), the dashboard's ``~teleop``. The defaults are these."""
    speed_step: float = field(0.5, lo=0.01, hi=10.0, unit="m/s", doc="per key press")
    steer_step: float = field(0.1, lo=0.001, hi=1.0, unit="rad", doc="per key press")
    max_speed: float = field(5.0, lo=0.01, hi=50.0, unit="m/s", doc="forward limit")
    max_reverse: float = field(2.0, lo=0.01, hi=50.0, unit="m/s",
                               doc="reverse limit (a positive number)")
    max_steer: float = field(2 * math.pi / 9, lo=0.01, hi=math.pi / 2, unit="rad",
                             doc="40 deg, positive = left")
    rate: float = field(20.0, lo=1.0, hi=200.0, unit="Hz",
                        doc="the command is published this often while the teleop drives")

    def __post_init__(self):
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"teleop param {f.name} must be a positive number, got {v!r}")


@dataclass(frozen=True)
class TerminalTeleopParams:
    """scripts/teleop.py's own keys (beside ``TeleopParams``' in the same namespace)."""
    drive_topic: str                         # params_tesse.yaml's (teleop.launch loads it)
    frame_id: str = "base_link_gt"
    yield_to: Optional[List[str]] = None     # None: YIELD_TO


def read_terminal_teleop(private: Mapping[str, Any], where: str = "~"
                         ) -> Tuple[TerminalTeleopParams, TeleopParams]:
    """scripts/teleop.py's namespace -> its two parts, each through the package's one
    reader (``node_params.read_node_params``): a key of neither fails naming it."""
    from .node_params import COMMON_KEYS, read_node_params
    keys = {f.name for f in dataclasses.fields(TeleopParams)}
    known = keys | {f.name for f in dataclasses.fields(TerminalTeleopParams)}
    unknown = sorted(set(private) - known - set(COMMON_KEYS))
    if unknown:
        raise ConfigError(f"{where}: unknown parameter(s) {unknown}; known: "
                          f"{', '.join(sorted(known))}")
    node = read_node_params(TerminalTeleopParams,
                            {k: v for k, v in private.items() if k not in keys}, where=where)
    steps = read_node_params(TeleopParams, {k: v for k, v in private.items() if k in keys},
                             where=where)
    if node.yield_to is None:
        node = dataclasses.replace(node, yield_to=list(YIELD_TO))
    elif not (isinstance(node.yield_to, list) and all(isinstance(n, str) for n in node.yield_to)):
        raise ConfigError(f"{where}: 'yield_to' must be a list of node names, "
                          f"got {node.yield_to!r}")
    return node, steps


@dataclass(frozen=True)
class Command:
    speed: float = 0.0    # [m/s]
    steer: float = 0.0    # [rad], positive = left


def apply_key(cmd: Command, key: str, p: TeleopParams) -> Tuple[Command, str]:
    """The command after ``key`` and the action's name; unknown keys raise KeyError."""
    action = KEYS[key]
    speed, steer = cmd.speed, cmd.steer
    if action == "faster":
        speed += p.speed_step
    elif action == "slower":
        speed -= p.speed_step
    elif action == "left":
        steer += p.steer_step
    elif action == "right":
        steer -= p.steer_step
    elif action == "centre":
        steer = 0.0
    elif action in ("stop", "quit"):
        speed, steer = 0.0, 0.0
    speed = min(max(round(speed, 6), -p.max_reverse), p.max_speed)
    steer = min(max(round(steer, 6), -p.max_steer), p.max_steer)
    return Command(speed, steer), action


def split_keys(data: str) -> Tuple[List[str], str]:
    """Terminal input -> key names (unknown bytes dropped) and an incomplete escape tail."""
    keys: List[str] = []
    i = 0
    while i < len(data):
        ch = data[i]
        if ch == "\x1b":
            seq = data[i:i + 3]
            if len(seq) < 3 and seq in ("\x1b", "\x1b[", "\x1bO"):
                return keys, data[i:]        # the rest of the sequence has not arrived yet
            if seq in ARROWS:
                keys.append(ARROWS[seq])
                i += 3
                continue
            i += 1                           # a lone escape or another sequence: skip
            continue
        if ch == " ":
            keys.append("space")
        elif ch in ("\x03", "\x04"):         # Ctrl-C, Ctrl-D in raw mode
            keys.append("q")
        elif ch.lower() in KEYS and len(ch) == 1 and ch.isalpha():
            keys.append(ch.lower())
        i += 1
    return keys, ""


def status_line(cmd: Command, note: str = "") -> str:
    """The one help/status line the terminal teleop keeps on screen."""
    text = (f"speed {cmd.speed:+.2f} m/s  steer {math.degrees(cmd.steer):+5.1f} deg  | "
            "w/up faster  s/down slower  a/left d/right steer  c centre  space stop  q quit")
    return f"{text}  [{note}]" if note else text


def yielding_to(publishers: Iterable[Sequence], topic: str,
                yield_to: Iterable[str]) -> Optional[str]:
    """The first node of ``yield_to`` that publishes ``topic``, or None.

    ``publishers`` is the master's ``getSystemState()[0]``: ``[topic, [node, ...]]`` rows.
    """
    wanted = set(yield_to)
    for row_topic, nodes in publishers:
        if row_topic == topic:
            for node in nodes:
                if node in wanted:
                    return node
    return None
