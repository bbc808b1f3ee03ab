"""Cone blob selection on seg images: exact label color, look-alikes, specks, edge flags."""
import dataclasses
import math

import numpy as np
import pytest
import synthetic_seg as ss

from visual_servoing_tesse.config import ConfigError, from_mapping
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.vision.cone import ConeDetector, ConeDetectorParams, draw_debug
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

CAM = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)


def detector(**kw):
    return ConeDetector(ss.CONE, ConeDetectorParams(**kw), hood_rgb=ss.HOOD)


def true_box(cam, xy):
    v, u = np.nonzero(ss.cone_mask(cam, *xy))
    return u.min(), v.min(), u.max(), v.max()


@pytest.mark.parametrize("xy", [(6.0, 0.0), (9.0, 1.5), (14.0, -1.0)])
def test_cone_wins_over_lookalikes_and_specks(xy):
    img = ss.render(CAM, cone=xy, lookalikes=True, specks=400, seed=2)
    det = detector().detect(img)
    assert det is not None
    assert det.bbox == true_box(CAM, xy)
    assert not det.touches_bottom and not det.touches_left and not det.touches_right
    u0, v0, u1, v1 = det.bbox
    assert det.bottom_center_px == (0.5 * (u0 + u1), v1 + 0.5)
    # A speck may touch the cone: the area is the cone's, give or take a pixel or two.
    assert det.area_px == pytest.approx(int(ss.cone_mask(CAM, *xy).sum()), abs=3)
    assert det.mask is not None and det.mask.shape == (480, 720)


def test_lookalike_colors_never_match():
    img = ss.render(CAM, lookalikes=True)
    # Large look-alike areas, one or two dozen units from the cone's color on some channel.
    img[300:380, 100:200] = ss.GUARD
    img[300:380, 300:400] = ss.SIDEWALK_X
    img[300:380, 500:600] = (194 - 9, 253, 94 + 9)
    assert detector().detect(img) is None
    assert detector().color_mask(img).max() == 0


def test_specks_alone_are_not_a_cone():
    img = ss.render(CAM, specks=2000, seed=5)
    assert detector().detect(img) is None


def test_color_tolerance_is_a_few_units():
    img = ss.render(CAM, cone=(7.0, 0.0))
    noisy = img.astype(int)
    cone = ss.cone_mask(CAM, 7.0, 0.0)
    noisy[cone] += np.array([2, -2, 1])
    assert detector().detect(np.clip(noisy, 0, 255).astype(np.uint8)) is not None
    noisy[cone] += np.array([6, 0, 0])
    assert detector().detect(np.clip(noisy, 0, 255).astype(np.uint8)) is None


def test_implausible_blobs_lose_to_the_cone():
    img = ss.render(CAM, cone=(12.0, 0.5))
    # A long thin bar and a ring of the cone's color, both larger than the far cone.
    img[250:252, 20:300] = ss.CONE
    ring = np.zeros(img.shape[:2], np.uint8)
    import cv2
    cv2.circle(ring, (600, 330), 40, 255, 1)
    img[ring > 0] = ss.CONE
    det = detector().detect(img)
    assert det is not None and det.bbox == true_box(CAM, (12.0, 0.5))


def test_close_cone_touches_hood_and_keeps_its_top():
    img = ss.render(CAM, cone=(2.8, 0.0))
    det = detector().detect(img)
    assert det is not None and det.touches_bottom and not det.touches_top
    hood_v = int(round(480 * 0.81))
    assert det.bbox[3] == hood_v - 1
    # Without hood knowledge it cannot tell: the blob ends above the image bottom.
    plain = ConeDetector(ss.CONE, ConeDetectorParams()).detect(img)
    assert plain is not None and not plain.touches_bottom
    by_row = ConeDetector(ss.CONE, ConeDetectorParams(), hood_v=hood_v).detect(img)
    assert by_row.touches_bottom


def test_side_and_bottom_flags_at_the_border():
    img = np.full((100, 200, 3), 255, np.uint8)
    img[60:100, 0:20] = ss.CONE     # cut by the left border and the image bottom
    det = detector().detect(img)
    assert det.touches_left and det.touches_bottom and not det.touches_right
    img = np.full((100, 200, 3), 255, np.uint8)
    img[20:50, 185:200] = ss.CONE
    det = detector().detect(img)
    assert det.touches_right and not det.touches_left and not det.touches_bottom


def test_rejects_non_rgb_arrays_and_params_fail_loudly():
    with pytest.raises(ValueError):
        detector().detect(np.zeros((10, 10), np.uint8))
    with pytest.raises(ConfigError):
        from_mapping(ConeDetectorParams, {"color_tolerance": 3, "colour_tolerance": 2})
    with pytest.raises(ConfigError):
        from_mapping(ConeDetectorParams, {"color_tolerance": 50})


def test_debug_view_marks_box_and_point():
    img = ss.render(CAM, cone=(6.0, 0.0))
    d = detector()
    det = d.detect(img)
    out = draw_debug(img, det, d.mask)
    assert out.shape == img.shape and out.dtype == np.uint8
    u, v = det.bottom_center_px
    assert tuple(out[int(v), int(u)]) == (255, 0, 255)
    assert draw_debug(img, None, d.mask).shape == img.shape


def test_search_below_the_horizon_only():
    img = ss.render(CAM, cone=(10.0, 0.0))
    img[100:200, 50:150] = ss.CONE      # a big cone-colored patch in the sky
    hv = CAM.horizon_v()
    det = ConeDetector(ss.CONE, ConeDetectorParams(), hood_rgb=ss.HOOD, horizon_v=hv).detect(img)
    assert det is not None and det.bbox == true_box(CAM, (10.0, 0.0))
    assert det.mask[:int(hv)].max() == 0
    # Without the horizon the patch wins: it is larger and plausible.
    assert detector().detect(img).bbox[1] == 100


def test_box_preference_window_and_connection():
    from visual_servoing_tesse.vision.cone import BoxPreference
    pref = BoxPreference(1.0)
    assert not pref.preferred(5.0)
    assert pref.preferred(5.0, connected=True)
    pref.box(5.0)
    assert pref.preferred(5.9) and not pref.preferred(6.0)
    only_connection = BoxPreference(0.0)
    only_connection.box(5.0)
    assert not only_connection.preferred(5.0)


def test_detection_problem_and_pixel_problem():
    from visual_servoing_tesse.vision.cone import (ConeDetection, detection_problem,
                                                   pixel_problem)
    det = ConeDetection(bbox=(10, 20, 30, 40), bottom_center_px=(20.0, 40.5), area_px=100,
                        centroid_px=(20.0, 30.0), image_size=(64, 48), touches_bottom=False,
                        touches_left=False, touches_right=False, touches_top=False)
    assert detection_problem(det, 64, 48) is None
    assert detection_problem(det, 640, 480) == "from a 64x48 image, camera_info says 640x480"
    outside = dataclasses.replace(det, bbox=(10, 20, 70, 40))
    assert "is not inside the 64x48 image" in detection_problem(outside, 64, 48)
    nan = dataclasses.replace(det, centroid_px=(float("nan"), 30.0))
    assert detection_problem(nan, 64, 48).startswith("non-finite pixel in")
    assert pixel_problem(-1.0, 48.0, 64, 48) is None
    assert pixel_problem(float("inf"), 1.0, 64, 48) == "is not finite (inf, 1.0)"
    assert pixel_problem(65.0, 1.0, 64, 48) == "(65.0, 1.0) is outside the 64x48 image; dropped"
