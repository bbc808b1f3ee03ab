#!/usr/bin/env python3
"""Perception accuracy against the built-in simulator's ground truth (ROS-free).

    .venv/bin/python scripts/evaluate_perception.py [--csv results/perception.csv]
    .venv/bin/python scripts/evaluate_perception.py --cone-shape 0.45,0.25   # a squat cone
    .venv/bin/python scripts/evaluate_perception.py --camera rgb   # the RGB camera, color detector

Renders seg images with the simulator's renderer (``sim.simulator.Simulator``), runs the
same core the nodes run (``perception.ConePipeline``: ``ConeDetector`` + ``ConeLocator``;
``perception.LanePipeline``: ``LaneFinder`` +
``lane_lookahead``, with the shipped params/*.yaml) and prints two tables:

* cone: the car still, the cone at 13 spots 2.5-15 m ahead of base_link_gt (left, right,
  centre; the nearest five with the base hidden by the hood), for 720x480 / 60 deg,
  640x360 / 60 deg, 1280x720 / 50 deg and 720x480 bgr8 images (converted by the node's
  ``ros.image`` boundary). Asserts: every spot seen, every error <= 5 % of the range,
  median error <= 5 cm. The "contact" column is the course's way alone (box bottom
  through the homography, moved back by the base radius) for comparison. As the
  homography node does, the cone's size is first learned from full views on an approach
  from 10 m (``geometry.cone_size``); ``--cone-shape H,R_BASE[,R_TOP]`` gives the
  simulated cone another size than the params' prior (a spot where no cone pixel is in
  the image, under the hood, is "not in view", not a miss).
* lane: the car on dashed and double lines, straight and on 25 m bends, on and beside
  the line and turned a little; the lookahead point's distance to the true centre line.
  Asserts: every case found, every distance <= 0.15 m.

``--camera rgb``: the simulator's RGB camera (``Simulator.render_rgb``) at 640x360 / 60 deg
under lighting seeds 0-5 and three random ones (``--lighting``), with the params of
camera:=rgb (params/camera_rgb.yaml: Module 1's color cone detector); the cone table only
(the lane on RGB is the paint line finder's, issue-14-lane).

Exits 1 when any assertion fails, 0 otherwise.
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import csv
import math
import os
import sys
import types
from typing import Optional
from dataclasses import dataclass

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from visual_servoing_tesse.labels import load_labels  # noqa: E402
from visual_servoing_tesse.perception import (  # noqa: E402
    cone_pipeline, lane_pipeline, load_perception_params)
from visual_servoing_tesse.ros.image import image_to_numpy, numpy_to_image  # noqa: E402
from visual_servoing_tesse.sim.simulator import Simulator  # noqa: E402
from visual_servoing_tesse.sim.renderer import CameraParams  # noqa: E402
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams  # noqa: E402
from visual_servoing_tesse.geometry.pose import Pose2D  # noqa: E402
from visual_servoing_tesse.sim.scene import L_CONE  # noqa: E402
from visual_servoing_tesse.sim.tracks import LINE_SEGMENTS, make_track  # noqa: E402

#: Cone spots (x ahead, y left) [m] in base_link_gt.
CONE_SPOTS = [(2.5, 0.0), (2.7, 0.3), (3.0, -0.4), (3.5, 0.6), (4.0, -0.3), (5.0, 1.0),
              (6.0, -1.5), (7.0, 0.0), (8.0, 2.0), (10.0, -2.5), (12.0, 1.0), (15.0, 0.0),
              (15.0, -3.0)]

#: Lane cases: (arc length s on the line track [m], lateral offset [m], heading offset [deg]).
LANE_CASES = [(10.0, 0.0, 0.0), (12.0, 0.5, -3.0), (195.0, -0.05, 0.0), (198.0, -0.6, 4.0),
              (140.0, 0.0, 0.0), (148.0, 0.4, 3.0), (95.0, 0.0, 0.0), (101.0, -0.4, -3.0),
              (107.0, 0.3, 0.0), (118.0, 0.0, 0.0), (124.0, -0.3, 3.0), (212.0, 0.0, 0.0),
              (220.0, 0.4, 3.0), (228.0, -0.3, -2.0), (35.0, 0.0, 0.0), (165.0, 0.2, 0.0)]

CAMERAS = [("720x480 60deg rgb8", 720, 480, 60.0, "rgb8"),
           ("640x360 60deg rgb8", 640, 360, 60.0, "rgb8"),
           ("1280x720 50deg rgb8", 1280, 720, 50.0, "rgb8"),
           ("720x480 60deg bgr8", 720, 480, 60.0, "bgr8")]

#: --camera rgb: (name, width, height, vfov [deg], lighting seed)
RGB_SIZE = (640, 360, 60.0)
RGB_LIGHTING = (0, 1, 2, 3, 4, 5, 11, 23, 42)

MAX_REL_ERROR = 0.05       # [-] of the range, every spot
MAX_MEDIAN_ERROR = 0.05    # [m]
MAX_LANE_ERROR = 0.15      # [m]
MAX_SIZE_ERROR = 0.10      # [-] learned cone height and radius


def parse_shape(text: str):
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"cone shape must be H,R_BASE[,R_TOP], not {text!r}") from None
    if len(vals) == 2:
        vals.append(vals[1] * 0.04 / 0.18)      # the default cone's top-to-base ratio
    if len(vals) != 3 or not (vals[0] > 0 and vals[1] > 0 and 0 <= vals[2] <= vals[1]):
        raise argparse.ArgumentTypeError(f"cone shape must be H,R_BASE[,R_TOP] > 0, "
                                         f"not {text!r}")
    return tuple(vals)


def through_boundary(image: np.ndarray, encoding: str) -> np.ndarray:
    """The image as a node gets it: an Image of ``encoding``, converted to rgb8 by ros.image."""
    msg = numpy_to_image(image, encoding, msg=types.SimpleNamespace())
    return image_to_numpy(msg, desired="rgb8")


def camera_params(w, h, fov_deg, encoding) -> CameraParams:
    return CameraParams(width=w, height=h, vfov=math.radians(fov_deg), encoding=encoding)


@dataclass
class ConeRow:
    camera: str
    spot: tuple
    truth: tuple
    estimate: Optional[tuple]
    contact: Optional[tuple]
    hidden: Optional[bool]

    @property
    def range(self) -> float:
        return math.hypot(*self.truth)

    @property
    def error(self) -> float:
        if self.estimate is None:
            return math.inf
        return math.hypot(self.estimate[0] - self.truth[0], self.estimate[1] - self.truth[1])

    @property
    def contact_error(self) -> float:
        if self.contact is None:
            return math.inf
        return math.hypot(self.contact[0] - self.truth[0], self.contact[1] - self.truth[1])


#: The approach the cone's size is learned on: (x, y) [m] of the cone in base_link_gt.
LEARN_SPOTS = [(10.0 - 0.5 * i, 0.3) for i in range(12)]


def frame(sim, enc, rgb: bool = False) -> np.ndarray:
    """What the node gets now: the seg (or RGB) camera's image through the ros.image boundary."""
    return through_boundary(sim.render_rgb() if rgb else sim.render(), enc)


