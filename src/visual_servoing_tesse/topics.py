"""The stack's topic names, each given once: params/params_tesse.yaml + params/topics.yaml.

``params_tesse.yaml`` is the course's file (the TESSE bridge's topics, the lane line, the
lane label); ``topics.yaml`` names every topic of the package's own. The launch files load
both into the private namespace of every node that talks on topics, and each node takes
the keys it uses (``node_params.COMMON_KEYS``). Tools that run outside a launch file
(check_tesse.py, the benchmarks, plot_errors.py, teleop.py and the dashboard's defaults)
read the same two files here: ``load_topics()`` -> ``Topics``, never a literal of their own.
"""
from __future__ import annotations

import dataclasses
import os
from dataclasses import dataclass
from typing import Any, Mapping, Optional

from .config import PARAMS_DIR, ConfigError, from_mapping, load_yaml

#: The course's file and the package's: every shared key comes from one of them.
COURSE_YAML = os.path.join(PARAMS_DIR, "params_tesse.yaml")
TOPICS_YAML = os.path.join(PARAMS_DIR, "topics.yaml")


@dataclass(frozen=True)
class Topics:
    """Every key of params_tesse.yaml and topics.yaml (no defaults: both files are read)."""
    # params_tesse.yaml (the course's keys, REFERENCE.md)
    scan_topic: str
    drive_topic: str
    odometry_topic: str
    seg_cam_topic: str
    seg_cam_info_topic: str
    depth_cam_topic: str
    depth_cam_info_topic: str
    lane_line_topic: str
    lane_semantic_label: str
    # topics.yaml (the package's own)
    cone_px_topic: str
    cone_box_topic: str
    cone_debug_image_topic: str
    cone_heartbeat_topic: str
    cone_topic: str
    cone_stamped_topic: str
    cone_marker_topic: str
    cone_size_topic: str
    lane_debug_image_topic: str
    lane_heartbeat_topic: str
    cone_preview_topic: str
    lane_preview_topic: str
    parking_error_topic: str
    cross_track_topic: str
    phase_topic: str
    controller_drive_topic: str
    rgb_cam_topic: str
    rgb_cam_info_topic: str
    gt_cone_topic: str
    gt_pose_topic: str
    gt_lane_topic: str
    gt_cross_track_topic: str
    sim_markers_topic: str
    rtf_topic: str
    camera_enabled_topic: str

    def replace(self, **changes: Any) -> Topics:
        return dataclasses.replace(self, **changes)


#: params_tesse.yaml's keys (the course's nine, the depth camera's included) and
#: topics.yaml's, in declaration order.
COURSE_KEYS = ("scan_topic", "drive_topic", "odometry_topic", "seg_cam_topic",
               "seg_cam_info_topic", "depth_cam_topic", "depth_cam_info_topic",
               "lane_line_topic", "lane_semantic_label")
TOPIC_KEYS = tuple(f.name for f in dataclasses.fields(Topics) if f.name not in COURSE_KEYS)
SHARED_KEYS = COURSE_KEYS + TOPIC_KEYS


def topics_from_mapping(data: Mapping[str, Any], where: str = "~",
                        ignore: tuple = ()) -> Topics:
    """``Topics`` from a mapping holding both files' keys (a node's namespace: ``ignore``
    its other keys); a missing key fails naming it."""
    return from_mapping(Topics, {k: v for k, v in data.items() if k not in ignore},
                        where=where)


def read_topics(private: Mapping[str, Any], where: str = "~") -> Topics:
    """The topic names in a node's private namespace (params_tesse.yaml and topics.yaml as
    the launch file loads them, with the node's own overrides): every node's reader; the
    namespace's other keys are the node's own."""
    return topics_from_mapping(private, where=where,
                               ignore=tuple(k for k in private if k not in SHARED_KEYS))


def load_topics(params_dir: Optional[str] = None, **overrides: Any) -> Topics:
    """The topic names as the launch files load them: ``params_dir``'s params_tesse.yaml
    and topics.yaml (the package's by default), then ``overrides``."""
    params_dir = params_dir or PARAMS_DIR
    data: dict = {}
    for name in ("params_tesse.yaml", "topics.yaml"):
        path = os.path.join(params_dir, name)
        part = load_yaml(path)
        clash = sorted(set(part) & set(data))
        if clash:
            raise ConfigError(f"{path}: {clash} already given in params_tesse.yaml "
                              f"(a name is given once)")
        data.update(part)
    unknown = sorted(set(overrides) - set(SHARED_KEYS))
    if unknown:
        raise ConfigError(f"load_topics: unknown topic key(s) {unknown}")
    data.update(overrides)
    return topics_from_mapping(data, where=f"{params_dir}/params_tesse.yaml + topics.yaml")
