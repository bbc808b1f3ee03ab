"""scripts/briefing.py: docs/briefing/figures.json is what the package produces now.

The full check (every figure: 24 closed-loop runs, 21 min wall at load 30 on 2 cores) is
``make briefing CHECK=1``; here the cheap figures are recomputed (homography: static renders;
module1_failures: Module 1 on the project's generated sets, about 15 s of CPU), a changed
number must fail naming its figure, and the runner's line-law option is exercised.
"""
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

from visual_servoing_tesse.evaluation.runner import EvalConfig, run_line_follow

from script_helpers import ROOT

sys.path.insert(0, os.path.join(ROOT, "scripts"))
import briefing  # noqa: E402  (scripts/briefing.py: its dataclasses need a registered module)

SCRIPT = os.path.join(ROOT, "scripts", "briefing.py")
FIGURES = os.path.join(ROOT, "docs", "briefing", "figures.json")
CHEAP = "homography,module1_failures"


def _check(*args, timeout=600):
    return subprocess.run([sys.executable, SCRIPT, "--check", *args], capture_output=True,
                          text=True, timeout=timeout, cwd=ROOT)


def test_every_figure_is_in_the_committed_data():
    with open(FIGURES) as fh:
        data = json.load(fh)
    assert list(data) == briefing.NAMES
    for name in briefing.NAMES:
        assert data[name], name
    for png in ("parking_speeds", "line_speeds", "line_lookaheads", "parking_gain_sweep",
                "lookahead_law", "homography", "module1_iou", "module1_worst",
                "parking_error_x_error", "parking_error_y_error", "parking_error_distance_error"):
        path = os.path.join(ROOT, "docs", "briefing", png + ".png")
        assert os.path.isfile(path), path
        assert os.path.getsize(path) < 150_000, path        # small PNGs


def test_the_cheap_figures_match_what_the_package_produces():
    r = _check("--only", CHEAP)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "match" in r.stdout


def test_a_changed_number_fails_naming_its_figure(tmp_path):
    with open(FIGURES) as fh:
        data = json.load(fh)
    data["homography"]["x_7_y_0"]["error_m"] += 0.05
    (tmp_path / "figures.json").write_text(json.dumps(data))
    r = _check("--only", "homography", "--out", str(tmp_path))
    assert r.returncode == 1
    assert "homography: x_7_y_0.error_m" in r.stderr and "FAILED for homography" in r.stderr


def test_differences_tolerance_texts_and_keys():
    diff = briefing.differences
    assert diff("f", {"a": 6.95}, {"a": 6.95 + 0.01}) == []           # within 0.002 + 0.2 %
    assert diff("f", {"a": 7.00}, {"a": 6.95})                         # one 0.05 s tick
    assert diff("f", {"w": "test1.jpg"}, {"w": "test2.jpg"})
    assert diff("f", {"n": 3}, {"n": 4}) and diff("f", {"ok": True}, {"ok": False})
    assert "no longer measured" in diff("f", {}, {"gone": 1.0})[0]
    assert "not in figures.json" in diff("f", {"new": 1.0}, {})[0]
    assert diff("f", {"a": None}, {"a": None}) == [] and diff("f", {"a": 1.0}, {"a": None})


def test_unknown_figure_is_refused():
    r = subprocess.run([sys.executable, SCRIPT, "--only", "nope"], capture_output=True,
                       text=True, cwd=ROOT, timeout=120)
    assert r.returncode == 2 and "unknown figure" in r.stderr


def test_the_parking_law_on_the_lookahead_point_follows_the_line():
    """The handout's line follower (EvalConfig.line_law "parking"): it stays near the line,
    though farther off than pure pursuit (docs/briefing.md has the measured figures)."""
    cfg = EvalConfig(line_law="parking", gains={"k_speed": 2.0})
    r = run_line_follow("line_follower_flat", 2.0, 25.0, cfg)
    assert r.distance >= 24.0 and r.lost_frames == 0
    assert r.max_cross_track < 0.6 and math.isfinite(r.rms_cross_track)
    assert set(r.trace.column("phase")) <= {"follow", "idle"}
    with pytest.raises(ValueError, match="line_law"):
        EvalConfig(line_law="stanley")


def test_the_pure_pursuit_default_is_unchanged():
    a = run_line_follow("line_follower_flat", 3.0, 15.0, EvalConfig())
    b = run_line_follow("line_follower_flat", 3.0, 15.0, EvalConfig(line_law="pure_pursuit"))
    assert a.rms_cross_track == b.rms_cross_track and a.distance == b.distance


@pytest.mark.skipif(shutil.which("make") is None, reason="no make")
def test_make_briefing_passes_check_to_the_script():
    r = subprocess.run(["make", "-n", "briefing", "CHECK=1", "BRIEFING_ARGS=--only homography"],
                       capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert r.returncode == 0
    assert "scripts/briefing.py --check --only homography" in r.stdout


def test_parking_error_comments_keep_the_course_md5():
    """msg/parking_error.msg documents its fields in comments: the md5 stays the course's."""
    genmsg = pytest.importorskip("genmsg")
    from genmsg import msg_loader
    ctx = genmsg.MsgContext.create_default()
    path = os.path.join(ROOT, "msg", "parking_error.msg")
    spec = msg_loader.load_msg_from_file(ctx, path, "visual_servoing_tesse/parking_error")
    assert genmsg.compute_md5(ctx, spec) == "4810d4b49fe73bd2860279ae911c9e0e"
    with open(path) as fh:
        text = fh.read()
    assert "distance_error = sqrt(x_error^2 + y_error^2)" in text
