#!/usr/bin/env python3
"""`make demo`: the whole lab, headless on the built-in TESSE stand-in, into results/demo/.

Runs (one progress line each), through the same ROS-free core objects the nodes use and
the same runner as scripts/evaluate.py:
  * parking from the course's big_cone_parking spawn and a few other kinds of start;
  * the same start at several speed caps (the handout's "compare plots at different speeds");
  * line following on line_follower_flat at a few speeds;
  * the course's spawn parked from the RGB camera (``--rgb-lighting``: the color cone
    detector, as ``camera:=rgb``), recorded with the detector's box into rgb_camera.mp4;
  * Module 1's cv_test scores on the project's own cone set.
Writes summary.json, summary.md, PNG plots, runs/*.csv traces and a video (MP4 + GIF)
of the seg camera with the detector's box, the lane line and the target point, and one of
the RGB camera (rgb_camera.mp4 + GIF) with the color detector's box.
summary.json is rewritten (atomically) after every finished run. Every file it writes is
listed in --out's .demo_manifest.json before it is written; the next demo removes exactly
those (and nothing else), and refuses to start (exit 2) when a file it would write is
there but not listed: a folder with the user's own files loses none of them. Ctrl-C stops
it: what was finished is kept and the summary says it was interrupted; a second Ctrl-C
skips the plots and video. No file is ever left half-written.
"""
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)
import argparse
import csv
import json
import math
import os
import signal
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
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams  # noqa: E402
from visual_servoing_tesse.sim.tracks import PARKING_TRACK_NAMES, make_track  # noqa: E402
from visual_servoing_tesse.robot import default_robot  # noqa: E402

#: where the simulator's camera sits (params/robot.yaml's seg camera): the videos' projection
SEG_MOUNT = default_robot().camera()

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
    ap.add_argument("--rgb-lighting", default="1",
                    help="lighting seeds of the RGB-camera parking runs from big_cone_parking "
                         "(sim/lighting.py; comma-separated, '' = none)")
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


#: What a demo may write into --out besides runs/*.csv and cv_test/ (checked before it
#: starts: none of them may be a file the demo did not write).
OUTPUT_FILES = ("summary.json", "summary.md", "parking_errors.png", "parking_errors_speeds.png",
                "parking_trajectories.png", "line_cross_track.png", "line_trajectory.png",
                "seg_camera.mp4", "seg_camera.gif", "rgb_camera.mp4", "rgb_camera.gif")
CV_SCORES = "cv_test/test_scores_cone.csv"
#: The list of what the demo wrote into --out (relative paths), kept up to date before
#: each file is written: a killed demo's files are listed too.
MANIFEST = ".demo_manifest.json"


def check_names(starts, speeds_text, line_speeds_text):
    """Problems with the arguments, found before anything runs (a list of messages)."""
    problems = []
    unknown = [n for n in starts if n not in PARKING_TRACK_NAMES]
    if unknown:
        problems.append(f"--parking: unknown start {', '.join(map(repr, unknown))}; known: "
                        f"{', '.join(PARKING_TRACK_NAMES)}")
    if not starts:
        problems.append("--parking: no start given")
    for flag, text in (("--parking-speeds", speeds_text), ("--line-speeds", line_speeds_text)):
        try:
            values = floats(text)
        except ValueError:
            problems.append(f"{flag}: {text!r} is not a comma-separated list of numbers")
            continue
        if any(not (math.isfinite(v) and v > 0.0) for v in values):
            problems.append(f"{flag}: speeds must be positive [m/s], got {text!r}")
    return problems


def temp_name(path: str) -> str:
    """A hidden name beside ``path`` with the same extension (writers pick formats by it)."""
    folder, base = os.path.split(path)
    stem, ext = os.path.splitext(base)
    return os.path.join(folder, f".{stem}.tmp{ext}")


def atomic(path: str, write) -> str:
    """``write(tmp)`` writes the file under a temporary name, then it is renamed to ``path``:
    ``path`` is the old file or the whole new one, never a partial one (Ctrl-C, a crash)."""
    tmp = temp_name(path)
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def write_text(path: str, text: str) -> str:
    def write(tmp):
        with open(tmp, "w") as handle:
            handle.write(text)
            handle.flush()
            os.fsync(handle.fileno())
    return atomic(path, write)


def read_manifest(out: str) -> list:
    """The relative paths an earlier demo listed as written into ``out`` ([] if none)."""
    try:
        with open(os.path.join(out, MANIFEST)) as handle:
            files = json.load(handle).get("files", [])
    except (OSError, ValueError, AttributeError):
        return []
    return [f for f in files if isinstance(f, str)] if isinstance(files, list) else []


