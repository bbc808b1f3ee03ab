"""The dashboard's state model (named fields -> the page's JSON), the overlay's choice of
what to draw on a frame, and its params (no ROS)."""
import math
import os

import numpy as np
import pytest

from paths import REPO
from visual_servoing_tesse.config import ConfigError, load_yaml
from visual_servoing_tesse.dashboard import overlay as ovl
from visual_servoing_tesse.dashboard.params import read_dashboard
from visual_servoing_tesse.dashboard.state import (CONE_SHOWN_FOR, DRIVE_SHOWN_FOR, CarPose,
                                                   ControllerStatus, PageStatus, Scene,
                                                   TeleopStatus, state_json)
from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography
from visual_servoing_tesse.teleop import YIELD_TO, TeleopParams, read_terminal_teleop
from visual_servoing_tesse.topics import load_topics

MOUNT = CameraMount(0.5, 0.0, 1.2)
CAMERA = PinholeCamera.from_fov(720, 480, math.radians(60), MOUNT)
STATUS = PageStatus(
    wall=100.0, ros_time=12.5, pages=1, viewers=0,
    controller=ControllerStatus(running=False, node="/parking_controller", paused=True,
                                started_here=False, mode="parking", params=True),
    teleop=TeleopStatus(active=True, speed=0.5, steer=-0.1, paused_by=None))


def push(scene, now, **kw):
    return state_json(scene.snapshot(now), STATUS, now, **kw)


def test_named_fields_become_the_pages_json():
    scene = Scene(box_window=1.0)
    scene.set_pose(CarPose(1.0, 2.0, math.pi / 2), now=10.0)
    scene.set_cone((3.0, 0.5), now=10.0)            # 3 m ahead, 0.5 m left: world (0.5, 5)
    scene.set_cone_truth((2.0, 0.0))
    scene.set_drive(1.5, float("nan"), "/parking_controller", now=10.0)
    scene.set_phase("approach")
    scene.set_rtf(0.98)
    scene.set_lane_truth([(0.123, 4.567), (1.0, 2.0)])
    out = push(scene, 10.5, car={"front": 2.0, "rear": 2.0, "half_width": 0.9},
               default_series=["/parking_error/x_error"], samples={"a/b": [[1.0, 2.0]]})
    np.testing.assert_allclose(out["pose"], [1.0, 2.0, math.pi / 2])
    np.testing.assert_allclose(out["cone_est"], [0.5, 5.0], atol=1e-12)
    np.testing.assert_allclose(out["cone_gt"], [1.0, 4.0], atol=1e-12)
    assert out["drive"] == {"speed": 1.5, "steer": None, "from": "/parking_controller"}
    assert out["phase"] == "approach" and out["rtf"] == 0.98
    assert out["trail"] == [(1.0, 2.0)]
    assert out["lane_gt"] == [(0.12, 4.57), (1.0, 2.0)]
    assert out["controller"] == {"running": False, "node": "/parking_controller",
                                 "paused": True, "started_here": False, "mode": "parking",
                                 "params": True}
    assert out["teleop"] == {"active": True, "speed": 0.5, "steer": -0.1, "paused_by": None}
    assert (out["wall"], out["ros_time"], out["pages"], out["viewers"]) == (100.0, 12.5, 1, 0)
    assert out["car"]["half_width"] == 0.9 and out["default_series"] == ["/parking_error/x_error"]
    assert out["samples"] == {"a/b": [[1.0, 2.0]]}
    assert out["lane_est"] is None, "no camera adopted yet"
    # a partial push leaves out what rarely changes; stale values go
    later = push(scene, 10.0 + max(CONE_SHOWN_FOR, DRIVE_SHOWN_FOR) + 0.1, full=False)
    assert later["lane_gt"] is None and later["car"] is None and later["default_series"] is None
    assert later["cone_est"] is None and later["drive"] is None
    assert later["cone_gt"] is not None and later["pose"] is not None


