"""control/drive_gate.py: what the drive watchdog sends to the vehicle, and when it lets go."""
import math
import os

import pytest

from visual_servoing_tesse.config import PARAMS_DIR, ConfigError, from_mapping, load_yaml
from visual_servoing_tesse.control import drive_gate as g
from visual_servoing_tesse.control.command import DriveCommand
from visual_servoing_tesse.control.drive_gate import (DriveGate, DriveWatchdogParams,
                                                      watchdog_setup)
from visual_servoing_tesse.robot import ROBOT_YAML, default_robot
from visual_servoing_tesse import namespace

WATCHDOG_YAML = os.path.join(PARAMS_DIR, "drive_watchdog.yaml")

TIMEOUT = 0.2       # [s] robot.yaml's command_hold
RELEASE = 0.5       # [s]
RATE = 50.0         # [Hz]


def gate():
    return DriveGate(TIMEOUT, RELEASE)


def run_ticks(gt, t0, t1, rate=RATE):
    """``on_tick`` from t0 to t1 at ``rate``: [(t, Decision)]."""
    out, n = [], 0
    while t0 + n / rate <= t1 + 1e-9:
        t = t0 + n / rate
        out.append((t, gt.on_tick(t)))
        n += 1
    return out


def test_fresh_commands_are_forwarded_as_they_come():
    gt = gate()
    d = gt.on_command(10.0, 10.0, 2.0, 0.1)
    assert d == g.Decision(DriveCommand(2.0, 0.1), g.FRESH, True)
    # the ticks add nothing while commands are fresh (20 Hz controller, 50 Hz ticks)
    for k in range(1, 20):
        t = 10.0 + k * 0.05
        assert gt.on_command(t, t, 2.0, 0.1).command == DriveCommand(2.0, 0.1)
        for tick_t, dec in run_ticks(gt, t, t + 0.04):
            assert dec.command is None and dec.reason == g.FRESH and dec.engaged, tick_t


def test_silence_gives_zero_within_the_timeout_then_release():
    gt = gate()
    gt.on_command(10.0, 10.0, 3.0, -0.2)
    ticks = run_ticks(gt, 10.0, 11.5)
    zeros = [t for t, d in ticks if d.command is not None]
    # the first zero: the first tick more than TIMEOUT after the last command
    assert zeros[0] == pytest.approx(10.0 + TIMEOUT + 1.0 / RATE, abs=1e-6)
    for _, d in ticks:
        if d.command is not None:
            assert d.command == DriveCommand(0.0, -0.2)     # zero speed, steering kept
            assert d.reason == g.TIMEOUT
    # zeros for release_after, then the topic is let go and nothing more is sent
    released = next(t for t, d in ticks if not d.engaged)
    assert released == pytest.approx(zeros[0] + RELEASE + 1.0 / RATE, abs=1e-6)
    assert all(d.command is None and d.reason == g.RELEASED for t, d in ticks if t >= released)
    assert zeros[-1] < released
    # the next command takes the topic back
    d = gt.on_command(12.0, 12.0, 1.0, 0.0)
    assert d.engaged and d.command == DriveCommand(1.0, 0.0)
    assert gt.on_tick(12.01).engaged


def test_a_stale_stamp_stops_the_car_although_commands_arrive():
    gt = gate()
    gt.on_command(10.0, 10.0, 2.0, 0.0)
    # a starved controller: commands keep arriving, their stamps fall behind
    d = gt.on_command(10.1, 9.95, 2.0, 0.0)                     # 0.15 s old: forwarded
    assert d == g.Decision(DriveCommand(2.0, 0.0), g.FRESH, True)
    d = gt.on_command(10.2, 9.95, 2.0, 0.0)                     # 0.25 s old on arrival
    assert d == g.Decision(DriveCommand(0.0, 0.0), g.STALE, True)
    # and while such commands keep coming the gate holds the topic with zeros
    for k in range(1, 100):
        t = 10.2 + k * 0.05
        assert gt.on_command(t, t - 0.3, 2.0, 0.0).command.speed == 0.0
        tick = gt.on_tick(t + 0.02)
        assert tick.engaged and tick.command.speed == 0.0


def test_a_fresh_command_whose_stamp_ages_out_is_stopped_on_the_tick():
    gt = gate()
    gt.on_command(10.15, 10.0, 2.0, 0.0)        # 0.15 s old on arrival: forwarded
    assert gt.on_tick(10.19).command is None
    d = gt.on_tick(10.21)                       # the stamp is now 0.21 s old
    assert d.command == DriveCommand(0.0, 0.0) and d.reason == g.STALE


def test_unstamped_commands_are_judged_by_arrival():
    gt = gate()
    assert gt.on_command(10.0, 0.0, 1.5, 0.0).reason == g.FRESH
    assert gt.on_tick(10.19).command is None
    assert gt.on_tick(10.21).command == DriveCommand(0.0, 0.0)


@pytest.mark.parametrize("speed, steer, stamp", [(math.nan, 0.0, 10.0), (math.inf, 0.0, 10.0),
                                                 (1.0, math.nan, 10.0), (1.0, -math.inf, 10.0),
                                                 (1.0, 0.0, math.nan)])
def test_non_finite_commands_give_zero(speed, steer, stamp):
    gt = gate()
    gt.on_command(9.95, 9.95, 2.0, 0.3)
    d = gt.on_command(10.0, stamp, speed, steer)
    assert d == g.Decision(DriveCommand(0.0, 0.3), g.NON_FINITE, True)
    assert gt.on_tick(10.02).command == DriveCommand(0.0, 0.3)    # and zeros go on
    assert gt.on_command(10.05, 10.05, 1.0, 0.0).command == DriveCommand(1.0, 0.0)


