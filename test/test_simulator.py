"""The ROS-free Simulator: stepping, commands, determinism, ground truth, params file."""
import dataclasses
import math
import os

import numpy as np
import pytest

from visual_servoing_tesse import config
from visual_servoing_tesse.labels import LabelMap
from visual_servoing_tesse.sim.simulator import RosParams, SimParams, Simulator
from visual_servoing_tesse.topics import load_topics
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.robot import ConeDims, default_robot
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams
from visual_servoing_tesse.sim.vehicle import VehicleSimParams


def test_drive_moves_the_car_and_time_advances():
    sim = Simulator("big_cone_parking")
    start = sim.pose
    for _ in range(60):                 # 3 s at 20 Hz, re-commanding like a controller
        sim.set_command(1.5, 0.0)
        sim.step(0.05)
    assert sim.time == pytest.approx(3.0)
    assert math.hypot(sim.pose.x - start.x, sim.pose.y - start.y) > 1.0


def test_same_seed_same_commands_same_run():
    def run(seed):
        sim = Simulator("big_cone_parking", seed=seed)
        frames = []
        for i in range(40):
            sim.set_command(1.0 + 0.02 * i, 0.3 * math.sin(0.2 * i))
            sim.step(0.05)
            if i % 10 == 0:
                frames.append(sim.render())
        return sim.state, frames
    (s1, f1), (s2, f2), (s3, _) = run(4), run(4), run(5)
    assert s1 == s2 and s1 != s3
    for a, b in zip(f1, f2):
        np.testing.assert_array_equal(a, b)


def test_ground_truth_parking_and_line():
    sim = Simulator("cone_ahead")
    gt = sim.ground_truth()
    np.testing.assert_allclose(gt.cone_base, [7.0, 0.0], atol=1e-9)
    assert gt.cross_track is None
    sim = Simulator("line_follower_flat")
    gt = sim.ground_truth()
    assert gt.cone_base is None and abs(gt.cross_track) < 1e-9
    bumper = default_robot().vehicle.bumper_offset
    np.testing.assert_allclose(sim.front_bumper_xy() - [sim.pose.x, sim.pose.y], [bumper, 0.0])


def test_brakes_without_commands():
    sim = Simulator("line_follower_flat")
    sim.set_command(3.0, 0.0)
    sim.step(2.0)
    assert sim.state.speed == 0.0


def test_image_and_camera_agree():
    sim = Simulator("big_cone_parking", camera=CameraParams(width=640, height=360))
    img = sim.render()
    assert img.shape == (360, 640, 3) and img.dtype == np.uint8
    assert sim.camera.k[0, 2] == pytest.approx(319.5)


def test_course_csv_works(shared_dir):
    full = LabelMap.from_csv(os.path.join(
        shared_dir, "reference", "tesse_windridge_city_scene_segmentation_mapping.csv"))
    img = Simulator("big_cone_parking", labels=full).render()
    assert (img == full.rgb("model")).all(axis=2).any()


def test_params_file_matches_the_dataclasses(repo_root):
    data = config.load_yaml(os.path.join(repo_root, "params", "sim.yaml"))
    assert set(data) == {"sim", "camera", "rgb_camera", "vehicle", "ros"}
    sim = config.from_mapping(SimParams, data["sim"], "sim.yaml:sim")
    cam = config.from_mapping(CameraParams, data["camera"], "sim.yaml:camera")
    veh = config.from_mapping(VehicleSimParams, data["vehicle"], "sim.yaml:vehicle")
    ros = config.from_mapping(RosParams, data["ros"], "sim.yaml:ros")
    with pytest.raises(config.ConfigError, match="image_topic"):
        config.from_mapping(RosParams, {"image_topic": "/x"})   # topic names: Topics'
    assert (cam.width, cam.height, cam.encoding) == (720, 480, "rgb8")
    assert cam.vfov == pytest.approx(math.pi / 3, abs=1e-6)
    assert veh.command_timeout == 0.5 and not veh.keep_last_command
    robot = default_robot()
    assert sim.cone(robot.cone) == robot.cone      # -1: the robot's cone
    squat = dataclasses.replace(sim, cone_height=0.45, cone_r_base=0.25)
    assert squat.cone(robot.cone) == ConeDims(0.45, 0.25, robot.cone.r_top)
    with pytest.raises(config.ConfigError, match="cone_height"):
        config.from_mapping(SimParams, {"cone_height": 0.0})
    assert sim.image_rate == 20.0
    assert (ros.world_frame, ros.base_frame, ros.camera_frame) == \
        ("world", "base_link_gt", "left_cam")
    rgb = config.from_mapping(RgbCameraParams, data["rgb_camera"], "sim.yaml:rgb_camera")
    assert rgb.camera_params(cam) == CameraParams()       # the seg camera's size and mount
    with pytest.raises(config.ConfigError):
        config.from_mapping(CameraParams, {"encoding": "mono8"})


def test_negative_step_is_an_error():
    with pytest.raises(ValueError):
        Simulator("cone_ahead").step(-0.1)


def test_rviz_config_shows_the_sim_topics(repo_root):
    import yaml
    with open(os.path.join(repo_root, "rviz", "tesse_sim.rviz")) as handle:
        cfg = yaml.safe_load(handle)
    displays = cfg["Visualization Manager"]["Displays"]
    topics = {d.get("Topic") or d.get("Marker Topic") or d.get("Image Topic") for d in displays}
    t = load_topics()
    assert {t.seg_cam_topic, t.odometry_topic, t.sim_markers_topic, t.gt_lane_topic,
            t.gt_cone_topic, t.cone_marker_topic} <= topics
    assert cfg["Visualization Manager"]["Global Options"]["Fixed Frame"] == RosParams().world_frame


def test_step_tolerates_float_noise_and_zero():
    sim = Simulator("cone_ahead")
    t = sim.time
    sim.step(0.0)
    sim.step(-1e-12)
    assert sim.time == t
