"""The ROS-free closed-loop runner, its plots and the evaluate.py command line (short runs)."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from visual_servoing_tesse.evaluation import plots
from visual_servoing_tesse.evaluation.runner import (EvalConfig, ParkingStart,
                                                     lookahead_for_speed, parking_starts,
                                                     run_line_follow, run_parking)
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams

from paths import REPO as ROOT


@pytest.fixture(scope="module")
def parked():
    return run_parking(ParkingStart("cone_left", "cone_left"))


def test_parks_from_the_left_and_judges_by_ground_truth(parked):
    r = parked
    assert r.success, r.reason
    assert 0.46 <= r.gap <= 0.61 and abs(r.bearing_deg) <= 2.0
    assert r.initial_range == pytest.approx(math.hypot(8.0, 3.5), abs=1e-6)
    assert 0.0 < r.time_to_park < r.time <= 40.0
    tr = r.trace
    t = tr.column("t")
    np.testing.assert_allclose(np.diff(t), 0.05, atol=1e-6)          # 20 Hz control
    # The published errors track the ground truth within a few centimetres at the end.
    assert abs(tr.column("x_error")[-1] - tr.column("true_x_error")[-1]) < 0.05
    assert tr.column("phase")[-1] == "parked"
    assert np.mean(tr.column("measured")) > 0.9                       # 20 Hz images
    assert np.all(np.isfinite(tr.column("cmd_speed")))


def test_too_close_start_backs_up():
    """Nearer than the target, base under the hood: the car only backs up, never coming
    nearer the cone than it started."""
    r = run_parking(ParkingStart("cone_too_close", "cone_too_close"))
    assert r.success, r.reason
    assert np.all(r.trace.column("cmd_speed") <= 1e-9)
    cx, cy = r.cone_world                       # the cone's range from base_link_gt, true
    rng = np.hypot(cx - r.trace.column("x"), cy - r.trace.column("y"))
    assert np.nanmin(rng) >= rng[0] - 0.01


def test_small_camera_near_side_start_maneuvers():
    cfg = EvalConfig(camera=CameraParams(width=640, height=360))
    r = run_parking(ParkingStart("random_1001", "big_cone_parking", 1001), cfg)
    assert r.success, r.reason
    assert "backup" in set(r.trace.column("phase"))


def test_parking_starts():
    starts = parking_starts(3, seed=10)
    assert [s.name for s in starts[-3:]] == ["random_010", "random_011", "random_012"]
    assert starts[0].track == "big_cone_parking" and starts[0].seed is None
    assert len(parking_starts(2, named=False)) == 2


def test_line_follow_short():
    r = run_line_follow("line_follower_flat", speed=4.0, distance=45.0)
    assert r.distance >= 45.0 and r.lost_frames == 0
    assert r.lookahead == pytest.approx(lookahead_for_speed(4.0)) == pytest.approx(6.0)
    assert r.rms_cross_track < 0.25 and r.max_cross_track < 0.7
    assert np.nanmax(np.abs(r.trace.column("cross_track"))) == pytest.approx(r.max_cross_track)
    assert r.rms_estimate_error < 0.1     # the controller's own cross-track estimate


def test_plots_write_pngs(parked, tmp_path):
    line = run_line_follow("line_dashed", speed=3.0, distance=10.0)
    crit = EvalConfig().criteria
    paths = [plots.plot_parking_errors([parked], str(tmp_path / "e.png"), crit),
             plots.plot_parking_trajectories([parked], str(tmp_path / "t.png"), crit),
             plots.plot_line_errors([line], str(tmp_path / "l.png")),
             plots.plot_success_table([{"kind": "x", "runs": 1, "successes": 1, "rate": 1.0,
                                        "median_gap_m": 0.5, "median_abs_bearing_deg": 0.1,
                                        "median_time_to_park_s": 3.0}],
                                      str(tmp_path / "s.png"))]
    for p in paths:
        with open(p, "rb") as handle:
            assert handle.read(8) == b"\x89PNG\r\n\x1a\n"


def test_evaluate_command_line(tmp_path):
    out = tmp_path / "eval"
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "evaluate.py"), "--parking", "1",
           "--no-named", "--seed", "5", "--parking-speeds", "2", "--speed-start", "cone_ahead",
           "--line-speeds", "", "--jobs", "1", "--camera", "640x360@60", "--stress", "1",
           "--rgb", "1", "--rgb-lighting", "3", "--conventions", "0", "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert "[  1/5]" in done.stdout and "[  5/5]" in done.stdout   # park, speed, 2 stress, rgb
    assert "## RGB parking (640x360" in done.stdout and "| lighting 3 | 1 |" in done.stdout
    assert "## Safety stress" in done.stdout and "Closest approach" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["camera"] == {"width": 640, "height": 360, "vfov_deg": pytest.approx(60.0)}
    assert summary["parking"]["table"][-1]["kind"] == "all"
    assert len(summary["safety_stress"]) == 2
    assert summary["rgb_parking"]["table"][-1]["kind"] == "all"
    assert summary["rgb_parking"]["runs"][0]["name"] == "random_005@light3"
    assert (out / "runs" / "rgb_random_005@light3.csv").exists()
    assert all(r["min_clearance_m"] > 0.25 for r in summary["safety_stress"])
    assert (out / "parking_errors_speeds.png").exists()
    assert (out / "runs" / "parking_random_005.csv").exists()
    header = (out / "runs" / "parking_random_005.csv").read_text().splitlines()[0]
    assert header.startswith("t,x,y,yaw,speed")


def test_bad_camera_spec_is_refused(tmp_path):
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "evaluate.py"), "--camera", "big",
           "--out", str(tmp_path)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=60)
    assert done.returncode == 2 and "640x360@60" in done.stderr


def test_custom_start_places_the_cone():
    start = ParkingStart("custom", cone_in_base=(5.0, -1.5), yaw=2.0)
    track = start.make()
    np.testing.assert_allclose(track.cone_in_base(track.start), (5.0, -1.5), atol=1e-9)
    assert track.start.yaw == pytest.approx(2.0) and track.name == "custom"


def test_cone_never_in_view_stays_stopped():
    # 3.2 m away, 35 deg off base_link_gt: 58 deg from the camera, outside its view.
    start = ParkingStart("hidden", cone_in_base=(3.2 * math.cos(0.61), 3.2 * math.sin(0.61)))
    r = run_parking(start, EvalConfig(t_max=3.0))
    assert not r.success
    assert np.all(r.trace.column("cmd_speed") == 0.0)
    assert set(r.trace.column("phase")) == {"idle"}


def test_camera_outage_stops_then_parks():
    r = run_parking(ParkingStart("cone_far", "cone_far"), EvalConfig(outages=((2.0, 2.0),)))
    assert r.success, r.reason
    t = r.trace.column("t") - r.trace.column("t")[0]
    cmd = r.trace.column("cmd_speed")
    blind = (t > 2.0 + 0.5 + 0.05 + 0.06) & (t < 4.0)   # image_timeout after the last image
    assert blind.any() and np.all(cmd[blind] == 0.0)
    assert np.any(cmd[(t > 2.0) & (t < 2.5)] > 0.5)     # still driving until the timeout


@pytest.mark.parametrize("start, lighting", [("cone_right", 4), ("cone_near", 0)])
def test_rgb_camera_parks(start, lighting):
    """camera_mode rgb: the RGB camera's frames and the color cone detector close the loop
    (a dark and a bright lighting seed)."""
    cfg = EvalConfig(camera_mode="rgb", rgb_camera=RgbCameraParams(
        width=640, height=360, lighting_seed=lighting))
    seen = []
    r = run_parking(ParkingStart(start, start), cfg,
                    observer=lambda t, image, xy, perception: seen.append(image.shape))
    assert r.success, r.reason
    assert 0.46 <= r.gap <= 0.61 and abs(r.bearing_deg) <= 5.0
    assert seen[0] == (360, 640, 3)          # the RGB camera's size, not the seg camera's


def test_unknown_camera_mode_is_refused():
    with pytest.raises(ValueError, match="camera_mode"):
        EvalConfig(camera_mode="thermal")
