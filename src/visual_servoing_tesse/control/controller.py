"""The controller the node and the offline runner share: inputs in, one command per tick out.

``Controller`` owns the cone tracker, the odometry history, the watchdogs and the
law's state; it is fed timestamped events (``on_frame``, ``on_odometry``,
``on_target``) and asked for a command at a steady rate (``step``). Every command
passes the safety envelope (``control.safety``): never faster than the car can stop
before the cone, whatever the law and its gains said. It never returns a non-finite
number, and commands zero speed when

* no usable camera frame arrived for ``image_timeout`` (the perception is blind),
* parking: no cone was ever seen (unless searching), or the tracker lost it
  (no measurement for ``lost_timeout``; with ``hold_hidden``, the course's perception, not
  within ``hidden_range``: under the hood),
* line following: no lookahead point for ``target_timeout``,
* the clock jumped backwards (a restarted simulator or bag): everything is reset and
  the car starts over from what it sees next.

Absurd measurements (non-finite, or farther than ``max_cone_range``) are dropped.
Times are seconds on one clock (ROS time in the node, simulated time offline). What the
two modes do differently (the target, the law, its errors, what bounds the envelope) is
their mode object's (``control.modes``, ``Controller.mode``).
"""
from __future__ import annotations

import dataclasses
import math
from typing import Optional, Tuple

from ..geometry.pose import Pose2D
from .command import ControlOutput, DriveCommand, Status
from .line_errors import SeenLane
from .modes import mode_of
from .params import ControllerParams
from .parking import ParkingState, Phase
from .braking import BrakingMonitor
from .memory import ConeMemory, sigma
from .safety import Timing, limit_speed
from .tracker import ConeTracker, OdometryHistory
from .watchdog import RecentMax, Watchdog

#: [s] a step this far behind the previous one is a clock jump (not float noise)
CLOCK_JUMP = 1e-3
#: [s] the control period, perception latency and image gap are the largest of this long
TIMING_WINDOW = 2.0
#: [s] how far before an obstacle's information the car's past speed is looked up
PAST_SPEED_SLACK = 1.0
#: [s] commands kept for the past-speed bound
COMMAND_SPAN = 5.0
#: [-] an estimate's clearance is taken this many of its standard deviations nearer
MARGIN_SIGMA = 2.0
#: [s] a converter input stamped this far ahead of its arrival is still fresh (clocks skew)
SOURCE_AHEAD = 0.1
#: converter inputs remembered to date its points (the latest few suffice)
COURSE_SOURCES = 8


def _finite(v: float) -> float:
    return v if math.isfinite(v) else 0.0


