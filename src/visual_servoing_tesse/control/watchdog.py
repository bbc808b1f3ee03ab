"""Arrival-time watchdog: is a stream (camera images, odometry) still alive?"""
from __future__ import annotations

from typing import Optional


class Watchdog:
    """Alive when the last arrival is at most ``timeout`` seconds old.

    ``timeout <= 0`` disables it (always alive). Before the first arrival it is not
    alive. A clock that jumps backwards (simulation restart) counts as a fresh
    start, not as a stream that is alive forever.
    """

    def __init__(self, timeout: float):
        self.timeout = timeout
        self.last: Optional[float] = None

    def tick(self, t: float) -> None:
        self.last = t

    def alive(self, now: float) -> bool:
        if self.timeout <= 0.0:
            return True
        if self.last is None or now < self.last:
            return False
        return now - self.last <= self.timeout

    def age(self, now: float) -> float:
        """Seconds since the last arrival (inf before the first)."""
        return float("inf") if self.last is None else max(0.0, now - self.last)


class RecentMax:
    """The largest value seen over the last ``window`` seconds (``default`` when none):
    the observed control period, perception latency, image gap of the envelope."""

    def __init__(self, window: float, default: float):
        self.window = window
        self.default = default
        self._samples: list = []     # (t, value), time-ordered

    def add(self, t: float, value: float) -> None:
        if self._samples and t < self._samples[-1][0]:
            self._samples = []       # the clock went back
        self._samples.append((t, value))
        cut = 0
        while cut < len(self._samples) and self._samples[cut][0] < t - self.window:
            cut += 1
        del self._samples[:cut]

    def value(self) -> float:
        return max((v for _, v in self._samples), default=self.default)
