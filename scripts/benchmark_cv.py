#!/usr/bin/env python3
"""Milliseconds per 640x360 photo (median, p90) of each Module 1 cone detector.

    python scripts/benchmark_cv.py [--data DIR] [--repeat 20]

Images are read once; only the detector call is timed (after one warm-up call per image).
With no --data, the course's dev photos are used when present beside the repo
(../shared/datasets/cone_dev), else the project's own generated set.
"""

import argparse
import os
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "computer_vision"))

import cv2  # noqa: E402
import numpy as np  # noqa: E402

import cv_test  # noqa: E402


def main() -> int:
    """Time every algorithm of cv_test.ALGORITHMS and print a table."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--data", default=None, help="dataset folder in the course's layout")
    ap.add_argument("--repeat", type=int, default=20, help="timed calls per image (color)")
    args = ap.parse_args()
    data = args.data
    if data is None:
        dev = os.path.normpath(os.path.join(REPO, "..", "shared", "datasets", "cone_dev"))
        data = dev if os.path.isdir(dev) else cv_test.ensure_default_dataset()
    rows = cv_test.load_dataset(data)
    template = cv_test.load_template(data)
    images = [cv2.imread(p) for p, _ in rows]
    print(f"{len(images)} images from {data}, OpenCV {cv2.__version__}, "
          f"{cv2.getNumThreads()} threads")
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"load average {load:.2f} on {os.cpu_count()} CPUs (other jobs inflate the figures)")
    print(f"{'algorithm':10s} {'median ms':>10s} {'p90 ms':>8s} {'min ms':>8s}")
    for name, det in cv_test.ALGORITHMS.items():
        repeat = args.repeat if name == "color" else max(1, args.repeat // 10)
        times = []
        for img in images:
            det(img, template)  # warm-up
            for _ in range(repeat):
                t0 = time.perf_counter()
                det(img, template)
                times.append((time.perf_counter() - t0) * 1e3)
        print(f"{name:10s} {np.median(times):10.3f} {np.percentile(times, 90):8.3f} "
              f"{np.min(times):8.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
