"""The controller's modes (control.modes): one object per mode holds what differs, and a
tick's status is a ``Status`` whose value is the word the logs show."""
import math
import os
import re

import pytest

from visual_servoing_tesse.control.command import Status
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.modes import LineFollowMode, ParkingMode, mode_of
from visual_servoing_tesse.control.params import MODES, PARKING_YAML, LINE_FOLLOWER_YAML, \
    load_controller_params
from visual_servoing_tesse.geometry.pose import Pose2D

SRC = os.path.join(os.path.dirname(__file__), "..", "src")


def test_every_mode_has_its_object_and_the_controller_takes_it_from_the_params():
    assert [mode_of(m).name for m in MODES] == list(MODES)
    assert isinstance(Controller(load_controller_params()).mode, ParkingMode)
    line = load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)
    assert isinstance(Controller(line).mode, LineFollowMode)


def test_status_reads_as_its_word():
    assert str(Status.NO_TARGET) == "no_target" and f"{Status.CLOCK_JUMP}" == "clock_jump"
    assert Status.OK == "ok" and Status("no_image") is Status.NO_IMAGE


def test_only_parking_moves_the_course_point_to_the_cone_centre():
    p = load_controller_params()
    r = p.safety.cone_radius
    assert mode_of("parking").course_point(3.0, 4.0, p) == pytest.approx(
        (3.0 * (5.0 + r) / 5.0, 4.0 * (5.0 + r) / 5.0))
    assert mode_of("line_follow").course_point(3.0, 4.0, p) == (3.0, 4.0)


def test_a_measurement_goes_where_the_mode_keeps_it():
    """Parking feeds the tracker; line following keeps the point in the world."""
    for name, yaml in (("parking", (PARKING_YAML,)),
                       ("line_follow", (PARKING_YAML, LINE_FOLLOWER_YAML))):
        ctl = Controller(load_controller_params(*yaml))
        ctl.on_odometry(0.0, Pose2D(1.0, 2.0, 0.0))
        ctl.on_frame(0.0)
        assert ctl.on_target(0.0, 6.0, 0.0)
        out = ctl.step(0.0)
        assert out.status == Status.OK and isinstance(out.status, Status)
        assert out.target == pytest.approx((6.0, 0.0))
        if name == "parking":
            assert ctl.tracker.has_estimate and ctl._line_world is None
        else:
            assert not ctl.tracker.has_estimate
            assert ctl._line_world == pytest.approx((0.0, 7.0, 2.0))
            assert math.isfinite(out.errors.distance_error)


@pytest.mark.parametrize("path", ["visual_servoing_tesse/control/controller.py",
                                  "visual_servoing_tesse/control/status_log.py",
                                  "visual_servoing_tesse/control/inputs.py",
                                  "visual_servoing_tesse/evaluation/loop.py",
                                  "parking_controller.py"])
def test_no_module_branches_on_the_mode_string(path):
    with open(os.path.join(SRC, path)) as f:
        text = f.read()
    assert not re.search(r"mode\s*[!=]=\s*[\"']", text), f"{path}: a mode string branch"
    assert not re.search(r"status\s*[!=]=\s*[\"']", text), f"{path}: a status string compare"