def learn_size(sim, pipeline, enc, rgb: bool = False) -> None:
    """The homography node's learning on an approach (the pipeline learns as it locates)."""
    cone_world = np.array(sim.track.cone_xy)
    for spot in LEARN_SPOTS:
        car = cone_world - np.array(spot)
        sim.reset(Pose2D(float(car[0]), float(car[1]), 0.0))
        pipeline(frame(sim, enc, rgb))
        if pipeline.learner is None or pipeline.learner.learned is not None:
            return


def rgb_cameras(lighting) -> list:
    """``CAMERAS``-like rows of the RGB camera, one per lighting seed (+ the seed)."""
    w, h, fov = RGB_SIZE
    return [(f"{w}x{h} rgb light {ls}", w, h, fov, "rgb8", ls) for ls in lighting]


def evaluate_cone(labels, params, shape=None, learned=None, cameras=None) -> list:
    """Cone rows per camera and spot; ``learned`` (a dict) gets each camera's learned size.
    ``cameras``: ``CAMERAS`` (seg) or ``rgb_cameras(...)`` (rows with a lighting seed)."""
    learned = {} if learned is None else learned
    rows = []
    mount = params.homography.camera_mount
    for name, w, h, fov, enc, *light in cameras or CAMERAS:
        track = make_track("big_cone_parking")
        if shape is not None:
            track.world.set_cone_shape(*shape)
        rgb = bool(light)
        sim = Simulator(track, camera=camera_params(w, h, fov, enc), mount=mount, labels=labels,
                        rgb_camera=RgbCameraParams(lighting_seed=light[0]) if rgb else None)
        pipeline = cone_pipeline(labels, sim.rgb_camera if rgb else sim.camera, params)
        learn_size(sim, pipeline, enc, rgb)
        learned[name] = pipeline.dims
        cone_world = np.array(sim.track.cone_xy)
        for spot in CONE_SPOTS:
            car = cone_world - np.array(spot)
            sim.reset(Pose2D(float(car[0]), float(car[1]), 0.0))
            truth = tuple(float(v) for v in sim.cone_in_base())
            det = pipeline.detect(frame(sim, enc, rgb))
            if det is None:
                in_view = bool((sim.render_labels() == L_CONE).any())
                rows.append(ConeRow(name, spot, truth, None, None, None if in_view else "out"))
                continue
            contact = None if det.touches_bottom else pipeline.from_ground_contact(
                det.bottom_center_px)
            rows.append(ConeRow(name, spot, truth, pipeline.locate(det), contact,
                                det.touches_bottom))
    return rows


