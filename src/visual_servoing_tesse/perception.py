"""The perception pipelines: one assembly of detector, homography and locator per task.

Every consumer builds its perception here, from the params as the launch files load
them (``load_perception_params``): the nodes (cone_detector and line_finder use the
image half, homography_node the ground half), the offline evaluation runner,
``scripts/evaluate_perception.py`` and ``scripts/benchmark_latency.py``.

* ``ConePipeline``: ``ConeDetector`` (cone label's color, searched below the horizon) or,
  with ``detector_mode: color``, ``ColorConeDetector`` (Module 1's color segmentation on an
  RGB camera, below the horizon too) -> ``ConeLocator`` (ground homography far away, the
  cone's box up close) with the ``ConeSizeLearner`` (the cone's size learned from full views).
* ``LanePipeline``: ``LaneFinder`` (a lane mask, Hough, fit on the ground) ->
  ``lane_lookahead`` (the point on the line ``lookahead`` metres from base_link_gt).
  The mask comes from the line finder's ``lane_mask`` param: ``label`` (the lane label's
  color in the seg image, the default) or ``paint`` (white / yellow road paint in an
  RGB image, ``vision.paint.PaintMask``, with the finder's tracking corridor).

Either half may be left out (a node that only detects has no homography params). A
camera (K, size and its mount) is given with ``set_camera``, when camera_info's is adopted,
and used as it is by every part: the node's ``CameraInfoGate`` mounts it by the node's
params, ``cone_pipeline`` / ``lane_pipeline`` mount an offline camera by theirs
(``mounted``). What was learned (the cone's size, the renderer's edge offset) survives a
camera change.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Optional, Tuple, Union

import numpy as np

from .config import PARAMS_DIR
from .geometry.camera import PinholeCamera
from .geometry.cone_range import ConeLocator
from .geometry.cone_size import ConeSizeLearner
from .geometry.homography import GroundHomography, lane_lookahead
from .labels import LabelMap
from .namespace import launch_namespace
from .vision.cone import ConeDetection, ConeDetector
from .vision.cone_rgb import ColorConeDetector
from .vision.lane import LabelMask, LaneFinder
from .vision.paint import PaintMask
from .node_params import (ConeDetectorNodeParams, HomographyNodeParams,
                                 LineFinderNodeParams, read_node_params)

XY = Tuple[float, float]


@dataclass
class PerceptionParams:
    """The three perception nodes' params, as their launch files load them."""
    cone_detector: ConeDetectorNodeParams
    homography: HomographyNodeParams
    line_finder: LineFinderNodeParams


def load_perception_params(params_dir: str = PARAMS_DIR, camera: str = "seg"
                           ) -> PerceptionParams:
    """Typed params of cone_detector, homography_node and line_finder from ``params_dir``,
    each with ``~robot`` (robot.yaml) and the camera file of ``camera`` over its own YAML and
    ``csv_path`` "" (the nodes' default table), as the launch files load them."""
    def read(cls, name):
        ns = launch_namespace(name, params_dir=params_dir, camera=camera, csv_path="")
        return read_node_params(cls, ns, where=f"{name} (camera {camera}): ")
    return PerceptionParams(read(ConeDetectorNodeParams, "cone_detector.yaml"),
                            read(HomographyNodeParams, "homography.yaml"),
                            read(LineFinderNodeParams, "line_finder.yaml"))


def mounted(camera: PinholeCamera, *halves) -> PinholeCamera:
    """``camera`` on the mount of a pipeline's halves' params (``camera_mount``; None: a
    half left out). ValueError when they disagree: the launch files load one camera file
    into every perception node, so both halves see the camera on one mount."""
    mounts = [h.camera_mount for h in halves if h is not None]
    if any(m != mounts[0] for m in mounts[1:]):
        raise ValueError(f"the pipeline's params name different camera mounts: {mounts}")
    return camera if not mounts else dataclasses.replace(camera, mount=mounts[0])


def lane_finder(labels: LabelMap, params: LineFinderNodeParams, camera: PinholeCamera,
                lookahead: Optional[float] = None) -> LaneFinder:
    """line_finder's ``LaneFinder`` for ``camera`` (mounted): the params' mask source
    (``lane_mask``) and, for paint, its tracking corridor; its tangent at ``lookahead``
    [m] when given."""
    finder_p = params.finder if lookahead is None else dataclasses.replace(
        params.finder, tangent_at_m=lookahead)
    if params.lane_mask == "paint":
        source, corridor = PaintMask(params.paint), params.paint.corridor()
    else:
        hood = labels.rgb(params.hood_label) if params.hood_label else None
        source = LabelMask(labels.rgb(params.lane_semantic_label), finder_p.color_tolerance,
                           hood)
        corridor = None
    return LaneFinder(source, finder_p, corridor=corridor, camera=camera)