def inside(out: str, rel: str):
    """The path of ``rel`` in ``out`` when it names a file strictly inside it (no absolute
    path, no '..', no symlinked folder leading out), else None."""
    if not rel or os.path.isabs(rel) or ".." in rel.replace("\\", "/").split("/"):
        return None
    path = os.path.join(out, rel)
    root, folder = os.path.realpath(out), os.path.realpath(os.path.dirname(path))
    if folder != root and not folder.startswith(root + os.sep):
        return None
    return path


def clear_previous(out: str) -> list:
    """Remove what an earlier demo wrote into ``out``: the files its manifest lists, their
    temp names, the manifest, and a folder of theirs that is left empty. Nothing else: a
    file the manifest does not list is not the demo's (a folder never written by a demo,
    or by one before the manifest existed, loses nothing). Returns what was removed."""
    removed, folders = [], set()
    for rel in read_manifest(out) + [MANIFEST]:
        path = inside(out, rel)
        if path is None:
            continue
        for candidate in (path, temp_name(path)):
            if os.path.isfile(candidate) or os.path.islink(candidate):
                os.remove(candidate)
                removed.append(os.path.relpath(candidate, out))
        folder = os.path.dirname(rel)
        while folder:
            folders.add(folder)
            folder = os.path.dirname(folder)
    for folder in sorted(folders, key=len, reverse=True):    # deepest first
        try:
            os.rmdir(os.path.join(out, folder))               # only when empty
        except OSError:
            pass
    return removed


def planned_files(starts, speeds, line_speeds, lightings, cv: bool) -> list:
    """Every relative path this demo may write (a superset: plots it may skip included)."""
    runs = [f"parking_{n}.csv" for n in starts] + [f"speed_{v:g}mps.csv" for v in speeds] + \
        [f"line_{v:g}mps.csv" for v in line_speeds] + \
        [f"rgb_parking_light{n}.csv" for n in lightings]
    return list(OUTPUT_FILES) + [f"runs/{r}" for r in runs] + ([CV_SCORES] if cv else [])


def old_demo_folder(out: str) -> bool:
    """Did a demo from before the manifest write ``out``? (its summary.json's shape)"""
    try:
        with open(os.path.join(out, "summary.json")) as handle:
            summary = json.load(handle)
    except (OSError, ValueError):
        return False
    return isinstance(summary, dict) and {"camera", "parking", "files", "complete"} <= set(summary)


def foreign_files(out: str, planned) -> list:
    """The planned paths that already exist in ``out`` and that no demo listed as its own
    (call after clear_previous): writing them would overwrite the user's files. A folder
    an older demo wrote (no manifest yet) may be overwritten: those are its own names."""
    listed = set(read_manifest(out))
    if not listed and not os.path.exists(os.path.join(out, MANIFEST)) and old_demo_folder(out):
        return []
    found = []
    for rel in planned:
        if rel in listed:
            continue
        path = os.path.join(out, rel)
        found += [os.path.relpath(p, out) for p in (path, temp_name(path)) if os.path.lexists(p)]
    return found


class DemoFiles:
    """The demo's files in ``out``: ``path(rel)`` lists ``rel`` in the manifest (rewritten
    atomically) before the caller writes it, and gives its path."""

    def __init__(self, out: str):
        self.out = out
        self.files: list = []

    def path(self, rel: str) -> str:
        if rel not in self.files:
            self.files.append(rel)
            os.makedirs(os.path.dirname(os.path.join(self.out, rel)) or self.out, exist_ok=True)
            write_text(os.path.join(self.out, MANIFEST), json.dumps(
                {"written_by": "scripts/demo.py", "files": self.files}, indent=1))
        return os.path.join(self.out, rel)


