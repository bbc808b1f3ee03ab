"""Closed-loop scenario runner: the built-in simulator and the nodes' core objects, no ROS.

One run wires exactly what the launch files wire, minus the message passing:

    sim.Simulator.render() --20 Hz--> ConeDetector -> ConeLocator        (parking)
                                      LaneFinder -> lane_lookahead       (line following)
        --> Controller.on_target (with the image's time) --> Controller.step --20 Hz-->
        Simulator.set_command ... Simulator.step

The perception objects are built from the same YAML files the perception nodes load
(params/cone_detector.yaml, homography.yaml, line_finder.yaml via
``node_params``), the controller from params/parking.yaml (+ line_follower.yaml).
Time is simulated: images, control ticks and the delivery of each measurement
(``latency`` after its image) are events on one clock, so a run is deterministic and
runs as fast as the CPU allows.

Public API (also used by ``make demo``):
    run_parking(start, cfg) -> ParkingResult
    run_line_follow(track, speed, distance, cfg) -> LineResult
    parking_starts(n, seed, named=True) -> list[ParkingStart]
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import (LINE_FOLLOWER_YAML, PARKING_YAML,
                                                  ControllerParams, load_controller_params)
from visual_servoing_tesse.control.safety import cone_clearance
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.labels import LabelMap, load_labels
from visual_servoing_tesse.perception import (ConePipeline, LanePipeline, cone_pipeline,
                                              lane_pipeline, load_perception_params)
from visual_servoing_tesse.robot import VehicleParams
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.sim.tracks import Track, make_track

from .metrics import ParkingCriteria, parking_outcome, rms

#: The named parking starts, by the kind of start they test.
NAMED_PARKING = ("big_cone_parking", "cone_ahead", "cone_left", "cone_right", "cone_near",
                 "cone_far", "cone_too_close")


def lookahead_for_speed(speed: float, base: float = 4.0, per_speed: float = 0.5) -> float:
    """[m] lookahead distance for a line-following speed (what line_follower.launch computes)."""
    return base + per_speed * max(0.0, speed)


@dataclass
class EvalConfig:
    """Everything a run depends on besides its start."""
    camera: CameraParams = field(default_factory=CameraParams)
    controller: Optional[ControllerParams] = None    # None: params/parking.yaml
    vehicle: Optional[VehicleParams] = None          # the simulated car; None: robot.yaml's
    image_rate: float = 20.0        # [Hz] seg images (TESSE bridge: ~20)
    control_rate: float = 20.0      # [Hz] drive commands (the node's rospy.Timer)
    latency: float = 0.05           # [s] image -> measurement at the controller
    control_phase: float = 0.025    # [s] control ticks are offset from the images by this
    t_max: float = 40.0             # [s] a parking run ends here at the latest
    hold: float = 1.0               # [s] parked and stopped this long ends a parking run
    criteria: ParkingCriteria = field(default_factory=ParkingCriteria)
    outages: Tuple[Tuple[float, float], ...] = ()   # (start, duration) [s] without images
    stamp_error: float = 0.0        # [s] added to the measurement times the controller is told
    lookahead_base: float = 4.0     # [m] line following: lookahead = base + per_speed * v
    lookahead_per_speed: float = 0.5  # [s]
    params_dir: str = PARAMS_DIR
    cone_shape: Optional[Tuple[float, float, float]] = None   # [m] h, r_base, r_top of the
                                                              # simulated cone (None: default)

    def controller_params(self, mode: str = "parking") -> ControllerParams:
        if mode == "parking":
            return self.controller or load_controller_params(PARKING_YAML)
        return load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)


@dataclass(frozen=True)
class ParkingStart:
    """A parking scenario: a named track start, a random one of the parking lot (``seed``),
    or the car placed so the cone is at ``cone_in_base`` (x, y in base_link_gt) with the
    car's heading ``yaw`` in the world."""
    name: str                   # row label, e.g. "cone_near" or "random_017"
    track: str = "big_cone_parking"
    seed: Optional[int] = None  # random start when not None
    cone_in_base: Optional[Tuple[float, float]] = None
    yaw: float = 0.0

    def make(self) -> Track:
        track = make_track(self.track, seed=self.seed)
        if self.cone_in_base is None:
            return track
        cx, cy = track.world.cone_xy
        rx, ry = self.cone_in_base
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        start = Pose2D(cx - (c * rx - s * ry), cy - (s * rx + c * ry), self.yaw)
        return dataclasses.replace(track, name=self.name, start=start)


