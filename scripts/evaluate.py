#!/usr/bin/env python3
"""Evaluate parking and line following headless in the built-in simulator (no ROS).

    scripts/evaluate.py --parking 50 --seed 0 --line-speeds 2,3,4 --out results/eval
    scripts/evaluate.py --parking 50 --camera 640x360@60 --out results/eval_640
    scripts/evaluate.py --parking 0 --line-speeds "" --stress 0 --rgb 50   # RGB parking only
    scripts/evaluate.py --parking 0 --parking-speeds "" --stress 0 --rgb 0 \
        --rgb-line-seeds 0,1,2,3,4,5                                      # RGB lines only

Runs the named parking starts (unless --no-named) plus N random ones (cone 3-18 m,
inside the camera's view), the parking speed comparison (one start at each of
--parking-speeds) and line following on --line-track at each of --line-speeds (on the
seg camera, and on the RGB camera under each of --rgb-line-seeds' lightings), on
--jobs processes (default: every core; the runs are independent and the results
are the same on any number); prints one line per run and a progress bar, and the wall
time at the end. Writes to --out:

  runs/*.csv                  per-run traces (t, pose, commands, published and true errors)
  parking_errors_speeds.png   x/y/distance errors over time at several speeds
  parking_trajectories.png    top-down paths around the cone
  line_cross_track.png        cross-track error along the lane at each speed (seg camera)
  line_trajectory.png         lane and path at the first line speed (seg camera)
  line_cross_track_rgb_seedN.png   the same on the RGB camera under lighting seed N
  parking_success.png         the success table as a figure
  (safety stress)             --stress N random starts at max_speed 10 with k_speed 5 and 20:
                              parked, and the closest the car came to the cone (ground truth)
  (RGB parking)               --rgb N random starts (the same seeds as --parking's) with the
                              RGB camera (--rgb-camera, 640x360@60) and the color cone
                              detector, the lighting seeds of --rgb-lighting taken in turn:
                              parked per lighting seed and overall
  summary.md, summary.json    success table (per kind of start), medians, line metrics
"""
import argparse
import dataclasses
import json
import math
import os
import re
import sys
import time
import traceback

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from visual_servoing_tesse.control.params import load_controller_params  # noqa: E402
from visual_servoing_tesse.control.safety import cone_clearance  # noqa: E402
from visual_servoing_tesse.evaluation import plots  # noqa: E402
from visual_servoing_tesse.evaluation.metrics import min_finite, success_table  # noqa: E402
from visual_servoing_tesse.evaluation.pool import Progress, available_cores, run_jobs  # noqa: E402
from visual_servoing_tesse.evaluation.report import (  # noqa: E402
    clearance_line, format_table, line_run_json, line_table_md, parking_run_json, speeds_table_md,
    stress_table_md, write_trace)
from visual_servoing_tesse.evaluation.runner import (  # noqa: E402
    EvalConfig, ParkingStart, parking_starts, run_line_follow, run_parking)
from visual_servoing_tesse.evaluation.tuning import law_of, load_gains  # noqa: E402
from visual_servoing_tesse.sim.renderer import EDGE_MODES, CameraParams  # noqa: E402
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams  # noqa: E402
from visual_servoing_tesse.sim.tracks import make_track  # noqa: E402


#: RGB parking: the lighting presets 0-5 (sim/lighting.py: bright 0 5, dark 3 4) and four
#: random lightings
RGB_LIGHTING = (0, 1, 2, 3, 4, 5, 11, 23, 42, 77)

#: the safety stress test: a speed cap and gains far above the defaults, inside their bounds
STRESS_MAX_SPEED = 10.0
STRESS_K_SPEED = (5.0, 20.0)


def parse_camera(text: str) -> CameraParams:
    """'WxH@VFOV_DEG' (e.g. 640x360@60) -> CameraParams."""
    m = re.fullmatch(r"(\d+)x(\d+)(?:@([\d.]+))?", text.strip())
    if not m:
        raise argparse.ArgumentTypeError(f"camera must look like 640x360@60, not {text!r}")
    vfov = math.radians(float(m.group(3) or 60.0))
    return CameraParams(width=int(m.group(1)), height=int(m.group(2)), vfov=vfov)


