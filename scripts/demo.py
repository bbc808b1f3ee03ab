#!/usr/bin/env python3
"""`make demo`: the whole lab, headless on the built-in TESSE stand-in, into results/demo/.

Runs (one progress line each), through the same ROS-free core objects the nodes use and
the same runner as scripts/evaluate.py:
  * parking from the course's big_cone_parking spawn and a few other kinds of start;
  * the same start at several speed caps (the handout's "compare plots at different speeds");
  * line following on line_follower_flat at a few speeds;
  * Module 1's cv_test scores on the project's own cone set.
Writes summary.json, summary.md, PNG plots, runs/*.csv traces and a video (MP4 + GIF)
of the seg camera with the detector's box, the lane line and the target point.
Ctrl-C stops it; what was finished is kept and the summary says it was interrupted.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(REPO, "src"))
sys.path.insert(0, os.path.join(REPO, "computer_vision"))

import cv_test  # noqa: E402  (the course's Module 1 harness: its IoU summary)

from visual_servoing_tesse.control.params import load_controller_params  # noqa: E402
from visual_servoing_tesse.evaluation import plots  # noqa: E402
from visual_servoing_tesse.evaluation.report import (  # noqa: E402
    line_run_json, line_table_md, parking_run_json, parking_table_md, write_trace)
from visual_servoing_tesse.evaluation.runner import (  # noqa: E402
    EvalConfig, ParkingStart, lookahead_for_speed, run_line_follow, run_parking)
from visual_servoing_tesse.evaluation.video import VideoSink, annotate  # noqa: E402
from visual_servoing_tesse.sim.tracks import make_track  # noqa: E402

PARKING_STARTS = ("big_cone_parking", "cone_left", "cone_right", "cone_near", "cone_far",
                  "cone_too_close")


def parse_args(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", default=os.path.join(REPO, "results", "demo"))
    ap.add_argument("--parking", default=",".join(PARKING_STARTS),
                    help="comma-separated parking starts (track names)")
    ap.add_argument("--parking-speeds", default="1,2,3",
                    help="speed caps [m/s] compared from big_cone_parking")
    ap.add_argument("--line-speeds", default="2,3,4", help="line-following speeds [m/s]")
    ap.add_argument("--line-distance", type=float, default=175.0, help="[m] along the lane")
    ap.add_argument("--no-cv", action="store_true", help="skip Module 1's cv_test scores")
    ap.add_argument("--no-video", action="store_true")
    return ap.parse_args(argv)


def floats(text):
    return [float(v) for v in text.split(",") if v.strip()]


class Recorder:
    """Observer for the runner: annotated frames of one run into a VideoSink."""

    def __init__(self, sink: VideoSink, camera, title: str, every: int = 1,
                 limit: int = 10 ** 6):
        self.sink, self.camera, self.title, self.every = sink, camera, title, every
        self.limit = limit      # frames of this run at most
        self.n = 0

    def __call__(self, t, image, xy, perception):
        self.n += 1
        if (self.n - 1) % self.every or (self.n - 1) // self.every >= self.limit:
            return
        det = getattr(perception, "last_detection", None)
        line = getattr(perception, "last_line", None)
        target_px = None
        if xy is not None:
            # the cone's centre (or the lookahead point) on the ground, back in the image
            uv = self.camera.project([[xy[0], xy[1], 0.0]])[0]
            target_px = tuple(uv) if all(math.isfinite(c) for c in uv) else None
        text = [self.title, f"t = {t:5.1f} s"]
        if xy is not None:
            text.append(f"target x {xy[0]:5.2f} m  y {xy[1]:+5.2f} m")
        self.sink.add(annotate(image, box=None if det is None else det.bbox,
                               line=None if line is None else (line.m, line.b),
                               target_px=target_px, text=text))


def cv_scores(out_dir: str) -> dict:
    """Module 1: cv_test.py on the project's own cone set; mean/median/min IoU per algorithm."""
    cv_dir = os.path.join(REPO, "computer_vision")
    scores_dir = os.path.join(out_dir, "cv_test")
    own = cv_test.ensure_default_dataset("cone")  # not the course's photos, even if present
    res = subprocess.run([sys.executable, os.path.join(cv_dir, "cv_test.py"), "cone",
                          "--data", own, "--scores-dir", scores_dir], cwd=cv_dir,
                         capture_output=True, text=True)
    if res.returncode != 0:
        return {"error": (res.stderr or res.stdout).strip()[-2000:]}
    path = os.path.join(scores_dir, "test_scores_cone.csv")
    by_algo: dict = {}
    with open(path, newline="") as handle:  # the course's rows: algorithm, image, score
        for algo, _image, score in csv.reader(handle):
            by_algo.setdefault(algo, []).append(score)
    out = {"csv": os.path.relpath(path, out_dir),
           "images": max((len(v) for v in by_algo.values()), default=0)}
    for algo, cells in by_algo.items():
        vals = [float(c) if _is_number(c) else 0.0 for c in cells]
        mean, median, low = cv_test.summary(vals)
        out[algo] = {"mean_iou": mean, "median_iou": median, "min_iou": low,
                     "failed": sum(not _is_number(c) for c in cells)}
    return out


