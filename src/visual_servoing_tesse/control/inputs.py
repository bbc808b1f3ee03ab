"""parking_controller's inputs before the controller sees them (ROS-free: the node converts
each message to floats and calls one method; warnings go to a ``log`` with ``info(text)``
and ``warn(text, every=None, key=None)``, ``every`` [s] throttling per ``key``).

- The stamped target (``target``) is dated by its stamp while the stamp is fresh
  (``clock_skew.StampFreshness``), by its arrival minus ``measurement_latency`` while the
  skew is learned or the stamp unset; a stale one (or one from the future) is dropped.
- The course's /relative_cone (``course_target``, no header) drives only while no stamped
  target was ever seen or is published; in parking its point (the cone's ground contact)
  is moved a base radius out to the centre (``modes.ParkingMode.course_point``). It is
  dated by its converter's stamped input (``course_source``: /relative_cone_px or
  /lane_line; ``Controller.course_time``).
- The camera watchdog counts heartbeats (``heartbeat``) with a fresh stamp, or, while no
  heartbeat was ever seen, the image topic's arrivals (``image``).
- Odometry is dated by its stamp when fresh, else by its arrival.
"""
from __future__ import annotations

from typing import Optional, Tuple

from ..clock_skew import StampFreshness
from ..geometry.pose import Pose2D