def main(argv=None) -> int:
    args = parse_args(argv if argv is not None else sys.argv[1:])
    out = args.out
    starts = [s.strip() for s in args.parking.split(",") if s.strip()]
    problems = check_names(starts, args.parking_speeds, args.line_speeds)
    if problems:
        for problem in problems:
            print(f"demo.py: {problem}", file=sys.stderr)
        return 2
    speeds, line_speeds = floats(args.parking_speeds), floats(args.line_speeds)
    try:
        lightings = [int(v) for v in args.rgb_lighting.split(",") if v.strip()]
    except ValueError:
        print(f"demo.py: --rgb-lighting: {args.rgb_lighting!r} is not a comma-separated list "
              "of integers", file=sys.stderr)
        return 2
    clear_previous(out)
    foreign = foreign_files(out, planned_files(starts, speeds, line_speeds, lightings,
                                               not args.no_cv))
    if foreign:
        print(f"demo.py: --out {out} holds {', '.join(foreign)}, which no earlier demo wrote "
              "(they are not in its .demo_manifest.json): the demo would overwrite them. "
              "Move them, or pick another --out.", file=sys.stderr)
        return 2
    written = DemoFiles(out)
    cfg = EvalConfig()
    params = load_controller_params()
    target_gap = params.parking.target_gap
    n_runs = len(starts) + len(speeds) + len(line_speeds) + len(lightings)
    summary = {"interrupted": False, "complete": False,
               "camera": {"width": cfg.camera.width, "height": cfg.camera.height,
                          "vfov_deg": math.degrees(cfg.camera.vfov)},
               "parking": [], "parking_speeds": [], "line": [], "rgb_parking": [], "files": []}
    parking, by_speed, lines, rgb_parking = [], [], [], []
    video = VideoSink(fps=cfg.image_rate / 2)
    rgb_video = VideoSink(fps=cfg.image_rate / 2)
    t_start = time.perf_counter()
    i = 0

    def save_summary():
        """summary.json as it stands, atomically (after every finished run)."""
        summary["wall_time_s"] = time.perf_counter() - t_start
        write_text(written.path("summary.json"), json.dumps(summary, indent=2))

    def progress(text):
        print(f"[demo {i:2d}/{n_runs}] {text}  ({time.perf_counter() - t_start:.0f} s)",
              flush=True)

    def trace(name, r):
        atomic(written.path(f"runs/{name}"), lambda tmp: write_trace(tmp, r.trace))

    save_summary()
    try:
        for name in starts:
            i += 1
            rec = None
            if name == "big_cone_parking" and not args.no_video:
                rec = Recorder(video, cfg.camera.pinhole(SEG_MOUNT), "parking: big_cone_parking",
                               every=2)
            r = run_parking(ParkingStart(name, name), cfg, observer=rec)
            parking.append(r)
            trace(f"parking_{name}.csv", r)
            summary["parking"].append(parking_run_json(r))
            save_summary()
            ttp = "-" if math.isnan(r.time_to_park) else f"{r.time_to_park:.1f} s"
            progress(f"parking {name}: {'parked' if r.success else 'FAILED (' + r.reason + ')'}"
                     f", gap {r.gap:.3f} m, bearing {r.bearing_deg:+.2f} deg, "
                     f"time to park {ttp}")
        for v in speeds:
            i += 1
            c = EvalConfig(controller=params.replace(max_speed=v))
            r = run_parking(ParkingStart(f"big_cone_parking@{v:g}mps", "big_cone_parking"), c)
            by_speed.append(r)
            trace(f"speed_{v:g}mps.csv", r)
            summary["parking_speeds"].append(parking_run_json(r))
            save_summary()
            ttp = "-" if math.isnan(r.time_to_park) else f"{r.time_to_park:.1f} s"
            progress(f"parking at max {v:g} m/s: gap {r.gap:.3f} m, "
                     f"time to park {ttp}, {'ok' if r.success else r.reason}")
        for j, v in enumerate(line_speeds):
            i += 1
            rec = None
            if j == len(line_speeds) // 2 and not args.no_video:
                rec = Recorder(video, cfg.camera.pinhole(SEG_MOUNT), f"line following at {v:g} m/s",
                               every=2, limit=300)
            r = run_line_follow("line_follower_flat", v, args.line_distance, cfg,
                                observer=rec)
            lines.append(r)
            trace(f"line_{v:g}mps.csv", r)
            summary["line"].append(line_run_json(r))
            save_summary()
            progress(f"line following at {v:g} m/s (lookahead "
                     f"{lookahead_for_speed(v):.1f} m): {r.distance:.0f} m, RMS cross-track "
                     f"{r.rms_cross_track:.3f} m, max {r.max_cross_track:.3f} m")
        for light in lightings:
            i += 1
            c = EvalConfig(camera_mode="rgb", rgb_camera=RgbCameraParams(lighting_seed=light))
            rec = None
            if not args.no_video and not len(rgb_video):
                sim_cam = c.rgb_camera.camera_params(c.camera).pinhole(SEG_MOUNT)
                rec = Recorder(rgb_video, sim_cam, f"RGB camera, lighting {light}: color "
                               "cone detector", every=2)
            r = run_parking(ParkingStart(f"big_cone_parking@rgb_light{light}",
                                         "big_cone_parking"), c, observer=rec)
            rgb_parking.append(r)
            trace(f"rgb_parking_light{light}.csv", r)
            summary["rgb_parking"].append(dict(parking_run_json(r), lighting_seed=light))
            save_summary()
            ttp = "-" if math.isnan(r.time_to_park) else f"{r.time_to_park:.1f} s"
            progress(f"RGB parking (lighting {light}): "
                     f"{'parked' if r.success else 'FAILED (' + r.reason + ')'}, gap "
                     f"{r.gap:.3f} m, bearing {r.bearing_deg:+.2f} deg, time to park {ttp}")
        if not args.no_cv:
            print("[demo] Module 1: cv_test.py cone on the project's own cone set", flush=True)
            written.path(CV_SCORES)
            summary["cv_test"] = cv_scores(out)
    except KeyboardInterrupt:
        signal.signal(signal.SIGINT, signal.SIG_IGN)   # the summary first, whole
        summary["interrupted"] = True
        save_summary()
        print("\n[demo] interrupted: writing what is finished (Ctrl-C again skips the plots "
              "and video not yet written; summary.json is already complete)", flush=True)

    # Ctrl-C while the plots and video are written only sets a flag, looked at between
    # files: a KeyboardInterrupt raised inside matplotlib's or OpenCV's C code can come
    # out as another error (matplotlib's Agg: "ValueError: Invalid bounding box").
    again = []      # a list, not an Event: a signal handler must not take a lock
    signal.signal(signal.SIGINT, lambda *_: again.append(True))
    files = []
    write_outputs(out, parking, by_speed, lines, video, files, cfg.criteria, rgb_video,
                  stop=lambda: bool(again), claim=written.path)
    if again:
        summary["interrupted"] = True
        print("[demo] interrupted again: the remaining plots and video skipped", flush=True)
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the last summary, whole
    summary["files"] = files
    summary["complete"] = not summary["interrupted"]
    save_summary()
    md = summary_md(summary, parking, by_speed, lines, target_gap, rgb_parking)
    write_text(written.path("summary.md"), md)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    print()
    print(md)
    print(f"[demo] results in {out}: summary.json, summary.md, " + ", ".join(files))
    if summary["interrupted"]:
        return 130
    ok = all(r.success for r in parking + rgb_parking) and \
        "error" not in summary.get("cv_test", {})
    return 0 if ok else 1


