"""frame_front.FrameFront: the perception nodes' per-frame path, with no ROS."""
import types

import numpy as np

from visual_servoing_tesse.frame_front import FrameFront
from visual_servoing_tesse.vision.channel_order import ChannelOrderCheck, ChannelOrderWatch


def image_msg(width=4, height=3, encoding="rgb8", rgb=(10, 20, 30), stamp=1.0):
    arr = np.zeros((height, width, 3), np.uint8)
    arr[:] = rgb
    return types.SimpleNamespace(encoding=encoding, height=height, width=width,
                                 step=width * 3, data=arr.tobytes(),
                                 header=types.SimpleNamespace(stamp=stamp))


class Stage:
    """A node's half: records what reached it; ``expected`` is camera_info's size."""

    def __init__(self, expected=(4, 3), result="found", raises=None, adopt_on_corroborate=False):
        self.expected = expected
        self.result = result
        self.raises = raises
        self.adopt = adopt_on_corroborate
        self.ran, self.published, self.corroborated = [], [], []

    def current(self):
        return "pipeline", self.expected

    def corroborate(self, width, height):
        self.corroborated.append((width, height))
        if self.adopt:
            self.expected = (width, height)

    def run(self, pipeline, image):
        if self.raises is not None:
            raise self.raises
        self.ran.append((pipeline, image.copy()))
        return self.result

    def failed(self, size, exc):
        return f"failed on {size[0]}x{size[1]}: {exc!r}"

    def publish(self, result, header):
        self.published.append((result, header.stamp))


def front(stage, order=None):
    warnings, beats = [], []
    f = FrameFront("node", "/cam", "/cam_info", order, warnings.append, beats.append,
                   stage.corroborate)
    return f, warnings, beats


def test_a_good_frame_runs_publishes_then_beats():
    stage = Stage()
    f, warnings, beats = front(stage)
    frame = f.frame(image_msg(), 1.0, stage)
    assert frame is not None and frame.result == "found" and frame.pipeline == "pipeline"
    np.testing.assert_array_equal(frame.image[0, 0], (10, 20, 30))
    assert stage.published == [("found", 1.0)] and len(beats) == 1 and warnings == []
    assert f.found_last is True


def test_nothing_found_still_beats_and_publishes_none():
    stage = Stage(result=None)
    f, warnings, beats = front(stage)
    assert f.frame(image_msg(), 1.0, stage) is not None
    assert stage.published == [(None, 1.0)] and len(beats) == 1 and f.found_last is False


def test_bad_encoding_is_dropped_with_one_warning_per_period():
    stage = Stage()
    f, warnings, beats = front(stage)
    for t in (1.0, 1.5, 2.0):
        assert f.frame(image_msg(encoding="32FC1"), t, stage) is None
    assert f.frame(image_msg(encoding="32FC1"), 3.1, stage) is None
    assert len(warnings) == 2 and warnings[0].startswith("node: dropping image on /cam: ")
    assert stage.ran == [] and beats == []


def test_a_size_camera_info_does_not_say_is_corroborated_then_dropped():
    stage = Stage(expected=(8, 6))
    f, warnings, beats = front(stage)
    assert f.frame(image_msg(), 1.0, stage) is None
    assert stage.corroborated == [(4, 3)] and stage.ran == [] and beats == []
    assert warnings == ["node: dropping 4x3 image: camera_info on /cam_info says 8x6"]


def test_a_size_the_gate_adopts_on_corroboration_goes_through():
    stage = Stage(expected=(8, 6), adopt_on_corroborate=True)
    f, warnings, beats = front(stage)
    assert f.frame(image_msg(), 1.0, stage) is not None
    assert warnings == [] and len(beats) == 1


def test_no_camera_info_means_any_size():
    stage = Stage(expected=None)
    f, warnings, beats = front(stage)
    assert f.frame(image_msg(width=7, height=5), 1.0, stage) is not None
    assert stage.corroborated == [] and len(beats) == 1


def test_a_failing_pipeline_drops_the_frame_with_a_throttled_warning():
    stage = Stage(raises=RuntimeError("boom"))
    f, warnings, beats = front(stage)
    assert f.frame(image_msg(), 1.0, stage) is None
    assert f.frame(image_msg(), 1.1, stage) is None
    assert warnings == ["node: failed on 4x3: RuntimeError('boom')"] and beats == []


def test_the_channel_order_check_swaps_bgr_data_labelled_rgb():
    palette = [(255, 0, 0), (0, 128, 255)]
    stage = Stage()
    f, warnings, _ = front(stage, ChannelOrderWatch(ChannelOrderCheck(palette)))
    frame = f.frame(image_msg(rgb=(255, 128, 0)), 1.0, stage)    # (0,128,255) as BGR
    np.testing.assert_array_equal(frame.image[0, 0], (0, 128, 255))
    assert len(warnings) == 1 and "labelled rgb8" in warnings[0]
