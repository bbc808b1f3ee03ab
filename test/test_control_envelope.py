"""The envelope is never off (issue #22): robot facts from robot.yaml only, braking
observed in odometry, the measured reaction time, the remembered cone places, the blind
zone when no cone was ever seen, and closed-loop repros of the issue's attacks on the
built-in simulator's car with an ideal perception (the cone's true position, delayed
like the node's, cut off by the fault), judged by the footprint's true clearance at
every physics step of the car."""
import dataclasses
import math

import numpy as np
import pytest

from visual_servoing_tesse.config import ConfigError, load_yaml
from visual_servoing_tesse.control.braking import BrakingMonitor
from visual_servoing_tesse.control.controller import MARGIN_SIGMA, Controller
from visual_servoing_tesse.control.memory import ConeMemory
from visual_servoing_tesse.control.params import (PARKING_YAML, controller_params,
                                                  load_controller_params)
from visual_servoing_tesse.control.safety import (Timing, braking_speed, cone_clearance,
                                                  stopping_speed)
from visual_servoing_tesse.control.watchdog import RecentMax
from visual_servoing_tesse.evaluation.scenarios import ParkingStart
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.robot import ROBOT_YAML, default_robot
from visual_servoing_tesse.sim.simulator import Simulator
from control_helpers import drive

PARAMS = load_controller_params()
V, S = PARAMS.vehicle, PARAMS.safety
STRESS = dict(k_speed=20.0, max_speed=10.0)


# ------------------------------------------------------------------ robot facts
def test_the_safety_facts_are_robot_yamls_and_parking_yaml_cannot_override_them():
    robot = default_robot()
    f = robot.safety
    assert (S.max_decel, S.reaction_time, S.top_speed, S.command_hold) == \
        (f.max_decel, f.reaction_time, f.top_speed, f.command_hold)
    assert (S.camera_x, S.camera_z) == (robot.camera().x, robot.camera().z)
    data = {**load_yaml(PARKING_YAML), "robot": load_yaml(ROBOT_YAML)}
    from visual_servoing_tesse.control.params import ROBOT_FACTS
    assert not ROBOT_FACTS & set(load_yaml(PARKING_YAML))
    for key, value in (("max_decel", 20.0), ("reaction_time", 0.05), ("top_speed", 30.0)):
        with pytest.raises(ConfigError, match=f"{key}.*robot.yaml"):
            controller_params({**data, key: value}, topics=False)
        with pytest.raises(ConfigError, match="robot.yaml"):
            load_controller_params(PARKING_YAML, **{key: value})
    # another robot's facts reach the envelope
    other = dataclasses.replace(robot, safety=dataclasses.replace(f, max_decel=2.0,
                                                                  command_hold=0.3))
    p = PARAMS.with_robot(other)
    assert (p.safety.max_decel, p.safety.command_hold) == (2.0, 0.3)
    assert p.replace(k_speed=2.0).safety.max_decel == 2.0


# ------------------------------------------------------------------ small parts
def test_recent_max_forgets_after_its_window():
    m = RecentMax(1.0, default=0.05)
    assert m.value() == 0.05
    m.add(0.0, 0.3)
    m.add(0.5, 0.1)
    assert m.value() == 0.3
    m.add(1.6, 0.05)
    assert m.value() == 0.05


def _brake(monitor, v0, decel, cmd=0.0, t0=0.0, dt=0.01, noise=0.0, rng=None,
           commanding=True):
    """Feed a car braking from v0 at ``decel`` while the command is ``cmd``."""
    x, v, t = 0.0, v0, t0
    for _ in range(20):                     # steady before braking
        monitor.on_command(t, v0)
        monitor.on_odometry(t, Pose2D(x, 0.0, 0.0))
        x += v * dt
        t += dt
    while v > 0.0:
        if commanding:
            monitor.on_command(t, cmd)
        n = rng.normal(0.0, noise) if rng is not None else 0.0
        monitor.on_odometry(t, Pose2D(x + n, 0.0, 0.0))
        v = max(0.0, v - decel * dt)
        x += v * dt
        t += dt
    for _ in range(20):
        monitor.on_odometry(t, Pose2D(x, 0.0, 0.0))
        t += dt
    return t


