"""The simulator node's params: its private namespace (params/sim.yaml's sections, the
robot in ``~robot``, the topic names of params_tesse.yaml and topics.yaml) plus the node's
``section/key=value`` arguments (sim.launch's ``sim_args``) -> typed objects, ROS-free."""
from __future__ import annotations

from typing import Any, Dict, Iterable, Mapping

import yaml

from .. import config
from ..robot import robot_from_mapping
from ..topics import SHARED_KEYS, read_topics
from .renderer import CameraParams
from .rgb_renderer import RgbCameraParams
from .simulator import RosParams, SimParams
from .vehicle import VehicleSimParams

#: params/sim.yaml's sections -> their dataclasses
SECTIONS = {"sim": SimParams, "camera": CameraParams, "rgb_camera": RgbCameraParams,
            "vehicle": VehicleSimParams, "ros": RosParams}


def read_sim_params(private: Mapping[str, Any], overrides: Iterable[str]) -> Dict[str, Any]:
    """Typed params per section (``SECTIONS``), ``robot`` (robot.Robot) and ``topics``
    (topics.Topics) from the private namespace plus ``section/key=value`` args
    (``ros/<topic key>=...`` moves a topic, e.g. ``ros/seg_cam_info_topic=/nowhere``)."""
    data = {k: dict(v) if isinstance(v, dict) else v for k, v in private.items()}
    if "robot" not in data:
        raise config.ConfigError("~robot: missing (the launch file loads params/robot.yaml "
                                 "into the node's ~robot)")
    robot = robot_from_mapping(data.pop("robot"), where="~robot")
    # the topic names: params_tesse.yaml and topics.yaml, loaded flat into ~ by sim.launch
    shared = {k: data.pop(k) for k in SHARED_KEYS if k in data}
    unknown = sorted(set(data) - set(SECTIONS))
    if unknown:
        raise config.ConfigError(f"~: unknown parameter section(s) {unknown}; "
                                 f"known: {sorted(SECTIONS) + ['robot']}")
    for arg in overrides:
        key, sep, value = arg.partition("=")
        section, _, name = key.partition("/")
        if not sep or section not in SECTIONS or not name:
            raise config.ConfigError(f"node argument {arg!r} is not section/key=value "
                                     f"with a section in {sorted(SECTIONS)}")
        value = yaml.safe_load(value) if value else ""
        if section == "ros" and name in SHARED_KEYS:
            shared[name] = value
        else:
            data.setdefault(section, {})[name] = value
    out = {name: config.from_mapping(cls, data.get(name, {}), where=f"~{name}")
           for name, cls in SECTIONS.items()}
    out["robot"] = robot
    out["topics"] = read_topics(shared)
    return out
