"""When the simulator node publishes what, and how fast it runs: ROS-free, on two clocks.

The node (``scripts/tesse_sim_node.py``) is the clock master, so it cannot use rospy
timers: it loops, stepping the physics by ``1 / physics_rate`` of sim time. Per step
:class:`Schedule` says which streams are due at the current sim time (odometry, images,
``/clock``), each on its own fixed grid of sim time, so rates stay exact whatever the
wall clock does; :class:`Pacer` says how long to sleep on the wall clock so that sim time
runs ``rate_factor`` times faster than wall time (0 = as fast as possible), without
bursting to catch up after the machine fell behind; :class:`RateMeter` measures the
real-time factor actually achieved.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

#: a stream is due when sim time reached its next tick within this [s] (float sums)
EPS = 1e-9


class Ticker:
    """A grid of sim times ``start, start + period, ...``: ``due(t)`` is true once per tick."""

    def __init__(self, period: float, start: float):
        self.period = period
        self.next = start

    def due(self, t: float) -> bool:
        if t < self.next - EPS:
            return False
        self.next += self.period
        return True


@dataclass
class Due:
    odom: bool
    image: bool


class Schedule:
    """The node's streams on sim time: odometry and images from the start (both at once on
    the first step), ``/clock`` one clock period after it (the first is sent before the loop)."""

    def __init__(self, physics_rate: float, image_rate: float, odom_rate: float,
                 clock_rate: float, start: float):
        self.dt = 1.0 / physics_rate
        self.odom = Ticker(1.0 / odom_rate, start)
        self.image = Ticker(1.0 / image_rate, start)
        clock_dt = 1.0 / min(clock_rate, physics_rate)
        self.clock = Ticker(clock_dt, start + clock_dt)

    def due(self, t: float) -> Due:
        """What to publish before stepping from sim time ``t`` (odometry first)."""
        return Due(odom=self.odom.due(t), image=self.image.due(t))

    def clock_due(self, t: float) -> bool:
        """Is a ``/clock`` due after the step that reached ``t``?"""
        return self.clock.due(t)


class Pacer:
    """Wall-clock pacing of sim time at ``rate_factor`` (0 = flat out)."""

    #: [s] this far behind, the pace restarts from now instead of bursting to catch up
    MAX_BEHIND = 0.5

    def __init__(self, rate_factor: float, wall: float, sim: float):
        self.rate_factor = rate_factor
        self.wall0, self.sim0 = wall, sim

    def wait(self, wall: float, sim: float) -> tuple:
        """``(sleep [s], behind [s] or None)`` at this wall and sim time: sleep that long
        before the next step; ``behind`` is set when the pace restarted (fell behind)."""
        if self.rate_factor <= 0:
            return 0.0, None
        ahead = self.wall0 + (sim - self.sim0) / self.rate_factor - wall
        if ahead > 0:
            return ahead, None
        if ahead < -self.MAX_BEHIND:
            self.wall0, self.sim0 = wall, sim
            return 0.0, -ahead
        return 0.0, None


class RateMeter:
    """Sim seconds per wall second, over windows of ``window`` wall seconds."""

    def __init__(self, wall: float, sim: float, window: float = 2.0):
        self.window = window
        self.wall, self.sim = wall, sim

    def update(self, wall: float, sim: float) -> Optional[float]:
        """The real-time factor of the window that just closed, else None."""
        if wall - self.wall < self.window:
            return None
        rtf = (sim - self.sim) / (wall - self.wall)
        self.wall, self.sim = wall, sim
        return rtf
