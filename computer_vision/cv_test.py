"""The course's IoU harness for Module 1, in Python 3: cone, citgo and map.

From inside computer_vision/ (or anywhere):

    python cv_test.py cone                  # all three algorithms -> scores/test_scores_cone.csv
    python cv_test.py citgo                 # all three too (color scores low here, as in
    python cv_test.py map                   # the course's harness) -> test_scores_<kind>.csv
    python cv_test.py cone color            # one algorithm: one line per image, then the summary
    python cv_test.py citgo SIFT --data DIR # DIR/test_images_citgo/test_citgo.csv
    python cv_test.py map --save-overlays ../results/overlays/map --worst 3

Data, in this order: ``--data DIR``; else the course's folder beside this file (e.g.
``computer_vision/test_images_citgo/``, copied there by the student: it is git-ignored;
a folder there without its CSV is an error, not skipped); else the project's own generated
set for that kind, rendered on first use into ``computer_vision/generated/<kind>/``
(``--regenerate`` redoes it), after one line saying the course's data is missing and how
to get it (COURSE_DATA). The first ``data:`` line says which set is scored.

The course's calling convention: the template is read in grayscale (``cv2.imread(path, 0)``)
and, for ``map``, the roles swap: the basement map (in color) is the image, each scrap (in
grayscale) the template.
Algorithms take the course's names (``color_segmentation``, ``template_matching``, ``SIFT``)
or the short ones (``color``, ``template``, ``sift``). Scores files have the course's rows,
``algorithm,./test_images_x/name,score`` (the score at full precision), the algorithms in
the staff's files' order, so they diff against the staff's; the project's generated
images are named by their own path (``./generated/<kind>/...``). Where SIFT finds too few
matches it falls back to template matching (``cd_sift_ransac``): the output says so.
"""

import argparse
import ast
import csv
import os
import statistics
import sys
import time
from typing import Callable, Dict, List, NamedTuple, Optional, Sequence, Tuple

