"""Clock skew told from staleness: are the stamps late, or is the sender's clock apart?

With the simulator on another machine and no time sync (or ``use_sim_time`` set on one
side only), every header stamp is seconds away from this node's clock, and a node that
judges freshness by ``now - stamp`` drops everything. A camera that stopped, or replays
old frames, must still count as stale. The two differ in time: a skew is there from the
first message on and constant; staleness comes later. ``ClockSkew`` watches the first
``samples`` (stamp, arrival) pairs: when their delay is beyond ``threshold`` and nearly
constant it takes the smallest one as the offset (the skew plus the shortest transport
delay) and from then on judges ``age`` against it: freshness by arrival. Otherwise the
offset is 0 and a later jump in the delay is staleness, as it should be. ``reset`` on a
clock jump. ``StampFreshness`` is the freshness rule built on it that every node applies
(homography_node, parking_controller) and the offline loop mirrors. ROS-free: times are
float seconds.
"""
from __future__ import annotations

import statistics
from dataclasses import dataclass
from typing import List, Optional, Tuple


class ClockSkew:
    """Learns a constant offset between message stamps and this node's clock at start."""

    def __init__(self, threshold: float = 0.3, samples: int = 20, spread: float = 0.2):
        self.threshold = threshold   # [s] a median delay beyond this is not transport
        self.samples = samples       # how many messages decide
        self.spread = spread         # [s] largest max - min delay of a constant skew
        self.reset()

    def reset(self) -> None:
        self.offset: Optional[float] = None     # [s] None while learning
        self._delays: List[float] = []
        self._warned_drift = False

    @property
    def learning(self) -> bool:
        return self.offset is None

    def observe(self, stamp: float, now: float) -> Optional[str]:
        """One message stamped ``stamp`` arrived at ``now``; returns a diagnosis (to log
        once) when a skew is found, or when stamps are far off but not constantly so.
        A ``now`` of 0 or less is no clock yet (``use_sim_time`` before the first /clock):
        a delay measured against it says nothing and would latch a wrong offset."""
        if self.offset is not None or now <= 0.0:
            return None
        self._delays.append(now - stamp)
        if len(self._delays) < self.samples:
            return None
        delays, self._delays = self._delays, []
        median = statistics.median(delays)
        if abs(median) <= self.threshold:
            self.offset = 0.0
            return None
        if max(delays) - min(delays) <= self.spread:
            self.offset = min(delays)
            side = "behind" if self.offset > 0 else "ahead of"
            return (f"message stamps are {abs(self.offset):.2f} s {side} this node's clock, "
                    f"constantly: the clocks of two machines apart, or use_sim_time on one "
                    f"side only? Judging freshness by arrival from now on")
        if self._warned_drift:
            return None
        self._warned_drift = True
        return (f"message stamps are {median:.2f} s off this node's clock and the offset "
                f"drifts by {max(delays) - min(delays):.2f} s: use_sim_time on one side only "
                f"with a simulator not at real time? Stamps are not used until it settles")

    def local(self, stamp: float) -> float:
        """A stamp on this node's clock (the learned offset added; as is while learning)."""
        return stamp + (self.offset or 0.0)

    def age(self, stamp: float, now: float) -> float:
        """[s] how old a message is, skew removed."""
        return now - self.local(stamp)


#: [s] a stamp this far ahead of this node's clock is still fresh (a node's /clock trails
#: the simulator's by a tick or so)
STAMP_AHEAD = 0.1


def within(age: float, max_age: float, ahead: float = STAMP_AHEAD) -> bool:
    """Is a message ``age`` seconds old (skew removed; negative: stamped ahead) fresh: not
    older than ``max_age`` and not ahead by more than ``ahead``?"""
    return -ahead <= age <= max_age


@dataclass(frozen=True)
class Freshness:
    """One stamp judged by a ``StampFreshness``."""
    age: float          # [s] skew removed; negative: stamped ahead of this node's clock
    zero: bool          # stamp 0: no age to judge
    learning: bool      # the skew is still being learned: skew and staleness not told apart
    why: Optional[str]  # the rule the age breaks ("0.62 s old (> max_age 0.5 s)"), or None

    @property
    def trusted(self) -> bool:
        """The stamp dates the message: set, skew known, inside the window."""
        return not self.zero and not self.learning and self.why is None

    @property
    def rejected(self) -> bool:
        """The message is stale or from the future beyond doubt: set, skew known, outside."""
        return not self.zero and not self.learning and self.why is not None


class StampFreshness:
    """The freshness rule of stamped inputs, one per node: the stamps' skew to this node's
    clock is learned (``ClockSkew``), then a message is fresh while its age is at most
    ``max_age`` and it is stamped at most ``ahead`` seconds in the future. ``limit`` names
    ``max_age`` in messages (the node's param name)."""

    def __init__(self, max_age: float, ahead: float = STAMP_AHEAD, limit: str = "max_age",
                 skew: Optional[ClockSkew] = None):
        self.max_age = max_age      # [s]
        self.ahead = ahead          # [s]
        self.limit = limit
        self.skew = skew if skew is not None else ClockSkew()
        self.last_now: Optional[float] = None

    @property
    def learning(self) -> bool:
        return self.skew.learning

    def reset(self) -> None:
        self.skew.reset()

    def observe(self, stamp: float, now: float, clock_back_resets: bool = False
                ) -> Optional[str]:
        """Teach the skew one (stamp, arrival) pair; its diagnosis to log once, or None.
        ``clock_back_resets``: a clock that went back (a restarted simulator) first forgets
        the skew (for nodes that get no other word of the jump)."""
        if clock_back_resets:
            if self.last_now is not None and now < self.last_now - 1e-3:
                self.skew.reset()
            self.last_now = now
        return self.skew.observe(stamp, now)

    def local(self, stamp: float) -> float:
        return self.skew.local(stamp)

    def admit(self, stamp: float, now: float, clock_back_resets: bool = False
              ) -> Tuple[bool, Optional[str], Optional[str]]:
        """``observe`` then ``judge`` one set stamp: (fresh, the skew's diagnosis to log
        once or None, the rule a stale one breaks to warn of or None). While the skew is
        learned a stamp outside the window is not fresh, silently: skew and staleness are
        not told apart yet."""
        note = self.observe(stamp, now, clock_back_resets)
        fresh = self.judge(stamp, now)
        if fresh.why is None:
            return True, note, None
        return False, note, (None if fresh.learning else fresh.why)

    def judge(self, stamp: float, now: float) -> Freshness:
        """Judge a message stamped ``stamp`` (0: unset) that arrived ``now``."""
        age = self.skew.age(stamp, now)
        why = None
        if age > self.max_age:
            why = f"{age:.2f} s old (> {self.limit} {self.max_age:g} s)"
        elif age < -self.ahead:
            why = (f"stamped {-age:.2f} s ahead of this node's clock (> the {self.ahead:g} s "
                   f"a stamp may lead it)")
        return Freshness(age, stamp == 0.0, self.skew.learning, why)