class ConePipeline:
    """Camera image -> the cone's ``ConeDetection`` -> its centre (x, y) in base_link_gt.

    The detector is the params' ``detector_mode``: ``seg`` (the label's color) or ``color``.
    """

    def __init__(self, labels: LabelMap, detector: Optional[ConeDetectorNodeParams] = None,
                 homography: Optional[HomographyNodeParams] = None,
                 camera: Optional[PinholeCamera] = None):
        self.labels = labels
        self.det_p, self.hom_p = detector, homography
        self.detector: Union[ConeDetector, ColorConeDetector, None] = None
        self.locator: Optional[ConeLocator] = None
        self.homography: Optional[GroundHomography] = None
        self.camera: Optional[PinholeCamera] = None
        self.learner = None
        if homography is not None:
            self.dims = homography.cone_prior
            self.edge_offset = homography.edge_offset_px     # [px] learned with the size
            self.learner = ConeSizeLearner(self.dims) if homography.learn_cone_size else None
        self.last_detection: Optional[ConeDetection] = None
        self._reported = 0          # the learner's decisions reported so far
        self._build_detector(None)
        if camera is not None:
            self.set_camera(camera)

    def _build_detector(self, horizon_v: Optional[float],
                        camera: Optional[PinholeCamera] = None) -> None:
        p = self.det_p
        if p is None:
            return
        if p.detector_mode == "color":
            self.detector = ColorConeDetector(p.color_detector, horizon_v=horizon_v,
                                              camera=camera)
            return
        hood = self.labels.rgb(p.hood_label) if p.hood_label else None
        self.detector = ConeDetector(self.labels.rgb(p.cone_label), p.detector, hood_rgb=hood,
                                     horizon_v=horizon_v)

    def set_camera(self, camera: PinholeCamera,
                   homography: Optional[GroundHomography] = None) -> None:
        """Use this camera (K, size, mount); ``homography``: its ground homography when
        already built. Raises ValueError when no homography can be made of it."""
        if self.hom_p is not None:
            homography = homography or GroundHomography(camera)
            self.locator = ConeLocator(camera, self.dims, refine=self.hom_p.refine,
                                       homography=homography,
                                       edge_offset_px=self.edge_offset)
            self.homography = homography
        self.camera = camera
        # Level camera: the horizon is the principal point's row; the cone is below it.
        self._build_detector(float(np.floor(camera.k[1, 2])), camera)

    # --- the image half
    def detect(self, image_rgb: np.ndarray) -> Optional[ConeDetection]:
        self.last_detection = self.detector.detect(image_rgb)
        return self.last_detection

    # --- the ground half
    def locate(self, det: ConeDetection) -> Optional[XY]:
        """The cone's centre from its box, learning the cone's size on the way; it does not
        trust an unlearned size with the base hidden (``ConeSizeLearner.locate``)."""
        if self.learner is None:
            return self.locator.locate(det)
        if self.learner.watching:
            new = self.learner.adapt(self.locator, det)
            if new is not None:
                self.locator, self.dims, self.edge_offset = new, new.dims, new.edge_offset_px
        return self.learner.locate(self.locator, det)

    def newly_learned(self) -> bool:
        """True once per decision of the learner: the prior kept, or a size adopted
        (``learner.decision`` has the figures)."""
        if self.learner is None or self.learner.decisions <= self._reported:
            return False
        self._reported = self.learner.decisions
        return True

    def from_ground_contact(self, pixel) -> Optional[XY]:
        """The course's way: the box's bottom centre through the homography."""
        return self.locator.from_ground_contact(pixel)

    def __call__(self, image_rgb: np.ndarray) -> Optional[XY]:
        det = self.detect(image_rgb)
        return None if det is None else self.locate(det)


class LanePipeline:
    """Camera image (seg, or RGB with ``lane_mask: paint``) -> the lane line (v = m u + b) ->
    its point ``lookahead`` m ahead."""

    def __init__(self, labels: LabelMap, finder: Optional[LineFinderNodeParams] = None,
                 homography: Optional[HomographyNodeParams] = None,
                 camera: Optional[PinholeCamera] = None, lookahead: Optional[float] = None):
        self.labels = labels
        self.lf_p, self.hom_p = finder, homography
        self.lookahead = lookahead if lookahead is not None else (
            homography.lookahead_distance if homography is not None else None)
        self.finder: Optional[LaneFinder] = None
        self.homography: Optional[GroundHomography] = None
        self.camera: Optional[PinholeCamera] = None
        self.last_line = None
        if camera is not None:
            self.set_camera(camera)

    def set_camera(self, camera: PinholeCamera,
                   homography: Optional[GroundHomography] = None) -> None:
        """Use this camera (K, size, mount); ``homography``: its ground homography when
        already built (homography_node's cone half made it)."""
        if self.lf_p is not None:
            self.finder = lane_finder(self.labels, self.lf_p, camera, self.lookahead)
        if self.hom_p is not None:
            self.homography = homography or GroundHomography(camera)
        self.camera = camera

    def find(self, image_rgb: np.ndarray):
        self.last_line = self.finder.find(image_rgb)
        return self.last_line

    def lookahead_point(self, m: float, b: float, distance: Optional[float] = None
                        ) -> Optional[XY]:
        return lane_lookahead(self.homography, self.camera, m, b,
                              self.lookahead if distance is None else distance)

    def __call__(self, image_rgb: np.ndarray) -> Optional[XY]:
        line = self.find(image_rgb)
        return None if line is None else self.lookahead_point(line.m, line.b)


def cone_pipeline(labels: LabelMap, camera: PinholeCamera,
                  params: Optional[PerceptionParams] = None) -> ConePipeline:
    """The whole cone pipeline (detector and ground half) for ``camera`` on the params'
    mount, from the package's params unless given: what the offline tools run."""
    params = params or load_perception_params()
    det, hom = params.cone_detector, params.homography
    return ConePipeline(labels, det, hom, mounted(camera, det, hom))


def lane_pipeline(labels: LabelMap, camera: PinholeCamera, lookahead: Optional[float] = None,
                  params: Optional[PerceptionParams] = None) -> LanePipeline:
    """The whole lane pipeline for ``camera``; ``lookahead`` [m] overrides the params' (as
    line_follower.launch sets it from the speed, for both nodes)."""
    params = params or load_perception_params()
    lf, hom = params.line_finder, params.homography
    return LanePipeline(labels, lf, hom, mounted(camera, lf, hom), lookahead)