def parking_starts(n: int, seed: int = 0, named: bool = True) -> List[ParkingStart]:
    """The named starts (optionally) plus ``n`` random ones with seeds seed .. seed+n-1."""
    out = [ParkingStart(name, name) for name in NAMED_PARKING] if named else []
    out += [ParkingStart(f"random_{seed + i:03d}", "big_cone_parking", seed + i)
            for i in range(n)]
    return out


# ------------------------------------------------------------------------------ perception
def cone_perception(sim: Simulator, labels: LabelMap, params_dir: str = PARAMS_DIR
                    ) -> ConePipeline:
    """cone_detector + homography_node on one image (``perception.ConePipeline``)."""
    return cone_pipeline(labels, sim.camera, load_perception_params(params_dir))


def lane_perception(sim: Simulator, labels: LabelMap, lookahead: float,
                    params_dir: str = PARAMS_DIR) -> LanePipeline:
    """line_finder + homography_node on one image (``perception.LanePipeline``)."""
    return lane_pipeline(labels, sim.camera, lookahead, load_perception_params(params_dir))


def _bind(observer, perception):
    """``observer(t, image, xy, perception)`` as the loop's ``observer(t, image, xy)``."""
    if observer is None:
        return None
    return lambda t, image, xy: observer(t, image, xy, perception)


# ------------------------------------------------------------------------------ the loop
@dataclass
class Trace:
    """Per-control-tick samples of one run (what the CSV holds)."""
    columns: Tuple[str, ...] = (
        "t", "x", "y", "yaw", "speed", "steer", "cmd_speed", "cmd_steer",
        "x_error", "y_error", "distance_error", "true_x_error", "true_y_error",
        "true_distance_error", "cross_track", "along_track", "measured", "phase",
        "est_cross_track")
    rows: List[tuple] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        i = self.columns.index(name)
        return np.array([r[i] for r in self.rows], dtype=object if name == "phase" else float)


def _closed_loop(sim: Simulator, perceive, controller: Controller, cfg: EvalConfig,
                 target_distance: float, done, observer=None) -> Trace:
    """Run images, deliveries and control ticks in time order until ``done(sim, out)``.

    ``observer(t, image, xy)``, when given, sees every image and what perception made of it
    (the demo's video).
    """
    trace = Trace()
    t0 = sim.time
    next_image, next_control = t0, t0 + cfg.control_phase
    pending: List[Tuple[float, float, Tuple[float, float]]] = []   # (deliver, t_image, xy)
    image_dt, control_dt = 1.0 / cfg.image_rate, 1.0 / cfg.control_rate
    measured_since_tick = False
    eps = 1e-6   # [s] events this close count as simultaneous (the sim rounds its clock)
    while True:
        deliver = pending[0][0] if pending else math.inf
        t_next = min(next_image, next_control, deliver)
        if t_next > sim.time + eps:
            sim.step(t_next - sim.time)
        now = sim.time
        pose = Pose2D(sim.state.x, sim.state.y, sim.state.yaw)
        controller.on_odometry(now, pose)
        if deliver <= now + eps:
            _, t_img, xy = pending.pop(0)
            controller.on_frame(t_img + cfg.latency)
            if xy is not None:
                controller.on_target(t_img + cfg.stamp_error, *xy)
                measured_since_tick = True
            continue
        if next_image <= now + eps:
            if not any(a <= now - t0 < a + d for a, d in cfg.outages):
                image = sim.render()
                xy = perceive(image)
                if observer is not None:
                    observer(now, image, xy)
                pending.append((next_image + cfg.latency, next_image, xy))
            next_image += image_dt
            continue
        if next_control > now + eps:
            continue
        out = controller.step(now)
        sim.set_command(out.command.speed, out.command.steer)
        est = controller.cross_track(now) if controller.params.node.mode == "line_follow" \
            else None
        trace.rows.append(_sample(sim, out, target_distance, measured_since_tick)
                          + (math.nan if est is None else est,))
        measured_since_tick = False
        next_control += control_dt
        if done(sim, out):
            return trace


