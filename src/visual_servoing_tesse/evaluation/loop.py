"""The evaluation's event loop: images, measurement deliveries and control ticks on one
simulated clock, in time order (what the nodes do with message passing in between), and
the per-tick ``Trace`` it records.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import List, Tuple

import numpy as np

from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.sim.simulator import Simulator

from .scenarios import EvalConfig
from .wiring import render_for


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


def closed_loop(sim: Simulator, perceive, controller: Controller, cfg: EvalConfig,
                 target_distance: float, done, observer=None) -> Trace:
    """Run images, deliveries and control ticks in time order until ``done(sim, out)``.

    ``observer(t, image, xy)``, when given, sees every image and what perception made of it
    (the demo's video).
    """
    trace = Trace()
    render = render_for(sim, cfg.camera_mode)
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
                image = render()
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