def test_braking_monitor_adopts_a_weaker_brake_only_on_evidence():
    m = BrakingMonitor(4.0)
    _brake(m, 3.0, 8.0)                      # brakes better than planned: kept
    assert m.adopted is None and m.decel == 4.0
    m = BrakingMonitor(4.0)
    _brake(m, 3.0, 2.0)                      # brakes at half: adopted, with the figures
    assert m.decel == pytest.approx(2.0, rel=0.1)
    note = m.take_note()
    assert "observed braking 2.0" in note and "4.00 m/s^2 planned" in note
    assert m.take_note() is None
    m = BrakingMonitor(4.0)
    _brake(m, 3.0, 2.0, cmd=2.5)             # a gentle slow-down is not the brake's limit
    assert m.adopted is None
    m = BrakingMonitor(4.0)                  # paused: another driver slows the car gently
    _brake(m, 3.0, 1.0, commanding=False)
    assert m.adopted is None
    m = BrakingMonitor(4.0)                  # very noisy odometry: no adoption on noise
    _brake(m, 3.0, 3.8, noise=0.05, rng=np.random.default_rng(0))
    assert m.adopted is None or m.adopted > 3.0


def test_cone_memory_keeps_confident_places_and_drags():
    mem = ConeMemory(gate_sigma=5.0, min_count=10)
    cov = np.eye(2) * 0.02 ** 2
    mem.observe(np.array([10.0, 0.0]), cov, count=3)        # not confident yet
    assert mem.empty
    mem.observe(np.array([10.0, 0.0]), cov, count=12)
    mem.observe(np.array([10.03, 0.0]), cov, count=13)      # refined: one place
    assert mem.points(np.array([10.03, 0.0]), cov) == []    # agrees with the estimate
    for i in range(30):                                     # dragged away 3 cm a tick
        mem.observe(np.array([10.0 + 0.03 * i, 0.0]), cov, count=14 + i)
    far = mem.points(np.array([10.9, 0.0]), cov)
    assert min(p[0] for p in far) == pytest.approx(10.0)     # the first place is an obstacle
    assert far[0][2] == pytest.approx(0.02)                  # with its estimate's std
    mem.end_track(np.array([10.9, 0.0]), cov, count=44)
    kept = [p[:2] for p in mem.kept]
    assert (10.9, 0.0) in kept and min(p[0] for p in kept) == pytest.approx(10.0)
    mem.end_track(np.array([3.0, 0.0]), cov, count=1)       # a wrong first fix: forgotten
    assert (3.0, 0.0) not in [p[:2] for p in mem.kept]
    mem.clear()
    assert mem.empty


def test_cone_memory_a_converging_track_leaves_no_phantom():
    """Far away the estimate is uncertain and may sit 0.3 m short; as the car nears it
    converges on the cone. Its early samples agree within their own noise: no obstacle short
    of the cone (judged by the final estimate's noise alone they were, and RGB starts 15 m
    out stopped 0.2 m short)."""
    mem = ConeMemory(gate_sigma=5.0, min_count=10)
    for i in range(40):                                     # 9.7 m -> 10.0 m, std 0.3 -> 0.02
        f = i / 39.0
        mem.observe(np.array([9.7 + 0.3 * f, 0.0]), np.eye(2) * (0.3 - 0.28 * f) ** 2,
                    count=10 + i)
    final = np.eye(2) * 0.02 ** 2
    assert mem.points(np.array([10.0, 0.0]), final) == []


def test_cone_memory_a_kept_place_found_again_is_released_a_spoof_does_not_release_it():
    mem = ConeMemory(gate_sigma=5.0, min_count=10)
    cov = np.eye(2) * 0.02 ** 2
    mem.end_track(np.array([10.0, 0.0]), cov, count=40)     # lost (a camera outage)
    mem.observe(np.array([11.0, 0.0]), cov, count=12)       # a confident track 1 m farther
    assert [p[:2] for p in mem.kept] == [(10.0, 0.0)]        # (a spoof): still an obstacle
    mem.observe(np.array([10.03, 0.01]), cov, count=12)     # the cone found again
    assert mem.kept == []
    mem.end_track(np.array([10.0, 0.0]), cov, count=40)
    mem.observe(np.array([10.03, 0.0]), cov, count=3)        # not confident: kept stays
    assert (10.0, 0.0) in [p[:2] for p in mem.kept]