def _sample(sim: Simulator, out, target_distance: float, measured: bool) -> tuple:
    gt = sim.ground_truth()
    nan = math.nan
    e = out.errors
    if gt.cone_base is not None:
        cx, cy = float(gt.cone_base[0]), float(gt.cone_base[1])
        true = (cx - target_distance, cy, math.hypot(cx, cy) - target_distance)
    else:
        true = (nan, nan, nan)
    return (gt.time, gt.pose.x, gt.pose.y, gt.pose.yaw, gt.speed, gt.steer,
            out.command.speed, out.command.steer,
            e.x_error if e else nan, e.y_error if e else nan, e.distance_error if e else nan,
            *true,
            nan if gt.cross_track is None else gt.cross_track,
            nan if gt.along_track is None else gt.along_track,
            float(measured), out.phase)


# ------------------------------------------------------------------------------ parking
@dataclass
class ParkingResult:
    start: ParkingStart
    success: bool
    gap: float                  # [m] final cone centre ahead of the front bumper
    bearing_deg: float          # [deg] final bearing of the cone from base_link_gt's x axis
    final_speed: float          # [m/s]
    time: float                 # [s] sim time of the run's end (from its start)
    time_to_park: float         # [s] first time the success conditions held (nan if never)
    initial_range: float        # [m] cone from base_link_gt at the start
    initial_bearing_deg: float  # [deg]
    reason: str                 # "ok" or what failed
    max_speed: float            # [m/s] the controller's speed cap in this run
    cone_world: Tuple[float, float]
    trace: Trace = field(repr=False, default_factory=Trace)
    min_clearance: float = math.nan   # [m] closest the car's footprint came to the cone's surface


def min_clearance(trace: Trace, target_distance: float, params: ControllerParams,
                  cone_radius: Optional[float] = None) -> float:
    """[m] smallest footprint-to-cone-surface gap over a run, from the ground truth
    (the trace's true errors against ``target_distance``), the car's footprint as in
    ``params`` and the simulated cone's radius (default: the robot's, as in ``params``)."""
    xs = trace.column("true_x_error") + target_distance
    ys = trace.column("true_y_error")
    safety = params.safety if cone_radius is None else dataclasses.replace(
        params.safety, cone_radius=cone_radius)
    gaps = [cone_clearance(x, y, params.vehicle, safety) for x, y in zip(xs, ys)
            if math.isfinite(x) and math.isfinite(y)]
    return min(gaps) if gaps else math.nan


