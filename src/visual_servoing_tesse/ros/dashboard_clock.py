"""ROS time for what a page does, with ``/clock`` subscribed only while a page is open.

Every rospy node under ``/use_sim_time`` subscribes ``/clock`` in ``init_node``, and the
simulator's publisher then serves each subscriber from a writer thread of its own, woken at
every tick (100 a second at real time, over 1000 flat out). On a 2-core machine an idle
node costs the simulator 5-10 % of its flat-out rate that way (benchmark_dashboard.py
variant 5; docs/dashboard.md has the figures). The dashboard needs ROS time only for a
page: the plots' time axis and the stamps of teleop commands. So it starts with rospy's
own clock off (``init_node(..., disable_rostime=True)``, the one switch rospy has for
that; ``rospy.get_time()`` is then the wall clock) and subscribes ``/clock`` itself from
the first page until the page's topics are released after the last one.
"""
from __future__ import annotations

import threading
import time
from typing import Optional


class PageClock:
    """Sim time while ``start``ed under /use_sim_time (None until its first tick), else the
    wall clock."""

    def __init__(self, use_sim_time: bool):
        self.use_sim_time = bool(use_sim_time)
        self._lock = threading.Lock()
        self._sub = None
        self._last = None       # the last /clock received (rospy.Time)

    def start(self) -> None:
        if not self.use_sim_time:
            return
        import rospy
        from rosgraph_msgs.msg import Clock
        with self._lock:
            if self._sub is None:
                self._sub = rospy.Subscriber("/clock", Clock, self._on_clock, queue_size=1)

    def stop(self) -> None:
        with self._lock:
            sub, self._sub = self._sub, None
        if sub is not None:
            sub.unregister()

    @property
    def running(self) -> bool:
        return self._sub is not None

    def _on_clock(self, msg) -> None:
        with self._lock:
            self._last = msg.clock

    def now(self):
        """rospy.Time: the wall clock, or under sim time the last tick received (None before
        the first; after ``stop`` it stands still, as rospy's own clock would)."""
        import rospy
        if not self.use_sim_time:
            return rospy.Time.from_sec(time.time())
        with self._lock:
            return self._last

    def now_sec(self) -> Optional[float]:
        t = self.now()
        return None if t is None else t.to_sec()