def test_stopping_speed_counts_the_distance_driven_since_an_old_obstacle():
    t = Timing(ahead=0.25, v_past=0.0)
    v, t_r = stopping_speed(5.0, 0.0, t, S)
    assert t_r == pytest.approx(0.25) and v == pytest.approx(braking_speed(5.0, S, 0.25))
    v_old, t_r = stopping_speed(5.0, 1.0, t, S)          # 1 s old: t_r 1.25 s
    assert t_r == pytest.approx(1.25) and v_old == pytest.approx(braking_speed(5.0, S, 1.25))
    # the car was faster before: the distance since is age * v_past
    v_slow, _ = stopping_speed(5.0, 1.0, Timing(0.25, v_past=4.0), S)
    assert v_slow == pytest.approx(braking_speed(1.0, S, 0.25))
    assert stopping_speed(5.0, 0.0, Timing(0.01), S)[1] == S.reaction_time    # the floor


# ------------------------------------------------------------------ the controller


def test_reaction_time_is_measured_from_the_control_period():
    ctl = Controller(PARAMS.replace(**STRESS))
    fast = [drive(ctl, 0.05 * i, (8.0, 0.0)) for i in range(10)][-1]
    assert fast.reaction_time == pytest.approx(0.05 + S.command_hold)
    ctl = Controller(PARAMS.replace(**STRESS))
    slow = [drive(ctl, 0.15 * i, (8.0, 0.0)) for i in range(10)][-1]   # 3x slow compute
    assert slow.reaction_time == pytest.approx(0.15 + S.command_hold)
    assert slow.speed_limit < fast.speed_limit
    pad = MARGIN_SIGMA * math.sqrt(np.max(np.linalg.eigvalsh(ctl.tracker.cov)))
    assert 0.0 < pad < 0.2              # ten measurements at 8 m (range std 0.24 m each)
    free = cone_clearance(8.0, 0.0, V, S) - S.min_clearance - pad
    assert slow.speed_limit == pytest.approx(braking_speed(free, S, slow.reaction_time))


def test_an_uncorrected_measurement_adds_its_age():
    ctl = Controller(PARAMS.replace(**STRESS, target_timeout=2.0))   # no odometry at all
    ctl.on_frame(0.0)
    ctl.on_target(0.0, 8.0, 0.0)
    out0 = ctl.step(0.0)
    for i in range(1, 21):
        ctl.on_frame(0.05 * i)
        out1 = ctl.step(0.05 * i)
    assert out1.reaction_time == pytest.approx(out0.reaction_time + 1.0)
    assert out1.speed_limit < out0.speed_limit


def test_blind_zone_caps_the_search_when_no_cone_was_ever_seen():
    ctl = Controller(PARAMS.replace(search_speed=5.0, search_steer=0.0))
    out = drive(ctl, 0.0, None)
    assert out.phase == "search" and out.law_speed == 5.0
    ground = S.camera_x + S.camera_z / math.tan(S.camera_vfov / 2)
    assert S.nearest_ground == pytest.approx(ground)
    free = cone_clearance(ground + S.cone_radius, 0.0, V, S) - S.min_clearance
    assert 0.0 < out.command.speed == pytest.approx(
        braking_speed(free, S, out.reaction_time), rel=1e-6)
    assert out.command.speed < 2.0


def test_remembered_cone_caps_the_search_after_the_tracker_lost_it():
    ctl = Controller(PARAMS.replace(search_speed=5.0, search_steer=0.0, lost_timeout=0.5))
    for i in range(20):
        drive(ctl, 0.05 * i, (6.0, 0.0))
    assert ctl.tracker.count >= 10
    t, out = 1.0, None
    for _ in range(40):                       # 2 s without the cone: lost, searching
        t += 0.05
        out = drive(ctl, t, None)
    assert not ctl.tracker.has_estimate and out.phase == "search"
    free = cone_clearance(6.0, 0.0, V, S) - S.min_clearance
    assert out.command.speed <= braking_speed(free, S, out.reaction_time) + 1e-9
    ctl.reset()                               # resume after a pause: still remembered
    assert ctl.memory.kept
    assert drive(ctl, t + 0.05, None).command.speed < 5.0
    drive(ctl, 0.0, None)                     # clock jump: the world restarted
    assert ctl.memory.empty


