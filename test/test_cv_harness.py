"""cv_test.py: IoU convention, CSV parsing, and the CLI run as the course runs it."""

import csv
import os
import shutil
import subprocess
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
from conegen import generate_dataset  # noqa: E402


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
    assert lines[0].startswith("data: the given folder")
    lines = lines[1:]
    assert len(lines) == 4 + 4
    for i, line in enumerate(lines[:4], start=1):
        path, score = line.split()[:2]
        assert path == f"./test_images_cone/test{i}.jpg"
        assert 0.0 <= float(score) <= 1.0
    assert [ln.split()[0] for ln in lines[4:]] == ["mean", "median", "min", "ms/image"]
    assert sorted(os.listdir(overlays)) == sorted(f"test{i}.png" for i in range(1, 5))


def _score_rows(path):
    return list(csv.reader(open(path, newline="")))


def test_cli_all_algorithms_writes_the_course_scores_csv(tiny_dataset, tmp_path):
    res = _run(["cone", "--data", tiny_dataset, "--scores-dir", str(tmp_path)], cwd=CV_DIR)
    assert res.returncode == 0, res.stderr
    rows = _score_rows(tmp_path / "test_scores_cone.csv")
    # The course's rows: algorithm, the CSV's own image path, score; no header.
    assert len(rows) == 3 * 4
    # in the staff's files' order, the score at full precision
    assert [r[0] for r in rows] == ["template_matching"] * 4 + ["SIFT"] * 4 + \
        ["color_segmentation"] * 4
    assert [r[1] for r in rows[:4]] == [f"./test_images_cone/test{i}.jpg" for i in range(1, 5)]
    for row in rows:
        assert len(row) == 3 and 0.0 <= float(row[2]) <= 1.0
    summary = [ln for ln in res.stdout.splitlines() if "ms/image" in ln]
    assert [ln.split()[0] for ln in summary] == ["template_matching", "SIFT",
                                                 "color_segmentation"]
    for ln in summary:
        assert {"mean", "median", "min"} <= set(ln.split())


def test_algorithm_names_course_and_short():
    assert cv_test.algorithm_name("SIFT") == "SIFT"
    assert cv_test.algorithm_name("sift") == "SIFT"
    assert cv_test.algorithm_name("color") == "color_segmentation"
    assert cv_test.algorithm_name("template_matching") == "template_matching"
    with pytest.raises(ValueError, match="unknown algorithm"):
        cv_test.algorithm_name("hough")


def test_unknown_algorithm_is_a_clear_error(tiny_dataset, capsys):
    assert cv_test.main(["cone", "hough", "--data", tiny_dataset]) == 2
    assert "unknown algorithm 'hough'" in capsys.readouterr().err


def test_failing_algorithm_scores_zero_and_says_why(tiny_dataset, tmp_path, monkeypatch,
                                                    capsys):
    def broken(img, template):
        raise RuntimeError("no SIFT here")

    monkeypatch.setitem(cv_test.ALGORITHMS, "SIFT", broken)
    assert cv_test.main(["cone", "--data", tiny_dataset, "--scores-dir", str(tmp_path)]) == 0
    rows = _score_rows(tmp_path / "test_scores_cone.csv")
    sift = [r for r in rows if r[0] == "SIFT"]
    assert len(sift) == 4 and all(float(r[2]) == 0.0 for r in sift)
    out = capsys.readouterr()
    assert "4 failed: RuntimeError: no SIFT here" in out.out
    assert all(0.0 <= float(r[2]) <= 1.0 for r in rows if r[0] == "color_segmentation")


def test_the_harness_passes_a_grayscale_template_and_swaps_for_map(tmp_path, monkeypatch):
    """What the detectors receive, as the course's harness passes it: (image, gray
    template); for map (the map in color, the scrap in gray)."""
    generate_logo = cv_test.generate("citgo", str(tmp_path / "c"), 2, seed=1)
    generate_map = cv_test.generate("map", str(tmp_path / "m"), 2, seed=1)
    assert os.path.isfile(generate_logo) and os.path.isfile(generate_map)
    seen = []

    def spy(img, template):
        seen.append((img.shape, template.shape))
        return ((0, 0), (1, 1))

    monkeypatch.setitem(cv_test.ALGORITHMS, "SIFT", spy)
    assert cv_test.main(["citgo", "sift", "--data", str(tmp_path / "c")]) == 0
    assert all(len(i) == 3 and len(t) == 2 for i, t in seen)  # color photo, gray template
    seen.clear()
    assert cv_test.main(["map", "SIFT", "--data", str(tmp_path / "m")]) == 0
    world = cv2.imread(os.path.join(tmp_path, "m", "test_images_localization",
                                    "basement_fixed.png"))
    assert seen and all(i == world.shape and len(t) == 2 for i, t in seen)  # color map, gray scrap


def _course_layout(tmp_path, with_data=()):
    """A computer_vision/ copy beside a link to src/, with the given course folders in it."""
    cv = tmp_path / "computer_vision"
    cv.mkdir()
    for name in ("cv_test.py", "color_segmentation.py", "sift_template.py"):
        shutil.copy(os.path.join(CV_DIR, name), cv / name)
    os.symlink(os.path.join(REPO, "src"), tmp_path / "src")
    for kind_dir, folder in with_data:
        os.symlink(os.path.join(kind_dir, folder), cv / folder)
    return cv


