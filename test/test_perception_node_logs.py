"""The perception nodes' camera_info log (issue 22): two cameras on one topic, whose images
confirm each camera_info in turn, flip the adopted camera on every frame; each node must say
so as one throttled warning per kind, not one per frame. Drives each node's
ros.node.CameraInfoUse with the gate's verdicts, rospy's log calls caught and its pipelines
stubbed."""
import importlib.util
import os
import threading

import pytest

from paths import REPO
pytest.importorskip("rospy")
pytest.importorskip("visual_servoing_tesse.msg", reason="workspace not built/sourced: make build")

from test_geometry_camera_info import flip_flop  # noqa: E402


def load(script):
    spec = importlib.util.spec_from_file_location(script[:-3] + "_node_under_test",
                                                  os.path.join(REPO, "src", script))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class Stub:
    """A pipeline: takes anything, keeps the camera it was given."""

    def __init__(self, *_args, camera=None, **_kwargs):
        self.camera = camera
        self.finder = self
        self.homography = None

    def set_camera(self, camera, homography=None):
        self.camera = camera


def cone_detector(module):
    node = module.ConeDetectorNode.__new__(module.ConeDetectorNode)
    node.labels, node.p, node.active = None, None, (Stub(), None)
    module.ConePipeline = Stub
    node.camera_info = module.CameraInfoUse("cone_detector", None, node.adopt)
    return node


def line_finder(module):
    node = module.LineFinderNode.__new__(module.LineFinderNode)
    node.labels, node.p, node.finder, node.lock = None, None, None, threading.Lock()
    module.lane_finder = lambda _labels, _p, camera: Stub(camera=camera)
    node.camera_info = module.CameraInfoUse("line_finder", None, node.adopt)
    return node


def homography_node(module):
    node = module.HomographyNode.__new__(module.HomographyNode)
    node.cone, node.lane, node.lock = Stub(), Stub(), threading.Lock()
    node.camera_info = module.CameraInfoUse("homography_node", None, node.adopt,
                                            first="built the ", again="rebuilt the ")
    return node


@pytest.mark.parametrize("script, make", [("cone_detector.py", cone_detector),
                                          ("line_finder.py", line_finder),
                                          ("homography_node.py", homography_node)])
def test_a_flip_flopping_camera_is_one_throttled_warning(script, make, monkeypatch):
    module = load(script)
    rospy = module.rospy
    clock = [0.0]
    logged = []
    monkeypatch.setattr(rospy, "get_time", lambda: clock[0])
    monkeypatch.setattr(rospy, "loginfo", lambda text, *a: logged.append(("INFO", text % a)))
    monkeypatch.setattr(rospy, "logwarn", lambda text, *a: logged.append(("WARN", text % a)))
    monkeypatch.setattr(rospy, "logwarn_throttle",      # (the old code's problem lines)
                        lambda _p, text, *a: logged.append(("WARN", text % a)))
    node = make(module)
    adopted = 0
    for t, verdict in flip_flop(seconds=12.0):
        clock[0] = t
        adopted += verdict.adopted
        node.camera_info.use(verdict)
    assert adopted >= 450                   # the camera changed on every image
    changed = [text for level, text in logged if "changed and persisted" in text]
    assert all(level == "WARN" for level, text in logged if text in changed)
    assert len(changed) == 3, f"{len(changed)} 'changed' warnings in 12 s: {changed[:3]}"
    assert "more like it" in changed[-1]
    assert len([1 for level, _ in logged if level == "INFO"]) == 1     # the first camera
