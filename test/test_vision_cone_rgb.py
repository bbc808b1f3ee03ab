"""The color cone detector (cone_detector's ``color`` mode) on synthetic color frames."""
import dataclasses
import math

import numpy as np
import pytest

from synthetic_rgb import render
from synthetic_seg import cone_mask
from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.perception import ConePipeline, load_perception_params
from visual_servoing_tesse.vision.cone_color import find_box, segment
from visual_servoing_tesse.vision.cone_rgb import ColorConeDetector, ColorConeParams

CAM = PinholeCamera.from_fov(640, 360, math.radians(60), CameraMount(1.50, 0.05, 1.03))
HORIZON = math.floor(CAM.k[1, 2])


def detector(**kw) -> ColorConeDetector:
    return ColorConeDetector(ColorConeParams(**kw), horizon_v=HORIZON, camera=CAM)


def truth_box(x, y):
    vs, us = np.nonzero(cone_mask(CAM, x, y))
    return us.min(), vs.min(), us.max(), vs.max()


@pytest.mark.parametrize("x, y", [(6.0, 0.3), (8.0, -1.5), (10.0, 1.0), (15.0, -0.5)])
def test_whole_cone_box_is_its_pixels(x, y):
    det = detector().detect(render(CAM, (x, y)))
    assert det is not None
    np.testing.assert_allclose(det.bbox, truth_box(x, y), atol=1)
    assert not (det.touches_bottom or det.touches_left or det.touches_right or det.touches_top)
    assert det.bottom_center_px[1] == det.bbox[3] + 0.5
    assert det.mask.shape == (CAM.height, CAM.width) and det.area_px > 20


@pytest.mark.parametrize("x", [2.6, 3.0, 4.0])
def test_hood_hides_the_base(x):
    """Close up the hood cuts the cone (also where only its white band rests on the hood):
    the base is reported hidden, the box reaches down to the hood."""
    det = detector().detect(render(CAM, (x, 0.3)))
    assert det is not None and det.touches_bottom
    hood_row = detector().hood_rows(CAM.width, CAM.height)
    u = int(round(det.bottom_center_px[0]))
    assert abs(det.bbox[3] + 1 - hood_row[u]) <= 2


def test_without_hood_model_only_the_image_bottom_hides_the_base():
    det = ColorConeDetector(ColorConeParams(hood_top=10.0), horizon_v=HORIZON,
                            camera=CAM).detect(render(CAM, (3.0, 0.3), hood=False))
    assert det is not None and det.touches_bottom   # the image bottom cuts it
    det = ColorConeDetector(ColorConeParams(hood_top=10.0), horizon_v=HORIZON,
                            camera=CAM).detect(render(CAM, (8.0, 0.3), hood=False))
    assert det is not None and not det.touches_bottom


def test_no_cone_no_detection():
    d = detector()
    assert d.detect(render(CAM, None)) is None
    assert d.mask is None


def test_orange_above_the_horizon_is_no_cone():
    """An orange board above the horizon: skipped with the horizon, found without it."""
    frame = render(CAM, None, sign=True)
    assert detector().detect(frame) is None
    assert ColorConeDetector(ColorConeParams()).detect(frame) is not None
    det = detector().detect(render(CAM, (9.0, 0.0), sign=True))
    np.testing.assert_allclose(det.bbox, truth_box(9.0, 0.0), atol=1)


@pytest.mark.parametrize("brightness", [0.35, 0.6, 1.3])
def test_exposure(brightness):
    det = detector().detect(render(CAM, (7.0, 0.5), brightness=brightness, seed=3))
    assert det is not None
    np.testing.assert_allclose(det.bbox, truth_box(7.0, 0.5), atol=2)


def test_channel_order_is_the_conversion_only():
    """RGB frames with rgb=True and the same frame as BGR photo give the same box: one
    implementation (the course's BGR cd_color_segmentation runs the same code)."""
    frame = render(CAM, (6.0, -0.4))
    rgb = segment(frame, rgb=True, scale=1, min_area_frac=5e-5)
    bgr = segment(np.ascontiguousarray(frame[:, :, ::-1]), rgb=False, scale=1,
                  min_area_frac=5e-5)
    assert rgb.box == bgr.box
    assert find_box(frame, rgb=True) == find_box(np.ascontiguousarray(frame[:, :, ::-1]))
    det = ColorConeDetector(ColorConeParams(), horizon_v=HORIZON, camera=CAM, rgb=False)
    np.testing.assert_array_equal(det.detect(frame[:, :, ::-1].copy()).bbox,
                                  detector().detect(frame).bbox)


def test_bad_input_raises_value_error():
    with pytest.raises(ValueError):
        detector().detect(np.zeros((10, 10), np.uint8))


@pytest.mark.parametrize("x, y", [(5.0, -1.0), (8.0, 1.0), (12.0, 0.5), (15.0, -1.0)])
def test_pipeline_color_mode_locates_the_cone(x, y):
    """ConePipeline builds the color detector from detector_mode and places the cone within
    5% of its range (the synthetic cone is the params' prior size)."""
    params = load_perception_params()
    params.cone_detector = dataclasses.replace(params.cone_detector, detector_mode="color")
    pipe = ConePipeline(load_labels(), params.cone_detector, params.homography, CAM)
    assert isinstance(pipe.detector, ColorConeDetector)
    xy = pipe(render(CAM, (x, y)))
    assert xy is not None
    assert math.hypot(xy[0] - x, xy[1] - y) <= 0.05 * math.hypot(x, y)


def test_pipeline_seg_mode_is_the_default():
    params = load_perception_params()
    pipe = ConePipeline(load_labels(), params.cone_detector, params.homography, CAM)
    assert params.cone_detector.detector_mode == "seg"
    assert not isinstance(pipe.detector, ColorConeDetector)


def test_pipeline_color_mode_close_up_after_learning_the_size():
    """Driving up to the cone: the full views teach the size, then the hood-cut views close
    up are placed from the visible top and width, within 5% of range."""
    params = load_perception_params()
    params.cone_detector = dataclasses.replace(params.cone_detector, detector_mode="color")
    pipe = ConePipeline(load_labels(), params.cone_detector, params.homography, CAM)
    for x in np.linspace(9.0, 5.0, 15):
        pipe(render(CAM, (float(x), 0.2)))
    assert pipe.learner.learned is not None
    for x in (4.0, 3.5, 3.0):
        xy = pipe(render(CAM, (x, 0.2)))
        assert pipe.last_detection.touches_bottom
        assert math.hypot(xy[0] - x, xy[1] - 0.2) <= 0.05 * x


def test_camera_files_as_the_launch_files_load_them():
    """camera seg changes nothing; rgb and zed pick the color detector and their topics."""
    seg = load_perception_params(camera="seg")
    assert seg.cone_detector.detector_mode == "seg"
    assert seg.cone_detector.image_topic == "/tesse/seg_cam/rgb/image_raw"
    rgb = load_perception_params(camera="rgb")
    assert rgb.cone_detector.detector_mode == "color"
    assert rgb.homography.camera_info_topic == "/tesse/left_cam/camera_info"
    zed = load_perception_params(camera="zed")
    assert zed.cone_detector.image_topic == "/zed/zed_node/rgb/image_rect_color"
    assert zed.cone_detector.color_detector.hood_top == 10.0      # no hood in view
    assert zed.homography.camera_mount == zed.cone_detector.camera_mount
    assert zed.homography.camera_mount.z < 0.5                    # a 1/10 car
    with pytest.raises(ValueError, match="camera must be one of"):
        load_perception_params(camera="thermal")