class Controller:
    """Parking (mode ``parking``) or line following (mode ``line_follow``) on timestamped input."""

    def __init__(self, params: ControllerParams):
        self.params = params
        self.mode = mode_of(params.node.mode)     # control.modes: what the mode does
        self.tracker = ConeTracker(params.tracker)
        self.odometry = OdometryHistory(span=2.0)
        self.images = Watchdog(params.node.image_timeout)
        self.state = ParkingState()
        self._raw: Optional[Tuple[float, float, float]] = None          # t, x, y (car frame)
        self._line_world: Optional[Tuple[float, float, float]] = None   # t, wx, wy
        self._last_step: Optional[float] = None
        self.clock_jumps = 0      # how often time went backwards (the node logs each)
        self.learned_radius: Optional[float] = None   # [m] from perception (learned_cone)
        self.ranged_radius: Optional[float] = None    # [m] the base radius perception last said
        self.seen_lane = SeenLane()     # line following: the line as seen, for cross_track()
        # The perception is not ours (no heartbeat, or the course's unstamped target: a
        # detector of ground contacts only): a cone under the hood is kept (``_lost``).
        # The node sets it; False (ours, the offline runner): lost_timeout as ever.
        self.hold_hidden = False
        self._course_sources: list = []     # (arrival, image time) of the converter's input
        tp = params.tracker
        self.memory = ConeMemory(tp.gate_sigma, tp.reset_after)   # every cone place held
        self.braking = BrakingMonitor(params.safety.max_decel)
        self._timing()

    # ------------------------------------------------------------------ configuration
    def set_params(self, params: ControllerParams) -> None:
        """Swap parameters live (dynamic_reconfigure); the tracker's estimate is kept."""
        self.params = params
        self.mode = mode_of(params.node.mode)
        self.tracker.params = params.tracker
        self.images.timeout = params.node.image_timeout
        self.memory.gate_sigma = params.tracker.gate_sigma
        self.memory.min_count = params.tracker.reset_after

    def _timing(self) -> None:
        period = 1.0 / self.params.node.rate
        self.periods = RecentMax(TIMING_WINDOW, period)      # between steps [s]
        # measurement arrival - its time [s]; the assumed one before any was seen
        self.latencies = RecentMax(TIMING_WINDOW, self.params.node.measurement_latency)
        self.frame_gaps = RecentMax(TIMING_WINDOW, period)   # between usable frames [s]
        self._commands: list = []                            # (t, forward speed) sent

    def reset(self) -> None:
        """A fresh tracker and phase (resume after a pause): the cone's places are kept."""
        self._end_track()
        self.tracker.reset()
        self.state = ParkingState(Phase.IDLE, self.state.steer_now)
        self._raw = self._line_world = None

    def restart(self) -> None:
        """Forget everything time-dependent (the clock jumped): tracker, odometry, watchdog,
        the cone's remembered places (the world restarted), the measured timing."""
        self.reset()
        self.memory.clear()
        self.braking.restart()
        self.odometry = OdometryHistory(span=self.odometry.span)
        self.images = Watchdog(self.params.node.image_timeout)
        self._course_sources = []
        self._last_step = None
        self._timing()

    def _end_track(self) -> None:
        tr = self.tracker
        self.memory.end_track(tr.mean, tr.cov, tr.count)

    def learned_cone(self, r_base: float) -> None:
        """Perception measured the cone's base radius: the envelope keeps its clearance from
        the larger of it and ``cone_radius`` (a measurement can only widen the margin)."""
        if math.isfinite(r_base) and r_base > self.params.safety.cone_radius:
            self.learned_radius = r_base

    def cone_size(self, r_base: float) -> None:
        """Perception decided the cone's size (homography_node's ``~cone_size``): the
        envelope's radius (``learned_cone``), and, for a size other than the one before, a
        restart of the tracker and of ConeMemory's track samples: both were ranged with the
        old size (a squat cone's tracker, started before the adoption, converged 0.56 m over
        5 s, and its early samples read as a drag held the car 1.25 m short)."""
        if not math.isfinite(r_base):
            return
        before = self.ranged_radius if self.ranged_radius is not None \
            else self.params.safety.cone_radius
        self.ranged_radius = r_base
        if r_base != before:
            self.tracker.reset()
            self.memory.new_ranging()
        self.learned_cone(r_base)

    @property
    def safety(self):
        """The envelope's parameters, with a learned larger cone radius and a smaller braking
        observed in odometry (``braking``)."""
        s = self.params.safety
        if self.learned_radius is not None and self.learned_radius > s.cone_radius:
            s = dataclasses.replace(s, cone_radius=self.learned_radius)
        if self.braking.decel < s.max_decel:
            s = dataclasses.replace(s, max_decel=self.braking.decel)
        return s

    def plausible(self, x: float, y: float) -> bool:
        """A cone/lookahead measurement that can be real: finite and within max_cone_range."""
        return (math.isfinite(x) and math.isfinite(y)
                and math.hypot(x, y) <= self.params.safety.max_cone_range)

    # ------------------------------------------------------------------ inputs
    def on_frame(self, t: float) -> None:
        """A usable camera frame was processed at ``t`` (the perception's heartbeat)."""
        if self.images.last is not None and t >= self.images.last:
            self.frame_gaps.add(t, t - self.images.last)
        self.images.tick(t)

    def on_odometry(self, t: float, pose: Pose2D) -> None:
        self.odometry.add(t, pose)
        self.braking.on_odometry(t, pose)

    def _pose_at(self, t: float) -> Optional[Pose2D]:
        """The car's pose at ``t`` from odometry; None when odometry is stale or does not
        reach back to ``t`` (a measurement older than the history is not corrected)."""
        latest = self.odometry.latest()
        if latest is None or t - latest[0] > self.params.node.odom_timeout:
            return None
        if t < self.odometry.oldest() - CLOCK_JUMP:
            return None
        return self.odometry.at(t)

    def on_target(self, t: float, x: float, y: float, now: Optional[float] = None) -> bool:
        """A cone (or lookahead) position in base_link_gt that refers to time ``t``,
        arriving at ``now`` (default: the latest odometry's time, if later); False when it
        is dropped (absurd, or rejected by the tracker's gate)."""
        if not self.plausible(x, y):
            return False
        if now is None:
            latest = self.odometry.latest()
            now = latest[0] if latest is not None else t
        if now >= t:
            self.latencies.add(now, now - t)
        self._raw = (t, x, y)
        return self.mode.measure(self, t, x, y, self._pose_at(t))

    def on_course_source(self, t_image: float, arrival: float) -> None:
        """A stamped input of the course's converter arrived (its /relative_cone_px or
        /lane_line, the image's stamp ``t_image`` on this clock): the next new unstamped
        target is made from it (``course_time``)."""
        self._course_sources = self._course_sources[-(COURSE_SOURCES - 1):] + \
            [(arrival, t_image)]

    def course_time(self, arrival: float) -> Optional[float]:
        """When the image behind an unstamped target arriving at ``arrival`` was taken: the
        stamp of the converter's latest stamped input that arrived before it (the
        skeleton's converter publishes its last input's point on its next 10 Hz tick; one
        arriving in the same clock tick as the point counts only when no other did); None
        when that image is older than ``max_stamp_age`` (stale: dropped, as a stale stamped
        target is, not re-dated as fresh); ``arrival - measurement_latency`` while no
        stamped input was ever seen. A student's detector and the converter's hold make
        the point 0.15-0.8 s old at 2x real time: dated as 0.05 s old, the tracker placed
        the cone up to 1.2 m too far at 2 m/s and the car drove into it."""
        node = self.params.node
        if not self._course_sources:
            return arrival - node.measurement_latency
        # an input that arrived in the same clock tick as the point may not have reached the
        # converter's loop yet: the one before it then (older: the cone is placed nearer)
        before = [s for s in self._course_sources if s[0] < arrival - 1e-9] or \
            [s for s in self._course_sources if s[0] <= arrival + CLOCK_JUMP]
        if not before:
            return None
        t = before[-1][1]
        if -SOURCE_AHEAD <= arrival - t <= node.max_stamp_age:
            return min(t, arrival)
        return None

    def on_course_target(self, arrival: float, x: float, y: float) -> bool:
        """The course's unstamped target (/relative_cone from a student's or the skeleton's
        converter) arriving at ``arrival``, dated by ``course_time`` (dropped when stale);
        parking: the cone's
        centre from its ground contact. With ``hold_hidden``
        (the course's perception) a centre within ``hidden_range`` is dropped: there the
        cone's base is under the hood, so the detector's lowest pixel is the hood's edge,
        not the ground contact, and its ground point is farther than the cone (fed to the
        tracker it pulled the estimate forward: the car drove to 0.14 m of the cone's
        surface). The tracker keeps the cone meanwhile (``_lost``)."""
        if self.mode.drops_course_target(self, x, y):
            return False
        t = self.course_time(arrival)
        if t is None:
            return False
        return self.on_target(t, x, y, now=arrival)

    def cross_track(self, now: float) -> Optional[float]:
        """Line following: the car's signed distance [m] to the lane line it has seen
        (positive left of it), or None; see ``line_errors``."""
        return self.seen_lane.update(self._line_world, self._pose_at(now))

    # ------------------------------------------------------------------ the tick
    def _lost(self, now: float, pose: Optional[Pose2D]) -> bool:
        """The tracker lost the cone, unless ``hold_hidden`` and it is estimated within
        ``hidden_range`` (its base under the hood, where a ground-contact detector sees it
        no more; our box detector does): kept."""
        if not self.tracker.lost(now):
            return False
        if not self.hold_hidden or pose is None or not self.tracker.has_estimate:
            return True
        return math.hypot(*self.tracker.relative(pose)) > self.params.tracker.hidden_range

    def _advance_steer(self, now: float, steer: float) -> None:
        dt = 0.0 if self._last_step is None else max(0.0, now - self._last_step)
        self._last_step = now
        step = self.params.vehicle.max_steer_rate * dt
        prev = self.state.steer_now
        new = prev + max(-step, min(step, steer - prev))
        self.state = ParkingState(self.state.phase, new)

    def _obstacles(self, now: float, target) -> list:
        """Every hypothesis of where the cone is: (x, y) in the car's frame now, the age
        [s] of that relative position (how long ago the car's pose or the measurement
        that places it was known) and a margin [m] for the estimate's own uncertainty
        (MARGIN_SIGMA standard deviations; none for a raw measurement, which is taken as it
        is: the nearest hypothesis counts). The tracker's estimate and every remembered place
        (``memory``), carried by the latest odometry however old; the latest raw
        measurement (odometry-corrected when odometry covers its time); and, when no cone
        position is known at all, a cone just beyond the camera's nearest visible ground."""
        out = []
        latest = self.odometry.latest()
        tr = self.tracker
        if latest is not None:
            t_o, pose = latest
            age = max(0.0, now - t_o)
            if tr.has_estimate:
                out.append((*tr.relative(pose), age, MARGIN_SIGMA * sigma(tr.cov)))
            for wx, wy, sd in self.memory.points(tr.mean, tr.cov if tr.has_estimate else None):
                out.append((*pose.point_to_base(wx, wy), age, MARGIN_SIGMA * sd))
        if self._raw is not None and now - self._raw[0] <= self.params.node.target_timeout:
            t, x, y = self._raw
            oldest = self.odometry.oldest()
            if latest is not None and oldest is not None and oldest <= t < latest[0]:
                then = self.odometry.at(t)
                out.append((*latest[1].point_to_base(*then.point_to_world(x, y)),
                            max(0.0, now - latest[0]), 0.0))
            else:
                out.append((x, y, max(0.0, now - t), 0.0))   # uncorrected: as old as it is
        if not out and target is None:
            s = self.safety
            seen_after = self.frame_gaps.value() + self.latencies.value()
            out.append((s.nearest_ground + s.cone_radius, 0.0, seen_after, 0.0))
        return out

    def _past_speed(self, since: float) -> float:
        """[m/s] the fastest forward speed the car may have had since ``since``: commands
        sent from PAST_SPEED_SLACK before it, and the speed odometry shows."""
        v = max((c for t, c in self._commands if t >= since - PAST_SPEED_SLACK), default=0.0)
        if self.braking.speed is not None:
            v = max(v, self.braking.speed)
        return max(0.0, v)

    def timing(self, oldest_age: float = 0.0, now: Optional[float] = None) -> Timing:
        """The envelope's measured timing now (see ``control.safety.Timing``)."""
        ahead = self.periods.value() + self.params.safety.command_hold
        since = (self._last_step if now is None else now) or 0.0
        return Timing(ahead=ahead, v_past=self._past_speed(since - oldest_age))

    def envelope(self, now: float, target: Optional[Tuple[float, float]],
                 steer: float = 0.0) -> float:
        """[m/s] the safety envelope's forward speed cap now (control.safety), the law
        steering at ``steer``."""
        return self._envelope(now, target, steer)[0]

    def _envelope(self, now: float, target, steer: float = 0.0) -> Tuple[float, float]:
        steer = max(abs(self.state.steer_now), abs(_finite(steer)))
        return self.mode.envelope(self, now, target, steer)

    def step(self, now: float) -> ControlOutput:
        """The command for time ``now`` (call at the control rate)."""
        if self._last_step is not None and now < self._last_step - CLOCK_JUMP:
            self.restart()
            self.clock_jumps += 1
            return ControlOutput(DriveCommand(0.0, self.state.steer_now), None, "idle",
                                 Status.CLOCK_JUMP, None, 0.0, 0.0)
        if self._last_step is not None:
            self.periods.add(now, max(0.0, now - self._last_step))
        out = self._decide(now)
        tr = self.tracker
        if tr.has_estimate:
            self.memory.observe(tr.mean, tr.cov, tr.count)
        limit, t_r = self._envelope(now, out.target, out.command.steer)
        law = _finite(out.command.speed)
        cmd = DriveCommand(limit_speed(law, limit, self.params.safety),
                           _finite(out.command.steer))
        self._advance_steer(now, cmd.steer)
        self._commands.append((now, cmd.speed))
        while self._commands and self._commands[0][0] < now - COMMAND_SPAN:
            self._commands.pop(0)
        self.braking.on_command(now, cmd.speed)
        return ControlOutput(cmd, out.errors, out.phase, out.status, out.target, limit, law,
                             t_r, self.safety.max_decel)

    def _decide(self, now: float) -> ControlOutput:
        """The mode's target, errors and law; zero speed while the camera is silent."""
        target = self.mode.target(self, now)
        errors = None if target is None else self.mode.errors(target, self.params)
        if not self.images.alive(now):
            return ControlOutput(DriveCommand(0.0, self.state.steer_now), errors,
                                 self.state.phase.value, Status.NO_IMAGE, target)
        return self.mode.law(self, target, errors, now)
