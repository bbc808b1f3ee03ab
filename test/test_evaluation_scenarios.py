"""EvalConfig: what a run's controller and criteria are, as the launch files would load them."""
import dataclasses
import os

from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation.metrics import ParkingCriteria
from visual_servoing_tesse.evaluation.scenarios import (LINE_FOLLOWER_YAML, PARKING_YAML,
                                                        EvalConfig)
from visual_servoing_tesse.robot import default_robot


def test_line_mode_is_the_given_controller_with_line_followers_keys():
    """Line following runs the config's controller (its car, its gains) with
    line_follower.yaml over it, as parking_controller.launch mode:=line_follow loads it."""
    robot = default_robot()
    big = dataclasses.replace(robot, vehicle=dataclasses.replace(robot.vehicle, wheelbase=3.1))
    controller = load_controller_params().with_robot(big).replace(sigma_range=0.3)
    line = EvalConfig(controller=controller).controller_params("line_follow")
    assert line.node.mode == "line_follow"
    assert line.vehicle.wheelbase == 3.1 and line.tracker.sigma_range == 0.3
    shipped = load_controller_params(os.path.join(PARAMS_DIR, PARKING_YAML),
                                     os.path.join(PARAMS_DIR, LINE_FOLLOWER_YAML))
    assert EvalConfig().controller_params("line_follow") == shipped
    assert line.line == shipped.line


def test_criteria_follow_the_controller():
    assert EvalConfig().criteria == ParkingCriteria.for_controller(load_controller_params())
    other = load_controller_params().replace(target_gap=0.5)
    assert EvalConfig(controller=other).criteria.target_gap == 0.5
    given = ParkingCriteria(target_gap=0.55, bumper_offset=1.0)
    assert EvalConfig(controller=other, criteria=given).criteria is given
