"""The evaluation's perception: the nodes' pipelines on the simulator's camera.

cone_detector + homography_node (``perception.ConePipeline``) and line_finder +
homography_node (``perception.LanePipeline``), built through the one factory
(``perception.cone_pipeline`` / ``lane_pipeline``) from the params the launch files load.
"""
from __future__ import annotations

from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.labels import LabelMap
from visual_servoing_tesse.perception import (ConePipeline, LanePipeline, cone_pipeline,
                                              lane_pipeline, load_perception_params)
from visual_servoing_tesse.sim.simulator import Simulator


def cone_perception(sim: Simulator, labels: LabelMap, params_dir: str = PARAMS_DIR
                    ) -> ConePipeline:
    """cone_detector + homography_node on one image (``perception.ConePipeline``)."""
    return cone_pipeline(labels, sim.camera, load_perception_params(params_dir))


def lane_perception(sim: Simulator, labels: LabelMap, lookahead: float,
                    params_dir: str = PARAMS_DIR) -> LanePipeline:
    """line_finder + homography_node on one image (``perception.LanePipeline``)."""
    return lane_pipeline(labels, sim.camera, lookahead, load_perception_params(params_dir))


def bind_observer(observer, perception):
    """``observer(t, image, xy, perception)`` as the loop's ``observer(t, image, xy)``."""
    if observer is None:
        return None
    return lambda t, image, xy: observer(t, image, xy, perception)
