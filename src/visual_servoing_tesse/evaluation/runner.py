"""Closed-loop scenario runner: the built-in simulator and the nodes' core objects, no ROS.

One run wires exactly what the launch files wire, minus the message passing:

    sim.Simulator.render() --20 Hz--> ConeDetector -> ConeLocator        (parking)
                                      LaneFinder -> lane_lookahead       (line following)
    (``EvalConfig.camera_mode = "rgb"``: ``Simulator.render_rgb()`` and the params of
    camera:=rgb, params/camera_rgb.yaml: the color cone detector)
        --> Controller.on_target (with the image's time) --> Controller.step --20 Hz-->
        Simulator.set_command ... Simulator.step

The perception objects are built from the same YAML files the perception nodes load
(params/cone_detector.yaml, homography.yaml, line_finder.yaml via
``node_params``), the controller from params/parking.yaml (+ line_follower.yaml).
Time is simulated: images, control ticks and the delivery of each measurement
(``latency`` after its image) are events on one clock, so a run is deterministic and
runs as fast as the CPU allows.

The parts live apart: ``scenarios.py`` (``EvalConfig``, ``ParkingStart``, the starts),
``wiring.py`` (the perception pipelines on the simulator's camera), ``loop.py`` (the
event loop and its ``Trace``); this module plays a scenario through them and scores it.

Public API (also used by ``make demo``; the scenario names are re-exported here):
    run_parking(start, cfg) -> ParkingResult
    run_line_follow(track, speed, distance, cfg) -> LineResult
    parking_starts(n, seed, named=True) -> list[ParkingStart]
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Optional, Tuple, Union

import numpy as np

from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import ControllerParams
from visual_servoing_tesse.control.modes import LineFollowMode
from visual_servoing_tesse.control.parking_on_line import ParkingOnLookahead
from visual_servoing_tesse.control.safety import cone_clearance
from visual_servoing_tesse.labels import LabelMap, load_labels
from visual_servoing_tesse.sim.lighting import Lighting
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.sim.tracks import Track, make_track

from .loop import Trace, closed_loop
from .metrics import parking_outcome, rms
from .scenarios import (CAMERA_MODES, NAMED_PARKING, EvalConfig, ParkingStart,
                        lookahead_for_speed, parking_starts)
from .wiring import bind_observer, cone_perception, lane_perception, render_for

#: What ``from evaluation.runner import ...`` gives (the scenarios, perception wiring and
#: loop live in their own modules; the runner plays them).
__all__ = ["EvalConfig", "ParkingStart", "parking_starts", "NAMED_PARKING", "CAMERA_MODES",
           "lookahead_for_speed", "cone_perception", "lane_perception", "render_for", "Trace",
           "ParkingResult", "LineResult", "min_clearance", "clearance_floor", "judge_clearance",
           "run_parking", "run_line_follow"]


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
    start_clearance: float = math.nan  # [m] the same at the start
    #: the whole run kept ``clearance_floor(...)`` (a run that did not fails whatever its end)
    clearance_ok: bool = True


#: [m] a run's clearance may fall this far below its floor (float noise of the first tick)
CLEARANCE_TOLERANCE = 1e-3


def clearance_floor(min_clearance_param: float, start_clearance: float) -> float:
    """[m] the clearance a parking run must keep at every step: the controller's
    ``min_clearance``, or, for a start already nearer than that, the start's clearance
    (the car may only back away from there)."""
    if math.isfinite(start_clearance):
        return min(min_clearance_param, start_clearance)
    return min_clearance_param


def judge_clearance(min_clear: float, floor: float, ok: bool, reason: str) -> Tuple[bool, str]:
    """(success, reason) of a run that ended ``(ok, reason)`` and came ``min_clear`` m from
    the cone: a run that ever came within ``floor`` is a failure whatever its final state."""
    if not math.isfinite(min_clear) or min_clear >= floor - CLEARANCE_TOLERANCE:
        return ok, reason
    close = f"came within {min_clear:.3f} m of the cone (floor {floor:.3f} m)"
    return False, close if ok else f"{close}; at the end: {reason}"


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
    """Park from ``start`` in closed loop; success per ``cfg.criteria`` at the run's end,
    and only when the car never came within the controller's ``min_clearance`` of the
    cone (ground truth at every control tick; see ``clearance_floor``).

    ``observer(t, image, xy, perception)`` sees every image (see ``closed_loop``).
    """
    cfg = cfg or EvalConfig()
    labels = labels or load_labels()
    track = start.make()
    if cfg.cone_shape is not None:
        track.world.set_cone_shape(*cfg.cone_shape)
    sim = cfg.make_sim(track, labels)
    params = cfg.controller_params("parking")
    controller = Controller(params)
    pipeline = cone_perception(sim, labels, cfg.params_dir, cfg.camera_mode)

    def perceive(image):
        xy = pipeline(image)
        if pipeline.newly_learned():      # homography_node's ~cone_size -> the controller
            controller.cone_size(pipeline.dims.r_base)
        return xy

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

    trace = closed_loop(sim, perceive, controller, cfg, params.target_distance, done,
                         bind_observer(observer, pipeline))
    gt = sim.ground_truth()
    ok, reason = parking_outcome(gt.cone_base, gt.speed, crit)
    cx, cy = float(gt.cone_base[0]), float(gt.cone_base[1])
    radius = track.world.cone_shape[1]
    closest = min_clearance(trace, params.target_distance, params, cone_radius=radius)
    safety = dataclasses.replace(params.safety, cone_radius=radius)
    at_start = cone_clearance(float(c0[0]), float(c0[1]), params.vehicle, safety)
    floor = clearance_floor(params.safety.min_clearance, at_start)
    ok, reason = judge_clearance(closest, floor, ok, reason)
    return ParkingResult(
        start=start, success=ok, gap=math.hypot(cx, cy) - crit.bumper_offset,
        bearing_deg=math.degrees(math.atan2(cy, cx)), final_speed=gt.speed,
        time=sim.time - t0,
        time_to_park=math.nan if state["first_ok"] is None else state["first_ok"],
        initial_range=float(np.hypot(*c0)), initial_bearing_deg=math.degrees(math.atan2(c0[1],
                                                                                       c0[0])),
        reason=reason, max_speed=params.parking.max_speed,
        cone_world=tuple(track.world.cone_xy), trace=trace,
        min_clearance=closest, start_clearance=at_start,
        clearance_ok=judge_clearance(closest, floor, True, "ok")[0])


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
    camera: str = "seg"         # the camera the perception saw: "seg" or "rgb <lighting>"
    #: [s] longest stretch of consecutive images without a lookahead point
    longest_lost: float = 0.0
    #: [m] along the lane (from the run's start) of each image without a lookahead point
    lost_along: Tuple[float, ...] = ()


def run_line_follow(track: Union[str, Track] = "line_follower_flat", speed: float = 2.0,
                    distance: float = 175.0, cfg: Optional[EvalConfig] = None,
                    labels: Optional[LabelMap] = None, observer=None) -> LineResult:
    """Follow the lane for ``distance`` m of its arc length at ``speed``; cross-track metrics."""
    cfg = cfg or EvalConfig()
    labels = labels or load_labels()
    trk = make_track(track) if isinstance(track, str) else track
    sim = cfg.make_sim(trk, labels)
    lookahead = lookahead_for_speed(speed, cfg.lookahead_base, cfg.lookahead_per_speed)
    params = cfg.controller_params("line_follow").replace(line_speed=speed)
    controller = Controller(params)
    if cfg.line_law != "pure_pursuit":    # the handout's law, for comparison (no node option)
        controller.mode = LineFollowMode(ParkingOnLookahead(params.parking,
                                                            cfg.line_law == "parking"))
    lane = lane_perception(sim, labels, lookahead, cfg.params_dir, cfg.camera_mode)
    s0 = sim.ground_truth().along_track
    lost, run = [], [0, 0]    # along-track of lost images; current and longest lost streak

    def perceive(image):
        xy = lane(image)
        if xy is None:
            lost.append(sim.ground_truth().along_track - s0)
            run[0] += 1
            run[1] = max(run)
        else:
            run[0] = 0
        return xy

    t0 = sim.time
    t_limit = 3.0 * distance / max(speed, 0.1) + 20.0

    def done(s: Simulator, out) -> bool:
        gt = s.ground_truth()
        return gt.along_track - s0 >= distance or s.time - t0 > t_limit or (
            gt.along_track >= s.track.lane.length - 0.5)

    trace = closed_loop(sim, perceive, controller, cfg, params.target_distance, done,
                         bind_observer(observer, lane))
    cte = trace.column("cross_track")
    along = trace.column("along_track") - s0
    return LineResult(
        track=trk.name, speed=speed, lookahead=lookahead, distance=float(along[-1]),
        rms_cross_track=rms(cte), max_cross_track=float(np.max(np.abs(cte))),
        time=sim.time - t0, lost_frames=len(lost), trace=trace,
        rms_estimate_error=_rms_finite(trace.column("est_cross_track") - cte),
        camera=_camera_name(cfg), longest_lost=run[1] / cfg.image_rate,
        lost_along=tuple(lost))


def _camera_name(cfg: EvalConfig) -> str:
    if cfg.camera_mode == "seg":
        return "seg"
    seed = cfg.rgb_camera.lighting_seed
    return f"rgb {Lighting.from_seed(seed).name} (seed {seed})"


def _rms_finite(values: np.ndarray) -> float:
    ok = np.isfinite(values)
    return float(np.sqrt(np.mean(values[ok] ** 2))) if ok.any() else math.nan
