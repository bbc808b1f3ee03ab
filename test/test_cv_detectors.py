"""Cone detectors on rendered images with known boxes, and on the course's photos if present."""

import os
import sys

import cv2
import numpy as np
import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CV_DIR = os.path.join(REPO, "computer_vision")
for _p in (CV_DIR, os.path.join(REPO, "src")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cv_test  # noqa: E402
from color_segmentation import NO_BOX, cd_color_segmentation  # noqa: E402
from sift_template import cd_sift_ransac, cd_template_matching  # noqa: E402
from visual_servoing_tesse.conegen import render_scene, render_template  # noqa: E402

CONE_DEV = os.path.normpath(os.path.join(REPO, "..", "shared", "datasets", "cone_dev"))
ORANGE = (0, 110, 255)  # BGR, a fluorescent cone orange


def _plain_cone(shape=(360, 640), apex=(320, 150), height=120, half_base=45):
    """A flat orange triangle on grey: the simplest cone, with its exact box."""
    img = np.full(shape + (3,), 90, np.uint8)
    x, y = apex
    pts = np.array([[x - 6, y], [x + 6, y], [x + half_base, y + height],
                    [x - half_base, y + height]], np.int32)
    cv2.fillPoly(img, [pts], ORANGE)
    bx, by, bw, bh = cv2.boundingRect(pts)
    return img, ((bx, by), (bx + bw, by + bh))


def test_plain_cone_is_found_tightly():
    img, truth = _plain_cone()
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.9


def test_no_orange_means_no_box():
    img = np.full((360, 640, 3), 120, np.uint8)
    cv2.rectangle(img, (100, 100), (200, 200), (200, 60, 30), -1)  # blue
    assert cd_color_segmentation(img, None) == NO_BOX


def test_cone_cut_by_the_image_border():
    img, _ = _plain_cone(apex=(10, 180), height=160, half_base=60)
    (x0, y0), (x1, y1) = cd_color_segmentation(img, None)
    assert x0 == 0 and 60 <= x1 <= 75 and y1 >= 339


def test_white_bands_do_not_split_the_cone():
    img, truth = _plain_cone(apex=(300, 100), height=200, half_base=60)
    img[150:175] = np.where(img[150:175] == ORANGE, 235, img[150:175])  # two white bands
    img[215:235] = np.where(img[215:235] == ORANGE, 235, img[215:235])
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.85


def test_cone_beats_a_bigger_brown_slab_and_an_orange_band():
    img, truth = _plain_cone(apex=(450, 220), height=80, half_base=30)
    cv2.rectangle(img, (40, 60), (260, 160), (40, 90, 150), -1)  # brown cabinet
    cv2.rectangle(img, (0, 30), (640, 45), (30, 120, 220), -1)  # long orange wall band
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.85


def test_small_far_cone():
    img, truth = _plain_cone(apex=(500, 190), height=30, half_base=12)
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.7


def test_rendered_scenes_are_deterministic():
    a, box_a = render_scene(np.random.default_rng(5))
    b, box_b = render_scene(np.random.default_rng(5))
    assert box_a == box_b
    np.testing.assert_array_equal(a, b)


def test_color_segmentation_on_rendered_scenes():
    """Median IoU on 16 rendered photos is high; most images individually pass 0.5."""
    rng = np.random.default_rng(11)
    scores = []
    for _ in range(16):
        img, truth = render_scene(rng)
        ok, buf = cv2.imencode(".jpg", img, [cv2.IMWRITE_JPEG_QUALITY, 80])
        scores.append(cv_test.iou(truth, cd_color_segmentation(cv2.imdecode(buf, 1), None)))
    assert np.median(scores) > 0.8
    assert np.mean(np.array(scores) > 0.5) >= 0.75


def test_sift_and_template_return_boxes_inside_the_image():
    img, _ = render_scene(np.random.default_rng(2))
    tmpl = render_template(0)
    for det in (cd_sift_ransac, cd_template_matching):
        (x0, y0), (x1, y1) = det(img, tmpl)
        assert 0 <= x0 <= x1 <= 640 and 0 <= y0 <= y1 <= 360


def test_template_matching_finds_the_template_itself():
    tmpl = render_template(0)
    img = np.full((360, 640, 3), 245, np.uint8)
    h, w = tmpl.shape[:2]
    img[100:100 + h, 300:300 + w] = tmpl
    pred = cd_template_matching(img, tmpl, scales=np.array([1.0]))
    assert cv_test.iou(((300, 100), (300 + w, 100 + h)), pred) > 0.9


def _dev_rows():
    if not os.path.isdir(CONE_DEV):
        pytest.skip(f"course photos not found at {CONE_DEV} (kept outside the repo)")
    return cv_test.load_dataset(CONE_DEV)


def test_color_segmentation_on_the_course_photos():
    rows = _dev_rows()
    scores = [cv_test.iou(truth, cd_color_segmentation(cv2.imread(p), None))
              for p, truth in rows]
    assert np.mean(scores) >= 0.9, scores
    assert min(scores) >= 0.7, scores
