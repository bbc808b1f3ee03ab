"""The one reader of a node's private namespace: typed params and the topic names.

Each launch file loads the course's ``params/params_tesse.yaml`` and the package's
``params/topics.yaml`` (every topic name, given once) into every node's private namespace,
then the node's own files (``namespace.launch_namespace`` builds the same mapping offline).
``read_topics`` turns the two shared files' keys into the one ``topics.Topics`` object; a
node's own override of one (a ``<param>``) wins, a missing one fails naming it.
``read_node_params`` reads a perception node's (cone_detector, homography_node, line_finder)
params: its YAML, ``csv_path``, ``params/robot.yaml`` in ``~robot`` (the camera mounts, the
cone prior: ``robot.Robot``, of which ``camera``, set by params/camera_<seg|rgb|zed>.yaml,
picks the mount) and ``topics``. A missing, misspelled or out-of-range key fails at
start-up naming it (``config.from_mapping``). The camera's topics: ``camera_topics`` (set by
the camera file) picks the seg camera's course keys (``seg_cam_topic``,
``seg_cam_info_topic``) or topics.yaml's RGB camera keys.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Mapping, Optional, Type, TypeVar

from visual_servoing_tesse.config import ConfigError, field, from_mapping
from visual_servoing_tesse.geometry.camera import CameraMount
from visual_servoing_tesse.namespace import CAMERA_KEYS, CAMERA_TOPICS
from visual_servoing_tesse.preview import PreviewParams
from visual_servoing_tesse.robot import ConeDims, robot_from_mapping
from visual_servoing_tesse.topics import SHARED_KEYS, Topics, read_topics
from visual_servoing_tesse.vision.cone import ConeDetectorParams
from visual_servoing_tesse.vision.cone_rgb import ColorConeParams
from visual_servoing_tesse.vision.lane import LaneFinderParams
from visual_servoing_tesse.vision.paint import PaintMaskParams

T = TypeVar("T")

#: ``lane_mask`` values of the line finder: the seg camera's lane label, or road paint in color
LANE_MASKS = ("label", "paint")

#: ``color_order`` values: check the channel order against the palette, or trust the label
COLOR_ORDERS = ("auto", "as_labelled")

#: Keys every perception node may see: the course's params_tesse.yaml, the package's
#: topics.yaml (topics.SHARED_KEYS), and csv_path (all three launch files pass it, whether
#: the node needs the label map or not).
COMMON_KEYS = SHARED_KEYS + ("csv_path",)

#: ``detector_mode`` values of cone_detector: the seg label's color, or Module 1's color
#: segmentation on a color camera
DETECTOR_MODES = ("seg", "color")


def adopt_after_field():
    """``camera_info_adopt_after`` of every perception node (geometry/camera_info.py)."""
    return field(5.0, lo=0.0, hi=60.0, unit="s",
                 doc="a changed camera_info is used once it persisted this long")


class _CameraTopics:
    """``image_topic`` / ``camera_info_topic``: the topics ``camera_topics`` names."""

    @property
    def image_topic(self) -> str:
        return getattr(self.topics, f"{self.camera_topics}_topic")

    @property
    def camera_info_topic(self) -> str:
        return getattr(self.topics, f"{self.camera_topics}_info_topic")


@dataclass
class ConeDetectorNodeParams(_CameraTopics):
    csv_path: str
    cone_label: str = "model"
    hood_label: str = "body"                 # "" = no hood color check
    camera_topics: str = "seg_cam"           # seg_cam | rgb_cam: whose image topic (camera file)
    preview: Dict[str, Any] = None           # PreviewParams fields
    color_order: str = "auto"                # auto: check RGB/BGR against the palette; as_labelled
    camera_info_adopt_after: float = adopt_after_field()
    detector_mode: str = "seg"               # seg: the label's color; color: Module 1's on RGB
    detector: Dict[str, Any] = None          # ConeDetectorParams fields (seg)
    color_detector: Dict[str, Any] = None    # ColorConeParams fields (color)
    camera: str = "seg_cam"                  # whose mount (of robot.yaml's cameras): color mode
    robot: Dict[str, Any] = None             # ~robot: params/robot.yaml -> robot.Robot
    topics: Optional[Topics] = None          # the namespace's topic names (read_topics)

    @property
    def camera_mount(self) -> CameraMount:
        return self.robot.camera(self.camera)


@dataclass
class HomographyNodeParams(_CameraTopics):
    camera_topics: str = "seg_cam"           # seg_cam | rgb_cam: whose camera_info (camera file)
    base_frame: str = "base_link_gt"
    lookahead_distance: float = field(6.0, lo=0.5, hi=100.0, unit="m")
    max_age: float = field(0.5, lo=0.0, hi=60.0, unit="s",
                           doc="older measurements are dropped; 0 = no age check")
    box_preferred_for: float = field(1.0, lo=0.0, hi=60.0, unit="s",
                                     doc="after a /relative_cone_box, ignore /relative_cone_px "
                                         "this long (the box carries the same cone)")
    learn_cone_size: bool = True             # learn height/radius from full views (cone_size.py)
    edge_offset_px: float = field(0.5, lo=-2.0, hi=2.0, unit="px")
    refine: bool = True
    camera_info_adopt_after: float = adopt_after_field()
    # A cone pixel on the ego car's hood edge is no ground contact (the base is hidden
    # under the hood): from a detector that sends no boxes (a student's) it is dropped.
    hood_top: float = field(0.3592, lo=0.0, hi=10.0, unit="",
                            doc="hood edge, tan below the optical axis at the centre column "
                                "(as cone_detector.yaml's color_detector; 10 = no hood)")
    hood_curve: float = field(0.061, lo=-1.0, hi=1.0, unit="",
                              doc="hood edge curvature: y_n = hood_top + hood_curve * x_n^2")
    hood_margin_px: float = field(2.0, lo=0.0, hi=50.0, unit="px",
                                  doc="a cone pixel this close above the hood edge is on it")
    camera: str = "seg_cam"                  # whose mount (of robot.yaml's cameras) to use
    robot: Dict[str, Any] = None             # ~robot: params/robot.yaml -> robot.Robot
    topics: Optional[Topics] = None          # the namespace's topic names (read_topics)

    @property
    def camera_mount(self) -> CameraMount:
        return self.robot.camera(self.camera)

    def on_hood(self, k, u: float, v: float) -> bool:
        """Is pixel (u, v) on (or below) the hood edge, for intrinsics ``k``?"""
        x_n = (u - k[0][2]) / k[0][0]
        edge = k[1][2] + k[1][1] * (self.hood_top + self.hood_curve * x_n * x_n)
        return v >= edge - self.hood_margin_px

    @property
    def cone_prior(self) -> ConeDims:
        """The cone expected (robot.yaml's): a prior, its size is learned."""
        return self.robot.cone


@dataclass
class LineFinderNodeParams(_CameraTopics):
    csv_path: str
    hood_label: str = "body"
    camera_topics: str = "seg_cam"           # seg_cam | rgb_cam: whose image topic (camera file)
    preview: Dict[str, Any] = None           # PreviewParams fields
    color_order: str = "auto"                # auto: check RGB/BGR against the palette; as_labelled
    camera_info_adopt_after: float = adopt_after_field()
    camera: str = "seg_cam"                  # whose mount (of robot.yaml's cameras) to use
    robot: Dict[str, Any] = None             # ~robot: params/robot.yaml -> robot.Robot
    lane_mask: str = "label"                 # label: lane_semantic_label's color (seg camera);
                                             # paint: white/yellow road paint (RGB camera)
    finder: Dict[str, Any] = None            # LaneFinderParams fields
    paint: Dict[str, Any] = None             # PaintMaskParams fields (lane_mask: paint)
    topics: Optional[Topics] = None          # the namespace's topic names (read_topics)

    @property
    def camera_mount(self) -> CameraMount:
        return self.robot.camera(self.camera)

    @property
    def lane_semantic_label(self) -> str:
        """The lane's label in the seg image (params_tesse.yaml's, the course's key)."""
        return self.topics.lane_semantic_label


#: Nested sections -> how to read them (a dataclass, or the robot description's reader).
SECTIONS = {"detector": ConeDetectorParams, "finder": LaneFinderParams, "preview": PreviewParams,
            "paint": PaintMaskParams, "color_detector": ColorConeParams,
            "robot": robot_from_mapping}


def read_node_params(cls: Type[T], private: Mapping[str, Any], where: str = "~") -> T:
    """``cls`` from a node's private namespace; its sections become their typed objects,
    its ``topics`` field (when it has one) the namespace's topic names (``read_topics``).

    ``where`` (the node's name, e.g. ``/cone_detector/``) prefixes every error, so a
    message names the parameter as ``rosparam`` shows it.
    """
    if not isinstance(private, Mapping):
        raise ConfigError(f"{where}: expected a mapping, got {type(private).__name__}")
    with_topics = "topics" in cls.__annotations__
    if with_topics and "topics" in private:
        raise ConfigError(f"{where}: unknown parameter 'topics' (the topic names are "
                          f"params_tesse.yaml's and topics.yaml's keys)")
    params = from_mapping(cls, private, where=where,
                          ignore=tuple(k for k in COMMON_KEYS + CAMERA_KEYS
                                       if k not in cls.__annotations__))
    if with_topics:
        params.topics = read_topics(private, where)
    for name, section_cls in SECTIONS.items():
        if name in cls.__annotations__:
            value = getattr(params, name)
            if section_cls is robot_from_mapping:
                if value is None:
                    raise ConfigError(f"{where}robot: missing (params/robot.yaml; the launch "
                                      f"file loads it into the node's ~robot)")
                setattr(params, name, robot_from_mapping(value, where=f"{where}robot"))
                continue
            setattr(params, name, from_mapping(section_cls, {} if value is None else value,
                                               where=f"{where}{name}"))
    check = CHECKS.get(cls)
    if check is not None:
        check(params, where)
    return params


def _check_choice(p, key: str, choices: tuple, where: str) -> None:
    """``p.<key>`` must be one of ``choices``."""
    value = getattr(p, key)
    if value not in choices:
        raise ConfigError(f"{where}: {key} must be one of {choices}, got {value!r}")


def _check_color_order(p, where: str) -> None:
    _check_choice(p, "color_order", COLOR_ORDERS, where)


def _check_camera(p, where: str) -> None:
    """``camera`` must name one of the robot's cameras; ``camera_topics`` a topic pair."""
    _check_choice(p, "camera_topics", CAMERA_TOPICS, where)
    try:
        p.robot.camera(p.camera)
    except ConfigError as exc:
        raise ConfigError(f"{where}camera: {exc}") from None


def _check_cone_detector(p: ConeDetectorNodeParams, where: str) -> None:
    _check_color_order(p, where)
    _check_camera(p, where)
    _check_choice(p, "detector_mode", DETECTOR_MODES, where)


def _check_line_finder(p: LineFinderNodeParams, where: str) -> None:
    _check_color_order(p, where)
    _check_camera(p, where)
    _check_choice(p, "lane_mask", LANE_MASKS, where)
    q = p.paint
    if not q.yellow_hue_lo_deg <= q.yellow_hue_hi_deg:
        raise ConfigError(f"{where}paint: yellow_hue_lo_deg = {q.yellow_hue_lo_deg} must not "
                          f"exceed yellow_hue_hi_deg = {q.yellow_hue_hi_deg}")
    if not q.min_width_m < q.max_width_m:
        raise ConfigError(f"{where}paint: min_width_m = {q.min_width_m} m must be below "
                          f"max_width_m = {q.max_width_m} m")


#: Cross-key checks per params class (single keys are bounded by their fields).
CHECKS = {HomographyNodeParams: _check_camera, ConeDetectorNodeParams: _check_cone_detector,
          LineFinderNodeParams: _check_line_finder}
