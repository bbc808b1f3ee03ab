"""Bring your own node (issue #23): parking.launch and line_follower.launch leave out any
of this package's nodes with one argument (``cone_detector:=false``, ``homography:=false``,
``line_finder:=false``, ``controller:=false``), the skeleton's ``homography_converter.launch``
is homography_node.launch, and the controller gets the camera's image topic (its watchdog
when no heartbeat exists). ``roslaunch --nodes`` / ``--dump-params``, offline, no master;
skipped when the workspace is not built."""
import os
import subprocess

import pytest
import yaml

from visual_servoing_tesse.control.params import controller_params
from visual_servoing_tesse.namespace import private_tree
from visual_servoing_tesse.namespace import CAMERA_KEYS
from visual_servoing_tesse.topics import SHARED_KEYS

from paths import REPO
SETUP = os.path.join(REPO, "catkin_ws", "devel", "setup.bash")

needs_ws = pytest.mark.skipif(not os.path.isfile(SETUP),
                              reason=f"catkin workspace not built ({SETUP}): make build")


def roslaunch(*args, ok=True):
    cmd = f"source {SETUP} && exec roslaunch " + " ".join(args)
    out = subprocess.run(["bash", "-c", cmd], capture_output=True, text=True, timeout=120)
    if ok:
        assert out.returncode == 0, out.stderr
    return out


def nodes(launch_file, *args):
    return set(roslaunch("--nodes", "visual_servoing_tesse", launch_file, *args).stdout.split())


def params(launch_file, *args):
    return yaml.safe_load(roslaunch("--dump-params", "visual_servoing_tesse", launch_file,
                                    *args).stdout)


PARKING = {"/tesse_sim", "/cone_detector", "/homography_node", "/parking_controller"}
LINE = {"/tesse_sim", "/line_finder", "/homography_node", "/parking_controller"}


@needs_ws
@pytest.mark.parametrize("launch_file, full, arg, gone", [
    ("parking.launch", PARKING, "cone_detector", "/cone_detector"),
    ("parking.launch", PARKING, "homography", "/homography_node"),
    ("parking.launch", PARKING, "controller", "/parking_controller"),
    ("line_follower.launch", LINE, "line_finder", "/line_finder"),
    ("line_follower.launch", LINE, "homography", "/homography_node"),
    ("line_follower.launch", LINE, "controller", "/parking_controller"),
])
def test_one_argument_leaves_one_node_out(launch_file, full, arg, gone):
    have = nodes(launch_file)
    assert full <= have, have
    without = nodes(launch_file, f"{arg}:=false")
    assert gone not in without
    assert (have - {gone}) - {"/drive_watchdog"} <= without, without
    if arg == "controller":
        return
    # the controller stays, and its params do not change with the swap
    assert params(launch_file, f"{arg}:=false")["/parking_controller/mode"] == \
        params(launch_file)["/parking_controller/mode"]


def test_only_where_it_applies():
    """parking.launch has no line finder, so no line_finder arg (roslaunch refuses an
    unused arg at launch time: a typo does not pass silently)."""
    import xml.etree.ElementTree as ET
    declared = {f: {a.get("name") for a in ET.parse(os.path.join(REPO, "launch", f)).getroot()
                    .findall("arg")} for f in ("parking.launch", "line_follower.launch")}
    assert {"cone_detector", "homography", "controller"} <= declared["parking.launch"]
    assert "line_finder" not in declared["parking.launch"]
    assert {"line_finder", "homography", "controller"} <= declared["line_follower.launch"]
    assert "cone_detector" not in declared["line_follower.launch"]


@needs_ws
@pytest.mark.parametrize("camera", ["seg", "rgb"])
def test_homography_converter_is_homography_node(camera):
    args = (f"camera:={camera}",)
    assert nodes("homography_converter.launch", *args) == nodes("homography_node.launch", *args)
    assert params("homography_converter.launch", *args) == \
        params("homography_node.launch", *args)


@needs_ws
@pytest.mark.parametrize("launch_file, camera, topic", [
    ("parking.launch", "seg", "/tesse/seg_cam/rgb/image_raw"),
    ("parking.launch", "rgb", "/tesse/left_cam/rgb/image_raw"),
    ("parking.launch", "zed", "/zed/zed_node/rgb/image_rect_color"),
    ("line_follower.launch", "rgb", "/tesse/left_cam/rgb/image_raw"),
    ("parking_controller.launch", None, "/tesse/seg_cam/rgb/image_raw"),
])
def test_the_controller_watches_the_launch_files_camera(launch_file, camera, topic):
    args = () if camera is None else (f"camera:={camera}",)
    ns = private_tree(params(launch_file, *args), "parking_controller")
    node = controller_params(ns, ignore=("enabled", "drive_watchdog")).node
    assert node.image_topic == topic
    assert node.topics.cone_topic == "/relative_cone"


def test_camera_file_keys_are_the_declared_ones():
    """Every camera file holds only ``namespace.CAMERA_KEYS`` (and topic names), which the
    perception nodes and the controller both accept."""
    for camera in ("seg", "rgb", "zed"):
        with open(os.path.join(REPO, "params", f"camera_{camera}.yaml")) as handle:
            data = yaml.safe_load(handle)
        assert set(data) - set(SHARED_KEYS) <= set(CAMERA_KEYS), camera
