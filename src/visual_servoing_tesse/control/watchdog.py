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
