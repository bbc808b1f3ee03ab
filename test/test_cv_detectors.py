"""Cone detectors on rendered images with known boxes, and on the course's photos if present."""

import os
import sys

import cv2
import numpy as np
import pytest

from paths import REPO
CV_DIR = os.path.join(REPO, "computer_vision")
for _p in (CV_DIR, os.path.join(REPO, "src")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cv_test  # noqa: E402
from color_segmentation import NO_BOX, cd_color_segmentation  # noqa: E402
from sift_template import cd_sift_ransac, cd_template_matching  # noqa: E402
from conegen import render_scene, render_template  # noqa: E402
from templategen import (cut_scrap, render_logo,  # noqa: E402
                                               render_logo_scene, render_map)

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


# ---------------------------------------------------------------- the course's calling convention

DETECTORS = (cd_color_segmentation, cd_template_matching, cd_sift_ransac)


def _inside(box, shape):
    (x0, y0), (x1, y1) = box
    return all(isinstance(v, int) for v in (x0, y0, x1, y1)) and \
        0 <= x0 <= x1 < shape[1] + 1 and 0 <= y0 <= y1 < shape[0] + 1


def _logo_scene(seed=4):
    logo = render_logo()
    img, truth = render_logo_scene(np.random.default_rng(seed), logo)
    return img, truth, logo


def test_template_detectors_take_the_grayscale_template_the_harness_reads():
    img, truth, logo = _logo_scene()
    gray = cv2.cvtColor(logo, cv2.COLOR_BGR2GRAY)
    for det in (cd_template_matching, cd_sift_ransac):
        for tmpl in (gray, logo):  # the course's gray template, and a color one
            box = det(img, tmpl)
            assert _inside(box, img.shape)
            assert cv_test.iou(truth, box) > 0.6, (det.__name__, tmpl.ndim, box, truth)


def test_map_swap_gray_map_and_color_scrap():
    rng = np.random.default_rng(2)
    world = render_map(rng)
    gray_world = cv2.cvtColor(world, cv2.COLOR_BGR2GRAY)
    scores = []
    for _ in range(4):
        scrap, truth = cut_scrap(rng, world)
        for det in (cd_template_matching, cd_sift_ransac):
            box = det(gray_world, scrap)  # the course's map call: (gray map, color scrap)
            assert _inside(box, gray_world.shape)
            scores.append(cv_test.iou(truth, box))
        assert cd_color_segmentation(gray_world, scrap) == NO_BOX  # no color, no cone, no raise
    assert np.median(scores) > 0.8, scores


@pytest.mark.parametrize("det", DETECTORS, ids=lambda d: d.__name__)
def test_odd_inputs_return_a_box_not_an_exception(det):
    img = np.full((120, 160, 3), 128, np.uint8)
    tmpl = np.full((30, 20), 200, np.uint8)
    cases = [
        (img, tmpl),  # flat template: no features, no correlation
        (img, np.zeros((0, 0), np.uint8)),  # empty template
        (img, None),
        (img, np.full((400, 500), 9, np.uint8)),  # template larger than the image
        (np.zeros((0, 0, 3), np.uint8), tmpl),  # empty image
        (img[:, :, 0], tmpl),  # grayscale image
        (np.dstack([img, img[:, :, :1]]), tmpl),  # BGRA
        (np.random.default_rng(0).integers(0, 255, (120, 160, 3), dtype=np.uint8),
         np.random.default_rng(1).integers(0, 255, (30, 20), dtype=np.uint8)),  # noise
    ]
    for a, b in cases:
        box = det(a, b)
        assert isinstance(box, tuple) and len(box) == 2
        shape = a.shape if a.size else (1, 1)
        assert _inside(box, shape) or box == NO_BOX


def test_sift_homography_is_sanity_checked():
    from sift_template import _plausible
    square = np.float32([[0, 0], [99, 0], [99, 99], [0, 99]])
    assert _plausible(square * 0.5 + 10, 100, 100)
    assert _plausible(np.float32([[0, 0], [80, 10], [80, 70], [0, 99]]), 100, 100)  # perspective
    assert not _plausible(square[[1, 0, 3, 2]], 100, 100)  # mirrored
    assert not _plausible(np.float32([[0, 0], [99, 99], [99, 0], [0, 99]]), 100, 100)  # bow tie
    assert not _plausible(square * 0.05, 100, 100)  # a 5 px speck
    assert not _plausible(np.float32([[0, 0], [99, 0], [60, 5], [40, 5]]), 100, 100)  # collapsed


def test_sift_falls_back_to_template_matching_when_matches_are_few(monkeypatch):
    import sift_template
    img, truth, logo = _logo_scene()
    monkeypatch.setattr(sift_template, "MIN_MATCHES", 10 ** 6)  # SIFT can never succeed
    assert sift_template.sift_match(img, logo) == (None, "few matches")
    assert cd_sift_ransac(img, logo) == cd_template_matching(img, logo)
    assert cv_test.iou(truth, cd_sift_ransac(img, logo)) > 0.6


def test_sift_finds_a_textured_logo_by_homography():
    import sift_template
    logo = render_logo()
    img = np.full((300, 400, 3), 90, np.uint8)
    quad = np.float32([[100, 40], [300, 95], [300, 185], [100, 250]])  # strong perspective
    hom = cv2.getPerspectiveTransform(np.float32([[0, 0], [139, 0], [139, 135], [0, 135]]),
                                      quad)
    warped = cv2.warpPerspective(logo, hom, (400, 300))
    mask = cv2.warpPerspective(np.full(logo.shape[:2], 255, np.uint8), hom, (400, 300)) > 0
    img[mask] = warped[mask]
    box, how = sift_template.sift_match(img, cv2.cvtColor(logo, cv2.COLOR_BGR2GRAY))
    assert how == "homography"  # a similarity cannot fit this view: the homography wins
    # OpenCV 5.1's SIFT: 17 matches, 14 inliers, IoU 0.89; 4.8's (the oldest pins, Debian 11):
    # 15 matches, 9 inliers, IoU 0.77, the far corner loose. Both find the logo, not the scene.
    assert cv_test.iou(((100, 40), (300, 250)), box) > 0.72


def test_generated_sets_score_well_with_their_detectors():
    """The project's own logo and map sets (the data every test can run on)."""
    rng = np.random.default_rng(7)
    logo = cv2.cvtColor(render_logo(), cv2.COLOR_BGR2GRAY)
    logo_scores = []
    for _ in range(8):
        img, truth = render_logo_scene(rng, render_logo())
        logo_scores.append(cv_test.iou(truth, cd_sift_ransac(img, logo)))
    assert np.median(logo_scores) > 0.75, logo_scores


def test_an_orange_bar_touching_the_apex_is_cut_off():
    """A desk edge or box of the cone's own orange right on its tip: the box stops at the neck."""
    img, truth = _plain_cone(apex=(320, 150), height=120, half_base=45)
    cv2.rectangle(img, (250, 138), (400, 149), (10, 100, 235), -1)  # orange bar on the apex
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.85


def test_an_underexposed_photo_still_finds_the_cone_not_the_wood():
    """Everything darker by one factor (V of the cone's face 115 < VAL_SEED): thresholds follow."""
    img, truth = _plain_cone(apex=(450, 220), height=80, half_base=30)
    cv2.rectangle(img, (40, 60), (200, 160), (40, 90, 150), -1)  # brown cabinet
    dark = (img.astype(np.float32) * 0.45).astype(np.uint8)
    assert cv_test.iou(truth, cd_color_segmentation(dark, None)) > 0.85


def test_a_color_template_is_matched_on_color():
    """Given a color template (cv_test --color-template), a* lifts the orange cone off the room."""
    rng = np.random.default_rng(21)
    tmpl = render_template(0)
    gray_t = cv2.cvtColor(tmpl, cv2.COLOR_BGR2GRAY)
    color, gray = [], []
    for _ in range(8):
        img, truth = render_scene(rng)
        color.append(cv_test.iou(truth, cd_template_matching(img, tmpl)))
        gray.append(cv_test.iou(truth, cd_template_matching(img, gray_t)))
    assert np.mean(color) > np.mean(gray) + 0.2, (color, gray)
    world = render_map(np.random.default_rng(3))  # grey map in color: flat a*, gray is used
    scrap, truth = cut_scrap(np.random.default_rng(4), world)
    assert cd_template_matching(world, scrap) == cd_template_matching(
        cv2.cvtColor(world, cv2.COLOR_BGR2GRAY), scrap)


def test_a_scrap_cut_at_1_to_1_is_found_at_its_exact_size():
    """A crop of the map at its own size is found to the pixel (the stretch factors alone are
    4 % apart, 1-2 px on such a crop; the pixel polish closes that: map_scrap3 of the course)."""
    rng = np.random.default_rng(5)
    world = render_map(rng)
    gray_world = cv2.cvtColor(world, cv2.COLOR_BGR2GRAY)
    exact = []
    for _ in range(6):
        _, ((x0, y0), (x1, y1)) = cut_scrap(rng, world)  # a distinctive place in the map
        crop = gray_world[y0:y1 + 1, x0:x1 + 1]
        exact.append(cd_template_matching(gray_world, crop) == ((x0, y0), (x1, y1)))
    assert sum(exact) >= 5, exact
