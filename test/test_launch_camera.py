"""``camera:=seg|rgb|zed`` on the task launch files: every file parses with every camera and
its perception nodes get that camera's topics and detector mode (``roslaunch --dump-params``
and ``--nodes``, offline, no master). Skipped when the workspace is not built."""
import dataclasses
import os
import subprocess

import pytest
import yaml

from visual_servoing_tesse.namespace import private_tree
from visual_servoing_tesse.node_params import (ConeDetectorNodeParams, HomographyNodeParams,
                                               LineFinderNodeParams, read_node_params)

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")

#: launch file -> its perception nodes
TASKS = {"parking.launch": ("cone_detector", "homography_node"),
         "line_follower.launch": ("line_finder", "homography_node"),
         "cone_detector.launch": ("cone_detector",),
         "homography_node.launch": ("homography_node",),
         "line_finder.launch": ("line_finder",)}
#: camera -> (image topic, camera_info topic, cone detector mode)
CAMERAS = {"seg": ("/tesse/seg_cam/rgb/image_raw", "/tesse/seg_cam/camera_info", "seg"),
           "rgb": ("/tesse/left_cam/rgb/image_raw", "/tesse/left_cam/camera_info", "color"),
           "zed": ("/zed/zed_node/rgb/image_rect_color", "/zed/zed_node/rgb/camera_info",
                   "color")}

pytestmark = pytest.mark.skipif(not os.path.isfile(SETUP),
                                reason=f"catkin workspace not built ({SETUP}): make build")


def roslaunch(*args):
    cmd = f"source {SETUP} && exec roslaunch " + " ".join(args)
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def params(launch_file, *args):
    return yaml.safe_load(roslaunch("--dump-params", "visual_servoing_tesse", launch_file,
                                    *args))


def nodes(launch_file, *args):
    return set(roslaunch("--nodes", "visual_servoing_tesse", launch_file, *args).split())


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("launch_file", TASKS)
def test_camera_sets_the_perception_topics(launch_file, camera):
    image, info, mode = CAMERAS[camera]
    p = params(launch_file, f"camera:={camera}")
    for node in TASKS[launch_file]:
        typed = node_params_of(p, node)
        assert typed.camera_info_topic == info, node
        if node != "homography_node":
            assert typed.image_topic == image, node
    if "cone_detector" in TASKS[launch_file]:
        assert p["/cone_detector/detector_mode"] == mode
    started = nodes(launch_file, f"camera:={camera}")
    assert set(f"/{n}" for n in TASKS[launch_file]) <= started
    # the built-in simulator for seg and rgb; the real car (sim:=none) for the ZED
    assert ("/tesse_sim" in started) == (camera != "zed")
    assert not any(n.startswith("/bad_") for n in started)


def test_seg_is_the_default_and_unchanged():
    """No camera arg = camera:=seg = the course's topics and the seg detector."""
    p = params("parking.launch")
    assert p == params("parking.launch", "camera:=seg")
    assert node_params_of(p, "cone_detector").image_topic == "/tesse/seg_cam/rgb/image_raw"
    assert p["/cone_detector/detector_mode"] == "seg"
    assert p["/parking_controller/drive_topic"] == "/tesse/drive"
    # through the drive watchdog: the controller publishes its own topic, the watchdog drives
    assert p["/parking_controller/drive_watchdog"] is True
    assert p["/drive_watchdog/drive_topic"] == "/tesse/drive"


@pytest.mark.parametrize("launch_file", ["parking.launch", "line_follower.launch"])
def test_zed_drives_the_racecar(launch_file):
    p = params(launch_file, "camera:=zed")
    assert p["/parking_controller/drive_topic"] == "/vesc/ackermann_cmd_mux/input/navigation"
    assert p["/drive_watchdog/drive_topic"] == "/vesc/ackermann_cmd_mux/input/navigation"
    for node in TASKS[launch_file]:   # every perception node: the ZED's mount of robot.yaml
        assert p[f"/{node}/camera"] == "zed", node
        assert node_params_of(p, node).camera_mount.z < 0.5, node      # a 1/10 car
        assert params(launch_file)[f"/{node}/camera"] == "seg_cam", node
    p = params(launch_file, "camera:=zed", "drive_topic:=/my_car/drive")
    assert p["/parking_controller/drive_topic"] == "/my_car/drive"
    assert p["/drive_watchdog/drive_topic"] == "/my_car/drive"


def refused(*args):
    """The last line roslaunch prints when it refuses a launch (exit code 1, no traceback)."""
    cmd = f"source {SETUP} && exec roslaunch --nodes visual_servoing_tesse " + " ".join(args)
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    assert out.returncode == 1, out.stdout + out.stderr
    assert "Traceback" not in out.stdout + out.stderr, out.stderr
    return out.stderr.strip().splitlines()[-1]


def test_zed_with_a_simulator_fails_clearly():
    assert refused("parking.launch", "camera:=zed", "sim:=builtin") == (
        "launch argument sim:=builtin is not one of: none (camera:=zed is the real racecar)")
    assert refused("cone_detector.launch", "camera:=mono") == (
        "launch argument camera:=mono is not one of: seg, rgb, zed")


