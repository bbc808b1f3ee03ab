"""make demo's script: a short run writes the summary, plots and video; Ctrl-C keeps results."""
import json
import os
import signal
import subprocess
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEMO = os.path.join(REPO, "scripts", "demo.py")


def test_short_demo_writes_summary_plots_and_video(tmp_path):
    out = tmp_path / "demo"
    res = subprocess.run([sys.executable, DEMO, "--out", str(out), "--parking", "cone_too_close,"
                          "big_cone_parking", "--parking-speeds", "3", "--line-speeds", "3",
                          "--line-distance", "15", "--no-cv"],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stdout[-3000:] + res.stderr[-3000:]
    assert "[demo  1/4] parking cone_too_close: parked" in res.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert not summary["interrupted"]
    park = {r["name"]: r for r in summary["parking"]}
    assert park["cone_too_close"]["success"] and park["big_cone_parking"]["success"]
    assert 0.46 <= park["big_cone_parking"]["gap_m"] <= 0.61
    assert summary["line"][0]["distance_m"] >= 15 and summary["line"][0]["rms_cross_track_m"] < 0.3
    for name in ("parking_errors.png", "parking_errors_speeds.png", "parking_trajectories.png",
                 "line_cross_track.png", "line_trajectory.png", "seg_camera.mp4",
                 "seg_camera.gif", "summary.md"):
        assert (out / name).stat().st_size > 500, name
        if name != "summary.md":
            assert name in summary["files"]
    assert "| big_cone_parking |" in (out / "summary.md").read_text()


def test_ctrl_c_keeps_what_finished(tmp_path):
    out = tmp_path / "demo"
    proc = subprocess.Popen([sys.executable, DEMO, "--out", str(out), "--parking",
                             "cone_too_close,cone_far,cone_far", "--no-cv", "--no-video"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    # wait for the first run's progress line, then interrupt the second
    deadline = time.time() + 300
    seen = ""
    while time.time() < deadline:
        line = proc.stdout.readline()
        seen += line
        if "parking cone_too_close" in line:
            break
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
