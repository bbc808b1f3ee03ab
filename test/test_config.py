"""Typed parameter loading: missing, unknown, mistyped and out-of-range keys fail loudly."""
import dataclasses
import os

import pytest

from visual_servoing_tesse import config, node_params, topics
from visual_servoing_tesse.config import ConfigError, from_mapping, load_params, load_yaml
from visual_servoing_tesse.namespace import launch_namespace
from visual_servoing_tesse.robot import ROBOT_YAML, default_robot, load_robot, robot_from_mapping
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams
from visual_servoing_tesse.sim.simulator import RosParams, SimParams
from visual_servoing_tesse.sim.vehicle import VehicleSimParams
from visual_servoing_tesse.vision.cone import ConeDetectorParams
from visual_servoing_tesse.vision.cone_rgb import ColorConeParams
from visual_servoing_tesse.vision.lane import LaneFinderParams
from visual_servoing_tesse.vision.paint import PaintMaskParams


@dataclasses.dataclass(frozen=True)
class Demo:
    wheelbase: float = config.field(lo=0.1, hi=10.0, unit="m")
    name: str = "car"
    count: int = config.field(3, lo=0)
    enabled: bool = True


def test_defaults_and_coercion():
    d = from_mapping(Demo, {"wheelbase": 3})
    assert d == Demo(wheelbase=3.0, name="car", count=3, enabled=True)
    assert isinstance(d.wheelbase, float)


def test_missing_key_is_named():
    with pytest.raises(ConfigError, match="missing required parameter 'wheelbase'"):
        from_mapping(Demo, {}, where="params/x.yaml")


def test_misspelled_key_is_named_with_known_keys():
    with pytest.raises(ConfigError, match=r"unknown parameter\(s\) \['wheelbse'\].*wheelbase"):
        from_mapping(Demo, {"wheelbase": 2.7, "wheelbse": 2.7})


@pytest.mark.parametrize("data,needle", [
    ({"wheelbase": 0.0}, "outside"),
    ({"wheelbase": -2.7}, "outside"),
    ({"wheelbase": float("nan")}, "finite"),
    ({"wheelbase": "long"}, "must be float"),
    ({"wheelbase": 2.7, "count": 2.5}, "must be int"),
    ({"wheelbase": 2.7, "enabled": "yes"}, "must be bool"),
    ({"wheelbase": 2.7, "name": 5}, "must be str"),
])
def test_bad_values(data, needle):
    with pytest.raises(ConfigError, match=needle):
        from_mapping(Demo, data)


def test_ignore_lets_shared_namespace_keys_through():
    d = from_mapping(Demo, {"wheelbase": 1.0, "drive_topic": "/x"}, ignore=("drive_topic",))
    assert d.wheelbase == 1.0