def evaluate_lane(labels, params) -> list:
    rows = []
    for name, w, h, fov, enc in CAMERAS:
        sim = Simulator("line_follower_flat", camera=camera_params(w, h, fov, enc),
                        mount=params.line_finder.camera_mount, labels=labels)
        pipeline = lane_pipeline(labels, sim.camera, params=params)
        track = sim.track
        for s, offset, dyaw in LANE_CASES:
            p, yaw = track.lane.interp(s)
            n = np.array([-math.sin(yaw[0]), math.cos(yaw[0])])
            xy = p[0] + offset * n
            pose = Pose2D(float(xy[0]), float(xy[1]), float(yaw[0] + math.radians(dyaw)))
            sim.reset(pose)
            style = "double" if 115.0 <= s <= 160.0 else "dashed"
            bend = bend_radius(s)
            line = pipeline.find(through_boundary(sim.render(), enc))
            point = None
            if line is not None:
                m, b = float(np.float32(line.m)), float(np.float32(line.b))   # LaneLine float32
                point = pipeline.lookahead_point(m, b)
            err = math.inf
            if point is not None:
                world = pose.to_world([point])[0]
                err = abs(float(track.cross_track_error(world)))
            rows.append((name, style, bend, s, offset, dyaw, point, err))
    return rows


def bend_radius(s: float) -> str:
    """The line track's geometry around the lookahead point (s + ~6 m)."""
    start = 0.0
    for seg in LINE_SEGMENTS:
        length = seg[1] if seg[0] == "straight" else abs(seg[1] * seg[2])
        if start <= s + 6.0 < start + length:
            if seg[0] == "straight":
                return "straight"
            return f"R{seg[1]:.0f} {'left' if seg[2] > 0 else 'right'}"
        start += length
    return "straight"


