"""A node's private namespace as the launch files fill it, for code that runs a node's reader
without roslaunch: the offline evaluation and tuning, the benchmarks, the tests.

The launch files load into every node's ``~``: the course's ``params_tesse.yaml`` and the
package's ``topics.yaml`` (the topic names), the node's own YAML files in order,
``params/robot.yaml`` into ``~robot``, the camera file (``params/camera_<seg|rgb|zed>.yaml``,
which may set ``robot/...`` keys too) for the nodes that see, then single ``<param>`` values.
``launch_namespace`` builds the same mapping; ``private_tree`` reads one node's out of
``roslaunch --dump-params``.
"""
from __future__ import annotations

import os
from typing import Any, Dict, Mapping, Optional

from .config import load_yaml

#: The launch files' ``camera:=`` values: params/camera_<camera>.yaml per camera.
CAMERAS = ("seg", "rgb", "zed")

#: The files every node gets first (params_tesse.yaml: the course's; topics.yaml: ours).
SHARED_FILES = ("params_tesse.yaml", "topics.yaml")

#: Keys of the camera files, which the launch files load into every perception node after
#: its own YAML (each node takes those it has) and into the controller (for
#: ``camera_topics``: its camera watchdog's image topic).
CAMERA_KEYS = ("camera", "camera_topics", "detector_mode", "color_detector", "lane_mask",
               "paint", "hood_top")

#: ``camera_topics`` values: the image and camera_info keys a camera file picks
#: (seg_cam: params_tesse.yaml's seg_cam_topic / seg_cam_info_topic; rgb_cam: topics.yaml's
#: rgb_cam_topic / rgb_cam_info_topic)
CAMERA_TOPICS = ("seg_cam", "rgb_cam")


def camera_file(camera: str, params_dir: str) -> str:
    """params/camera_<camera>.yaml; ValueError for a camera the launch files do not know."""
    if camera not in CAMERAS:
        raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
    return os.path.join(params_dir, f"camera_{camera}.yaml")


def merge(base: Mapping[str, Any], over: Mapping[str, Any]) -> Dict[str, Any]:
    """``base`` updated by ``over``, nested mappings key by key (as ``rosparam load`` does)."""
    out = dict(base)
    for key, value in over.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = merge(out[key], value)
        else:
            out[key] = dict(value) if isinstance(value, Mapping) else value
    return out


def launch_namespace(*yaml_names: str, params_dir: str, camera: Optional[str] = None,
                     with_robot: bool = True, **params: Any) -> Dict[str, Any]:
    """The private namespace a launch file gives a node: ``params_dir``'s params_tesse.yaml
    and topics.yaml, then ``yaml_names`` (e.g. ``"parking.yaml", "line_follower.yaml"``),
    robot.yaml into ``robot`` (when ``with_robot``), the camera file of ``camera`` (None:
    none), then ``params`` (a ``<param>``: a key ``a/b`` sets ``ns["a"]["b"]``; ``robot=``
    replaces the robot description)."""
    ns: Dict[str, Any] = {}
    for name in SHARED_FILES + yaml_names:
        ns = merge(ns, load_yaml(os.path.join(params_dir, name)))
    if with_robot:
        ns["robot"] = load_yaml(os.path.join(params_dir, "robot.yaml"))
    if camera is not None:
        ns = merge(ns, load_yaml(camera_file(camera, params_dir)))
    for key, value in params.items():
        *parents, leaf = key.split("/")
        d = ns
        for part in parents:
            d = d.setdefault(part, {})
        d[leaf] = value
    return ns


def private_tree(dumped: Mapping[str, Any], node: str) -> Dict[str, Any]:
    """Node ``node``'s private namespace from ``roslaunch --dump-params`` (flat keys
    ``/node/a/b`` made a tree)."""
    ns: Dict[str, Any] = {}
    prefix = f"/{node}/"
    for key, value in dumped.items():
        if key.startswith(prefix):
            *path, leaf = key[len(prefix):].split("/")
            d = ns
            for part in path:
                d = d.setdefault(part, {})
            d[leaf] = value
    return ns