def test_no_pose_no_world_points_and_nan_is_null():
    scene = Scene(box_window=1.0)
    scene.set_cone((3.0, 0.5), now=1.0)
    scene.set_cone_truth((2.0, 0.0))
    scene.set_cone((float("nan"), 0.0), now=1.0)     # dropped: the last finite one stays
    out = push(scene, 1.0)
    assert out["cone_est"] is None and out["cone_gt"] is None and out["pose"] is None
    assert scene.snapshot(1.0).cone.base == (3.0, 0.5)
    scene.set_pose(CarPose(float("inf"), 0.0, 0.0), now=2.0)
    assert push(scene, 2.0)["pose"] == [None, 0.0, 0.0]


def test_trail_takes_a_point_each_quarter_second():
    scene = Scene(box_window=1.0)
    for i in range(11):                               # 10 Hz odometry for 1 s
        scene.set_pose(CarPose(0.1234567 * i, 0.0, 0.0), now=0.1 * i)
    trail = push(scene, 1.0)["trail"]
    assert [x for x, _ in trail] == [0.0, 0.37, 0.741, 1.111]   # every third (> 0.25 s), rounded


def test_a_box_hides_the_pixel_for_the_homography_window():
    scene = Scene(box_window=1.0)
    scene.set_cone_box(5.0, (10, 20, 30, 60), (20.0, 60.0), now=5.0)
    scene.set_cone_pixel(5.5, (99.0, 99.0), now=5.5)          # same cone, other connection
    assert scene.snapshot(5.5).sighting.box == (10, 20, 30, 60)
    scene.set_cone_pixel(6.2, (21.0, 61.0), now=6.2)          # no box for 1.2 s: the pixel
    s = scene.snapshot(6.2).sighting
    assert s.box is None and s.ground_px == (21.0, 61.0) and s.stamp == 6.2
    bare = Scene(box_window=0.0)                              # 0: only a connection counts
    bare.set_cone_box(5.0, (10, 20, 30, 60), (20.0, 60.0), now=5.0)
    bare.set_cone_pixel(5.1, (21.0, 61.0), now=5.1)
    assert bare.snapshot(5.1).sighting.box is None


def test_lane_estimate_is_the_lane_on_the_ground_in_the_world():
    scene = Scene(box_window=1.0)
    scene.set_homography(GroundHomography(CAMERA))
    scene.set_pose(CarPose(10.0, -1.0, 0.0), now=0.0)
    p0, p1 = ovl.target_pixel(CAMERA, (5.0, 1.0)), ovl.target_pixel(CAMERA, (12.0, 1.0))
    m = (p1[1] - p0[1]) / (p1[0] - p0[0])
    scene.set_lane(0.0, m, p0[1] - m * p0[0], now=0.0)
    np.testing.assert_allclose(push(scene, 0.5)["lane_est"], [[13.0, 0.0], [30.0, 0.0]],
                               atol=1e-6)
    assert push(scene, 1.5)["lane_est"] is None, "a lane line a second old is not shown"


def test_frame_overlay_draws_what_belongs_to_that_frame():
    scene = Scene(box_window=1.0)
    scene.set_homography(GroundHomography(CAMERA))
    scene.set_cone_box(7.0, (300, 200, 340, 300), (320.0, 300.0), now=50.0)
    scene.set_cone((8.0, 0.0), now=50.0)
    small = np.zeros((240, 360, 3), np.uint8)                 # a half-size preview
    drawn = ovl.draw_frame(small, (720, 480), 7.1, 50.2, scene.snapshot(50.2))
    assert tuple(drawn[100, 160]) == ovl.RED                  # the box, halved
    assert (drawn == ovl.YELLOW).all(axis=2).any(), "the target of a fresh cone"
    other = ovl.draw_frame(small, (720, 480), 7.5, 50.2, scene.snapshot(50.2))
    assert not (other == ovl.RED).all(axis=2).any(), "a box 0.5 s off the frame's stamp"
    wrong = ovl.draw_frame(small, (640, 480), 7.1, 50.2, scene.snapshot(50.2))
    assert not (wrong == ovl.YELLOW).all(axis=2).any(), "no target from another camera size"