def _is_number(text: str) -> bool:
    try:
        float(text)
        return True
    except ValueError:
        return False


def main(argv=None) -> int:
    args = parse_args(argv if argv is not None else sys.argv[1:])
    out = args.out
    runs_dir = os.path.join(out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    cfg = EvalConfig()
    params = load_controller_params()
    target_gap = params.parking.target_gap
    starts = [s.strip() for s in args.parking.split(",") if s.strip()]
    speeds, line_speeds = floats(args.parking_speeds), floats(args.line_speeds)
    n_runs = len(starts) + len(speeds) + len(line_speeds)
    summary = {"interrupted": False, "camera": {"width": cfg.camera.width,
                                                "height": cfg.camera.height,
                                                "vfov_deg": math.degrees(cfg.camera.vfov)},
               "parking": [], "parking_speeds": [], "line": [], "files": []}
    parking, by_speed, lines = [], [], []
    video = VideoSink(fps=cfg.image_rate / 2)
    t_start = time.perf_counter()
    i = 0

    def progress(text):
        print(f"[demo {i:2d}/{n_runs}] {text}  ({time.perf_counter() - t_start:.0f} s)",
              flush=True)

    try:
        for name in starts:
            i += 1
            rec = None
            if name == "big_cone_parking" and not args.no_video:
                rec = Recorder(video, cfg.camera.pinhole(), "parking: big_cone_parking", every=2)
            r = run_parking(ParkingStart(name, name), cfg, observer=rec)
            parking.append(r)
            summary["parking"].append(parking_run_json(r))
            write_trace(os.path.join(runs_dir, f"parking_{name}.csv"), r.trace)
            progress(f"parking {name}: {'parked' if r.success else 'FAILED (' + r.reason + ')'}"
                     f", gap {r.gap:.3f} m, bearing {r.bearing_deg:+.2f} deg, "
                     f"{r.time_to_park:.1f} s to park")
        for v in speeds:
            i += 1
            c = EvalConfig(controller=params.replace(max_speed=v))
            r = run_parking(ParkingStart(f"big_cone_parking@{v:g}mps", "big_cone_parking"), c)
            by_speed.append(r)
            summary["parking_speeds"].append(parking_run_json(r))
            write_trace(os.path.join(runs_dir, f"speed_{v:g}mps.csv"), r.trace)
            progress(f"parking at max {v:g} m/s: gap {r.gap:.3f} m, "
                     f"{r.time_to_park:.1f} s to park, {'ok' if r.success else r.reason}")
        for j, v in enumerate(line_speeds):
            i += 1
            rec = None
            if j == len(line_speeds) // 2 and not args.no_video:
                rec = Recorder(video, cfg.camera.pinhole(), f"line following at {v:g} m/s", every=2,
                               limit=300)
            r = run_line_follow("line_follower_flat", v, args.line_distance, cfg,
                                observer=rec)
            lines.append(r)
            summary["line"].append(line_run_json(r))
            write_trace(os.path.join(runs_dir, f"line_{v:g}mps.csv"), r.trace)
            progress(f"line following at {v:g} m/s (lookahead "
                     f"{lookahead_for_speed(v):.1f} m): {r.distance:.0f} m, RMS cross-track "
                     f"{r.rms_cross_track:.3f} m, max {r.max_cross_track:.3f} m")
        if not args.no_cv:
            print("[demo] Module 1: cv_test.py cone on the project's own cone set", flush=True)
            summary["cv_test"] = cv_scores(out)
    except KeyboardInterrupt:
        summary["interrupted"] = True
        print("\n[demo] interrupted: writing what is finished", flush=True)

    summary["wall_time_s"] = time.perf_counter() - t_start
    files = write_outputs(out, summary, parking, by_speed, lines, video, target_gap)
    summary["files"] = files
    with open(os.path.join(out, "summary.json"), "w") as handle:
        json.dump(summary, handle, indent=2)
    md = summary_md(summary, parking, by_speed, lines, target_gap)
    with open(os.path.join(out, "summary.md"), "w") as handle:
        handle.write(md)
    print()
    print(md)
    print(f"[demo] results in {out}: summary.json, summary.md, " + ", ".join(files))
    if summary["interrupted"]:
        return 130
    ok = all(r.success for r in parking) and "error" not in summary.get("cv_test", {})
    return 0 if ok else 1


def write_outputs(out, summary, parking, by_speed, lines, video, target_gap):
    """Plots and video of whatever finished; returns the file names written."""
    files = []

    def keep(path):
        files.append(os.path.relpath(path, out))

    big = [r for r in parking if r.start.name == "big_cone_parking"]
    if big:
        keep(plots.plot_parking_errors(big, os.path.join(out, "parking_errors.png"),
                                       title="big_cone_parking: /parking_error as rqt_plot shows"
                                             " it (dashed: ground truth)"))
    if by_speed:
        keep(plots.plot_parking_errors(by_speed, os.path.join(out,
                                                              "parking_errors_speeds.png")))
    if parking:
        keep(plots.plot_parking_trajectories(parking, os.path.join(out,
                                                                   "parking_trajectories.png")))
    if lines:
        keep(plots.plot_line_errors(lines, os.path.join(out, "line_cross_track.png")))
        lane = make_track("line_follower_flat").lane_centerline
        keep(plots.plot_line_trajectory(lines[0], lane, os.path.join(out,
                                                                     "line_trajectory.png")))
    if len(video):
        keep(video.write_mp4(os.path.join(out, "seg_camera.mp4")))
        keep(video.write_gif(os.path.join(out, "seg_camera.gif")))
    return files


def summary_md(summary, parking, by_speed, lines, target_gap) -> str:
    text = ["# visual_servoing_tesse demo", "",
            f"Built-in TESSE stand-in, camera {summary['camera']['width']}x"
            f"{summary['camera']['height']} @ {summary['camera']['vfov_deg']:.0f} deg; "
            f"{summary['wall_time_s']:.0f} s wall"
            + (" (INTERRUPTED: partial results)" if summary["interrupted"] else "") + ".", ""]
    if parking:
        text += [f"## Parking (target: cone centre {target_gap:.2f} m ahead of the bumper, "
                 "window 0.46-0.61 m, within 5 deg)", ""] + parking_table_md(parking, target_gap)
        text.append("")
    if by_speed:
        text += ["## Parking from big_cone_parking at different speed caps", ""]
        text += parking_table_md(by_speed, target_gap) + [""]
    if lines:
        text += ["## Line following (line_follower_flat: dashed line, R25/R30 bends)", ""]
        text += line_table_md(lines) + [""]
    cv = summary.get("cv_test")
    if cv and "error" not in cv:
        text += [f"## Module 1: cv_test.py cone on the project's own set ({cv['images']} images)",
                 "", "| algorithm | mean IoU | median IoU | min IoU |", "|---|---|---|---|"]
        text += [f"| {a} | {v['mean_iou']:.3f} | {v['median_iou']:.3f} | {v['min_iou']:.3f} |"
                 for a, v in cv.items() if isinstance(v, dict)] + [""]
    elif cv:
        text += ["## Module 1: cv_test.py failed", "", "```", cv["error"], "```", ""]
    return "\n".join(text)


if __name__ == "__main__":
    sys.exit(main())
