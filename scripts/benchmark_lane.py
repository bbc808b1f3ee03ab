#!/usr/bin/env python3
"""In-process cost of the line finder per frame: image -> LaneLine, no ROS.

    .venv/bin/python scripts/benchmark_lane.py [--frames 200] [--mask label,paint]

Renders ``--frames`` camera frames along ``line_follower_flat`` (the car on the centre
line, every 0.8 m of the lane) with the built-in simulator and times
``LanePipeline.find`` on each, per image size and mask source: ``label`` on the seg
camera (the default mode), ``paint`` on the RGB camera (``Simulator.render_rgb``, when
the simulator has one). Prints median / p90 / max [ms] and how many frames gave a line.
Rendering is not timed.
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from visual_servoing_tesse.labels import load_labels  # noqa: E402
from visual_servoing_tesse.perception import LanePipeline, load_perception_params  # noqa: E402
from visual_servoing_tesse.sim.renderer import CameraParams  # noqa: E402
from visual_servoing_tesse.sim.scene import Pose2D  # noqa: E402
from visual_servoing_tesse.sim.simulator import Simulator  # noqa: E402

SIZES = [("720x480", 720, 480), ("640x360", 640, 360)]


def frames(sim: Simulator, n: int, render) -> list:
    lane = sim.track.lane
    out = []
    for s in 5.0 + 0.8 * np.arange(n):
        p, yaw = lane.interp(float(s))
        sim.reset(Pose2D(float(p[0, 0]), float(p[0, 1]), float(yaw[0])))
        out.append(render())
    return out


def pipeline(mask: str, camera, labels) -> LanePipeline:
    """The line finder of ``mask``: label on the seg camera's params, paint on camera:=rgb's."""
    params = load_perception_params() if mask == "label" else load_perception_params(
        camera="rgb")
    return LanePipeline(labels, params.line_finder, params.homography, camera)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--mask", default="label,paint", help="mask sources, comma separated")
    args = ap.parse_args(argv)
    labels = load_labels()
    for name, w, h in SIZES:
        cam = CameraParams(width=w, height=h, vfov=math.pi / 3)
        sim = Simulator("line_follower_flat", camera=cam, labels=labels)
        for mask in [m.strip() for m in args.mask.split(",") if m.strip()]:
            if mask == "label":
                images, camera = frames(sim, args.frames, sim.render), sim.camera
            elif hasattr(sim, "render_rgb"):
                images, camera = frames(sim, args.frames, sim.render_rgb), sim.rgb_camera
            else:
                print(f"{name} {mask}: this simulator has no RGB camera; skipped")
                continue
            pipe = pipeline(mask, camera, labels)
            times, found = [], 0
            for image in images:
                t0 = time.perf_counter()
                line = pipe.find(image)
                times.append(time.perf_counter() - t0)
                found += line is not None
            ms = 1e3 * np.array(times)
            print(f"{name} {mask:5s}: median {np.median(ms):.2f} ms, p90 "
                  f"{np.percentile(ms, 90):.2f} ms, max {ms.max():.2f} ms; "
                  f"line in {found}/{len(images)} frames", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
