"""Typed parameter loading: missing, unknown, mistyped and out-of-range keys fail loudly."""
import dataclasses
import os

import pytest

from visual_servoing_tesse import config
from visual_servoing_tesse.config import ConfigError, from_mapping, load_params, load_yaml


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


def test_course_params_file_has_the_course_keys():
    data = config.load_tesse_params()
    assert data.seg_cam_topic == "/tesse/seg_cam/rgb/image_raw"
    assert data.lane_semantic_label == "Decal_Road_Border_left(Clone)"
    assert data.drive_topic == "/tesse/drive"
    assert os.path.isfile(os.path.join(config.PARAMS_DIR, "params_tesse.yaml"))
