"""What parking_controller logs about the controller's output, tick by tick (ROS-free: a
``log`` with ``info(text)`` and ``warn(text, every=None, key=None)``, as control.inputs).

Why the car stands: waiting at start-up and a lane's end are INFO, once; a stop after that
(cone lost, camera silent, a lane line lost for less than ``LANE_END_AFTER``) is a WARN.
The envelope: a WARN when the measured reaction time grows past 1.5 x nominal and caps
the speed, and when braking weaker than planned is adopted.
"""
from __future__ import annotations

import math
from typing import Optional

from .command import Status

LANE_END_AFTER = 2.0   # [s] no lane line this long (car stopped): the lane has ended


class StatusLog:
    """One node's status and envelope log; ``status`` and ``envelope`` once per tick.
    ``mode``: the controller's (control.modes), for its words and whether a lane ends."""

    def __init__(self, name: str, log, mode):
        self.name = name
        self.log = log
        self.mode = mode
        self.seen = {"image": False, "target": False}   # start-up waits log at INFO, once
        self.stop_logged: Optional[str] = None   # the INFO stop already said, if any
        self.lane_lost_at: Optional[float] = None   # [s] when the lane line went out of view

    def status(self, now: float, status: Status, node) -> None:
        """The controller's ``status`` at ``now``; ``node``: its NodeParams (topics,
        target_timeout)."""
        name = self.name
        if status == Status.OK:
            if self.stop_logged == "lane_end":
                self.log.info(f"{name}: lane line back in view: following again")
            elif self.lane_lost_at is not None:
                self.log.warn(f"{name}: lost the lane line for "
                              f"{now - self.lane_lost_at + node.target_timeout:.1f} s mid-lane "
                              "(stopped meanwhile)")
            self.seen["image"] = self.seen["target"] = True
            self.stop_logged = self.lane_lost_at = None
            return
        if status == Status.NO_IMAGE and not self.seen["image"]:
            if self.stop_logged != "wait_image":
                self.log.info(f"{name}: waiting for the first usable camera frame on "
                              f"{node.heartbeat_topic} (or, while none has come, an image on "
                              f"{node.image_topic})")
                self.stop_logged = "wait_image"
            return
        self.seen["image"] = True
        if status == Status.NO_TARGET and not self.seen["target"]:
            if self.stop_logged != "wait_target":
                self.log.info(f"{name}: waiting for the first {self.mode.target_word} on "
                              f"{node.target_topic}")
                self.stop_logged = "wait_target"
            return
        if status == Status.NO_TARGET and self.mode.follows_lane:
            # a short dropout mid-lane is a problem (WARN once it is over); a lane that
            # stays out of view has ended (INFO)
            if self.lane_lost_at is None:
                self.lane_lost_at = now
            if self.stop_logged != "lane_end" and now - self.lane_lost_at >= LANE_END_AFTER:
                self.log.info(f"{name}: lane ended (no lane line in view for "
                              f"{now - self.lane_lost_at + node.target_timeout:.1f} s): "
                              "stopped until one is seen")
                self.stop_logged = "lane_end"
            return
        self.log.warn(f"{name}: stopped: {status}", every=5.0, key="stopped")

    def envelope(self, out, note: Optional[str], nominal: float) -> None:
        """The envelope's side of a tick's ``out`` (ControlOutput); ``note``: the braking
        estimate's news, if any; ``nominal`` [s]: the reaction time by the tick period."""
        if note:
            self.log.warn(f"{self.name}: {note}")
        if math.isfinite(out.reaction_time) and out.reaction_time > 1.5 * nominal and \
                out.speed_limit < out.law_speed:
            self.log.warn(f"{self.name}: reaction time {out.reaction_time:.2f} s (nominal "
                          f"{nominal:.2f} s: slow ticks or old measurements): the envelope "
                          f"caps the speed at {out.speed_limit:.2f} m/s", every=5.0,
                          key="reaction_time")