# ------------------------------------------------------------------ closed loop
def run(params, cone_in_base=(12.0, 0.0), t_max=25.0, perceive=None, odometry=True,
        vehicle=None, control_dt=0.05, latency=0.05, image_dt=0.05, blind=(),
        vehicle_sim=None, frozen=None):
    """The built-in simulator's car and ``Controller`` on one clock: images every
    ``image_dt`` (the frame heartbeat), the cone's true position delivered ``latency``
    later unless ``perceive(t, sim, state, xy)`` says None, odometry at 100 Hz, control
    every ``control_dt``; no image at all within a (start, end) of ``blind``; no control
    tick while ``frozen(t, sim)`` (a stopped controller). Returns
    (min true clearance over every physics step, final speed, controller, outputs)."""
    track = ParkingStart("envelope", cone_in_base=cone_in_base).make()
    sim = Simulator(track, vehicle=vehicle, vehicle_sim=vehicle_sim)
    ctl = Controller(params)
    radius = track.world.cone_shape[1]
    safety = dataclasses.replace(params.safety, cone_radius=radius)
    state = {"parked_at": None}
    pending, outs = [], []
    next_img, next_ctl, t = 0.0, 0.025, 0.0
    worst = math.inf
    dt = 0.01
    while t < t_max:
        sim.step(dt)
        t = sim.time
        c = sim.cone_in_base()
        worst = min(worst, cone_clearance(float(c[0]), float(c[1]), sim.vehicle_params,
                                          safety))
        if odometry:
            ctl.on_odometry(t, sim.pose)
        if t + 1e-9 >= next_img and any(a <= t < b for a, b in blind):
            next_img += image_dt
        if t + 1e-9 >= next_img:
            xy = (float(c[0]), float(c[1]))
            if perceive is not None:
                xy = perceive(t, sim, state, xy)
            pending.append((t + latency, t, xy))
            next_img += image_dt
        while pending and pending[0][0] <= t + 1e-9:
            _, t_img, xy = pending.pop(0)
            ctl.on_frame(t_img + latency)
            if xy is not None:
                ctl.on_target(t_img, *xy, now=t)
        if t + 1e-9 >= next_ctl and frozen is not None and frozen(t, sim):
            next_ctl += control_dt
        if t + 1e-9 >= next_ctl:
            out = ctl.step(t)
            outs.append(out)
            if out.phase == "parked" and state["parked_at"] is None:
                state["parked_at"] = t
            sim.set_command(out.command.speed, out.command.steer)
            next_ctl += control_dt
    return worst, sim.state.speed, ctl, outs


@pytest.mark.parametrize("gains", [{}, STRESS])
def test_parking_still_parks_in_the_loop(gains):
    worst, speed, ctl, outs = run(PARAMS.replace(**gains), cone_in_base=(12.0, -1.0),
                                  t_max=15.0)
    assert outs[-1].phase == "parked" and abs(speed) < 0.05
    assert worst == pytest.approx(0.53 - S.cone_radius, abs=0.03)
    assert ctl.braking.adopted is None            # the simulator's car brakes at 8 m/s^2


def test_fast_straight_search_after_perception_stops_5m_out():
    """Issue row 1: {search_speed 5, search_steer 0, lost_timeout 0.5}, perception stops
    5 m out: the remembered cone stops the car (it used to drive through at 5 m/s)."""
    p = PARAMS.replace(search_speed=5.0, search_steer=0.0, lost_timeout=0.5)

    def cut(t, sim, state, xy):
        if math.hypot(*xy) < 5.0:
            state["cut"] = True
        return None if state.get("cut") else xy
    worst, speed, ctl, outs = run(p, perceive=cut, t_max=20.0)
    assert any(o.phase == "search" for o in outs)
    assert worst >= S.min_clearance and abs(speed) < 0.05


def test_slow_search_after_perception_stops_5s_after_parking():
    """Issue row 2: search_speed 0.5, perception stops 5 s after parking."""
    p = PARAMS.replace(search_speed=0.5)

    def cut(t, sim, state, xy):
        parked = state["parked_at"]
        return None if parked is not None and t > parked + 5.0 else xy
    worst, speed, ctl, outs = run(p, cone_in_base=(7.0, 0.0), perceive=cut, t_max=25.0)
    assert any(o.phase == "search" for o in outs)
    assert worst >= S.min_clearance and abs(speed) < 0.05


