"""Keyed log throttling, ROS-free: at most one message per key per period.

``rospy.logwarn_throttle`` throttles per call site, so when one site reports several
kinds of bad input (a truncated image, then an unknown encoding) the first kind
hides the others for the whole period. A node keeps one ``KeyedThrottle`` and asks
``due(key, now)`` before logging; keys are few and fixed (the kinds of problem).
"""
from __future__ import annotations

from typing import Dict, Hashable


class KeyedThrottle:
    """``due(key, now)`` is True at most once per ``period`` seconds for each key."""

    def __init__(self, period: float):
        self.period = float(period)
        self._last: Dict[Hashable, float] = {}

    def due(self, key: Hashable, now: float) -> bool:
        last = self._last.get(key)
        # A clock that jumps back (a restarted simulation) starts afresh.
        if last is None or now - last >= self.period or now < last:
            self._last[key] = now
            return True
        return False
