"""cv_test.py: IoU convention, CSV parsing, and the CLI run as the course runs it."""

import csv
import os
import subprocess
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
from visual_servoing_tesse.conegen import generate_dataset  # noqa: E402


def test_iou_identical_boxes_is_one():
    box = ((10, 20), (30, 60))
    assert cv_test.iou(box, box) == pytest.approx(1.0)


def test_iou_disjoint_and_touching_boxes():
    assert cv_test.iou(((0, 0), (9, 9)), ((20, 20), (30, 30))) == 0.0
    # Inclusive pixels: boxes sharing the column x=9 overlap by one column.
    shared = cv_test.iou(((0, 0), (9, 9)), ((9, 0), (18, 9)))
    assert shared == pytest.approx(10 / (100 + 100 - 10))
    assert cv_test.iou(((0, 0), (9, 9)), ((10, 0), (19, 9))) == 0.0


def test_iou_nested_box_is_area_ratio():
    outer, inner = ((0, 0), (19, 19)), ((5, 5), (14, 14))  # 400 and 100 pixels
    assert cv_test.iou(outer, inner) == pytest.approx(100 / 400)
    assert cv_test.iou(inner, outer) == pytest.approx(100 / 400)


def test_iou_no_detection_scores_zero_against_a_real_box():
    assert cv_test.iou(((349, 198), (459, 343)), ((0, 0), (0, 0))) == 0.0


def test_parse_box_accepts_the_course_spacing():
    assert cv_test.parse_box("((349,198), (459, 343))") == ((349, 198), (459, 343))
    assert cv_test.parse_box(" ((0, 209),(46,360)) ") == ((0, 209), (46, 360))


def test_summary_mean_median_min():
    assert cv_test.summary([0.5, 1.0, 0.0, 0.9]) == pytest.approx((0.6, 0.7, 0.0))


@pytest.fixture(scope="module")
def tiny_dataset(tmp_path_factory):
    """Four rendered images in the course's layout."""
    out = tmp_path_factory.mktemp("cones")
    generate_dataset(str(out), count=4, seed=3)
    return str(out)


def _run(args, cwd):
    return subprocess.run([sys.executable, os.path.join(CV_DIR, "cv_test.py")] + args,
                          cwd=cwd, capture_output=True, text=True, timeout=300)


def test_generated_layout_matches_the_course(tiny_dataset):
    folder = os.path.join(tiny_dataset, "test_images_cone")
    rows = list(csv.reader(open(os.path.join(folder, "test_images_cone.csv"))))
    assert len(rows) == 4
    assert rows[0][0] == "./test_images_cone/test1.jpg"
    assert cv2.imread(os.path.join(folder, "test1.jpg")).shape == (360, 640, 3)
    assert cv2.imread(os.path.join(folder, "cone_template.png")) is not None


def test_cli_one_algorithm_prints_each_image_then_stats(tiny_dataset, tmp_path):
    overlays = tmp_path / "ov"
    res = _run(["cone", "color", "--data", tiny_dataset, "--save-overlays", str(overlays)],
               cwd=str(tmp_path))  # not computer_vision/: must work from anywhere
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    assert len(lines) == 4 + 3
    for i, line in enumerate(lines[:4], start=1):
        path, score = line.split()[:2]
        assert path.endswith(f"test{i}.jpg")
        assert 0.0 <= float(score) <= 1.0
    assert [ln.split()[0] for ln in lines[4:]] == ["mean", "median", "min"]
    assert sorted(os.listdir(overlays)) == sorted(f"test{i}.jpg" for i in range(1, 5))


def test_cli_all_algorithms_writes_the_scores_csv(tiny_dataset, tmp_path):
    res = _run(["cone", "--data", tiny_dataset, "--scores-dir", str(tmp_path)], cwd=CV_DIR)
    assert res.returncode == 0, res.stderr
    rows = list(csv.reader(open(tmp_path / "test_scores_cone.csv")))
    assert rows[0] == ["image", "truth", "color", "template", "sift"]
    assert len(rows) == 5
    for row in rows[1:]:
        for cell in row[2:]:
            assert 0.0 <= float(cell) <= 1.0


def test_failing_algorithm_stays_in_the_csv_with_its_reason(tiny_dataset, tmp_path,
                                                            monkeypatch):
    def broken(img, template):
        raise RuntimeError("no SIFT here")

    monkeypatch.setitem(cv_test.ALGORITHMS, "sift", broken)
    assert cv_test.main(["cone", "--data", tiny_dataset, "--scores-dir", str(tmp_path)]) == 0
    rows = list(csv.reader(open(tmp_path / "test_scores_cone.csv")))
    col = rows[0].index("sift")
    assert all("no SIFT here" in r[col] for r in rows[1:])
    assert all(0.0 <= float(r[rows[0].index("color")]) <= 1.0 for r in rows[1:])


def test_missing_dataset_is_a_clear_error(tmp_path, capsys):
    assert cv_test.main(["cone", "color", "--data", str(tmp_path)]) == 2
    assert "no dataset CSV" in capsys.readouterr().err


def test_overlay_draws_both_boxes(tmp_path):
    img = np.zeros((50, 60, 3), np.uint8)
    out = tmp_path / "o.png"
    cv_test.save_overlay(img, ((5, 5), (20, 20)), ((30, 10), (50, 40)), str(out))
    vis = cv2.imread(str(out))
    assert tuple(vis[5, 10]) == (0, 255, 0)
    assert tuple(vis[10, 40]) == (255, 0, 255)