def test_yaml_files(tmp_path):
    good = tmp_path / "good.yaml"
    good.write_text("car:\n  wheelbase: 2.7  # [m]\n  count: 1\n")
    assert load_params(Demo, str(good), section="car").count == 1
    with pytest.raises(ConfigError, match="missing section 'truck'"):
        load_params(Demo, str(good), section="truck")
    bad = tmp_path / "bad.yaml"
    bad.write_text("car: [1, 2\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_yaml(str(bad))
    with pytest.raises(ConfigError, match="not found"):
        load_yaml(str(tmp_path / "nope.yaml"))
    lst = tmp_path / "list.yaml"
    lst.write_text("- 1\n")
    with pytest.raises(ConfigError, match="must hold a mapping"):
        load_yaml(str(lst))


def test_course_params_file_has_the_keys_the_nodes_read():
    """params_tesse.yaml (the course's nine keys, the depth camera's included; also at the
    package root, as in the skeleton) and topics.yaml hold exactly the shared keys
    node_params lets through, and the line finder (the one node using all the course's)
    reads its topics and lane label from them."""
    path = os.path.join(config.PARAMS_DIR, "params_tesse.yaml")
    course = load_yaml(path)
    assert set(course) == set(topics.COURSE_KEYS) and len(course) == 9
    assert course["depth_cam_topic"] == "/tesse/depth_cam/mono/image_raw"
    # findable where the course's skeleton has it: the package root
    root = os.path.join(os.path.dirname(config.PARAMS_DIR), "params_tesse.yaml")
    assert load_yaml(root) == course
    own = load_yaml(topics.TOPICS_YAML)
    assert set(own) == set(topics.TOPIC_KEYS)
    assert set(course) | set(own) == set(node_params.COMMON_KEYS) - {"csv_path"}
    assert course["seg_cam_topic"] == "/tesse/seg_cam/rgb/image_raw"
    assert course["drive_topic"] == "/tesse/drive"
    private = launch_namespace("line_finder.yaml", params_dir=config.PARAMS_DIR,
                               csv_path="labels.csv")
    p = node_params.read_node_params(node_params.LineFinderNodeParams, private)
    assert p.lane_semantic_label == "Decal_Road_Border_left(Clone)"
    assert (p.topics.seg_cam_topic, p.topics.lane_line_topic) == \
        (course["seg_cam_topic"], "/lane_line")


#: YAML file (section) -> the dataclass declaring its keys' defaults and bounds.
DEFAULTS_DECLARED_IN = [
    ("cone_detector.yaml", None, node_params.ConeDetectorNodeParams),
    ("cone_detector.yaml", "detector", ConeDetectorParams),
    ("cone_detector.yaml", "color_detector", ColorConeParams),
    ("homography.yaml", None, node_params.HomographyNodeParams),
    ("line_finder.yaml", None, node_params.LineFinderNodeParams),
    ("line_finder.yaml", "finder", LaneFinderParams),
    ("line_finder.yaml", "paint", PaintMaskParams),
    ("sim.yaml", "sim", SimParams),
    ("sim.yaml", "camera", CameraParams),
    ("sim.yaml", "rgb_camera", RgbCameraParams),
    ("sim.yaml", "vehicle", VehicleSimParams),
    ("sim.yaml", "ros", RosParams),
]


@pytest.mark.parametrize("name, section, cls", DEFAULTS_DECLARED_IN,
                         ids=[f"{n}:{s or '-'}" for n, s, _ in DEFAULTS_DECLARED_IN])
def test_yaml_values_are_the_declared_defaults(name, section, cls):
    """These files list every key with its field's default: the dataclass is where a
    default is declared, and this keeps the YAML copy from drifting away from it."""
    data = load_yaml(os.path.join(config.PARAMS_DIR, name))
    if section is not None:
        data = data[section]
    fields = {f.name: f for f in dataclasses.fields(cls)}
    for key, value in data.items():
        if isinstance(value, dict):
            continue                          # a nested section: its own row
        assert key in fields, f"{name}: {key} is no field of {cls.__name__}"
        default = fields[key].default
        assert default is not dataclasses.MISSING, f"{name}: {key} has no default"
        assert value == default, f"{name}: {key} = {value!r}, {cls.__name__} says {default!r}"
    missing = [k for k, f in fields.items()
               if f.default is not dataclasses.MISSING and f.default is not None
               and k not in data]
    assert not missing, f"{name}: keys left to their default: {missing}"


def test_robot_yaml_is_the_one_robot_description():
    """params/robot.yaml: every key required, read once into the shared dataclasses."""
    robot = load_robot()
    assert robot is default_robot() and load_robot(ROBOT_YAML) is robot
    data = load_yaml(ROBOT_YAML)
    assert robot_from_mapping(data) == robot
    assert set(robot.cameras) == {"seg_cam", "left_cam", "zed"}
    assert robot.camera("left_cam") == robot.camera("seg_cam")     # TESSE's RGB: same mount
    assert robot.camera("zed").z < 0.5                              # the 1/10 racecar's ZED
    assert robot.cone.r_top <= robot.cone.r_base < robot.vehicle.half_width
    for section in ("vehicle", "cone"):
        for key in data[section]:
            short = {**data, section: {k: v for k, v in data[section].items() if k != key}}
            with pytest.raises(ConfigError, match=f"missing required parameter '{key}'"):
                robot_from_mapping(short)
    with pytest.raises(ConfigError, match="unknown.*'wheel_base'"):
        robot_from_mapping({**data, "vehicle": {**data["vehicle"], "wheel_base": 2.7}})
    with pytest.raises(ConfigError, match="missing \\['cone'\\]"):
        robot_from_mapping({k: v for k, v in data.items() if k != "cone"})
    with pytest.raises(ConfigError, match="cameras/seg_cam.*'z'"):
        robot_from_mapping({**data, "cameras": {"seg_cam": {"x": 1.5, "y": 0.0, "z": -1.0}}})


def test_the_robots_facts_live_only_in_robot_yaml():
    """No other params file repeats the car's geometry, the camera mount or the cone."""
    facts = {"wheelbase", "cg_to_rear", "max_steer", "bumper_offset", "half_width",
             "cone_height", "cone_r_base", "cone_r_top", "cone_radius", "camera_mount",
             "mount_x", "mount_y", "mount_z", "steer_rate", "max_steer_rate"}
    for name in sorted(os.listdir(config.PARAMS_DIR)):
        if not name.endswith(".yaml") or name == "robot.yaml":
            continue
        data = load_yaml(os.path.join(config.PARAMS_DIR, name))
        keys = set(data) | {k for v in data.values() if isinstance(v, dict) for k in v}
        sim_cone = {"cone_height", "cone_r_base", "cone_r_top"} if name == "sim.yaml" else set()
        assert not (keys & facts) - sim_cone, f"{name} repeats {sorted(keys & facts)}"
    sim = load_yaml(os.path.join(config.PARAMS_DIR, "sim.yaml"))["sim"]
    assert {sim[k] for k in ("cone_height", "cone_r_base", "cone_r_top")} == {-1.0}