def test_raw_measurements_without_odometry_stopped_2s_at_2mps():
    """Issue row {odom_timeout 0, target_timeout 2}: odom_timeout 0 is refused; a car
    without odometry at all and target_timeout 2 s, perception stopped 2 s at 2 m/s:
    the old measurement's age is in the envelope."""
    p = PARAMS.replace(target_timeout=2.0)

    def stall(t, sim, state, xy):
        if state.get("from") is None and sim.state.speed >= 1.95:
            state["from"] = t
        f = state.get("from")
        return None if f is not None and f <= t < f + 2.0 else xy
    worst, speed, ctl, outs = run(p, cone_in_base=(9.0, 0.0), perceive=stall,
                                  odometry=False, t_max=20.0)
    assert worst >= S.min_clearance


@pytest.mark.parametrize("gains", [dict(k_speed=5.0, max_speed=10.0), STRESS])
def test_stress_gains_with_3x_slow_compute(gains):
    """Issue row rate_factor=3: control ticks and perception 3x slower than planned."""
    worst, speed, ctl, outs = run(PARAMS.replace(**gains), cone_in_base=(15.0, 1.0),
                                  control_dt=0.15, latency=0.15, image_dt=0.15)
    assert worst >= S.min_clearance
    assert max(o.reaction_time for o in outs) >= 0.15 + S.command_hold - 1e-9


def test_a_car_that_brakes_at_half_the_plan_is_found_out():
    """max_decel 4 planned, the car brakes at 2: the controller sees it in odometry the
    first time it brakes hard (here: the camera went silent 1.5 s, far from the cone),
    plans with it, and keeps its clearance. (Before that first hard braking nothing
    can tell: a car that cannot brake as robot.yaml says may hit the cone then.)"""
    car = dataclasses.replace(V, max_decel=2.0)
    worst, speed, ctl, outs = run(PARAMS.replace(**STRESS), cone_in_base=(28.0, 0.0),
                                  vehicle=car, blind=((1.5, 3.0),), t_max=30.0)
    assert ctl.braking.adopted == pytest.approx(2.0, rel=0.15)
    assert outs[-1].max_decel == pytest.approx(ctl.braking.adopted)
    assert worst >= S.min_clearance


@pytest.mark.parametrize("ahead", [8.0, 4.0, 2.0])
def test_a_controller_stopped_1s_at_speed_behind_a_drive_watchdog(ahead):
    """Issue row: the stress gains, the controller stopped 1 s while fast (here: when the
    cone is ``ahead`` m in front of the bumper, the car at 4.2 m/s or more from 8 m, on
    the braking curve nearer); the car holds its last command for robot.yaml's
    command_hold (the drive watchdog's timeout, played by the simulator's command
    timeout), then brakes: the envelope counted that hold in its reaction time."""
    from visual_servoing_tesse.sim.vehicle import VehicleSimParams
    hold = VehicleSimParams(command_timeout=S.command_hold)
    state = {}

    def stop_1s(t, sim):
        gap = float(sim.cone_in_base()[0]) - V.bumper_offset
        if "at" not in state and gap <= ahead:
            state["at"], state["speed"] = t, sim.state.speed
        return "at" in state and state["at"] <= t < state["at"] + 1.0
    worst, speed, ctl, outs = run(PARAMS.replace(**STRESS), cone_in_base=(25.0, 0.0),
                                  vehicle_sim=hold, frozen=stop_1s)
    assert state["speed"] >= (4.2 if ahead >= 8.0 else 1.0)
    assert worst >= S.min_clearance


@pytest.mark.parametrize("spoof", ["jump_1m", "jump_2m", "drag_1mps"])
def test_a_spoofed_cone_does_not_pull_the_car_through_the_real_one(spoof):
    """After 1.5 s of the real cone, the measurements say it is 1-2 m farther, or moving
    away at 1 m/s: the tracker re-initialises on them, the remembered real cone stops
    the car."""
    def fake(t, sim, state, xy):
        if t < 1.5:
            return xy
        r = math.hypot(*xy)
        extra = {"jump_1m": 1.0, "jump_2m": 2.0}.get(spoof, 1.0 * (t - 1.5))
        return xy[0] * (r + extra) / r, xy[1] * (r + extra) / r
    worst, speed, ctl, outs = run(PARAMS.replace(**STRESS), cone_in_base=(12.0, 0.5),
                                  perceive=fake, t_max=20.0)
    assert worst >= S.min_clearance and abs(speed) < 0.05


