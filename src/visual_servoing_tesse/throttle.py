"""Keyed log throttling, ROS-free: at most one message per key per period.

``rospy.logwarn_throttle`` throttles per call site, so when one site reports several
kinds of bad input (a truncated image, then an unknown encoding) the first kind
hides the others for the whole period. A node keeps one ``KeyedThrottle`` and asks
``due(key, now)`` before logging; keys are few and fixed (the kinds of problem).
``report(key, now)`` also says how many of that kind were held back since the last
one logged, so a line can say "(and 37 more like it)".
"""
from __future__ import annotations

from typing import Dict, Hashable, Optional


class KeyedThrottle:
    """``due(key, now)`` is True at most once per ``period`` seconds for each key."""

    def __init__(self, period: float):
        self.period = float(period)
        self._last: Dict[Hashable, float] = {}
        self._held: Dict[Hashable, int] = {}

    def report(self, key: Hashable, now: float) -> Optional[int]:
        """None when ``key`` is not due at ``now``; else how many of it were not due since
        the last time it was (0 the first time)."""
        last = self._last.get(key)
        # A clock that jumps back (a restarted simulation) starts afresh.
        if last is None or now - last >= self.period or now < last:
            self._last[key] = now
            return self._held.pop(key, 0)
        self._held[key] = self._held.get(key, 0) + 1
        return None

    def due(self, key: Hashable, now: float) -> bool:
        return self.report(key, now) is not None


def more_like_it(held: int) -> str:
    """The suffix of a throttled line that stands for ``held`` unlogged ones."""
    return f" (and {held} more like it since the last such line)" if held else ""
