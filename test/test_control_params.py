"""Controller parameters: YAML -> typed objects, loud failures, and the dynamic_reconfigure cfg."""
import dataclasses
import importlib.util
import math
import os
import subprocess
import sys

import pytest

from visual_servoing_tesse.config import PARAMS_DIR, ConfigError, load_yaml
from visual_servoing_tesse.control.params import (FROM_ROBOT, LINE_FOLLOWER_YAML, PARKING_YAML,
                                                  controller_params, load_controller_params)
from visual_servoing_tesse.namespace import launch_namespace
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.topics import load_topics

from paths import REPO as ROOT


def test_yaml_files_load():
    p = load_controller_params()
    assert p.node.mode == "parking"
    robot = default_robot()
    assert p.vehicle == robot.vehicle and p.safety.cone_radius == robot.cone.r_base
    assert p.target_distance == pytest.approx(robot.vehicle.bumper_offset + 0.53)
    lf = load_controller_params(PARKING_YAML, LINE_FOLLOWER_YAML)
    assert lf.node.mode == "line_follow"


def test_unknown_missing_and_out_of_range_keys_fail():
    # the node's namespace: params_tesse.yaml, topics.yaml and parking.yaml flat, robot.yaml
    # in ~robot
    data = launch_namespace("parking.yaml", params_dir=PARAMS_DIR)
    p = controller_params(data)
    assert p.node.topics == load_topics()
    assert dataclasses.replace(p, node=dataclasses.replace(p.node, topics=None)) == \
        load_controller_params()
    with pytest.raises(ConfigError, match="unknown"):
        controller_params({**data, "k_sped": 1.0})
    missing = dict(data)
    del missing["k_speed"]
    with pytest.raises(ConfigError, match="k_speed"):
        controller_params(missing)
    with pytest.raises(ConfigError, match="outside"):
        controller_params({**data, "max_speed": -1.0})
    with pytest.raises(ConfigError, match="mode"):
        controller_params({**data, "mode": "drift"})
    # the robot: required, and its facts are not parking.yaml's
    with pytest.raises(ConfigError, match="missing 'robot'"):
        controller_params(load_yaml(PARKING_YAML))
    with pytest.raises(ConfigError, match=r"robot/vehicle.*missing required parameter 'wheelbase'"):
        controller_params({**data, "robot": {**data["robot"], "vehicle": {
            k: v for k, v in data["robot"]["vehicle"].items() if k != "wheelbase"}}})
    with pytest.raises(ConfigError, match="bumper_offset.*robot.yaml"):
        controller_params({**data, "bumper_offset": 2.0})
    assert not FROM_ROBOT & set(load_yaml(PARKING_YAML))


def test_replace_validates():
    p = load_controller_params()
    assert p.replace(k_speed=2.0).parking.k_speed == 2.0
    with pytest.raises(ConfigError):
        p.replace(no_such_key=1)
    assert controller_params(p.as_flat(), robot=default_robot(), topics=False) == p


@pytest.mark.skipif(importlib.util.find_spec("dynamic_reconfigure") is None,
                    reason="dynamic_reconfigure (Debian's python3-dynamic-reconfigure) absent")
def test_reconfigure_cfg_matches_the_yaml(tmp_path):
    cfg = os.path.join(ROOT, "cfg", "Parking.cfg")
    out = [str(tmp_path / d) for d in ("share", "include", "py")]
    dr_base = "/usr/share/dynamic_reconfigure"
    subprocess.run([sys.executable, cfg, dr_base, *out], check=True, capture_output=True)
    spec = importlib.util.spec_from_file_location("ParkingConfig",
                                                  tmp_path / "py" / "cfg" / "ParkingConfig.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    flat = load_controller_params().as_flat()
    numeric = {k: v for k, v in mod.defaults.items() if k not in ("refused", "enabled")}
    assert mod.defaults["refused"] == ""        # the node's report of a refused change
    assert mod.defaults["enabled"] is True      # false pauses the node (set_enabled)
    assert set(numeric) <= set(flat)
    for name, value in numeric.items():
        assert value == pytest.approx(flat[name]), name
        # no clamping by dynamic_reconfigure: the node refuses out-of-range values itself
        if isinstance(value, float):
            assert mod.min[name] == -math.inf and mod.max[name] == math.inf, name
    # (drive_watchdog: the launch file's wiring, not a knob)
    tunable = {k for k, v in flat.items() if isinstance(v, (int, float))
               and not isinstance(v, bool) and k != "rate"}
    assert tunable == set(numeric)
