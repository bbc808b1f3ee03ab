"""Color segmentation against the failure modes of real photos (issue 13, cone part).

Each case is built here from a flat synthetic cone (exact box) or, where the course's photos
are beside the repo, from those photos changed the way ``scripts/benchmark_cv.py
--robustness`` changes them; nothing is read from or written to ``../shared``.
"""

import os
import sys

import cv2
import numpy as np
import pytest

from paths import REPO
for _p in (os.path.join(REPO, "computer_vision"), os.path.join(REPO, "src"),
           os.path.join(REPO, "scripts")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import benchmark_cv  # noqa: E402
import cv_test  # noqa: E402
from color_segmentation import NO_BOX, cd_color_segmentation  # noqa: E402
from visual_servoing_tesse.vision import cone_color  # noqa: E402

CONE_DEV = os.path.normpath(os.path.join(REPO, "..", "shared", "datasets", "cone_dev"))
ORANGE = (0, 110, 255)  # BGR, a fluorescent cone orange (OpenCV hue 13)


def _cone(shape=(360, 640), apex=(320, 150), height=120, half_base=45, top=6):
    """A flat orange cone (trapezoid) on grey carpet-like noise, with its exact box."""
    rng = np.random.default_rng(3)
    img = np.clip(rng.normal(95, 6, shape + (3,)), 0, 255).astype(np.uint8)
    x, y = apex
    pts = np.array([[x - top, y], [x + top, y], [x + half_base, y + height],
                    [x - half_base, y + height]], np.int32)
    cv2.fillPoly(img, [pts], ORANGE)
    bx, by, bw, bh = cv2.boundingRect(pts)
    return img, ((bx, by), (bx + bw, by + bh))


def test_a_shelf_of_the_cone_color_beside_the_apex_is_not_the_cone():
    """A wooden shelf of the cone's hue behind the tip and beside its upper part, off the
    cone's axis and never wider than the cone below it (so no neck): the top rows outside the
    wedge of the cone's sides go (dev test3's cabinet)."""
    img, truth = _cone()
    # Same hue and saturation as the cone, darker (V 140, still a seed): one piece with it.
    cv2.rectangle(img, (322, 128), (350, 175), (0, 60, 140), -1)
    box = cd_color_segmentation(img, None)
    assert abs(box[0][1] - truth[0][1]) <= 2, (box, truth)
    assert cv_test.iou(truth, box) > 0.9


def test_the_apex_trim_keeps_a_cone_cut_by_the_top_border():
    """A cone whose tip is above the image shows no apex: nothing is trimmed off its top."""
    img, truth = _cone(apex=(320, -40), height=260, half_base=70, top=8)
    (x0, y0), (x1, y1) = cd_color_segmentation(img, None)
    assert y0 == 0
    assert cv_test.iou(((truth[0][0], 0), truth[1]), ((x0, y0), (x1, y1))) > 0.9


def test_the_apex_trim_keeps_the_tip_above_a_white_band():
    """A traffic cone's tip above its top band is its own: the wedge rule does not cut it."""
    img, truth = _cone(apex=(300, 100), height=200, half_base=60)
    img[130:150] = np.where(img[130:150] == ORANGE, 235, img[130:150])
    box = cd_color_segmentation(img, None)
    assert abs(box[0][1] - truth[0][1]) <= 2, (box, truth)


def test_an_orange_box_standing_beside_the_cone_is_not_joined_to_it():
    """Same orange, same height band, a hand's width away across the floor: two objects."""
    img, truth = _cone()
    cv2.rectangle(img, (380, 200), (470, 269), ORANGE, -1)  # 15 px of floor from the base
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.9


def test_a_cone_split_by_a_shade_streak_is_still_one_cone():
    """The side join still bridges a gap that looks like the cone: its own orange, shaded."""
    img, truth = _cone()
    img[:, 316:326] = np.where(img[:, 316:326] == ORANGE, (0, 50, 115), img[:, 316:326])
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.9


def test_a_big_orange_slab_does_not_beat_a_small_cone():
    """A wall-wide slab of cone orange has more pixels than a far cone but no cone shape."""
    img, truth = _cone(apex=(500, 280), height=20, half_base=8, top=2)
    cv2.rectangle(img, (0, 10), (639, 230), ORANGE, -1)  # 140 000 px against the cone's 250
    assert cv_test.iou(truth, cd_color_segmentation(img, None)) > 0.8


def test_a_far_cone_too_small_for_the_half_size_search_is_found():
    """A cone 5 x 12 px: the half-size search despeckles it away; the full-size retry finds it."""
    img, truth = _cone(apex=(400, 200), height=12, half_base=3, top=1)
    assert cone_color.segment(img) is None  # what the half-size search alone sees
    box = cd_color_segmentation(img, None)
    assert box != NO_BOX
    assert cv_test.iou(truth, box) > 0.5


def test_a_dark_noisy_photo_still_gives_the_cone():
    img, truth = _cone()
    dark, t = benchmark_cv._dark_noisy(img, truth)
    assert dark.mean() < 40
    assert cv_test.iou(t, cd_color_segmentation(dark, None)) > 0.85


@pytest.mark.parametrize("side", ["left", "right"])
def test_cones_cut_by_the_side_border(side):
    img, truth = _cone()
    cut, t = benchmark_cv._border(side)(img, truth)
    assert cut.shape[1] < img.shape[1] and t[1][0] <= cut.shape[1]
    assert cv_test.iou(t, cd_color_segmentation(cut, None)) > 0.85


def test_robustness_changes_keep_their_truth_boxes_on_the_cone():
    """The benchmark's changes move the truth box with the cone (or the figures mean nothing)."""
    img, truth = _cone()
    for name, change in benchmark_cv.ROBUSTNESS:
        changed, t = change(img, truth)
        (x0, y0), (x1, y1) = t
        assert 0 <= x0 < x1 <= changed.shape[1] and 0 <= y0 < y1 <= changed.shape[0], name
        inside = changed[y0:y1, x0:x1].reshape(-1, 3).astype(int)
        orange = (inside[:, 2] > inside[:, 0] + 40).mean()
        assert orange > 0.3, (name, orange)  # the cone is still there, under its box


def _dev_rows():
    if not os.path.isdir(CONE_DEV):
        pytest.skip(f"course photos not found at {CONE_DEV} (kept outside the repo)")
    return cv_test.load_dataset(CONE_DEV)


@pytest.mark.parametrize("name", ["orange slab beside", "cut by left border", "3x farther",
                                  "low light x0.35"])
def test_course_photos_under_real_photo_changes(name):
    """The course's photos changed at run time: each change keeps a mean IoU above 0.85."""
    change = dict(benchmark_cv.ROBUSTNESS)[name]
    scores = []
    for path, truth in _dev_rows():
        img, t = change(cv2.imread(path), truth)
        scores.append(cv_test.iou(t, cd_color_segmentation(img, None)))
    assert np.mean(scores) > 0.85, scores
