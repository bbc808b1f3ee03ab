#!/usr/bin/env python3
"""Frames per second of the built-in simulator's seg-cam renderer, on one core.

Renders a track while the pose moves along it (so the raster lookups and the
solids change every frame) and prints fps for each image size, plus the split
between the ground lookup, the solids and the colorizing. Speed figures belong
here, not in tests.

    .venv/bin/python scripts/benchmark_render.py                  # 720x480 and 1280x720
    .venv/bin/python scripts/benchmark_render.py --sizes 720x480 --frames 1000
"""
from __future__ import annotations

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


def bench(track, width: int, height: int, frames: int, labels) -> dict:
    renderer = Renderer(track.world, CameraParams(width=width, height=height), labels)
    poses = poses_along(track, frames)
    out = np.empty((height, width), np.uint8)
    for p in poses[:10]:   # warm up
        renderer.render(p)
    from visual_servoing_tesse.sim.scene import as_pose
    pose2d = [as_pose(p) for p in poses]

    def best(fn, repeats=3):
        """Fastest of a few passes (s per frame): the machine may be shared."""
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            for p in pose2d:
                fn(p)
            times.append((time.perf_counter() - t0) / frames)
        return min(times)

    total = best(renderer.render)
    t_labels = best(lambda p: renderer.render_labels(p, out))
    t_ground = best(renderer._ground_labels)
    return {"fps": 1.0 / total, "ms": 1e3 * total, "ground_ms": 1e3 * t_ground,
            "solids_hood_ms": 1e3 * max(0.0, t_labels - t_ground),
            "colorize_ms": 1e3 * max(0.0, total - t_labels)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--tracks", default="big_cone_parking,line_follower_flat")
    ap.add_argument("--sizes", default="720x480,1280x720")
    ap.add_argument("--frames", type=int, default=400)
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
    return 0


if __name__ == "__main__":
    sys.exit(main())