def run_parking(start: ParkingStart, cfg: Optional[EvalConfig] = None,
                labels: Optional[LabelMap] = None, observer=None) -> ParkingResult:
    """Park from ``start`` in closed loop; success per ``cfg.criteria`` at the run's end.

    ``observer(t, image, xy, perception)`` sees every image (see ``_closed_loop``).
    """
    cfg = cfg or EvalConfig()
    labels = labels or load_labels()
    track = start.make()
    if cfg.cone_shape is not None:
        track.world.set_cone_shape(*cfg.cone_shape)
    sim = Simulator(track, camera=cfg.camera, vehicle=cfg.vehicle, labels=labels)
    params = cfg.controller_params("parking")
    controller = Controller(params)
    perceive = cone_perception(sim, labels, cfg.params_dir)
    crit = cfg.criteria
    c0 = sim.cone_in_base()
    t0 = sim.time
    state = {"parked_since": None, "first_ok": None}

    def done(s: Simulator, out) -> bool:
        gt = s.ground_truth()
        ok, _ = parking_outcome(gt.cone_base, gt.speed, crit)
        if ok and state["first_ok"] is None:
            state["first_ok"] = s.time - t0
        stopped = out.phase == "parked" and abs(gt.speed) < crit.stopped_speed
        if stopped:
            state["parked_since"] = state["parked_since"] or s.time
            if s.time - state["parked_since"] >= cfg.hold:
                return True
        else:
            state["parked_since"] = None
        return s.time - t0 >= cfg.t_max

    trace = _closed_loop(sim, perceive, controller, cfg, params.target_distance, done,
                         _bind(observer, perceive))
    gt = sim.ground_truth()
    ok, reason = parking_outcome(gt.cone_base, gt.speed, crit)
    cx, cy = float(gt.cone_base[0]), float(gt.cone_base[1])
    return ParkingResult(
        start=start, success=ok, gap=math.hypot(cx, cy) - crit.bumper_offset,
        bearing_deg=math.degrees(math.atan2(cy, cx)), final_speed=gt.speed,
        time=sim.time - t0,
        time_to_park=math.nan if state["first_ok"] is None else state["first_ok"],
        initial_range=float(np.hypot(*c0)), initial_bearing_deg=math.degrees(math.atan2(c0[1],
                                                                                       c0[0])),
        reason=reason, max_speed=params.parking.max_speed,
        cone_world=tuple(track.world.cone_xy), trace=trace,
        min_clearance=min_clearance(trace, params.target_distance, params,
                                    cone_radius=track.world.cone_shape[1]))


# ------------------------------------------------------------------------------ lines
@dataclass
class LineResult:
    track: str
    speed: float                # [m/s] commanded
    lookahead: float            # [m]
    distance: float             # [m] along the lane actually covered
    rms_cross_track: float      # [m] of base_link_gt to the lane centre line
    max_cross_track: float      # [m] |.| max
    time: float                 # [s] sim time
    lost_frames: int            # images without a lookahead point
    trace: Trace = field(repr=False, default_factory=Trace)
    #: [m] RMS of (the controller's cross-track estimate - the truth), where it had one
    rms_estimate_error: float = math.nan


def run_line_follow(track: str | Track = "line_follower_flat", speed: float = 2.0,
                    distance: float = 175.0, cfg: Optional[EvalConfig] = None,
                    labels: Optional[LabelMap] = None, observer=None) -> LineResult:
    """Follow the lane for ``distance`` m of its arc length at ``speed``; cross-track metrics."""
    cfg = cfg or EvalConfig()
    labels = labels or load_labels()
    trk = make_track(track) if isinstance(track, str) else track
    sim = Simulator(trk, camera=cfg.camera, vehicle=cfg.vehicle, labels=labels)
    lookahead = lookahead_for_speed(speed, cfg.lookahead_base, cfg.lookahead_per_speed)
    params = cfg.controller_params("line_follow").replace(line_speed=speed)
    controller = Controller(params)
    lane = lane_perception(sim, labels, lookahead, cfg.params_dir)
    lost = [0]

    def perceive(image):
        xy = lane(image)
        lost[0] += xy is None
        return xy

    s0 = sim.ground_truth().along_track
    t0 = sim.time
    t_limit = 3.0 * distance / max(speed, 0.1) + 20.0

    def done(s: Simulator, out) -> bool:
        gt = s.ground_truth()
        return gt.along_track - s0 >= distance or s.time - t0 > t_limit or (
            gt.along_track >= s.track.lane.length - 0.5)

    trace = _closed_loop(sim, perceive, controller, cfg, params.target_distance, done,
                         _bind(observer, lane))
    cte = trace.column("cross_track")
    along = trace.column("along_track") - s0
    return LineResult(
        track=trk.name, speed=speed, lookahead=lookahead, distance=float(along[-1]),
        rms_cross_track=rms(cte), max_cross_track=float(np.max(np.abs(cte))),
        time=sim.time - t0, lost_frames=lost[0], trace=trace,
        rms_estimate_error=_rms_finite(trace.column("est_cross_track") - cte))


def _rms_finite(values: np.ndarray) -> float:
    ok = np.isfinite(values)
    return float(np.sqrt(np.mean(values[ok] ** 2))) if ok.any() else math.nan
