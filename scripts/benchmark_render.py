#!/usr/bin/env python3
"""Frames per second of the built-in simulator's renderers (seg camera and RGB camera), one core.

Renders a track while the pose moves along it (so the raster lookups and the
solids change every frame) and prints fps for each image size: the seg camera with the
split between the ground lookup, the solids and the colorizing, then the RGB camera
(sim/rgb_renderer.py) at its lighting seed, with its label part and the rest (textures,
shading, compositing, noise), then the simulator's loop (physics at 100 Hz, seg and RGB
images at 20 Hz, as the node runs it without ROS) in sim seconds per wall second. Speed
figures belong here, not in tests.

    .venv/bin/python scripts/benchmark_render.py     # seg 720x480, 1280x720; rgb 640x360, 720x480
    .venv/bin/python scripts/benchmark_render.py --sizes 720x480 --frames 1000
    .venv/bin/python scripts/benchmark_render.py --rgb-sizes 640x360 --lighting-seed 4 --jpeg 80
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import math
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from visual_servoing_tesse.labels import load_labels  # noqa: E402
from visual_servoing_tesse.sim.renderer import CameraParams, Renderer  # noqa: E402
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams, RgbRenderer  # noqa: E402
from visual_servoing_tesse.sim.tracks import make_track  # noqa: E402


def poses_along(track, n: int):
    """n poses: along the lane for line tracks, a slow arc toward the cone for parking."""
    if track.lane is not None:
        s0 = track.along_track((track.start.x, track.start.y))
        pts, yaw = track.lane.interp(s0 + np.linspace(0.0, 150.0, n))
        return [(p[0], p[1], y) for p, y in zip(pts, yaw)]
    st = track.start
    out = []
    for i in range(n):
        t = i / max(1, n - 1)
        yaw = st.yaw - 0.3 * t
        out.append((st.x + 5.0 * t * math.cos(st.yaw), st.y + 5.0 * t * math.sin(st.yaw), yaw))
    return out


def best(fn, poses, repeats=3, clock=time.perf_counter):
    """Fastest of a few passes over ``poses`` (s per frame): the machine may be shared."""
    times = []
    for _ in range(repeats):
        t0 = clock()
        for i, p in enumerate(poses):
            fn(p, i)
        times.append((clock() - t0) / len(poses))
    return min(times)


def bench(track, width: int, height: int, frames: int, labels) -> dict:
    renderer = Renderer(track.world, CameraParams(width=width, height=height), labels)
    poses = poses_along(track, frames)
    out = np.empty((height, width), np.uint8)
    for p in poses[:10]:   # warm up
        renderer.render(p)
    from visual_servoing_tesse.sim.scene import as_pose
    pose2d = [as_pose(p) for p in poses]

    def best(fn, repeats=3):
        return _best(lambda p, i: fn(p), pose2d, repeats)

    total = best(renderer.render)
    t_labels = best(lambda p: renderer.render_labels(p, out))
    t_ground = best(renderer._ground_labels)
    return {"fps": 1.0 / total, "ms": 1e3 * total, "ground_ms": 1e3 * t_ground,
            "solids_hood_ms": 1e3 * max(0.0, t_labels - t_ground),
            "colorize_ms": 1e3 * max(0.0, total - t_labels)}


_best = best


def bench_rgb(track, width: int, height: int, frames: int, labels, seed: int,
              jpeg: int) -> dict:
    """RGB camera fps at ``width`` x ``height``: the whole image, and its label part."""
    from visual_servoing_tesse.sim.scene import as_pose
    params = RgbCameraParams(width=width, height=height, lighting_seed=seed, jpeg_quality=jpeg)
    renderer = RgbRenderer(track.world, CameraParams(), params, labels)
    poses = [as_pose(p) for p in poses_along(track, frames)]
    for i, p in enumerate(poses[:10]):   # warm up
        renderer.render(p, i)
    total = best(renderer.render, poses)
    cpu = best(renderer.render, poses, clock=time.process_time)
    t_labels = best(lambda p, i: renderer.render_labels(p), poses)
    return {"fps": 1.0 / total, "ms": 1e3 * total, "cpu_ms": 1e3 * cpu,
            "labels_ms": 1e3 * t_labels,
            "rest_ms": 1e3 * max(0.0, total - t_labels), "lighting": renderer.lighting}


def loop_rtf(track_name: str, width: int, height: int, seconds: float, seed: int) -> float:
    """Sim seconds per wall second of the Simulator's loop: physics at 100 Hz, the seg image
    (720x480) and the RGB image (``width`` x ``height``) at 20 Hz, the car driving."""
    from visual_servoing_tesse.sim.simulator import Simulator
    sim = Simulator(track_name, rgb_camera=RgbCameraParams(width=width, height=height,
                                                           lighting_seed=seed))
    sim.render_rgb()                           # builds the RGB renderer (not timed)
    t0, wall0 = sim.time, time.perf_counter()
    while sim.time - t0 < seconds:
        sim.render()
        sim.render_rgb()
        sim.set_command(2.0, 0.05)
        for _ in range(5):
            sim.step(0.01)
    return (sim.time - t0) / (time.perf_counter() - wall0)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tracks", default="big_cone_parking,line_follower_flat")
    ap.add_argument("--sizes", default="720x480,1280x720")
    ap.add_argument("--rgb-sizes", default="640x360,720x480",
                    help="RGB camera sizes ('' = no RGB figures)")
    ap.add_argument("--lighting-seed", type=int, default=0, help="RGB camera lighting seed")
    ap.add_argument("--jpeg", type=int, default=0, help="RGB camera JPEG quality (0 = off)")
    ap.add_argument("--frames", type=int, default=400)
    ap.add_argument("--loop-seconds", type=float, default=20.0,
                    help="sim seconds of the simulator loop to time (0 = skip)")
    ap.add_argument("--csv", default="", help="mapping CSV (default: the project's)")
    args = ap.parse_args(argv)
    cv2.setNumThreads(1)
    labels = load_labels(args.csv or None)
    print(f"renderer benchmark, one thread, best of 3 x {args.frames} frames;"
          f" load average {os.getloadavg()[0]:.2f}")
    cols = ("fps", "ms", "ground", "solids", "color")
    print(f"{'track':<20} {'size':>9} " + " ".join(f"{c:>7}" for c in cols))
    for name in args.tracks.split(","):
        track = make_track(name)
        for size in args.sizes.split(","):
            w, h = (int(v) for v in size.lower().split("x"))
            r = bench(track, w, h, args.frames, labels)
            print(f"{name:<20} {size:>9} {r['fps']:7.0f} {r['ms']:7.2f} {r['ground_ms']:7.2f}"
                  f" {r['solids_hood_ms']:7.2f} {r['colorize_ms']:7.2f}")
    if not args.rgb_sizes:
        return 0
    print(f"\nRGB camera (lighting seed {args.lighting_seed}, jpeg {args.jpeg or 'off'})")
    cols = ("fps", "ms", "cpu ms", "labels", "rest", "x20Hz")
    print(f"{'track':<20} {'size':>9} " + " ".join(f"{c:>7}" for c in cols))
    for name in args.tracks.split(","):
        track = make_track(name)
        for size in args.rgb_sizes.split(","):
            w, h = (int(v) for v in size.lower().split("x"))
            r = bench_rgb(track, w, h, args.frames, labels, args.lighting_seed, args.jpeg)
            # cpu ms: process time (less sensitive to a loaded machine than wall ms);
            # x20Hz: how many times faster than a 20 Hz camera needs (the RGB render alone).
            print(f"{name:<20} {size:>9} {r['fps']:7.0f} {r['ms']:7.2f} {r['cpu_ms']:7.2f}"
                  f" {r['labels_ms']:7.2f}"
                  f" {r['rest_ms']:7.2f} {r['fps'] / 20.0:7.1f}")
    if args.loop_seconds > 0:
        w, h = (int(v) for v in args.rgb_sizes.split(",")[0].lower().split("x"))
        print(f"\nsimulator loop (physics 100 Hz, seg 720x480 + RGB {w}x{h} at 20 Hz), "
              f"{args.loop_seconds:.0f} sim s")
        for name in args.tracks.split(","):
            rtf = loop_rtf(name, w, h, args.loop_seconds, args.lighting_seed)
            print(f"{name:<20} real-time factor {rtf:6.2f} (sim s per wall s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
