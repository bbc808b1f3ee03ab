"""The evaluation's perception: the nodes' pipelines on the simulator's camera.

cone_detector + homography_node (``perception.ConePipeline``) and line_finder +
homography_node (``perception.LanePipeline``), built through the one factory
(``perception.cone_pipeline`` / ``lane_pipeline``) from the params the launch files load,
for the seg camera or (camera_mode "rgb") the RGB camera with params/camera_rgb.yaml.
"""
from __future__ import annotations

from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.labels import LabelMap
from visual_servoing_tesse.perception import (ConePipeline, LanePipeline, cone_pipeline,
                                              lane_pipeline, load_perception_params)
from visual_servoing_tesse.sim.simulator import Simulator


def cone_perception(sim: Simulator, labels: LabelMap, params_dir: str = PARAMS_DIR,
                    camera_mode: str = "seg") -> ConePipeline:
    """cone_detector + homography_node on one image (``perception.ConePipeline``), for the
    seg or the RGB camera."""
    cam = sim.rgb_camera if camera_mode == "rgb" else sim.camera
    return cone_pipeline(labels, cam, load_perception_params(params_dir, camera_mode))


def lane_perception(sim: Simulator, labels: LabelMap, lookahead: float,
                    params_dir: str = PARAMS_DIR, camera_mode: str = "seg") -> LanePipeline:
    """line_finder + homography_node on one image (``perception.LanePipeline``)."""
    cam = sim.rgb_camera if camera_mode == "rgb" else sim.camera
    return lane_pipeline(labels, cam, lookahead,
                         load_perception_params(params_dir, camera_mode))


def render_for(sim: Simulator, camera_mode: str):
    """The image source of ``camera_mode``: ``sim.render`` (seg) or ``sim.render_rgb``."""
    return sim.render_rgb if camera_mode == "rgb" else sim.render


def bind_observer(observer, perception):
    """``observer(t, image, xy, perception)`` as the loop's ``observer(t, image, xy)``."""
    if observer is None:
        return None
    return lambda t, image, xy: observer(t, image, xy, perception)