HERE = os.path.dirname(os.path.abspath(__file__))
for _p in (HERE, os.path.join(os.path.dirname(HERE), "src")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cv2  # noqa: E402
import numpy as np  # noqa: E402

from color_segmentation import cd_color_segmentation  # noqa: E402
from sift_template import cd_sift_ransac, cd_template_matching, sift_match  # noqa: E402

Box = Tuple[Tuple[int, int], Tuple[int, int]]
Detector = Callable[[np.ndarray, np.ndarray], Box]

# The course's names, in the order of the staff's scores files.
ALGORITHMS: Dict[str, Detector] = {
    "template_matching": cd_template_matching,
    "SIFT": cd_sift_ransac,
    "color_segmentation": cd_color_segmentation,
}
COURSE_ORDER = tuple(ALGORITHMS)
ALIASES = {"color": "color_segmentation", "template": "template_matching", "sift": "SIFT"}


class Kind(NamedTuple):
    """One of the course's datasets: its folder, CSV, template, and whether roles swap."""

    folder: str
    csv: str
    template: str
    swap: bool  # True: the template file is the image searched, each CSV image the template
    algorithms: Tuple[str, ...]  # what ``python cv_test.py <kind>`` scores


KINDS: Dict[str, Kind] = {
    "cone": Kind("test_images_cone", "test_images_cone.csv", "cone_template.png", False,
                 COURSE_ORDER),
    "citgo": Kind("test_images_citgo", "test_citgo.csv", "citgo_template.png", False,
                  COURSE_ORDER),
    "map": Kind("test_images_localization", "test_localization.csv", "basement_fixed.png",
                True, COURSE_ORDER),
}
#: Where the course's data comes from (said in one line when it is missing).
COURSE_REPO = "https://github.com/mit-rss/visual_servoing (computer_vision/)"
GENERATED = os.path.join(HERE, "generated")
DEFAULT_DATA = os.path.join(GENERATED, "cone")
GENERATED_COUNT = {"cone": 48, "citgo": 24, "map": 16}  # images in the project's own sets
DEFAULT_SEED = 0


def algorithm_name(name: str) -> str:
    """The course's algorithm name for a course or short name; ValueError otherwise."""
    if name in ALGORITHMS:
        return name
    if name.lower() in ALIASES:
        return ALIASES[name.lower()]
    raise ValueError(f"unknown algorithm {name!r}: use one of "
                     f"{', '.join(list(ALGORITHMS) + list(ALIASES))}")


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


def csv_path(data_dir: str, kind: str = "cone") -> str:
    """Where a dataset folder in the course's layout keeps its labels."""
    k = KINDS[kind]
    return os.path.join(data_dir, k.folder, k.csv)


def load_dataset(data_dir: str, kind: str = "cone") -> List[Tuple[str, Box]]:
    """(image path, true box) rows of the kind's CSV, e.g. ``test_images_cone.csv``."""
    path = csv_path(data_dir, kind)
    if not os.path.isfile(path):
        raise FileNotFoundError(f"no dataset CSV at {path}")
    rows = []
    with open(path, newline="") as f:
        for rec in csv.reader(f):
            if len(rec) < 2 or not rec[0].strip():
                continue
            rows.append((os.path.normpath(os.path.join(data_dir, rec[0].strip())),
                         parse_box(rec[1])))
    return rows


def template_path(data_dir: str, kind: str = "cone") -> str:
    """The kind's template file (for ``map``: the basement map)."""
    k = KINDS[kind]
    return os.path.join(data_dir, k.folder, k.template)


def load_template(data_dir: str, kind: str = "cone", color: bool = False) -> np.ndarray:
    """The kind's template, in grayscale as the course's harness reads it (or in color)."""
    path = template_path(data_dir, kind)
    tmpl = cv2.imread(path, cv2.IMREAD_COLOR if color else cv2.IMREAD_GRAYSCALE)
    if tmpl is None:
        raise FileNotFoundError(f"no template image at {path}")
    return tmpl


def generate(kind: str, data_dir: str, count: int, seed: int = DEFAULT_SEED,
             progress: Optional[Callable[[int, int], None]] = None) -> str:
    """Render the project's own set of a kind into ``data_dir``; returns the CSV path."""
    if kind == "cone":
        from conegen import generate_dataset
        return generate_dataset(data_dir, count, seed, progress=progress)
    import templategen
    if kind == "citgo":
        return templategen.generate_logo_dataset(data_dir, count, seed, progress=progress)
    return templategen.generate_map_dataset(data_dir, count, seed, progress=progress)


def ensure_default_dataset(kind: str = "cone", regenerate: bool = False,
                           data_dir: Optional[str] = None) -> str:
    """The project's own set of a kind, rendered on first use (with a progress line)."""
    data_dir = data_dir or os.path.join(GENERATED, kind)
    if os.path.isfile(csv_path(data_dir, kind)) and not regenerate:
        return data_dir

    tty = sys.stderr.isatty()

    def show(i: int, n: int) -> None:
        if tty or i in (1, n):  # one line per image on a terminal, else first and last
            print(f"{chr(13) if tty else ''}generating the project's {kind} set into "
                  f"{data_dir}: {i}/{n}", end="" if tty and i < n else "\n", file=sys.stderr,
                  flush=True)

    generate(kind, data_dir, GENERATED_COUNT[kind], DEFAULT_SEED, progress=show)
    return data_dir


def course_data_note(kind: str, here: str = HERE) -> Optional[str]:
    """None when the course's folder for ``kind`` is beside cv_test.py; else the one line
    saying it is missing and how to get it. FileNotFoundError for a half-copied folder
    (there, but without its CSV or template)."""
    k = KINDS[kind]
    folder = os.path.join(here, k.folder)
    if os.path.isdir(folder):
        for need in (k.csv, k.template):
            if not os.path.isfile(os.path.join(folder, need)):
                raise FileNotFoundError(
                    f"{folder} has no {need}: a half-copied course folder; copy all of "
                    f"{k.folder}/ (images, {k.csv}, {k.template}) or remove it")
        return None
    return (f"no course data for {kind} ({k.folder}/ beside cv_test.py): pass --data DIR "
            f"(DIR/{k.folder}/{k.csv}) or copy the course's {k.folder}/ here (scripts/"
            f"course_files.py --from DIR --datasets), from the course's starter repository "
            f"{COURSE_REPO}; scoring the project's own generated set instead")


def resolve_data(kind: str, data: Optional[str] = None, regenerate: bool = False,
                 here: str = HERE) -> Tuple[str, str]:
    """(data folder, which it is): ``--data``, the course's folder beside cv_test, or ours
    (a half-copied course folder: FileNotFoundError, ``course_data_note``)."""
    if data is not None:
        return data, "the given folder"
    if course_data_note(kind, here) is None:
        return here, "the course's data beside cv_test.py"
    return ensure_default_dataset(kind, regenerate), "the project's own generated set"


class Result(NamedTuple):
    """One image's outcome: prediction is None and error says why when the detector failed."""

    path: str
    truth: Box
    pred: Optional[Box]
    score: float
    error: str = ""
    ms: float = 0.0
    note: str = ""      # e.g. SIFT fell back to template matching, and why


def sift_noting_fallback(img: np.ndarray, template: np.ndarray) -> Tuple[Box, str]:
    """``cd_sift_ransac``'s box, and a note when it is template matching's (SIFT's own
    match failed: too few matches, or no plausible fit)."""
    box, how = sift_match(img, template)
    if box is not None:
        return box, ""
    return cd_template_matching(img, template), f"fell back to template matching ({how})"


def run_algorithm(detector: Detector, rows: Sequence[Tuple[str, Box]], template: np.ndarray,
                  overlay_dir: Optional[str] = None, swap: bool = False,
                  backdrop: Optional[np.ndarray] = None) -> List[Result]:
    """Score one detector on every row; a failure on an image scores 0 and keeps its reason.

    ``swap`` (the course's ``map``): as the course's harness, the image searched is the
    template file read in color (``backdrop``; default ``template``) and each row's image,
    read in grayscale, is passed as the template. ``backdrop`` is also what overlays are
    drawn on.
    """
    results = []
    for path, truth in rows:
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE if swap else cv2.IMREAD_COLOR)
        pred: Optional[Box] = None
        error, ms, note = "", 0.0, ""
        try:
            if img is None:
                raise OSError(f"cannot read image {path}")
            searched = backdrop if backdrop is not None else template
            args = (searched, img) if swap else (img, template)
            t0 = time.perf_counter()
            if detector is cd_sift_ransac:
                pred, note = sift_noting_fallback(*args)
            else:
                pred = detector(*args)
            ms = (time.perf_counter() - t0) * 1e3
            score = iou(truth, pred)
        except Exception as exc:  # report and go on: one image must not sink the run
            error = f"{type(exc).__name__}: {exc}"
            print(f"  {os.path.basename(path)}: {error}", file=sys.stderr)
            pred, score = None, 0.0
        results.append(Result(path, truth, pred, score, error, ms, note))
    if overlay_dir is not None:
        run_overlays(results, overlay_dir, template, swap, backdrop)
    return results