def test_camera_file_overrides(tmp_path):
    """camera_file:= points the nodes at a measured copy of the ZED file; its ``robot:``
    section overrides robot.yaml's mount key by key (loaded after it, as rosparam does)."""
    mine = tmp_path / "my_zed.yaml"
    data = yaml.safe_load(open(os.path.join(REPO, "params", "camera_zed.yaml")))
    data["robot"] = {"cameras": {"zed": {"z": 0.21}}}
    mine.write_text(yaml.safe_dump(data))
    p = params("homography_node.launch", "camera:=zed", f"camera_file:={mine}")
    assert p["/homography_node/robot/cameras/zed/z"] == 0.21
    shipped = params("homography_node.launch", "camera:=zed")
    assert node_params_of(p, "homography_node").camera_mount == dataclasses.replace(
        node_params_of(shipped, "homography_node").camera_mount, z=0.21)


#: node name -> its params class
PARAMS_CLASS = {"cone_detector": ConeDetectorNodeParams, "homography_node": HomographyNodeParams,
                "line_finder": LineFinderNodeParams}


def node_params_of(dumped, node):
    """The node's typed params from ``roslaunch --dump-params``."""
    return read_node_params(PARAMS_CLASS[node], private_tree(dumped, node), where=f"/{node}/")


#: camera:= -> the robot.yaml camera whose mount the dashboard uses
MOUNTS = {"seg": "seg_cam", "rgb": "left_cam", "zed": "zed"}


@pytest.mark.parametrize("camera", CAMERAS)
@pytest.mark.parametrize("launch_file", ["parking.launch", "line_follower.launch"])
def test_the_dashboard_follows_the_camera(launch_file, camera):
    """dashboard:=true gets the camera's raw topics (its fallback when no preview is
    published) and the name of its mount, with the robot description to look it up."""
    image, info, _ = CAMERAS[camera]
    p = params(launch_file, f"camera:={camera}", "dashboard:=true")
    which = p["/dashboard/camera_topics"]       # the camera file's: seg_cam or rgb_cam keys
    assert p[f"/dashboard/{which}_topic"] == image
    assert p[f"/dashboard/{which}_info_topic"] == info
    assert p["/dashboard/camera"] == MOUNTS[camera]
    assert isinstance(p[f"/dashboard/robot/cameras/{MOUNTS[camera]}/z"], float)


#: launch file -> every node that gets ~robot (the simulator's included when it is built in)
ROBOT_NODES = {"parking.launch": ("tesse_sim", "cone_detector", "homography_node",
                                  "parking_controller"),
               "line_follower.launch": ("tesse_sim", "line_finder", "homography_node",
                                        "parking_controller"),
               "cone_detector.launch": ("tesse_sim", "cone_detector"),
               "homography_node.launch": ("tesse_sim", "homography_node"),
               "line_finder.launch": ("tesse_sim", "line_finder"),
               "sim.launch": ("tesse_sim",), "parking_controller.launch": ("parking_controller",),
               "dashboard.launch": ("dashboard",)}


@pytest.mark.parametrize("launch_file", ROBOT_NODES)
def test_robot_file_reaches_every_node(launch_file, tmp_path):
    """robot_file:= (your own car, docs/real_racecar.md) replaces params/robot.yaml in every
    node the launch file starts, through its includes."""
    with open(os.path.join(REPO, "params", "robot.yaml")) as fh:
        shipped = yaml.safe_load(fh)
    bumper = shipped["vehicle"]["bumper_offset"]
    shipped["vehicle"]["bumper_offset"] = 0.27
    mine = tmp_path / "my_robot.yaml"
    mine.write_text(yaml.safe_dump(shipped))
    extra = ("dashboard:=true",) if launch_file in ("parking.launch",
                                                   "line_follower.launch") else ()
    p = params(launch_file, f"robot_file:={mine}", *extra)
    for node in ROBOT_NODES[launch_file] + (("dashboard",) if extra else ()):
        assert p[f"/{node}/robot/vehicle/bumper_offset"] == 0.27, node
    default = params(launch_file)
    for node in ROBOT_NODES[launch_file]:
        assert default[f"/{node}/robot/vehicle/bumper_offset"] == bumper, node


@pytest.mark.parametrize("launch_file, args", [
    ("parking.launch", ()), ("line_follower.launch", ()), ("parking.launch", ("camera:=zed",)),
    ("parking_controller.launch", ()), ("parking_controller.launch", ("mode:=line_follow",))])
def test_every_controller_drives_through_the_watchdog(launch_file, args):
    """Wherever the controller is launched, drive_watchdog sits between it and the car:
    the controller publishes what the watchdog subscribes, the watchdog the vehicle's topic,
    with the robot's command_hold as its timeout; both respawn."""
    from visual_servoing_tesse.control.drive_gate import watchdog_setup
    from visual_servoing_tesse.control.params import controller_params
    from visual_servoing_tesse.robot import default_robot
    assert {"/parking_controller", "/drive_watchdog"} <= nodes(launch_file, *args)
    p = params(launch_file, *args)
    ctrl = controller_params(private_tree(p, "parking_controller"), ignore=("enabled",)).node
    wd = watchdog_setup(private_tree(p, "drive_watchdog"))
    assert ctrl.command_topic == wd.input_topic != ctrl.topics.drive_topic
    assert wd.output_topic == ctrl.topics.drive_topic
    assert wd.timeout == default_robot().safety.command_hold
    with open(os.path.join(REPO, "launch", "parking_controller.launch")) as handle:
        text = handle.read()
    for node in ("drive_watchdog", "parking_controller"):
        block = text[text.index(f'name="{node}"'):]
        assert 'respawn="true"' in block[:block.index(">")], node