def parse_speeds(text: str):
    try:
        return [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"speeds must be like 2,3,4, not {text!r}") from None


def parse_seeds(text: str):
    try:
        return [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"seeds must be like 0,4, not {text!r}") from None


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--parking", type=int, default=50, help="random parking starts (default 50)")
    ap.add_argument("--seed", type=int, default=0, help="first random seed (default 0)")
    ap.add_argument("--no-named", action="store_true", help="skip the named parking starts")
    ap.add_argument("--parking-speeds", type=parse_speeds, default=[1.0, 2.0, 3.0],
                    help="max speeds [m/s] of the speed comparison (default 1,2,3)")
    ap.add_argument("--speed-start", default="27",
                    help="start of the speed comparison: a track name or a random seed "
                         "(default 27: cone 13.5 m away, 34 deg right)")
    ap.add_argument("--line-speeds", type=parse_speeds, default=[2.0, 3.0, 4.0, 6.0],
                    help="line-following speeds [m/s] (default 2,3,4,6; empty: none)")
    ap.add_argument("--line-track", default="line_follower_flat")
    ap.add_argument("--line-distance", type=float, default=175.0, help="[m] along the lane")
    ap.add_argument("--rgb-line-seeds", type=parse_seeds, default=[0, 4],
                    help="lighting seeds of the RGB camera's line runs, each at every line "
                         "speed (default 0,4: noon and dusk; empty: none)")
    ap.add_argument("--camera", type=parse_camera, default=CameraParams(),
                    help="seg camera WxH@VFOV_DEG (default 720x480@60)")
    ap.add_argument("--stress", type=int, default=10,
                    help="random starts of the safety stress test, run at max_speed 10 m/s "
                         "with k_speed 5 and 20 (default 10; 0: none)")
    ap.add_argument("--rgb", type=int, default=50,
                    help="random parking starts with the RGB camera (default 50; 0: none)")
    ap.add_argument("--rgb-camera", type=parse_camera, default=CameraParams(width=640, height=360),
                    help="RGB camera WxH@VFOV_DEG (default 640x360@60)")
    ap.add_argument("--rgb-lighting", default=",".join(str(v) for v in RGB_LIGHTING),
                    help="lighting seeds the RGB starts take in turn (default %(default)s: "
                         "the six presets and four random lightings)")
    ap.add_argument("--edges", choices=EDGE_MODES, default="centre",
                    help="how the simulator draws solids' edges (sim.yaml camera/edges; "
                         "default centre)")
    ap.add_argument("--rgb-blur", type=float, default=0.0,
                    help="[px] the RGB camera's blur sigma (sim.yaml rgb_camera/blur; default 0)")
    ap.add_argument("--gains", default=None,
                    help="a gains overlay (scripts/tune.py's results/tune/best_parking.yaml): "
                         "its controller keys over params/*.yaml in every run, as launch's "
                         "gains_file:= (a line overlay's lookahead law too)")
    ap.add_argument("--out", default="results/eval", help="output folder")
    ap.add_argument("--jobs", "--workers", dest="jobs", type=int, default=available_cores(),
                    help="processes running the runs (default: every core, %(default)s here)")
    return ap


# --- one task per run, executed in a worker
def _task(job):
    kind, arg, cfg = job
    t0 = time.perf_counter()
    try:
        if kind == "line":
            result = run_line_follow(arg[0], arg[1], arg[2], cfg)
        else:
            result = run_parking(arg, cfg)
    except Exception:   # one broken run must not lose the others: report it, go on
        name = f"{arg[0]} {arg[1]:g} m/s" if kind == "line" else arg.name
        return "error", f"{kind} {name}: {traceback.format_exc()}", time.perf_counter() - t0
    return kind, result, time.perf_counter() - t0