def save_overlay(img: np.ndarray, truth: Box, pred: Optional[Box], out_path: str,
                 score: Optional[float] = None) -> None:
    """Write the image with the true box (green), the predicted box (magenta) and the IoU."""
    vis = cv2.cvtColor(img, cv2.COLOR_GRAY2BGR) if img.ndim == 2 else img.copy()
    cv2.rectangle(vis, truth[0], truth[1], (0, 255, 0), 2)
    if pred is not None and pred != ((0, 0), (0, 0)):
        cv2.rectangle(vis, tuple(pred[0]), tuple(pred[1]), (255, 0, 255), 2)
    if score is not None:
        cv2.putText(vis, f"IoU {score:.2f}", (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(vis, f"IoU {score:.2f}", (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (255, 255, 255), 1, cv2.LINE_AA)
    os.makedirs(os.path.dirname(out_path) or ".", exist_ok=True)
    cv2.imwrite(out_path, vis)


def summary(scores: Sequence[float]) -> Tuple[float, float, float]:
    """(mean, median, minimum) of the scores."""
    return (float(np.mean(scores)), float(statistics.median(scores)), float(np.min(scores)))


def course_name(path: str, data_dir: str) -> str:
    """The image's name as scores files and the per-image lines give it: the CSV's own
    spelling (``./test_images_x/name``) for course-layout data, the path from this folder
    (``./generated/<kind>/test_images_x/name``) for the project's generated sets, so a
    score never names a course image that was not scored."""
    if os.path.commonpath([os.path.abspath(path), GENERATED]) == GENERATED:
        data_dir = HERE
    return "./" + os.path.relpath(path, data_dir).replace(os.sep, "/")


def write_scores(out_csv: str, data_dir: str, by_algorithm: Dict[str, List[Result]]) -> None:
    """The course's scores file: one ``algorithm,./test_images_x/name,score`` row per image,
    the score at full precision (as the course's harness writes it)."""
    os.makedirs(os.path.dirname(out_csv) or ".", exist_ok=True)
    with open(out_csv, "w", newline="") as f:
        w = csv.writer(f)
        for name, results in by_algorithm.items():
            for r in results:
                w.writerow([name, course_name(r.path, data_dir), repr(float(r.score))])


def summary_line(name: str, results: Sequence[Result]) -> str:
    """``name mean .. median .. min .. ms/image ..`` (+ how many images failed, and why)."""
    mean, median, low = summary([r.score for r in results])
    ms = statistics.median([r.ms for r in results if not r.error] or [0.0])
    text = (f"{name:18s} mean {mean:.3f}  median {median:.3f}  min {low:.3f}  "
            f"{ms:.1f} ms/image")
    failed = [r for r in results if r.error]
    if failed:
        text += f"  ({len(failed)} failed: {failed[0].error})"
    noted = [r for r in results if r.note]
    if noted:
        text += f"  ({len(noted)}/{len(results)} {noted[0].note})"
    return text


def _worst(results: List[Result], n: Optional[int]) -> List[Result]:
    return results if n is None else sorted(results, key=lambda r: r.score)[:n]


def main(argv: Optional[List[str]] = None) -> int:
    """CLI entry point; returns the process exit code."""
    ap = argparse.ArgumentParser(description="IoU of the Module 1 detectors on a labelled set.")
    ap.add_argument("kind", choices=sorted(KINDS), help="which of the course's datasets")
    ap.add_argument("algorithm", nargs="?", default=None,
                    help="score one algorithm per image (color_segmentation/color, "
                         "template_matching/template, SIFT/sift); omit to score the kind's "
                         "algorithms into scores/")
    ap.add_argument("--data", default=None,
                    help="folder in the course's layout (default: the course's folder beside "
                         "cv_test.py, else the project's own, generated)")
    ap.add_argument("--save-overlays", metavar="DIR", default=None,
                    help="write images with the true (green) and predicted (magenta) box")
    ap.add_argument("--worst", type=int, default=None, metavar="N",
                    help="with --save-overlays: only the N lowest-scoring images")
    ap.add_argument("--color-template", action="store_true",
                    help="read the template in color (the course's harness reads it in gray)")
    ap.add_argument("--scores-dir", default=os.path.join(HERE, "scores"),
                    help="where the scores CSV goes (default: computer_vision/scores)")
    ap.add_argument("--regenerate", action="store_true",
                    help="re-render the project's own set before scoring")
    args = ap.parse_args(argv)
    try:
        algos = [algorithm_name(args.algorithm)] if args.algorithm else None
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    kind = KINDS[args.kind]

    try:
        note = None if args.data is not None else course_data_note(args.kind, HERE)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if note:
        print(note, flush=True)
    data_dir, which = resolve_data(args.kind, args.data, args.regenerate, HERE)
    try:
        rows = load_dataset(data_dir, args.kind)
        template = load_template(data_dir, args.kind, color=args.color_template)
    except FileNotFoundError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if not rows:
        print(f"error: no rows in the dataset at {csv_path(data_dir, args.kind)}",
              file=sys.stderr)
        return 2
    print(f"data: {which}: {os.path.join(data_dir, kind.folder)} ({len(rows)} images)")
    backdrop = cv2.imread(template_path(data_dir, args.kind)) if kind.swap else None

    def run(name: str, overlay_dir: Optional[str]) -> List[Result]:
        res = run_algorithm(ALGORITHMS[name], rows, template, None, kind.swap, backdrop)
        if overlay_dir is not None:  # overlays only of what was asked for
            run_overlays(_worst(res, args.worst), overlay_dir, template, kind.swap, backdrop)
        return res

    if algos is None:
        out: Dict[str, List[Result]] = {}
        for name in kind.algorithms:
            sub = None if args.save_overlays is None else os.path.join(args.save_overlays, name)
            out[name] = run(name, sub)
            print(summary_line(name, out[name]), flush=True)
        out_csv = os.path.join(args.scores_dir, f"test_scores_{args.kind}.csv")
        write_scores(out_csv, data_dir, out)
        print(f"wrote {out_csv}")
        return 0

    res = run(algos[0], args.save_overlays)
    for r in res:
        why = f"  (failed: {r.error})" if r.error else (f"  ({r.note})" if r.note else "")
        print(f"{course_name(r.path, data_dir)} {r.score:.4f}{why}")
    mean, median, low = summary([r.score for r in res])
    print(f"mean {mean:.4f}")
    print(f"median {median:.4f}")
    print(f"min {low:.4f}")
    print(f"ms/image {statistics.median([r.ms for r in res]):.2f}")
    return 0


def run_overlays(results: Sequence[Result], overlay_dir: str, template: np.ndarray,
                 swap: bool, backdrop: Optional[np.ndarray]) -> None:
    """Overlays of already-scored results (the image searched, both boxes, the IoU)."""
    for r in results:
        shown = backdrop if swap else cv2.imread(r.path)
        if shown is None and swap:
            shown = template
        if shown is not None:
            name = os.path.splitext(os.path.basename(r.path))[0] + ".png"
            save_overlay(shown, r.truth, r.pred, os.path.join(overlay_dir, name), r.score)


if __name__ == "__main__":
    sys.exit(main())
