"""The course's IoU harness for Module 1, in Python 3.

From inside computer_vision/ (or anywhere):

    python cv_test.py cone                     # every algorithm -> scores/test_scores_cone.csv
    python cv_test.py cone color               # one line per image, then mean/median/min
    python cv_test.py cone sift --data DIR     # DIR/test_images_cone/test_images_cone.csv
    python cv_test.py cone color --save-overlays overlays/

With no --data, the project's own rendered dataset is used, generated on first use into
computer_vision/generated/ (``--regenerate`` to redo it). The template is
``cone_template.png`` in the dataset's test_images_cone folder.
"""

import argparse
import ast
import csv
import os
import statistics
import sys
import time
import traceback
from typing import Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
for _p in (HERE, os.path.join(os.path.dirname(HERE), "src")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from color_segmentation import cd_color_segmentation  # noqa: E402
from sift_template import cd_sift_ransac, cd_template_matching  # noqa: E402

Box = Tuple[Tuple[int, int], Tuple[int, int]]
Detector = Callable[[np.ndarray, np.ndarray], Box]

ALGORITHMS: Dict[str, Detector] = {
    "color": cd_color_segmentation,
    "template": cd_template_matching,
    "sift": cd_sift_ransac,
}
DEFAULT_DATA = os.path.join(HERE, "generated", "cone")
DEFAULT_COUNT = 48  # images in the project's own dataset
DEFAULT_SEED = 0


def iou(box_a: Box, box_b: Box) -> float:
    """Intersection over union with the course's inclusive pixels: area = (x2-x1+1)(y2-y1+1)."""
    (ax1, ay1), (ax2, ay2) = box_a
    (bx1, by1), (bx2, by2) = box_b
    iw = min(ax2, bx2) - max(ax1, bx1) + 1
    ih = min(ay2, by2) - max(ay1, by1) + 1
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    area_a = (ax2 - ax1 + 1) * (ay2 - ay1 + 1)
    area_b = (bx2 - bx1 + 1) * (by2 - by1 + 1)
    return inter / float(area_a + area_b - inter)


def parse_box(text: str) -> Box:
    """Parse the course's CSV box text ``((x1,y1), (x2, y2))``."""
    (x1, y1), (x2, y2) = ast.literal_eval(text.strip())
    return ((int(x1), int(y1)), (int(x2), int(y2)))


def load_dataset(data_dir: str, kind: str = "cone") -> List[Tuple[str, Box]]:
    """(image path, true box) rows of ``data_dir/test_images_<kind>/test_images_<kind>.csv``."""
    csv_path = os.path.join(data_dir, f"test_images_{kind}", f"test_images_{kind}.csv")
    if not os.path.isfile(csv_path):
        raise FileNotFoundError(f"no dataset CSV at {csv_path}")
    rows = []
    with open(csv_path, newline="") as f:
        for rec in csv.reader(f):
            if len(rec) < 2 or not rec[0].strip():
                continue
            rows.append((os.path.normpath(os.path.join(data_dir, rec[0].strip())),
                         parse_box(rec[1])))
    return rows


def ensure_default_dataset(data_dir: str = DEFAULT_DATA, regenerate: bool = False) -> str:
    """Render the project's own dataset on first use (with a progress line); returns its dir."""
    csv_path = os.path.join(data_dir, "test_images_cone", "test_images_cone.csv")
    if os.path.isfile(csv_path) and not regenerate:
        return data_dir
    from visual_servoing_tesse.conegen import generate_dataset

    def show(i: int, n: int) -> None:
        print(f"\rgenerating the project's cone dataset into {data_dir}: {i}/{n}",
              end="" if i < n else "\n", file=sys.stderr, flush=True)

    generate_dataset(data_dir, DEFAULT_COUNT, DEFAULT_SEED, progress=show)
    return data_dir


class Result(NamedTuple):
    """One image's outcome: prediction is None and error says why when the detector failed."""

    path: str
    truth: Box
    pred: Optional[Box]
    score: float
    error: str = ""


def run_algorithm(detector: Detector, rows: Sequence[Tuple[str, Box]], template: np.ndarray,
                  overlay_dir: Optional[str] = None) -> List[Result]:
    """Score one detector on every row; a failure on an image scores 0 and keeps its reason."""
    results = []
    for path, truth in rows:
        img = cv2.imread(path)
        pred: Optional[Box] = None
        error = ""
        try:
            if img is None:
                raise OSError(f"cannot read image {path}")
            pred = detector(img, template)
            score = iou(truth, pred)
        except Exception as exc:  # report and go on: one image must not sink the run
            error = f"{type(exc).__name__}: {exc}"
            print(f"  {os.path.basename(path)}: {error}", file=sys.stderr)
            pred, score = None, 0.0
        results.append(Result(path, truth, pred, score, error))
        if overlay_dir is not None and img is not None:
            save_overlay(img, truth, pred, os.path.join(overlay_dir, os.path.basename(path)))
    return results


def save_overlay(img: np.ndarray, truth: Box, pred: Optional[Box], out_path: str) -> None:
    """Write the image with the true box (green) and the predicted box (magenta)."""
    vis = img.copy()
    cv2.rectangle(vis, truth[0], truth[1], (0, 255, 0), 2)
    if pred is not None and pred != ((0, 0), (0, 0)):
        cv2.rectangle(vis, tuple(pred[0]), tuple(pred[1]), (255, 0, 255), 2)
    os.makedirs(os.path.dirname(out_path) or ".", exist_ok=True)
    cv2.imwrite(out_path, vis)


def summary(scores: Sequence[float]) -> Tuple[float, float, float]:
    """(mean, median, minimum) of the scores."""
    return (float(np.mean(scores)), float(statistics.median(scores)), float(np.min(scores)))


def load_template(data_dir: str, kind: str = "cone") -> np.ndarray:
    """The dataset's ``test_images_<kind>/<kind>_template.png``."""
    path = os.path.join(data_dir, f"test_images_{kind}", f"{kind}_template.png")
    tmpl = cv2.imread(path)
    if tmpl is None:
        raise FileNotFoundError(f"no template image at {path}")
    return tmpl


def score_all(rows, template, out_csv: str, overlay_dir: Optional[str]) -> int:
    """Run every algorithm, write one CSV row per image with each algorithm's IoU."""
    columns: Dict[str, List[str]] = {}
    for name, det in ALGORITHMS.items():
        t0 = time.perf_counter()
        try:
            sub = None if overlay_dir is None else os.path.join(overlay_dir, name)
            res = run_algorithm(det, rows, template, sub)
            columns[name] = [f"error: {r.error}" if r.error else f"{r.score:.4f}" for r in res]
            mean, median, low = summary([r.score for r in res])
            print(f"{name:9s} mean {mean:.3f}  median {median:.3f}  min {low:.3f}  "
                  f"({(time.perf_counter() - t0) / len(rows) * 1e3:.1f} ms/image)")
        except Exception as exc:  # the algorithm stays in the CSV, with the reason
            reason = f"failed: {type(exc).__name__}: {exc}"
            traceback.print_exc()
            print(f"{name:9s} {reason}")
            columns[name] = [reason] * len(rows)
    os.makedirs(os.path.dirname(out_csv) or ".", exist_ok=True)
    with open(out_csv, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["image", "truth"] + list(ALGORITHMS))
        for i, (path, truth) in enumerate(rows):
            w.writerow([os.path.basename(path), str(truth)] + [columns[n][i] for n in ALGORITHMS])
    print(f"wrote {out_csv}")
    return 0


def main(argv: Optional[List[str]] = None) -> int:
    """CLI entry point; returns the process exit code."""
    ap = argparse.ArgumentParser(description="IoU of the cone detectors on a labelled set.")
    ap.add_argument("kind", choices=["cone"], help="dataset kind (the course's only one here)")
    ap.add_argument("algorithm", nargs="?", choices=sorted(ALGORITHMS),
                    help="score one algorithm per image; omit to score all into scores/")
    ap.add_argument("--data", default=None,
                    help="folder in the course's layout (default: the project's own, generated)")
    ap.add_argument("--save-overlays", metavar="DIR", default=None,
                    help="write each image with the true (green) and predicted (magenta) box")
    ap.add_argument("--scores-dir", default=os.path.join(HERE, "scores"),
                    help="where the all-algorithm CSV goes (default: computer_vision/scores)")
    ap.add_argument("--regenerate", action="store_true",
                    help="re-render the project's own dataset before scoring")
    args = ap.parse_args(argv)

    data_dir = args.data or ensure_default_dataset(regenerate=args.regenerate)
    try:
        rows = load_dataset(data_dir, args.kind)
        template = load_template(data_dir, args.kind)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not rows:
        print(f"error: no rows in the dataset at {data_dir}", file=sys.stderr)
        return 2

    if args.algorithm is None:
        out_csv = os.path.join(args.scores_dir, f"test_scores_{args.kind}.csv")
        return score_all(rows, template, out_csv, args.save_overlays)

    res = run_algorithm(ALGORITHMS[args.algorithm], rows, template, args.save_overlays)
    for r in res:
        note = f"  (failed: {r.error})" if r.error else ""
        print(f"{os.path.relpath(r.path, data_dir)} {r.score:.4f}{note}")
    mean, median, low = summary([r.score for r in res])
    print(f"mean {mean:.4f}")
    print(f"median {median:.4f}")
    print(f"min {low:.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