# ------------------------------------------------------------------ the offline runner
def runner_run(params, start, cut, t_max):
    """The offline runner's loop (rendered seg images, the perception pipeline of the
    nodes, the evaluation's timing) with the perception's cone cut off by
    ``cut(t, sim, state)``: frames still count (the detector runs), no cone is delivered
    (homography_node killed). Returns (min true clearance at the control ticks, the
    final speed, the trace's phases)."""
    from visual_servoing_tesse.evaluation.loop import closed_loop
    from visual_servoing_tesse.evaluation.runner import EvalConfig, min_clearance
    from visual_servoing_tesse.evaluation.wiring import cone_perception
    from visual_servoing_tesse.labels import load_labels
    cfg = EvalConfig(controller=params)
    labels = load_labels()
    track = start.make()
    sim = cfg.make_sim(track, labels)
    pipeline = cone_perception(sim, labels, cfg.params_dir, cfg.camera_mode)
    state = {"parked_at": None}
    t0 = sim.time

    def perceive(image):
        xy = pipeline(image)
        return None if cut(sim.time - t0, sim, state) else xy

    def done(s, out):
        if out.phase == "parked" and state["parked_at"] is None:
            state["parked_at"] = s.time - t0
        return s.time - t0 >= t_max

    ctl = Controller(params)
    trace = closed_loop(sim, perceive, ctl, cfg, params.target_distance, done)
    worst = min_clearance(trace, params.target_distance, params,
                          cone_radius=track.world.cone_shape[1])
    return worst, sim.state.speed, list(trace.column("phase"))


def test_runner_fast_search_after_perception_stops_5m_out():
    """Issue row 1 on the offline runner: {search_speed 5, search_steer 0, lost_timeout
    0.5}, the cone's measurements stop 5 m out (the detector's frames go on)."""
    p = PARAMS.replace(search_speed=5.0, search_steer=0.0, lost_timeout=0.5)

    def cut(t, sim, state):
        if math.hypot(*sim.cone_in_base()) < 5.0:
            state["cut"] = True
        return state.get("cut", False)
    worst, speed, phases = runner_run(p, ParkingStart("cone_ahead", "cone_ahead"), cut, 12.0)
    assert "search" in phases
    assert worst >= S.min_clearance and abs(speed) < 0.05


def test_runner_slow_search_after_perception_stops_5s_after_parking():
    """Issue row 2 on the offline runner: search_speed 0.5, measurements stop 5 s after
    the car parked."""
    p = PARAMS.replace(search_speed=0.5)

    def cut(t, sim, state):
        return state["parked_at"] is not None and t > state["parked_at"] + 5.0
    worst, speed, phases = runner_run(p, ParkingStart("cone_ahead", "cone_ahead"), cut, 22.0)
    assert "search" in phases
    assert worst >= S.min_clearance and abs(speed) < 0.05


def test_a_measurement_older_than_the_odometry_history_is_not_corrected():
    """max_stamp_age may be up to 10 s, the odometry history is 2 s: an older measurement
    is not placed by a clamped (wrong) pose (it would be 3 m off here); beyond
    target_timeout it is no hypothesis either, and its latency is measured."""
    ctl = Controller(PARAMS.replace(max_stamp_age=5.0, target_timeout=2.0))
    for i in range(80):                                  # 4 s of odometry, driving 1 m/s
        ctl.on_odometry(0.05 * i, Pose2D(0.05 * i, 0.0, 0.0))
    ctl.on_frame(3.95)
    assert ctl.odometry.oldest() > 1.0
    ctl.on_target(0.5, 8.0, 0.0, now=3.95)               # 3.45 s old
    assert not ctl.tracker.has_estimate
    assert ctl.latencies.value() == pytest.approx(3.45)
    ctl.on_target(3.0, 8.0, 0.0, now=3.95)               # within the history: tracked
    assert ctl.tracker.world() == pytest.approx((11.0, 0.0))
