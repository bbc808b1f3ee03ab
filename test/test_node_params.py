"""The perception nodes' parameter files parse into their typed params; typos fail loudly."""
import os

import pytest

from visual_servoing_tesse.config import PARAMS_DIR, ConfigError
from visual_servoing_tesse.geometry.camera import CameraMount
from visual_servoing_tesse.namespace import launch_namespace
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.vision.cone import ConeDetectorParams
from visual_servoing_tesse.vision.lane import LaneFinderParams
from visual_servoing_tesse.node_params import (ConeDetectorNodeParams,
                                                      HomographyNodeParams,
                                                      LineFinderNodeParams, read_node_params)

NODES = [(ConeDetectorNodeParams, "cone_detector.yaml"),
         (HomographyNodeParams, "homography.yaml"),
         (LineFinderNodeParams, "line_finder.yaml")]


def private_namespace(yaml_name):
    """What the launch files load into ~ (``namespace.launch_namespace``), with a csv_path."""
    return launch_namespace(yaml_name, params_dir=PARAMS_DIR,
                            csv_path=os.path.join(PARAMS_DIR, "tesse_labels.csv"))


def with_mount(ns, mount):
    """``ns`` with another seg camera mount in its ~robot."""
    return {**ns, "robot": {**ns["robot"], "cameras": {"seg_cam": mount}}}


@pytest.mark.parametrize("cls,yaml_name", NODES)
def test_shipped_params_parse(cls, yaml_name):
    p = read_node_params(cls, private_namespace(yaml_name))
    if hasattr(p, "detector"):
        assert isinstance(p.detector, ConeDetectorParams)
    if hasattr(p, "finder"):
        assert isinstance(p.finder, LaneFinderParams)
    if hasattr(p, "camera_mount"):
        assert p.camera_mount == CameraMount(1.50, 0.05, 1.03)       # robot.yaml's seg_cam
        assert p.camera_mount == default_robot().camera()


def test_lookahead_matches_between_nodes():
    hom = read_node_params(HomographyNodeParams, private_namespace("homography.yaml"))
    line = read_node_params(LineFinderNodeParams, private_namespace("line_finder.yaml"))
    assert line.finder.tangent_at_m == hom.lookahead_distance
    assert line.camera_mount == hom.camera_mount
    assert hom.cone_prior == default_robot().cone


@pytest.mark.parametrize("cls,yaml_name", NODES)
def test_the_robot_is_required_and_its_camera_named(cls, yaml_name):
    ns = private_namespace(yaml_name)
    missing = {k: v for k, v in ns.items() if k != "robot"}
    with pytest.raises(ConfigError, match="robot: missing.*robot.yaml"):
        read_node_params(cls, missing)
    with pytest.raises(ConfigError, match="no camera 'front_cam'.*seg_cam"):
        read_node_params(cls, {**ns, "camera": "front_cam"})
    assert read_node_params(cls, {**ns, "camera": "zed"}).camera_mount.z < 0.5
    with pytest.raises(ConfigError, match="robot/cone.*r_top"):
        read_node_params(cls, {**ns, "robot": {**ns["robot"], "cone": {
            "height": 0.7, "r_base": 0.1, "r_top": 0.2}}})


@pytest.mark.parametrize("cls,yaml_name", NODES)
def test_typos_and_missing_keys_fail(cls, yaml_name):
    ns = private_namespace(yaml_name)
    with pytest.raises(ConfigError, match="lookahed"):
        read_node_params(cls, {**ns, "lookahed_distance": 5.0})
    if "detector" in ns or "finder" in ns:
        section = "detector" if "detector" in ns else "finder"
        with pytest.raises(ConfigError, match="colour"):
            read_node_params(cls, {**ns, section: {**ns[section], "colour": 1}})
    if "robot" in ns:
        with pytest.raises(ConfigError, match="colour"):
            read_node_params(cls, with_mount(ns, {**ns["robot"]["cameras"]["seg_cam"],
                                                  "colour": 1}))
    missing = dict(ns)
    del missing["seg_cam_topic" if "seg_cam_topic" in cls.__annotations__ else "lane_line_topic"]
    with pytest.raises(ConfigError, match="missing"):
        read_node_params(cls, missing)


@pytest.mark.parametrize("mount,needle", [
    ({"x": 1.5, "y": 0.05, "z": -1.03}, "'z' = -1.03"),
    ({"x": "far", "y": 0.05, "z": 1.03}, "'x' must be float"),
])
def test_absurd_camera_mount_fails_naming_the_key(mount, needle):
    """(A camera below the cone's top is no error: the cone's size is learned.)"""
    ns = with_mount(private_namespace("homography.yaml"), mount)
    with pytest.raises(ConfigError, match=needle) as info:
        read_node_params(HomographyNodeParams, ns, where="/homography_node/")
    assert "/homography_node/" in str(info.value)


def test_negative_distance_and_non_mapping_section_fail():
    ns = private_namespace("homography.yaml")
    with pytest.raises(ConfigError, match="lookahead_distance"):
        read_node_params(HomographyNodeParams, {**ns, "lookahead_distance": -6.0})
    ns = private_namespace("cone_detector.yaml")
    with pytest.raises(ConfigError, match="detector: expected a mapping"):
        read_node_params(ConeDetectorNodeParams, {**ns, "detector": 0})


def test_a_camera_below_the_cone_top_is_accepted():
    ns = with_mount(private_namespace("homography.yaml"), {"x": 1.5, "y": 0.05, "z": 0.5})
    assert read_node_params(HomographyNodeParams, ns).camera_mount.z == 0.5


def test_line_finder_lane_mask_and_paint_section():
    ns = private_namespace("line_finder.yaml")
    p = read_node_params(LineFinderNodeParams, ns)
    assert p.lane_mask == "label" and p.paint.max_width_m == pytest.approx(0.42)
    p = read_node_params(LineFinderNodeParams, {**ns, "lane_mask": "paint",
                                                "paint": {"near_m": 0.0}})
    assert p.lane_mask == "paint" and p.paint.near_m == 0.0 and p.paint.corridor_m == 1.2
    with pytest.raises(ConfigError, match="lane_mask must be one of"):
        read_node_params(LineFinderNodeParams, {**ns, "lane_mask": "rgb"}, where="/lf/")
    with pytest.raises(ConfigError, match="paint: unknown parameter"):
        read_node_params(LineFinderNodeParams, {**ns, "paint": {"max_widht_m": 0.3}})
    with pytest.raises(ConfigError, match="min_width_m"):
        read_node_params(LineFinderNodeParams, {**ns, "paint": {"min_width_m": 0.5,
                                                                "max_width_m": 0.4}})
    with pytest.raises(ConfigError, match="yellow_hue_lo_deg"):
        read_node_params(LineFinderNodeParams, {**ns, "paint": {"yellow_hue_lo_deg": 80.0}})