def write_outputs(out, parking, by_speed, lines, video, files, crit, rgb_video=None,
                  stop=lambda: False, claim=None):
    """Plots and video of whatever finished, each written whole or not at all; the names
    written go into ``files`` as they are done. Once ``stop()`` is true no further file is
    started. ``claim(name)``: the path to write ``name`` to (DemoFiles.path: listed first)."""

    def keep(name, write):
        if stop():
            return
        atomic(claim(name) if claim else os.path.join(out, name), write)
        files.append(name)

    big = [r for r in parking if r.start.name == "big_cone_parking"]
    if big:
        keep("parking_errors.png", lambda tmp: plots.plot_parking_errors(
            big, tmp, crit, title="big_cone_parking: /parking_error as rqt_plot shows it "
                            "(dashed: ground truth)"))
    if by_speed:
        keep("parking_errors_speeds.png", lambda tmp: plots.plot_parking_errors(by_speed, tmp,
                                                                                  crit))
    if parking:
        keep("parking_trajectories.png",
             lambda tmp: plots.plot_parking_trajectories(parking, tmp, crit))
    if lines:
        keep("line_cross_track.png", lambda tmp: plots.plot_line_errors(lines, tmp))
        lane = make_track("line_follower_flat").lane_centerline
        keep("line_trajectory.png", lambda tmp: plots.plot_line_trajectory(lines, lane, tmp))
    if len(video):
        keep("seg_camera.mp4", video.write_mp4)
        keep("seg_camera.gif", video.write_gif)
    if rgb_video is not None and len(rgb_video):
        keep("rgb_camera.mp4", rgb_video.write_mp4)
        keep("rgb_camera.gif", rgb_video.write_gif)
    return files


def summary_md(summary, parking, by_speed, lines, target_gap, rgb_parking=()) -> str:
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
    if rgb_parking:
        text += ["## Parking from the RGB camera (color cone detector, camera:=rgb)", ""]
        text += parking_table_md(list(rgb_parking), target_gap) + [""]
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
