"""requirements.txt pins one version of each package for every supported Python."""
import os

import pytest
from script_helpers import load_script

from paths import REPO as ROOT


def _module():
    return load_script("requirements_for")


def _pins(version: str) -> dict:
    with open(os.path.join(ROOT, "requirements.txt")) as f:
        pins = _module().pins_for(f, version)
    out = {}
    for pin in pins:
        name, _, ver = pin.partition("==")
        assert ver, f"{pin!r} is not pinned with =="
        assert name.lower() not in out, f"{name} pinned twice for Python {version}"
        out[name.lower()] = ver
    return out


@pytest.mark.parametrize("version", ["3.8", "3.9", "3.10", "3.11", "3.12", "3.13"])
def test_every_supported_python_gets_one_pin_of_each_package(version):
    pins = _pins(version)
    for name in ("numpy", "opencv-python-headless", "pyyaml", "pytest", "hypothesis",
                 "matplotlib", "imutils", "aiohttp", "selenium", "ruff", "vermin"):
        assert name in pins, f"no {name} for Python {version}"


def test_python_38_gets_numpy_1_and_debian_12_numpy_2():
    assert _pins("3.8")["numpy"].startswith("1.24")
    assert _pins("3.11")["numpy"].startswith("2.")


def test_markers_are_dropped_and_comments_ignored():
    lines = ["# a comment", "", "numpy==1.0; python_version < '3.9'  # old",
             "numpy==2.0; python_version >= '3.9'", "imutils==0.5.4"]
    assert _module().pins_for(lines, "3.8") == ["numpy==1.0", "imutils==0.5.4"]
    assert _module().pins_for(lines, "3.12") == ["numpy==2.0", "imutils==0.5.4"]
