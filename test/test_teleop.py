"""visual_servoing_tesse.teleop: key stepping, limits, terminal input parsing, who drives."""
import math

import pytest

from visual_servoing_tesse.teleop import (YIELD_TO, Command, TeleopParams, apply_key,
                                          split_keys, status_line, yielding_to)

P = TeleopParams(speed_step=0.5, steer_step=0.1, max_speed=1.0, max_reverse=0.5,
                 max_steer=0.25)


ZERO = Command()


def press(*keys, cmd=ZERO):
    for k in keys:
        cmd, _ = apply_key(cmd, k, P)
    return cmd


def test_keys_step_and_clamp():
    assert press("w") == Command(0.5, 0.0)
    assert press("up", "up", "up") == Command(1.0, 0.0)          # clamped at max_speed
    assert press("s", "down", "s") == Command(-0.5, 0.0)         # clamped at max_reverse
    assert press("a") == Command(0.0, 0.1)                        # left is positive (REP 103)
    assert press("right", "d", "d", "d").steer == pytest.approx(-0.25)
    assert press("w", "a", "space") == Command(0.0, 0.0)
    assert press("w", "a", "c") == Command(0.5, 0.0)
    assert press("w", "a", "q") == Command(0.0, 0.0)


def test_unknown_key_raises():
    with pytest.raises(KeyError):
        apply_key(Command(), "x", P)


def test_bad_params_fail():
    with pytest.raises(ValueError, match="speed_step"):
        TeleopParams(speed_step=0.0)
    with pytest.raises(ValueError, match="max_steer"):
        TeleopParams(max_steer=math.nan)


def test_split_keys_arrows_letters_and_partial_escape():
    keys, rest = split_keys("wA \x1b[A\x1bOD\x1b[Cz\x03")
    assert keys == ["w", "a", "space", "up", "left", "right", "q"]
    assert rest == ""
    keys, rest = split_keys("w\x1b[")
    assert keys == ["w"] and rest == "\x1b["
    keys, rest = split_keys(rest + "B")
    assert keys == ["down"] and rest == ""


def test_status_line_shows_command():
    line = status_line(Command(1.5, math.radians(10)), "paused")
    assert "speed +1.50 m/s" in line and "steer +10.0 deg" in line and "[paused]" in line


def test_yielding_to_finds_the_controller():
    pubs = [["/tesse/drive", ["/teleop", "/parking_controller"]], ["/rosout", ["/x"]]]
    assert yielding_to(pubs, "/tesse/drive", ["/parking_controller"]) == "/parking_controller"
    assert yielding_to(pubs, "/tesse/drive", ["/other"]) is None
    assert yielding_to(pubs, "/rosout", ["/parking_controller"]) is None


def test_the_teleop_yields_to_the_drive_watchdog():
    """The controller's commands reach the car through /drive_watchdog, which also holds the
    topic with zeros for a moment after they stop: a teleop waits while it publishes."""
    pubs = [["/tesse/drive", ["/drive_watchdog"]],
            ["/parking_controller/drive", ["/parking_controller"]]]
    assert yielding_to(pubs, "/tesse/drive", YIELD_TO) == "/drive_watchdog"
    assert yielding_to([["/tesse/drive", ["/teleop"]]], "/tesse/drive", YIELD_TO) is None