class ControllerInputs:
    """The input rules of one parking_controller; ``lock`` guards ``controller`` (shared
    with the node's control tick)."""

    def __init__(self, controller, params, log, name: str, lock):
        self.controller = controller
        self.params = params
        self.log = log
        self.name = name
        self.lock = lock
        # the skew learned from the heartbeats' (the images') stamps
        self.fresh = StampFreshness(params.node.max_stamp_age, limit="max_stamp_age")
        self.stamped_seen = False       # a stamped target arrived (ours, not the course's)
        self.heartbeat_seen = False     # a heartbeat arrived: images no longer watched
        self.last_course: Optional[Tuple[float, float]] = None   # last /relative_cone [m]
        self.controller.hold_hidden = True      # until our heartbeat and stamped target

    def set_params(self, params) -> None:
        """Live params (dynamic_reconfigure): ``max_stamp_age`` may change."""
        self.params = params
        self.fresh.max_age = params.node.max_stamp_age

    def clock_jump(self) -> None:
        self.fresh.reset()

    def _note(self, note: Optional[str]) -> None:
        if note:
            self.log.warn(f"{self.name}: {note}")

    def _update_hold(self) -> None:
        """Our perception (heartbeats and the stamped target) measures a cone under the hood
        from its box; anything else sees ground contacts only: the tracker keeps a cone
        within hidden_range (``Controller.hold_hidden``)."""
        with self.lock:
            self.controller.hold_hidden = not (self.heartbeat_seen and self.stamped_seen)

    def _plausible(self, x: float, y: float, topic: str) -> bool:
        """The controller's plausibility check, with a throttled warning when it drops."""
        if self.controller.plausible(x, y):
            return True
        self.log.warn(f"{self.name}: absurd target ({x:.3g}, {y:.3g}) m on {topic} dropped "
                      f"(non-finite or beyond max_cone_range "
                      f"{self.params.safety.max_cone_range:g} m)", every=2.0, key="absurd")
        return False

    def target(self, x: float, y: float, stamp: float, now: float) -> None:
        """The stamped target (base_link_gt [m]) stamped ``stamp`` (0: unset)."""
        if not self.stamped_seen:
            self.stamped_seen = True
            self._update_hold()
        node = self.params.node
        with self.lock:
            if not self._plausible(x, y, node.target_topic):
                return
            fresh = self.fresh.judge(stamp, now)
            if fresh.rejected:
                # stale (or from the future): dropped, not re-dated as if fresh (issue #22)
                self.log.warn(f"{self.name}: target on {node.target_topic} dropped: "
                              f"{fresh.why}", every=2.0, key="stale_target")
                return
            t = self.fresh.local(stamp) if fresh.trusted else now - node.measurement_latency
            self.controller.on_target(t, x, y, now=now)

    def course_target(self, x: float, y: float, now: float, stamped_published: bool) -> None:
        """The course's /relative_cone (no header): used only while no stamped target was
        ever seen and none is published (``stamped_published``), dated by its converter's
        stamped input (``Controller.course_time``). Never both: one measurement must not
        feed the tracker twice.
        A bit-identical repeat of the last point is the skeleton's 10 Hz loop republishing
        it, not a measurement: dropped (fed at the car's new pose it would drag the tracker
        along with the car)."""
        if self.stamped_seen or stamped_published:
            return
        if now <= 0.0:
            return          # no time yet (sim time before the first /clock)
        if (x, y) == self.last_course:
            return          # the skeleton's loop republishing its last point
        self.last_course = (x, y)
        node = self.params.node
        x, y = self.controller.mode.course_point(x, y, self.params)
        with self.lock:
            if not self._plausible(x, y, node.topics.cone_topic):
                return
            self.controller.on_course_target(now, x, y)

    def course_source(self, stamp: float, now: float) -> None:
        """The course converter's stamped input (stamp 0: unset): its image's time dates
        the next course target."""
        if now > 0.0 and stamp != 0.0 and not self.fresh.learning:
            with self.lock:
                self.controller.on_course_source(self.fresh.local(stamp), now)

    def image(self, stamp: Optional[float], now: float) -> bool:
        """A camera image arrived (``stamp``: its header's, None when unreadable): the
        camera watchdog's input while no heartbeat was ever seen (a student's perception
        node publishes none, and a converter republishing its last point must not keep the
        car driving after the camera stops). False once a heartbeat was seen: the images
        are not watched any more."""
        if self.heartbeat_seen:
            return False
        if now <= 0.0:
            return True
        if stamp is not None:   # teaches the clock skew the heartbeats would
            self._note(self.fresh.observe(stamp, now))
        with self.lock:
            self.controller.on_frame(now)
        return True

    def odometry(self, pose: Optional[Pose2D], problem: Optional[str], stamp: float,
                 now: float) -> None:
        """An odometry pose (None: dropped for ``problem``) stamped ``stamp``; on the
        images' clock (their stamps date the measurements) unless it is not ours."""
        if pose is None:
            self.log.warn(f"{self.name}: odometry on {self.params.node.topics.odometry_topic} "
                          f"dropped: {problem}", every=2.0, key="odometry")
            return
        t = self.fresh.local(stamp) if self.fresh.judge(stamp, now).trusted else now
        with self.lock:
            self.controller.on_odometry(t, pose)

    def heartbeat(self, stamp: float, now: float) -> None:
        """One camera frame the detector could use, stamped with the image (0: unset)."""
        if not self.heartbeat_seen:
            self.heartbeat_seen = True      # from now on only heartbeats feed the watchdog
            self._update_hold()
        if now <= 0.0:
            return          # no time yet (sim time before the first /clock): nothing to judge
        topic = self.params.node.heartbeat_topic
        if stamp == 0.0:
            # no stamp, no age: it cannot show the frame is fresh (a replayed or unstamped
            # heartbeat would keep the watchdog alive through an outage)
            self.log.warn(f"{self.name}: camera heartbeat with stamp 0 on {topic} does not "
                          "count as a frame (the image's stamp is needed to judge its age)",
                          every=10.0, key="heartbeat_zero")
            return
        fresh, note, why = self.fresh.admit(stamp, now)
        self._note(note)
        if why:     # the rule the stamp breaks: too old, or too far ahead (issue #26)
            self.log.warn(f"{self.name}: camera frame on {topic} does not count: {why}",
                          every=2.0, key="stale_heartbeat")
        if not fresh:
            return
        with self.lock:
            self.controller.on_frame(now)

    def cone_size(self, r_base: float) -> None:
        """The cone's base radius [m] perception measured."""
        with self.lock:
            before = self.controller.safety.cone_radius
            self.controller.cone_size(r_base)
            after = self.controller.safety.cone_radius
        if after > before:
            self.log.info(f"{self.name}: the cone's base radius was measured {after:.3f} m "
                          f"(params {self.params.safety.cone_radius:.3f} m): the safety "
                          "envelope keeps its clearance from that")
