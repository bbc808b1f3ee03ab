"""The dashboard's params: its private namespace (dashboard.launch loads params_tesse.yaml,
topics.yaml, the camera file, robot.yaml into ``~robot`` and homography.yaml into
``~homography``) read once, through ``node_params.read_node_params``, into typed objects;
a missing, misspelled or out-of-range key fails at start-up naming it. The topic names
are the shared files' (``topics.Topics``); the node script resolves what a run without
the launch file lacks (the package's files) before reading."""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional

from ..config import ConfigError, field, from_mapping
from ..geometry.camera import CameraMount
from ..node_params import (CAMERA_TOPICS, HomographyNodeParams, adopt_after_field,
                           read_node_params)
from ..teleop import TeleopParams
from ..topics import Topics

#: ``controller_mode`` values: what the Start button launches
CONTROLLER_MODES = ("parking", "line_follow")


def _field_of(cls, name: str):
    """``cls``'s field ``name`` (default, bounds, unit) for a key that means the same here."""
    f = next(f for f in dataclasses.fields(cls) if f.name == name)
    return dataclasses.field(default=f.default, metadata=f.metadata)


@dataclass
class BoxWindow:
    """homography.yaml's ``box_preferred_for``: the overlay picks box or pixel as
    homography_node does (``vision.cone.BoxPreference``)."""
    box_preferred_for: float = _field_of(HomographyNodeParams, "box_preferred_for")


@dataclass
class DashboardParams:
    host: str = "127.0.0.1"                  # anything but loopback logs a warning
    port: int = field(8080, lo=0, hi=65535, unit="", doc="TCP port; 0 = any free one")
    fps: float = field(10.0, lo=0.5, hi=60.0, unit="1/s", doc="camera frames to a page")
    jpeg_quality: int = field(70, lo=10, hi=100, unit="", doc="of the camera stream")
    scale: float = field(0.5, lo=0.1, hi=1.0, unit="",
                         doc="the raw camera shrunk to this fraction for the stream")
    camera_topics: str = "seg_cam"           # seg_cam | rgb_cam: the raw camera (camera file)
    camera: str = "seg_cam"                  # whose mount (robot.yaml cameras:) the overlay uses
    camera_mount: Dict[str, Any] = None      # {x, y, z} [m]: overrides ``camera``'s mount
    camera_info_adopt_after: float = adopt_after_field()
    preview_topic: str = ""                  # "": the mode's perception node's preview
    controller_node: str = "/parking_controller"
    controller_mode: str = "parking"         # parking | line_follow: what Start launches
    controller_speed: float = field(2.0, lo=0.1, hi=30.0, unit="m/s", doc="line_follow's")
    nice: int = field(10, lo=0, hi=19, unit="", doc="of the page's work; 0 = unchanged")
    camera_idle: bool = True                 # the camera path in SCHED_IDLE (nice > 0 only)
    teleop: Dict[str, Any] = None            # TeleopParams fields: the page's teleop
    homography: Dict[str, Any] = None        # params/homography.yaml: box_preferred_for
    robot: Dict[str, Any] = None             # ~robot: params/robot.yaml -> robot.Robot


@dataclass(frozen=True)
class DashboardConfig:
    """Everything the dashboard reads, typed."""
    p: DashboardParams
    topics: Topics
    teleop: TeleopParams
    box_window: float                        # [s] BoxWindow.box_preferred_for
    mount: CameraMount

    @property
    def image_topic(self) -> str:
        return getattr(self.topics, f"{self.p.camera_topics}_topic")

    @property
    def camera_info_topic(self) -> str:
        return getattr(self.topics, f"{self.p.camera_topics}_info_topic")

    @property
    def preview_topic(self) -> str:
        """The camera as the mode's perception node sees it, shrunk (preview.py)."""
        return self.p.preview_topic or (self.topics.cone_preview_topic
                                        if self.p.controller_mode == "parking"
                                        else self.topics.lane_preview_topic)

    @property
    def car(self) -> Dict[str, float]:
        """The car's outline for the top-down view [m]."""
        v = self.p.robot.vehicle
        return {"front": v.bumper_offset, "rear": v.bumper_offset, "half_width": v.half_width}


def _choice(value: str, key: str, choices, where: str) -> None:
    if value not in choices:
        raise ConfigError(f"{where}: {key} must be one of {choices}, got {value!r}")


def read_dashboard(private: Mapping[str, Any], topics: Topics, where: str = "~") -> DashboardConfig:
    """The dashboard's namespace (with ``robot``) and its topic names -> ``DashboardConfig``."""
    p = read_node_params(DashboardParams, private, where=where)
    _choice(p.camera_topics, "camera_topics", CAMERA_TOPICS, where)
    _choice(p.controller_mode, "controller_mode", CONTROLLER_MODES, where)
    teleop = from_mapping(TeleopParams, p.teleop or {}, where=f"{where}teleop")
    section: Optional[Mapping] = p.homography or {}
    window = from_mapping(BoxWindow, section, where=f"{where}homography",
                          ignore=tuple(k for k in section if k != "box_preferred_for"))
    if p.camera_mount is None:
        try:
            mount = p.robot.camera(p.camera)
        except ConfigError as exc:
            raise ConfigError(f"{where}camera: {exc}") from None
    else:
        mount = from_mapping(CameraMount, p.camera_mount, where=f"{where}camera_mount")
    return DashboardConfig(p, topics, teleop, window.box_preferred_for, mount)