def _seed_of(camera: str) -> int:
    """The lighting seed in a LineResult's camera name ("rgb noon (seed 0)"); -1 for seg."""
    return int(camera.split("seed ")[1].rstrip(")")) if "seed " in camera else -1


def _speed_start(spec: str, speed: float) -> ParkingStart:
    if spec.isdigit():
        return ParkingStart(f"random_{int(spec):03d}@{speed:g}mps", "big_cone_parking",
                            int(spec))
    return ParkingStart(f"{spec}@{speed:g}mps", spec)


def _start_clearance(r, params) -> float:
    """[m] footprint-to-cone-surface gap at a parking run's start."""
    b = math.radians(r.initial_bearing_deg)
    return cone_clearance(r.initial_range * math.cos(b), r.initial_range * math.sin(b),
                          params.vehicle, params.safety)


def _ttp(r) -> str:
    """Time to park: the first moment the success conditions held (the table's figure)."""
    if math.isnan(r.time_to_park):
        return "never parked"
    return f"{r.time_to_park:.1f} s to park"


def _describe(kind, r, wall) -> str:
    if kind == "line":
        return (f"line {r.track} {r.speed:.1f} m/s {r.camera}: {r.distance:.0f} m, RMS "
                f"{r.rms_cross_track:.3f} m, max {r.max_cross_track:.3f} m (controller's "
                f"estimate off by {r.rms_estimate_error:.3f} m RMS), lost "
                f"{r.lost_frames} frames, longest {r.longest_lost:.2f} s ({r.time:.0f} s sim, "
                f"{wall:.1f} s wall)")
    verdict = "OK  " if r.success else "FAIL"
    return (f"{kind} {r.start.name} {verdict} from {r.initial_range:.1f} m "
            f"{r.initial_bearing_deg:+.0f} deg -> gap {r.gap:.3f} m, bearing "
            f"{r.bearing_deg:+.2f} deg, {_ttp(r)}, min clearance {r.min_clearance:.3f} m "
            f"(run {r.time:.1f} s sim with the hold, {wall:.1f} s wall)"
            + ("" if r.success else f" [{r.reason}]"))