def test_a_stamp_far_ahead_of_the_clock_is_not_fresh():
    gt = gate()
    assert gt.on_command(10.0, 10.05, 1.0, 0.0).reason == g.FRESH     # a tick ahead: fine
    assert gt.on_command(10.1, 1.7e9, 1.0, 0.0).reason == g.AHEAD     # wall time in sim time


def test_start_up_sends_zeros_then_releases():
    """A respawned watchdog under a car that holds its predecessor's last command."""
    gt = gate()
    ticks = run_ticks(gt, 5.0, 6.0)
    assert ticks[0][1] == g.Decision(DriveCommand(0.0, 0.0), g.START, True)
    released = next(t for t, d in ticks if not d.engaged)
    assert released == pytest.approx(5.0 + RELEASE + 1.0 / RATE, abs=1e-6)


def test_clock_going_back_forgets_the_commands():
    gt = gate()
    gt.on_command(100.0, 100.0, 2.0, 0.0)
    d = gt.on_tick(0.5)                         # simulator restarted
    assert d.command == DriveCommand(0.0, 0.0) and d.reason == g.CLOCK_JUMP
    assert gt.on_command(0.6, 0.6, 1.0, 0.0).command == DriveCommand(1.0, 0.0)
    gt2 = gate()
    gt2.on_command(100.0, 100.0, 2.0, 0.0)
    assert gt2.on_command(1.0, 1.0, 1.0, 0.0).reason == g.FRESH       # a command after the jump
    assert gt2.on_tick(1.1).command is None


def test_stop_sends_a_last_zero_and_forwards_nothing_after():
    gt = gate()
    gt.on_command(10.0, 10.0, 2.0, 0.1)
    assert gt.stop() == g.Decision(DriveCommand(0.0, 0.1), g.STOPPING, True)
    assert gt.on_command(10.05, 10.05, 2.0, 0.1).command is None
    assert gt.on_tick(10.1).command is None
    released = gate()
    run_ticks(released, 0.0, 1.0)
    assert released.stop().command is None     # the topic was let go: not ours to touch


def test_pause_hand_over_to_a_teleop():
    """The controller's pause: one zero, then nothing; the watchdog forwards it, holds zero
    for timeout + release_after and lets go."""
    gt = gate()
    for k in range(20):
        gt.on_command(10.0 + 0.05 * k, 10.0 + 0.05 * k, 2.0, 0.0)
    t_pause = 11.0
    assert gt.on_command(t_pause, t_pause, 0.0, 0.0).command == DriveCommand(0.0, 0.0)
    ticks = run_ticks(gt, t_pause, t_pause + 2.0)
    sent = [d.command for t, d in ticks if d.command is not None]
    assert sent and all(c.speed == 0.0 for c in sent)
    released = next(t for t, d in ticks if not d.engaged)
    assert released == pytest.approx(t_pause + TIMEOUT + RELEASE + 2.0 / RATE, abs=1e-6)


def test_bad_construction_fails():
    with pytest.raises(ConfigError):
        DriveGate(0.0, 0.5)
    with pytest.raises(ConfigError):
        DriveGate(0.2, math.nan)


def launch_namespace(**changes):
    """The node's private namespace as launch/parking_controller.launch loads it."""
    return namespace.launch_namespace("drive_watchdog.yaml", params_dir=PARAMS_DIR, **changes)


def test_setup_from_the_launch_namespace():
    s = watchdog_setup(launch_namespace())
    assert (s.input_topic, s.output_topic) == ("/parking_controller/drive", "/tesse/drive")
    assert s.timeout == default_robot().safety.command_hold == pytest.approx(0.2)
    assert s.params.rate >= 50.0 and s.params.release_after == pytest.approx(0.5)
    assert s.gate().timeout == s.timeout


@pytest.mark.parametrize("change, match", [
    ({"timeout": 0.0}, r"unknown parameter\(s\) \['timeout'\]"),       # no off switch
    ({"command_hold": 5.0}, r"unknown parameter\(s\) \['command_hold'\]"),
    ({"enabled": False}, r"unknown parameter\(s\) \['enabled'\]"),
    ({"rate": 1.0}, "'rate' = 1.0 Hz is outside"),
    ({"release_after": 0.0}, "'release_after' = 0.0 s is outside"),
    ({"controller_drive_topic": "/tesse/drive"}, "forward to itself"),
    ({"drive_topic": ""}, "topic name 'drive_topic' is empty"),
    ({"robot": None}, "missing 'robot'")])
def test_setup_refuses(change, match):
    with pytest.raises(ConfigError, match=match):
        watchdog_setup(launch_namespace(**change))
    with pytest.raises(ConfigError, match="missing required parameter 'rate'"):
        watchdog_setup({k: v for k, v in launch_namespace().items() if k != "rate"})
    with pytest.raises(ConfigError, match="missing required parameter 'drive_topic'"):
        watchdog_setup({k: v for k, v in launch_namespace().items() if k != "drive_topic"})


def test_the_robot_fact_sets_the_timeout():
    robot = load_yaml(ROBOT_YAML)
    robot["safety"]["command_hold"] = 0.1
    assert watchdog_setup(launch_namespace(robot=robot)).timeout == pytest.approx(0.1)
    robot["safety"]["command_hold"] = 0.0
    with pytest.raises(ConfigError, match="command_hold"):
        watchdog_setup(launch_namespace(robot=robot))
    assert isinstance(from_mapping(DriveWatchdogParams, load_yaml(WATCHDOG_YAML)),
                      DriveWatchdogParams)