def namespace(**extra):
    """The dashboard's namespace as dashboard.launch loads it."""
    ns = {"host": "127.0.0.1", "port": 0, "fps": 10, "scale": 0.5,
          "controller_mode": "parking", "controller_speed": 2.0,
          "robot": load_yaml(os.path.join(REPO, "params", "robot.yaml")),
          "homography": load_yaml(os.path.join(REPO, "params", "homography.yaml"))}
    for name in ("params_tesse.yaml", "topics.yaml", "camera_seg.yaml"):
        ns.update(load_yaml(os.path.join(REPO, "params", name)))
    ns.update(extra)
    return ns


def test_params_typed_with_the_homography_window_and_teleop_defaults():
    topics = load_topics()
    cfg = read_dashboard(namespace(), topics, where="/dashboard/")
    assert cfg.p.port == 0 and cfg.p.jpeg_quality == 70 and cfg.p.nice == 10
    assert cfg.box_window == load_yaml(os.path.join(REPO, "params",
                                                    "homography.yaml"))["box_preferred_for"]
    assert cfg.teleop == TeleopParams()
    assert cfg.image_topic == topics.seg_cam_topic
    assert cfg.preview_topic == topics.cone_preview_topic
    assert cfg.mount == cfg.p.robot.camera("seg_cam")
    cfg = read_dashboard(namespace(homography={"box_preferred_for": 2.5, "max_age": 0.5},
                                   teleop={"speed_step": 0.25, "rate": 10},
                                   camera_mount={"x": 1.0, "y": 0.0, "z": 1.5},
                                   controller_mode="line_follow", camera_topics="rgb_cam"),
                         topics)
    assert cfg.box_window == 2.5 and cfg.teleop.speed_step == 0.25 and cfg.teleop.rate == 10.0
    assert cfg.mount == CameraMount(1.0, 0.0, 1.5)
    assert cfg.preview_topic == topics.lane_preview_topic
    assert cfg.image_topic == topics.rgb_cam_topic
    assert read_dashboard({"robot": namespace()["robot"]}, topics).box_window == 1.0


@pytest.mark.parametrize("extra, message", [
    ({"prot": 8080}, "unknown parameter"),
    ({"port": 70000}, "'port'"),
    ({"fps": 0.1}, "'fps'"),
    ({"controller_mode": "race"}, "controller_mode"),
    ({"camera_topics": "depth"}, "camera_topics"),
    ({"camera": "nose_cam"}, "/dashboard/camera"),
    ({"teleop": {"speed_stp": 0.5}}, "/dashboard/teleop"),
    ({"homography": {"box_preferred_for": -1.0}}, "/dashboard/homography"),
])
def test_params_fail_naming_the_key(extra, message):
    with pytest.raises(ConfigError, match=message):
        read_dashboard(namespace(**extra), load_topics(), where="/dashboard/")


def test_terminal_teleop_reads_one_namespace_into_two_parts():
    ns = {"drive_topic": "/tesse/drive", "speed_step": 0.3, "rate": 50,
          "scan_topic": "/tesse/front_lidar/scan"}       # params_tesse.yaml's: ignored
    node, steps = read_terminal_teleop(ns)
    assert node.drive_topic == "/tesse/drive" and node.yield_to == list(YIELD_TO)
    assert steps == TeleopParams(speed_step=0.3, rate=50.0)
    with pytest.raises(ConfigError, match="unknown parameter"):
        read_terminal_teleop({**ns, "max_sped": 3.0})
    with pytest.raises(ConfigError, match="rate"):
        read_terminal_teleop({**ns, "rate": 0.0})
    with pytest.raises(ConfigError, match="yield_to"):
        read_terminal_teleop({**ns, "yield_to": "/parking_controller"})
    with pytest.raises(ConfigError, match="drive_topic"):
        read_terminal_teleop({"speed_step": 0.3})
