"""make demo's script: a short run writes the summary, plots and video; Ctrl-C keeps results."""
import json
import os
import signal
import subprocess
import sys
import time

from paths import REPO
DEMO = os.path.join(REPO, "scripts", "demo.py")


def test_short_demo_writes_summary_plots_and_video(tmp_path):
    out = tmp_path / "demo"
    res = subprocess.run([sys.executable, DEMO, "--out", str(out), "--parking", "cone_too_close,"
                          "big_cone_parking", "--parking-speeds", "3", "--line-speeds", "3",
                          "--line-distance", "15", "--no-cv"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert "[demo  1/5] parking cone_too_close: parked" in res.stdout   # 5th: RGB parking
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["interrupted"]
    park = {r["name"]: r for r in summary["parking"]}
    assert park["cone_too_close"]["success"] and park["big_cone_parking"]["success"]
    assert 0.46 <= park["big_cone_parking"]["gap_m"] <= 0.61
    assert summary["line"][0]["distance_m"] >= 15 and summary["line"][0]["rms_cross_track_m"] < 0.3
    for name in ("parking_errors.png", "parking_errors_speeds.png", "parking_trajectories.png",
                 "line_cross_track.png", "line_trajectory.png", "seg_camera.mp4",
                 "seg_camera.gif", "rgb_camera.mp4", "rgb_camera.gif", "summary.md"):
        assert (out / name).stat().st_size > 500, name
        if name != "summary.md":
            assert name in summary["files"]
    assert "| big_cone_parking |" in (out / "summary.md").read_text()
    rgb = summary["rgb_parking"]
    assert len(rgb) == 1 and rgb[0]["lighting_seed"] == 1 and rgb[0]["success"], rgb
    assert 0.46 <= rgb[0]["gap_m"] <= 0.61
    assert "| big_cone_parking@rgb_light1 |" in (out / "summary.md").read_text()


def test_ctrl_c_keeps_what_finished(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.Popen([sys.executable, DEMO, "--out", str(out), "--parking",
                             "cone_too_close,cone_far,cone_far", "--no-cv", "--no-video",
                             "--rgb-lighting", ""],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # wait for the first run's progress line, then interrupt the second
    seen = _wait_for(proc, "parking cone_too_close")
    time.sleep(1.0)
    proc.send_signal(signal.SIGINT)
    rest, _ = proc.communicate(timeout=120)
    seen += rest
    assert proc.returncode == 130, seen[-3000:]
    assert "Traceback" not in seen
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True
    assert [r["name"] for r in summary["parking"]] == ["cone_too_close"]
    assert (out / "runs" / "parking_cone_too_close.csv").stat().st_size > 100
    assert "INTERRUPTED" in (out / "summary.md").read_text()


def _demo(*args):
    return [sys.executable, DEMO, *args]


def _wait_for(proc, text, timeout=300):
    seen = ""
    deadline = time.time() + timeout
    while time.time() < deadline:
        line = proc.stdout.readline()
        if not line and proc.poll() is not None:
            break
        seen += line
        if text in line:
            return seen
    raise AssertionError(f"{text!r} never printed:\n{seen[-3000:]}")


def _no_temp_files(out):
    return [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs if ".tmp." in f]


def test_unknown_start_or_speed_fails_before_any_run(tmp_path):
    out = tmp_path / "demo"
    out.mkdir()
    (out / "summary.json").write_text('{"old": true}')
    res = subprocess.run(_demo("--out", str(out), "--parking", "big_cone_parking,cone_lfet",
                               "--line-speeds", "2,fast", "--no-cv"),
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2, res.stdout + res.stderr
    assert "Traceback" not in res.stderr
    assert "unknown start 'cone_lfet'" in res.stderr and "cone_left" in res.stderr
    assert "--line-speeds: '2,fast'" in res.stderr
    assert "[demo" not in res.stdout          # no run started
    assert json.loads((out / "summary.json").read_text()) == {"old": True}   # left alone


def test_previous_runs_files_are_removed_first(tmp_path):
    """One short run into a folder an earlier demo wrote (its manifest lists its files) and
    where the user keeps files of their own: the earlier demo's go, the user's stay, and
    the new manifest lists exactly what this run wrote."""
    out = tmp_path / "demo"
    (out / "runs").mkdir(parents=True)
    earlier = ["line_cross_track.png", "line_trajectory.png", "seg_camera.mp4", "old_extra.png",
               "runs/line_9mps.csv", "summary.json"]
    for name in earlier + [".line_trajectory.tmp.png"]:
        (out / name).write_text("from an older run")
    (out / ".demo_manifest.json").write_text(json.dumps({"files": earlier + ["../outside"]}))
    (tmp_path / "outside").write_text("not the demo's")
    for name in ("notes.txt", "runs/mine.csv", ".mine.tmp.txt"):
        (out / name).write_text("the user's own")
    res = subprocess.run(_demo("--out", str(out), "--parking", "cone_too_close",
                               "--parking-speeds", "", "--line-speeds", "", "--no-cv",
                               "--no-video", "--rgb-lighting", ""),
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    left = sorted(str(p.relative_to(out)) for p in out.rglob("*"))
    assert left == [".demo_manifest.json", ".mine.tmp.txt", "notes.txt",
                    "parking_trajectories.png", "runs", "runs/mine.csv",
                    "runs/parking_cone_too_close.csv", "summary.json", "summary.md"], left
    summary = json.loads((out / "summary.json").read_text())
    assert summary["complete"] and summary["files"] == ["parking_trajectories.png"]
    assert (tmp_path / "outside").exists()
    listed = json.loads((out / ".demo_manifest.json").read_text())["files"]
    assert sorted(listed) == ["parking_trajectories.png", "runs/parking_cone_too_close.csv",
                              "summary.json", "summary.md"]


def _load_demo():
    from script_helpers import load_script
    return load_script("demo")


def _tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def test_a_folder_no_demo_wrote_loses_nothing(tmp_path):
    """The user's own files, some with the names a demo uses (summary.md, runs/, cv_test/,
    a hidden '.x.tmp.y'), in a folder with no manifest: cleaning removes none of them."""
    demo = _load_demo()
    out = tmp_path / "mine"
    (out / "runs").mkdir(parents=True)
    (out / "cv_test").mkdir()
    for name in ("summary.md", "seg_camera.mp4", "runs/results.csv", "cv_test/scores.csv",
                 ".draft.tmp.md", "thesis.tex"):
        (out / name).write_text("the user's own")
    (out / "summary.json").write_text(json.dumps({"files": ["thesis.tex"]}))
    before = _tree(out)
    assert demo.clear_previous(str(out)) == []
    assert _tree(out) == before
    # and the demo will not write over them: named before anything runs
    foreign = demo.foreign_files(str(out), demo.planned_files(["cone_far"], [], [], [], True))
    assert sorted(foreign) == ["seg_camera.mp4", "summary.json", "summary.md"]


def test_cleaning_removes_exactly_what_the_manifest_lists(tmp_path):
    demo = _load_demo()
    out = tmp_path / "demo"
    files = demo.DemoFiles(str(out))
    for rel in ("summary.json", "runs/parking_cone_far.csv", "cv_test/test_scores_cone.csv",
                "seg_camera.mp4"):
        with open(files.path(rel), "w") as handle:
            handle.write("the demo's")
    (out / ".seg_camera.tmp.mp4").write_text("a killed demo's half-written video")
    (out / "runs" / "mine.csv").write_text("the user's own, beside the demo's")
    (out / "notes.txt").write_text("the user's own")
    (tmp_path / "outside.txt").write_text("not in the folder")
    manifest = json.loads((out / demo.MANIFEST).read_text())
    manifest["files"] += ["../outside.txt", str(tmp_path / "outside.txt"), "runs"]
    (out / demo.MANIFEST).write_text(json.dumps(manifest))
    removed = demo.clear_previous(str(out))
    assert sorted(removed) == [".demo_manifest.json", ".seg_camera.tmp.mp4",
                               "cv_test/test_scores_cone.csv", "runs/parking_cone_far.csv",
                               "seg_camera.mp4", "summary.json"]
    assert _tree(out) == ["notes.txt", "runs", "runs/mine.csv"]   # cv_test/ was left empty
    assert (tmp_path / "outside.txt").exists()
    assert demo.foreign_files(str(out), demo.planned_files(["cone_far"], [], [], [], True)) == []


def test_a_folder_an_older_demo_wrote_may_be_overwritten_but_nothing_is_removed(tmp_path):
    """Before the manifest: a demo's summary.json marks the folder as the demo's; its files
    are overwritten by the new run's, none is deleted."""
    demo = _load_demo()
    out = tmp_path / "demo"
    out.mkdir()
    (out / "summary.json").write_text(json.dumps({"camera": {}, "parking": [], "files": [],
                                                  "complete": True}))
    (out / "summary.md").write_text("an older demo's")
    assert demo.clear_previous(str(out)) == []
    assert demo.foreign_files(str(out), demo.planned_files(["cone_far"], [], [], [], False)) == []


def test_the_demo_refuses_a_folder_whose_files_it_would_overwrite(tmp_path):
    demo = _load_demo()
    out = tmp_path / "mine"
    out.mkdir()
    (out / "summary.md").write_text("the user's own")
    code = demo.main(["--out", str(out), "--parking", "cone_far", "--no-cv"])
    assert code == 2
    assert (out / "summary.md").read_text() == "the user's own"
    assert _tree(out) == ["summary.md"]


def test_summary_is_written_after_each_run(tmp_path):
    """Killed outright (no chance to clean up) after the first run: summary.json holds it."""
    out = tmp_path / "demo"
    proc = subprocess.Popen(_demo("--out", str(out), "--parking", "cone_too_close,cone_far",
                                  "--no-cv", "--no-video"),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        _wait_for(proc, "parking cone_too_close")
    finally:
        proc.kill()
        proc.communicate(timeout=60)
    summary = json.loads((out / "summary.json").read_text())
    assert [r["name"] for r in summary["parking"]] == ["cone_too_close"]
    assert summary["complete"] is False
    assert _no_temp_files(out) == []


def test_second_ctrl_c_leaves_valid_summary_and_whole_files(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.Popen(_demo("--out", str(out), "--parking",
                                  "big_cone_parking,cone_far,cone_far", "--no-cv"),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    seen = _wait_for(proc, "parking big_cone_parking")
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    time.sleep(0.3)
    proc.send_signal(signal.SIGINT)
    rest, _ = proc.communicate(timeout=120)
    seen += rest
    assert proc.returncode == 130, seen[-3000:]
    assert "Traceback" not in seen, seen[-3000:]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["complete"] is False
    assert [r["name"] for r in summary["parking"]] == ["big_cone_parking"]
    assert _no_temp_files(out) == []
    for name in summary["files"]:
        assert (out / name).stat().st_size > 500, name
    video = out / "seg_camera.mp4"
    if video.exists():               # written whole before the second Ctrl-C, or not at all
        import cv2
        cap = cv2.VideoCapture(str(video))
        n = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        assert n > 10
        cap.set(cv2.CAP_PROP_POS_FRAMES, n - 1)
        assert cap.read()[0]