def print_lane(lane_rows, hom_p, failures) -> None:
    """The lane table; failures appended to ``failures``."""
    print(f"Lane: lookahead point at {hom_p.lookahead_distance:.1f} m vs the true centre line")
    print(f"{'camera':<21}{'paint':>7}{'ahead':>12}{'s [m]':>7}{'offset':>7}{'dyaw':>6}"
          f"{'lookahead x,y':>16}{'error':>8}")
    for name, style, bend, s, off, dyaw, point, err in lane_rows:
        pt = "none" if point is None else f"{point[0]:.2f},{point[1]:.2f}"
        print(f"{name:<21}{style:>7}{bend:>12}{s:>7.0f}{off:>7.2f}{dyaw:>6.0f}{pt:>16}{err:>8.3f}")
        if not err <= MAX_LANE_ERROR:
            failures.append(f"{name}: lane at s={s}, offset {off}, dyaw {dyaw}: error {err:.3f}")
    for name, *_ in CAMERAS:
        errs = [r[-1] for r in lane_rows if r[0] == name]
        print(f"{name:<21} lane error median {np.median(errs):.3f} m, max {max(errs):.3f} m")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--csv", help="also write the cone and lane rows to this CSV file")
    ap.add_argument("--cone-shape", type=parse_shape, default=None,
                    help="simulated cone H,R_BASE[,R_TOP] [m] (default: the params' cone)")
    ap.add_argument("--camera", choices=("seg", "rgb"), default="seg",
                    help="seg: the seg camera at four sizes (default); rgb: the RGB camera "
                         "with the color cone detector, one row per lighting seed")
    ap.add_argument("--lighting", default=",".join(str(v) for v in RGB_LIGHTING),
                    help="--camera rgb: lighting seeds (default %(default)s)")
    args = ap.parse_args()
    params = load_perception_params(camera=args.camera)
    cameras = CAMERAS if args.camera == "seg" else rgb_cameras(
        [int(v) for v in args.lighting.split(",") if v.strip()])
    hom_p = params.homography
    labels = load_labels(params.cone_detector.csv_path)
    failures = []

    learned = {}
    cone_rows = evaluate_cone(labels, params, args.cone_shape, learned, cameras)
    prior = hom_p.cone_prior
    shape = args.cone_shape or (prior.height, prior.r_base, prior.r_top)
    print(f"Cone: /relative_cone vs ground truth (edge_offset_px {hom_p.edge_offset_px}, "
          f"refine {hom_p.refine}); simulated cone height {shape[0]:.3f} m, base radius "
          f"{shape[1]:.3f} m; params' prior {prior.height:.3f} / {prior.r_base:.3f} m")
    for name, d in learned.items():
        eh, er = d.height / shape[0] - 1.0, d.r_base / shape[1] - 1.0
        print(f"  {name:<21} learned height {d.height:.3f} m ({100 * eh:+.1f}%), base radius "
              f"{d.r_base:.3f} m ({100 * er:+.1f}%)")
        if hom_p.learn_cone_size and max(abs(eh), abs(er)) > MAX_SIZE_ERROR:
            failures.append(f"{name}: learned cone size off by more than "
                            f"{100 * MAX_SIZE_ERROR:.0f}%")
    print(f"{'camera':<21}{'spot x,y [m]':>14}{'range':>7}{'base':>8}{'estimate x,y':>16}"
          f"{'error':>8}{'%':>6}{'contact':>9}")
    for name, *_ in cameras:
        rows = [r for r in cone_rows if r.camera == name]
        for r in rows:
            if r.hidden == "out":
                print(f"{name:<21}{r.spot[0]:>8.1f},{r.spot[1]:<5.1f}{r.range:>7.2f}"
                      f"{'not in view (under the hood)':>40}")
                continue
            est = "missed" if r.estimate is None else f"{r.estimate[0]:.3f},{r.estimate[1]:.3f}"
            base = "-" if r.hidden is None else "hidden" if r.hidden else "seen"
            contact = "-" if r.contact is None else f"{r.contact_error:.3f}"
            print(f"{name:<21}{r.spot[0]:>8.1f},{r.spot[1]:<5.1f}{r.range:>7.2f}{base:>8}"
                  f"{est:>16}{r.error:>8.3f}{100 * r.error / r.range:>6.1f}{contact:>9}")
            if r.estimate is None:
                failures.append(f"{name}: cone at {r.spot} not seen")
            elif r.error > MAX_REL_ERROR * r.range:
                failures.append(f"{name}: cone at {r.spot}: error {r.error:.3f} m > "
                                f"{100 * MAX_REL_ERROR:.0f}% of {r.range:.2f} m")
        rows = [r for r in rows if r.hidden != "out"]
        errors = [r.error for r in rows]
        median = float(np.median(errors))
        worst = max(r.error / r.range for r in rows)
        print(f"{name:<21} median error {median:.3f} m, worst {100 * worst:.1f}% of range, "
              f"{sum(r.hidden is True for r in rows)} spots with the base hidden")
        if median > MAX_MEDIAN_ERROR:
            failures.append(f"{name}: median cone error {median:.3f} m > {MAX_MEDIAN_ERROR} m")
    print()

    lane_rows = evaluate_lane(labels, params) if args.camera == "seg" else []
    if lane_rows:
        print_lane(lane_rows, hom_p, failures)
    else:
        print("Lane: not evaluated with --camera rgb (the paint line finder's, issue-14-lane)")
    print()

    if args.csv:
        os.makedirs(os.path.dirname(os.path.abspath(args.csv)), exist_ok=True)
        with open(args.csv, "w", newline="") as fh:
            out = csv.writer(fh)
            out.writerow(["kind", "camera", "a", "b", "c", "truth_or_point", "error_m"])
            for r in cone_rows:
                out.writerow(["cone", r.camera, r.spot[0], r.spot[1], r.hidden,
                              r.estimate, f"{r.error:.4f}"])
            for name, style, bend, s, off, dyaw, point, err in lane_rows:
                out.writerow(["lane", name, f"{style} {bend}", s, f"{off} {dyaw}", point,
                              f"{err:.4f}"])
    if failures:
        print("FAIL:")
        for f in failures:
            print("  " + f)
        return 1
    print("PASS: every cone spot seen, errors <= 5% of range, medians <= 5 cm; "
          "every lookahead point <= 0.15 m from the centre line")
    return 0


if __name__ == "__main__":
    sys.exit(main())