def rgb_table(results, target_gap: float) -> list:
    """Success rows per lighting seed of the RGB starts (``...@lightN``), then all of them."""
    by_light = {}
    for r in results:
        by_light.setdefault(int(r.start.name.split("@light")[1]), []).append(r)
    rows = []
    for light in sorted(by_light):
        row = success_table(by_light[light], target_gap)[-1]
        rows.append(dict(row, kind=f"lighting {light}"))
    rows.append(success_table(results, target_gap)[-1])
    return rows


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    args.camera = dataclasses.replace(args.camera, edges=args.edges)
    runs_dir = os.path.join(args.out, "runs")
    os.makedirs(runs_dir, exist_ok=True)
    gains = load_gains(args.gains) if args.gains else {}
    law = law_of(args.gains) if args.gains else {}
    cfg = EvalConfig(camera=args.camera, gains=gains, **law)
    base = load_controller_params().replace(**gains)
    jobs = [("parking", s, cfg) for s in parking_starts(args.parking, args.seed,
                                                        named=not args.no_named)]
    for v in args.parking_speeds:
        start = _speed_start(args.speed_start, v)
        jobs.append(("speed", start, EvalConfig(camera=args.camera,
                                                controller=base.replace(max_speed=v))))
    jobs += [("line", (args.line_track, v, args.line_distance), cfg) for v in args.line_speeds]
    for seed in args.rgb_line_seeds:
        line_rgb = dataclasses.replace(cfg, camera_mode="rgb",
                                       rgb_camera=RgbCameraParams(lighting_seed=seed,
                                                                  blur=args.rgb_blur))
        jobs += [("line", (args.line_track, v, args.line_distance), line_rgb)
                 for v in args.line_speeds]
    for k_speed in STRESS_K_SPEED if args.stress > 0 else ():
        stress = EvalConfig(camera=args.camera, controller=base.replace(
            max_speed=STRESS_MAX_SPEED, k_speed=k_speed))
        jobs += [("stress", dataclasses.replace(s, name=f"{s.name}@k{k_speed:g}"), stress)
                 for s in parking_starts(args.stress, args.seed, named=False)]

    lighting = [int(v) for v in args.rgb_lighting.split(",") if v.strip()]
    rc = args.rgb_camera
    for i, s in enumerate(parking_starts(args.rgb, args.seed, named=False)):
        light = lighting[i % len(lighting)]
        rgb_cfg = dataclasses.replace(cfg, camera_mode="rgb", rgb_camera=RgbCameraParams(
            width=rc.width, height=rc.height, vfov=rc.vfov, lighting_seed=light,
            blur=args.rgb_blur))
        jobs.append(("rgb", dataclasses.replace(s, name=f"{s.name}@light{light}"), rgb_cfg))

    cam = args.camera
    rgb_note = f", RGB camera {rc.width}x{rc.height} for the rgb runs" if args.rgb > 0 else ""
    workers = max(1, min(args.jobs, len(jobs)))
    print(f"evaluate: {len(jobs)} runs on {workers} processes, camera {cam.width}x{cam.height}"
          f" @ {math.degrees(cam.vfov):.0f} deg{rgb_note}, -> {args.out}", flush=True)
    t_start = time.perf_counter()
    parking, speeds, lines, stressed, rgb = [], [], [], [], []
    errors = []
    run_wall = 0.0      # [s] the runs' own wall times added up: what one process would take
    progress = Progress(len(jobs))
    # the longest runs first, so no worker is left with one at the end
    longest_first = sorted(range(len(jobs)), key=lambda i: (jobs[i][0] != "line", i))
    for n, (_, (kind, r, wall)) in enumerate(run_jobs(_task, [jobs[i] for i in longest_first],
                                                      workers), 1):
        run_wall += wall
        if kind == "error":
            errors.append(r)
            progress.step(f"[{n:3d}/{len(jobs)}] ERROR {r}")
            continue
        progress.step(f"[{n:3d}/{len(jobs)}] {_describe(kind, r, wall)}")
        if kind == "line":
            lines.append(r)
            tag = "" if r.camera == "seg" else f"_rgb{_seed_of(r.camera)}"
            write_trace(os.path.join(runs_dir, f"line_{r.track}_{r.speed:g}mps{tag}.csv"),
                        r.trace)
        else:
            {"parking": parking, "speed": speeds, "stress": stressed, "rgb": rgb}[kind].append(r)
            write_trace(os.path.join(runs_dir, f"{kind}_{r.start.name}.csv"), r.trace)
    progress.close()
    errors.sort()
    wall = time.perf_counter() - t_start

    order = {s.name: i for i, s in enumerate(j[1] for j in jobs if j[0] == "parking")}
    parking.sort(key=lambda r: order[r.start.name])
    speeds.sort(key=lambda r: r.max_speed)
    lines.sort(key=lambda r: (r.camera != "seg", _seed_of(r.camera), r.speed))
    stressed.sort(key=lambda r: r.start.name)
    rgb.sort(key=lambda r: r.start.name)
    summary = {"camera": {"width": cam.width, "height": cam.height,
                          "vfov_deg": math.degrees(cam.vfov)},
               "wall_time_s": wall, "workers": workers, "runs_wall_time_s": run_wall,
               "errors": errors, "gains_file": args.gains, "gains": gains}
    text = [f"# Evaluation ({cam.width}x{cam.height}, {math.degrees(cam.vfov):.0f} deg vertical "
            f"FOV; {wall:.0f} s wall on {workers} workers)", ""]
    floor = base.safety.min_clearance
    crit = cfg.criteria
    summary["min_clearance_floor_m"] = floor
    if parking:
        rows = success_table(parking, crit.target_gap)
        summary["parking"] = {"table": rows, "runs": [parking_run_json(r) for r in parking]}
        inside = [r for r in parking if _start_clearance(r, base) < floor]
        outside = [r for r in parking if r not in inside]
        text += ["## Parking", "", format_table(rows, crit.target_gap), "",
                 f"Closest approach of the car's footprint to the cone's surface: "
                 f"{min(r.min_clearance for r in outside):.3f} m over the "
                 f"{len(outside)} runs that start outside the envelope's floor "
                 f"({floor:g} m)"
                 + "".join(f"; {r.start.name} starts at {_start_clearance(r, base):.3f} m and "
                           f"comes no nearer than {r.min_clearance:.3f} m" for r in inside)
                 + ".", "", clearance_line(parking, floor, "parking runs"), ""]
        plots.plot_parking_trajectories(parking, os.path.join(args.out,
                                                              "parking_trajectories.png"), crit)
        plots.plot_success_table(rows, os.path.join(args.out, "parking_success.png"))
    if speeds:
        summary["parking_speeds"] = [parking_run_json(r) for r in speeds]
        summary["parking_speeds_min_clearance_m"] = min_finite(r.min_clearance for r in speeds)
        plots.plot_parking_errors(speeds, os.path.join(args.out, "parking_errors_speeds.png"),
                                  crit)
        text += ["## Parking at different speeds (" + speeds[0].start.name.split("@")[0] + ")",
                 ""] + speeds_table_md(speeds) + ["", clearance_line(speeds, floor), ""]
    if lines:
        summary["line"] = [line_run_json(r) for r in lines]
        seg = [r for r in lines if r.camera == "seg"]
        lane = make_track(args.line_track).lane_centerline
        if seg:
            plots.plot_line_errors(seg, os.path.join(args.out, "line_cross_track.png"))
            plots.plot_line_trajectory(seg, lane, os.path.join(args.out, "line_trajectory.png"))
        for seed in args.rgb_line_seeds:
            lit = [r for r in lines if _seed_of(r.camera) == seed]
            if lit:
                plots.plot_line_errors(lit, os.path.join(
                    args.out, f"line_cross_track_rgb_seed{seed}.png"), title=(
                    f"Line following on the RGB camera, lighting {lit[0].camera[4:]}: "
                    "cross-track error of base_link_gt\n(solid: ground truth; dotted: the "
                    "controller's estimate)"))
        text += ["## Line following (" + args.line_track + ")", ""] + line_table_md(lines) + [""]
    if stressed:
        summary["safety_stress"] = [parking_run_json(r) for r in stressed]
        summary["safety_stress_min_clearance_m"] = min_finite(r.min_clearance
                                                              for r in stressed)
        text += [f"## Safety stress (max_speed {STRESS_MAX_SPEED:g} m/s, gains raised; "
                 f"{args.stress} random starts each)", ""]
        text += stress_table_md(stressed, STRESS_K_SPEED) + [
            "", clearance_line(stressed, floor, "stress runs"), ""]
    if rgb:
        rows = rgb_table(rgb, crit.target_gap)
        summary["rgb_parking"] = {"camera": {"width": rc.width, "height": rc.height,
                                             "vfov_deg": math.degrees(rc.vfov)},
                                  "table": rows, "runs": [parking_run_json(r) for r in rgb]}
        text += [f"## RGB parking ({rc.width}x{rc.height}, {math.degrees(rc.vfov):.0f} deg; "
                 f"color cone detector; {len(rgb)} random starts over "
                 f"{len({r.start.name.split('@light')[1] for r in rgb})} lighting seeds)", "",
                 format_table(rows, crit.target_gap), "",
                 clearance_line(rgb, floor, "RGB parking runs"), ""]
    with open(os.path.join(args.out, "summary.json"), "w") as handle:
        json.dump(summary, handle, indent=2)
    with open(os.path.join(args.out, "summary.md"), "w") as handle:
        handle.write("\n".join(text))
    print("\n".join(text[2:]))
    print(f"evaluate: done in {wall:.0f} s wall on {workers} processes; the runs took "
          f"{run_wall:.0f} s added up ({run_wall / max(wall, 1e-9):.1f}x) -> {args.out}")
    if errors:
        print(f"evaluate: {len(errors)} run(s) raised an error (see above)", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
