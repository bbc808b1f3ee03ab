"""The evaluation's event loop: images, measurement deliveries and control ticks on one
simulated clock, in time order (what the nodes do with message passing in between), and
the per-tick ``Trace`` it records.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from visual_servoing_tesse.clock_skew import within
from visual_servoing_tesse.config import from_mapping, load_yaml
from visual_servoing_tesse.control.command import ControlOutput, DriveCommand, Status
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.drive_gate import DriveGate, DriveWatchdogParams
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.sim.simulator import Simulator

from .faults import NODES, FaultClock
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
    #: the faults that happened: (node, start, end) [s] from the run's start (end inf: for
    #: good), for "perception", "detector", "controller"; ("spoof"/"params", start, start)
    faults: List[Tuple[str, float, float]] = field(default_factory=list)

    def column(self, name: str) -> np.ndarray:
        i = self.columns.index(name)
        return np.array([r[i] for r in self.rows], dtype=object if name == "phase" else float)


def dated(now: float, stamp: float, node) -> Optional[float]:
    """The time the controller gives a measurement stamped ``stamp`` arriving ``now``, or
    None when the node drops it: what ``control.inputs.ControllerInputs.target`` does, with one
    clock (no skew to learn, every stamp set): the stamp when it is not older than
    ``max_stamp_age`` nor ahead by more than clock_skew.STAMP_AHEAD; a stale one is
    dropped, not re-dated (issue #22). ``node``: NodeParams."""
    if within(now - stamp, node.max_stamp_age):
        return stamp
    return None


def heartbeat_counts(now: float, stamp: float, node) -> bool:
    """Does a heartbeat stamped ``stamp`` arriving ``now`` feed the camera watchdog
    (``ControllerInputs.heartbeat``: not older than max_stamp_age, not ahead)?"""
    return within(now - stamp, node.max_stamp_age)


def drive_gate(params_dir: str) -> Tuple[DriveGate, float]:
    """The deployed stack's drive watchdog (control/drive_gate.py, what src/drive_watchdog.py
    runs): its timeout the robot's ``safety.command_hold``, its ``release_after`` and check
    rate [Hz] from ``params_dir``'s drive_watchdog.yaml."""
    path = os.path.join(params_dir, "drive_watchdog.yaml")
    p = from_mapping(DriveWatchdogParams, load_yaml(path), where=path)
    return DriveGate(default_robot().safety.command_hold, p.release_after), p.rate


def _drive(sim: Simulator, decision) -> None:
    """What the watchdog publishes (a Decision), to the car."""
    if decision.command is not None:
        sim.set_command(decision.command.speed, decision.command.steer)


def closed_loop(sim: Simulator, perceive, controller: Controller, cfg: EvalConfig,
                 target_distance: float, done, observer=None) -> Trace:
    """Run images, deliveries and control ticks in time order until ``done(sim, out)``.

    ``observer(t, image, xy)``, when given, sees every image and what perception made of it
    (the demo's video). ``cfg.faults`` (evaluation/faults.py) are played on the way; while
    the controller is stopped or dead the trace still gets a row per tick (the car's
    ground truth, the command it holds, phase "stopped").
    """
    trace = Trace()
    render = render_for(sim, cfg.camera_mode)
    faults = cfg.faults
    faulty = not faults.none
    t0 = sim.time
    clock = FaultClock(faults, t0)
    k = faults.slow_compute
    next_image, next_control = t0, t0 + cfg.control_phase
    # (deliver, t_image, xy, heartbeat, measurement): what reaches the controller when
    pending: List[tuple] = []
    image_dt, control_dt = k / cfg.image_rate, k / cfg.control_rate
    latency = cfg.latency * k
    hb_latency = latency if cfg.heartbeat_latency is None else cfg.heartbeat_latency * k
    # odometry: the pose at every event (None), or only at odom_rate (the simulator's
    # nav_msgs/Odometry, stamped when sent: the controller's latest pose is up to a period old)
    next_odom, odom_dt = (math.inf, math.inf) if cfg.odom_rate is None else \
        (t0, 1.0 / cfg.odom_rate)
    gate, next_watch, watch_dt = None, math.inf, math.inf
    if faults.watchdog:
        gate, rate = drive_gate(cfg.params_dir)
        next_watch, watch_dt = t0, k / rate
    start_params = controller.params
    bumper = sim.vehicle_params.bumper_offset
    was_blocked = {name: False for name in NODES}
    queued: dict = {}        # node -> what waits in its subscriber's queue while it is stopped
    last_phase = "idle"
    out = None
    measured_since_tick = False
    eps = 1e-6   # [s] events this close count as simultaneous (the sim rounds its clock)
    while True:
        deliver = pending[0][0] if pending else math.inf
        boundary = clock.boundaries(sim.time) if faulty else math.inf
        t_next = min(next_image, next_control, deliver, next_watch, boundary, next_odom)
        if t_next > sim.time + eps:
            sim.step(t_next - sim.time)
        now = sim.time
        ctl_up = True
        if faulty:
            if clock.pending:
                gt = sim.ground_truth()
                gap = math.inf if gt.cone_base is None else \
                    math.hypot(*gt.cone_base) - bumper
                clock.observe(now, gap, gt.speed, last_phase)
            for name in NODES:
                blocked = clock.blocked(name, now)
                if was_blocked[name] and not blocked:
                    _resume(name, now, queued, pending, controller, cfg, latency)
                was_blocked[name] = blocked
            ctl_up = not was_blocked["controller"]
            if ctl_up:
                for values in clock.param_changes(now):
                    controller.set_params(controller.params.live_change(start_params,
                                                                        **values))
        odom_due = next_odom <= now + eps
        if odom_due:
            next_odom += odom_dt
        if ctl_up and (odom_dt == math.inf or odom_due):
            pose = Pose2D(sim.state.x, sim.state.y, sim.state.yaw)
            controller.on_odometry(now, pose)
        if deliver <= now + eps:
            d, t_img, xy, heartbeat, measurement = pending.pop(0)
            if faulty and measurement and xy is not None:
                if clock.blocked("perception", now):      # homography_node stopped
                    if not clock.dead("perception", now):
                        queued["perception"] = (t_img, xy)
                    measurement = False
                else:
                    xy = clock.spoof(t_img, xy)
            if not ctl_up:
                if not clock.dead("controller", now):
                    _hold(queued, t_img, xy, heartbeat, measurement)
                continue
            if heartbeat and heartbeat_counts(now, t_img, controller.params.node):
                controller.on_frame(d)
            if measurement and xy is not None:
                measured_since_tick |= _target(controller, now, t_img + cfg.stamp_error, xy)
            continue
        if next_watch <= now + eps:
            _drive(sim, gate.on_tick(now))
            next_watch += watch_dt
            continue
        if next_image <= now + eps:
            listening = not faulty or not (clock.dead("detector", now)
                                           or clock.dead("controller", now))
            if listening and not any(a <= now - t0 < a + d for a, d in cfg.outages):
                image = render()
                xy = perceive(image)
                if observer is not None:
                    observer(now, image, xy)
                if faulty and clock.blocked("detector", now):
                    queued["detector"] = (next_image, xy)
                elif hb_latency == latency:
                    pending.append((next_image + latency, next_image, xy, True, True))
                else:
                    _insert(pending, (next_image + hb_latency, next_image, None, True, False))
                    _insert(pending, (next_image + latency, next_image, xy, False, True))
            next_image += image_dt
            continue
        if next_control > now + eps:
            continue
        if ctl_up:
            out = controller.step(now)
            last_phase = out.phase
            if gate is None:
                sim.set_command(out.command.speed, out.command.steer)
            else:       # stamped now: the node stamps rospy.Time.now()
                _drive(sim, gate.on_command(now, now, out.command.speed, out.command.steer))
            est = controller.cross_track(now) if controller.mode.follows_lane else None
        else:
            out = ControlOutput(DriveCommand(sim.vehicle.speed_cmd, sim.vehicle.steer_cmd),
                                None, "stopped", Status.CONTROLLER_STOPPED, None)
            est = None
        trace.rows.append(_sample(sim, out, target_distance, measured_since_tick)
                          + (math.nan if est is None else est,))
        measured_since_tick = False
        next_control += control_dt
        if done(sim, out):
            if faulty:
                trace.faults = clock.happened()
            return trace


def _target(controller: Controller, now: float, stamp: float, xy) -> bool:
    """Hand a measurement stamped ``stamp`` arriving ``now`` to the controller as the node
    does; False when the node drops it (stale)."""
    t = dated(now, stamp, controller.params.node)
    if t is None:
        return False
    controller.on_target(t, *xy, now=now)
    return True


def _insert(pending: list, entry: tuple) -> None:
    """Into ``pending`` in delivery order (after equal times)."""
    i = len(pending)
    while i > 0 and pending[i - 1][0] > entry[0]:
        i -= 1
    pending.insert(i, entry)


def _hold(queued: dict, t_img: float, xy, heartbeat: bool, measurement: bool) -> None:
    """A stopped controller's subscriber queues: the newest heartbeat and measurement."""
    if heartbeat:
        queued["controller_frame"] = t_img
    if measurement and xy is not None:
        queued["controller_target"] = (t_img, xy)


def _resume(name: str, now: float, queued: dict, pending: list, controller: Controller,
            cfg: EvalConfig, latency: float) -> None:
    """A stopped node continues (SIGCONT) with what waited in its queue, stamps old."""
    if name == "detector" and "detector" in queued:
        t_img, xy = queued.pop("detector")
        _insert(pending, (now + latency, t_img, xy, True, True))
    elif name == "perception" and "perception" in queued:
        t_img, xy = queued.pop("perception")
        _insert(pending, (now, t_img, xy, False, True))
    elif name == "controller":
        node = controller.params.node
        if "controller_frame" in queued and heartbeat_counts(
                now, queued.pop("controller_frame"), node):
            controller.on_frame(now)
        if "controller_target" in queued:
            t_img, xy = queued.pop("controller_target")
            _target(controller, now, t_img + cfg.stamp_error, xy)


def _sample(sim: Simulator, out, target_distance: float, measured: bool) -> tuple:
    gt = sim.ground_truth()
    nan = math.nan
    e = out.errors
    if gt.cone_base is not None:
        cx, cy = float(gt.cone_base[0]), float(gt.cone_base[1])
        true = (cx - target_distance, cy, math.hypot(cx - target_distance, cy))
    else:
        true = (nan, nan, nan)
    return (gt.time, gt.pose.x, gt.pose.y, gt.pose.yaw, gt.speed, gt.steer,
            out.command.speed, out.command.steer,
            e.x_error if e else nan, e.y_error if e else nan, e.distance_error if e else nan,
            *true,
            nan if gt.cross_track is None else gt.cross_track,
            nan if gt.along_track is None else gt.along_track,
            float(measured), out.phase)