def test_course_folder_beside_cv_test_is_preferred(tmp_path, tiny_dataset):
    cv = _course_layout(tmp_path, [(tiny_dataset, "test_images_cone")])
    res = subprocess.run([sys.executable, "cv_test.py", "cone", "color"], cwd=cv,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("data: the course's data beside cv_test.py")
    assert "(4 images)" in res.stdout.splitlines()[0]
    assert not (cv / "generated").exists()


def test_no_course_folder_falls_back_to_the_generated_set(tmp_path, monkeypatch):
    monkeypatch.setattr(cv_test, "GENERATED", str(tmp_path / "gen"))
    monkeypatch.setitem(cv_test.GENERATED_COUNT, "map", 3)
    data, which = cv_test.resolve_data("map", here=str(tmp_path))
    assert which == "the project's own generated set"
    assert data == str(tmp_path / "gen" / "map")
    assert len(cv_test.load_dataset(data, "map")) == 3
    # beside cv_test.py wins once the course's folder is there
    os.symlink(os.path.join(data, "test_images_localization"),
               tmp_path / "test_images_localization")
    assert cv_test.resolve_data("map", here=str(tmp_path)) == (
        str(tmp_path), "the course's data beside cv_test.py")
    assert cv_test.resolve_data("map", data="/x")[1] == "the given folder"


COURSE = {"cone": ("cone_dev", "test_images_cone", 10),
          "citgo": ("citgo_dev", "test_images_citgo", 7),
          "map": ("map_dev", "test_images_localization", 5)}


@pytest.mark.parametrize("kind", ["citgo", "map"])
def test_course_way_on_the_dev_data(kind, tmp_path, shared_dir):
    """`python cv_test.py citgo|map` from a course-layout computer_vision/ writes the scores."""
    dev, folder, count = COURSE[kind]
    cv = _course_layout(tmp_path, [(os.path.join(shared_dir, "datasets", dev), folder)])
    res = subprocess.run([sys.executable, "cv_test.py", kind], cwd=cv, capture_output=True,
                         text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    assert res.stdout.startswith("data: the course's data beside cv_test.py")
    rows = _score_rows(cv / "scores" / f"test_scores_{kind}.csv")
    # all three, as the course's harness scores them (color segmentation too, scoring low)
    assert [r[0] for r in rows] == ["template_matching"] * count + ["SIFT"] * count + \
        ["color_segmentation"] * count
    truth = [r[0] for r in csv.reader(open(os.path.join(cv, folder, cv_test.KINDS[kind].csv)))]
    assert [r[1] for r in rows[:count]] == truth  # the staff's spelling of each image
    best = max(np.mean([float(r[2]) for r in rows if r[0] == a])
               for a in ("template_matching", "SIFT"))
    assert best > 0.6, rows  # the staff's best: citgo 0.553, map 0.666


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


def test_no_course_data_says_so_first_and_names_the_generated_images(tmp_path, monkeypatch,
                                                                     capsys):
    monkeypatch.setattr(cv_test, "HERE", str(tmp_path))
    monkeypatch.setattr(cv_test, "GENERATED", str(tmp_path / "generated"))
    monkeypatch.setitem(cv_test.GENERATED_COUNT, "map", 2)
    assert cv_test.main(["map", "--scores-dir", str(tmp_path / "scores")]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("no course data for map (test_images_localization/ beside")
    for need in ("--data DIR", "test_localization.csv", "github.com/mit-rss/visual_servoing",
                 "course_files.py --from DIR --datasets", "generated set"):
        assert need in lines[0], need
    assert lines[1].startswith("data: the project's own generated set")
    rows = _score_rows(tmp_path / "scores" / "test_scores_map.csv")
    assert len(rows) == 3 * 2
    # the images scored, not the course's names
    assert {r[1].rsplit("/", 1)[0] for r in rows} == {
        "./generated/map/test_images_localization"}


@pytest.mark.parametrize("missing", ["test_citgo.csv", "citgo_template.png"])
def test_a_half_copied_course_folder_is_an_error(tmp_path, monkeypatch, capsys, missing):
    folder = tmp_path / "test_images_citgo"
    cv_test.generate("citgo", str(tmp_path), 2, seed=1)
    os.remove(folder / missing)
    monkeypatch.setattr(cv_test, "HERE", str(tmp_path))
    assert cv_test.main(["citgo", "--scores-dir", str(tmp_path / "scores")]) == 2
    err = capsys.readouterr().err
    assert f"has no {missing}: a half-copied course folder" in err
    assert not (tmp_path / "scores").exists()


def test_sift_falling_back_to_template_matching_is_said(tiny_dataset, tmp_path, monkeypatch,
                                                        capsys):
    monkeypatch.setattr(cv_test, "sift_match", lambda img, tmpl: (None, "few matches"))
    assert cv_test.main(["cone", "--data", tiny_dataset, "--scores-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    sift = [ln for ln in out.splitlines() if ln.startswith("SIFT")]
    assert "(4/4 fell back to template matching (few matches))" in sift[0]
    rows = _score_rows(tmp_path / "test_scores_cone.csv")
    tm = [r[2] for r in rows if r[0] == "template_matching"]
    assert [r[2] for r in rows if r[0] == "SIFT"] == tm      # the same boxes: template's
    assert cv_test.main(["cone", "sift", "--data", tiny_dataset]) == 0
    lines = capsys.readouterr().out.splitlines()[1:5]
    assert all(ln.endswith("(fell back to template matching (few matches))") for ln in lines)
