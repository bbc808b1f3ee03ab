#!/usr/bin/env python3
"""Module 1 figures: IoU (mean, median, min) and ms per image of every detector on every set.

    python scripts/benchmark_cv.py                       # course dev data + the project's own sets
    python scripts/benchmark_cv.py --sets dev --repeat 5
    python scripts/benchmark_cv.py --overlays results/module1 --worst 3
    python scripts/benchmark_cv.py --stress              # color segmentation under photo changes

Sets: the course's dev data beside the repo (``../shared/datasets/{cone,citgo,map}_dev``,
skipped when absent) and the project's own generated sets (``computer_vision/generated/``).
Images are called the course's way (grayscale template; for ``map`` the gray basement map is
the image and each scrap the template). Timing: OpenCV on one thread (``cv2.setNumThreads(1)``),
one warm-up call per image, then ``--repeat`` rounds, each one call per image in turn
(interleaved: a burst of load hits every image alike instead of one image's calls), of the
process's CPU time (``time.process_time``: on a shared machine the wall clock also counts the
time spent waiting for a CPU; the load average is printed). ms/img is the median over the
rounds of each round's median over the images; +- is half the spread (p25-p75) of those
round medians. Color segmentation on the course photos (cone_dev) has a bound: 1.5 ms.
``--stress`` scores color segmentation on the cone sets changed the way other photos differ
(exposure, gamma, white balance, a farther cone, JPEG, blur, noise, a shadow over half the cone,
a glare spot on it, an orange box elsewhere), to check its choices beyond the 10 dev photos.
``--map-labels`` checks the map labels against where each scrap really is: an exhaustive
search (width and height scales 0.40-1.60 in 0.02 steps, aspect within e^0.5, normalised
correlation over the whole map), the IoU that exact match scores against the label, and ours.
``--overlays DIR`` writes the worst images of each set and algorithm with the true (green) and
predicted (magenta) boxes: DIR/<set>/<algorithm>/<image>.png (course photos: keep them out of
git; results/ is ignored).
"""
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import os
import statistics
import sys
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
for _p in (os.path.join(REPO, "computer_vision"), os.path.join(REPO, "src")):
    if _p not in sys.path:
        sys.path.insert(0, _p)

import cv2  # noqa: E402
import numpy as np  # noqa: E402

import cv_test  # noqa: E402

SHARED = os.path.normpath(os.path.join(REPO, "..", "shared", "datasets"))
# The staff's mean IoU per dataset and algorithm (the course's scores files), for comparison.
STAFF = {("cone", "color_segmentation"): 0.617, ("cone", "template_matching"): 0.185,
         ("cone", "SIFT"): 0.0, ("citgo", "template_matching"): 0.444,
         ("citgo", "SIFT"): 0.553, ("map", "template_matching"): 0.666, ("map", "SIFT"): 0.0}


def sets(which: str):
    """(label, kind, data dir) of the sets to measure."""
    out = []
    if which in ("all", "dev"):
        for kind in cv_test.KINDS:
            d = os.path.join(SHARED, f"{kind}_dev")
            if os.path.isfile(cv_test.csv_path(d, kind)):
                out.append((f"{kind}_dev", kind, d))
            else:
                print(f"({kind}_dev not found at {d}: skipped)")
    if which in ("all", "own"):
        for kind in cv_test.KINDS:
            out.append((f"{kind}_own", kind, cv_test.ensure_default_dataset(kind)))
    return out


#: [ms] color segmentation per course photo (cone_dev), median: the issue's bound
COLOR_SEGMENTATION_BOUND_MS = 1.5


def measure(det, images, template, swap: bool, repeat: int):
    """(per image: (prediction, its median ms), [rounds][images] ms): a warm-up call per
    image (the prediction scored), then ``repeat`` interleaved rounds of one call per image."""
    calls = [(template, img) if swap else (img, template) for img in images]
    preds = [det(*args) for args in calls]      # warm-up, and the predictions scored
    rounds = []
    for _ in range(max(1, repeat)):
        times = []
        for args in calls:
            t0 = time.process_time()  # CPU time: waiting for a busy machine's CPUs is not ours
            det(*args)
            times.append((time.process_time() - t0) * 1e3)
        rounds.append(times)
    per_image = [statistics.median(r[i] for r in rounds) for i in range(len(calls))]
    return list(zip(preds, per_image)), rounds


def round_figure(rounds) -> tuple:
    """([ms] median over the rounds of each round's median over the images, [ms] half the
    p25-p75 spread of those round medians)."""
    medians = np.array([np.median(r) for r in rounds])
    p25, p75 = np.percentile(medians, [25, 75])
    return float(np.median(medians)), float(0.5 * (p75 - p25))


def _scaled(i, k):
    return np.clip(i.astype(np.float32) * k, 0, 255).astype(np.uint8)


def _far(i, t):
    """The photo at half size in the middle of a frame of its median color: a cone 2x farther."""
    h, w = i.shape[:2]
    out = np.empty_like(i)
    out[:] = np.median(i.reshape(-1, 3), axis=0)
    out[h // 4:h // 4 + h // 2, w // 4:w // 4 + w // 2] = cv2.resize(i, (w // 2, h // 2),
                                                                     interpolation=cv2.INTER_AREA)
    (x0, y0), (x1, y1) = t
    return out, ((x0 // 2 + w // 4, y0 // 2 + h // 4), (x1 // 2 + w // 4, y1 // 2 + h // 4))


def _shadow(i, t):
    out = i.astype(np.float32)
    out[:, (t[0][0] + t[1][0]) // 2:] *= 0.5  # the right half of the scene, cone included
    return out.astype(np.uint8), t


def _glare(i, t):
    (x0, y0), (x1, y1) = t
    m = np.zeros(i.shape[:2], np.float32)
    cv2.circle(m, ((x0 + x1) // 2, (y0 + 2 * y1) // 3), max(3, (x1 - x0) // 6), 1.0, -1)
    m = cv2.GaussianBlur(m, (0, 0), 3)[..., None]
    return np.clip(i * (1 - m) + 255 * m, 0, 255).astype(np.uint8), t


def _orange_box(i, t):
    (x0, y0), (x1, y1) = t
    out = i.copy()
    w, h = max(4, (x1 - x0) // 2), max(4, (y1 - y0) // 3)
    x = 20 if x0 > i.shape[1] // 2 else i.shape[1] - 20 - w
    out[60:60 + h, x:x + w] = (10, 100, 240)  # a flat box of cone orange, half its width
    return out, t


def _box_at(i, t, color, size, where="side"):
    """A flat patch of ``color`` (BGR) ``size`` (w, h fractions of the cone's box) beside
    the cone (``side``: its own height, a gap of a quarter of its width away) or above it
    on the wall (``wall``)."""
    (x0, y0), (x1, y1) = t
    out = i.copy()
    cw, ch = x1 - x0, y1 - y0
    w, h = max(4, int(size[0] * cw)), max(4, int(size[1] * ch))
    if where == "side":
        gap = max(4, cw // 4)
        x = x1 + gap if x1 + gap + w <= i.shape[1] else max(0, x0 - gap - w)
        y = max(0, y1 - h)
    else:
        x = min(max(0, (x0 + x1) // 2 - w // 2), i.shape[1] - w)
        y = max(0, y0 - h - max(4, ch // 4))
    out[y:y + h, x:x + w] = color
    return out, t


def _cone_shadow(i, t):
    """The cone's left half (and the floor beside it) in shade: x0.4, soft edge."""
    (x0, y0), (x1, y1) = t
    m = np.zeros(i.shape[:2], np.float32)
    m[:, :(x0 + x1) // 2] = 1.0
    m = cv2.GaussianBlur(m, (0, 0), 2)[..., None]
    return np.clip(i * (1 - 0.6 * m), 0, 255).astype(np.uint8), t


def _border(side: str, keep: float = 0.55):
    """The photo cropped at the left or right so that only ``keep`` of the cone's width stays
    inside (its apex too); the truth box clipped the same way. (A cut at the bottom is left
    out: the cone narrows upward, so the clipped box is not the cut cone's box.)"""
    def change(i, t):
        (x0, y0), (x1, y1) = t
        h, w = i.shape[:2]
        if side == "left":
            c = min(w - 8, max(0, int(x0 + (1 - keep) * (x1 - x0))))
            return np.ascontiguousarray(i[:, c:]), ((0, y0), (x1 - c, y1))
        c = max(8, int(x0 + keep * (x1 - x0)))
        return np.ascontiguousarray(i[:, :c]), ((x0, y0), (min(x1, c), y1))
    return change


def _far_k(k: int):
    """The photo at 1/k size in the middle of a frame of its median color: k times farther."""
    def change(i, t):
        h, w = i.shape[:2]
        out = np.empty_like(i)
        out[:] = np.median(i.reshape(-1, 3), axis=0)
        sw, sh = w // k, h // k
        ox, oy = (w - sw) // 2, (h - sh) // 2
        out[oy:oy + sh, ox:ox + sw] = cv2.resize(i, (sw, sh), interpolation=cv2.INTER_AREA)
        (x0, y0), (x1, y1) = t
        return out, ((x0 // k + ox, y0 // k + oy), (-(-x1 // k) + ox, -(-y1 // k) + oy))
    return change


def _orange_floor(i, t):
    """The floor (below the cone's top, outside its box) tinted orange-tan like a wooden or
    orange carpet: half the photo, half BGR (40, 110, 200) (hue 14, saturation 80 %)."""
    (x0, y0), (x1, y1) = t
    out = i.astype(np.float32)
    keep = out[y0:y1, x0:x1].copy()
    out[(y0 + y1) // 2:] = 0.5 * out[(y0 + y1) // 2:] + 0.5 * np.float32([40, 110, 200])
    out[y0:y1, x0:x1] = keep
    return out.astype(np.uint8), t


def _dark_noisy(i, t):
    """Low light: exposure x0.35 and sensor noise 4 (on the dark image)."""
    dark = i.astype(np.float32) * 0.35 + np.random.default_rng(1).normal(0, 4, i.shape)
    return np.clip(dark, 0, 255).astype(np.uint8), t


def _jpeg(q):
    return lambda i, t: (cv2.imdecode(cv2.imencode(".jpg", i, [cv2.IMWRITE_JPEG_QUALITY, q])[1],
                                      cv2.IMREAD_COLOR), t)


STRESS = [
    ("as taken", lambda i, t: (i, t)),
    ("exposure x0.6", lambda i, t: (_scaled(i, 0.6), t)),
    ("exposure x1.4", lambda i, t: (_scaled(i, 1.4), t)),
    ("gamma 1.5", lambda i, t: ((255 * (i / 255.0) ** 1.5).astype(np.uint8), t)),
    ("gamma 0.7", lambda i, t: ((255 * (i / 255.0) ** 0.7).astype(np.uint8), t)),
    ("warm white bal.", lambda i, t: (_scaled(i, np.float32([0.8, 1.0, 1.15])), t)),
    ("cool white bal.", lambda i, t: (_scaled(i, np.float32([1.2, 1.0, 0.85])), t)),
    ("2x farther", _far),
    ("JPEG q30", _jpeg(30)),
    ("blur 1.5 px", lambda i, t: (cv2.GaussianBlur(i, (0, 0), 1.5), t)),
    ("noise 8", lambda i, t: (np.clip(i + np.random.default_rng(0).normal(0, 8, i.shape), 0,
                                      255).astype(np.uint8), t)),
    ("half in shadow", _shadow),
    ("glare spot", _glare),
    ("orange box", _orange_box),
]
# The failure modes of real photos (issue 13, cone part): what the course's unseen photos may
# show that the 10 dev photos do not, made from each photo at run time.
ROBUSTNESS = [
    ("as taken", lambda i, t: (i, t)),
    ("red box beside", lambda i, t: _box_at(i, t, (30, 20, 200), (0.8, 1.0))),
    ("brown box beside", lambda i, t: _box_at(i, t, (30, 75, 130), (1.0, 1.0))),
    ("orange slab beside", lambda i, t: _box_at(i, t, (10, 100, 240), (1.0, 0.6))),
    ("orange bar on wall", lambda i, t: _box_at(i, t, (10, 100, 240), (3.0, 0.12), "wall")),
    ("cone half shaded", _cone_shadow),
    ("glare spot", _glare),
    ("cut by left border", _border("left")),
    ("cut by right border", _border("right")),
    ("3x farther", _far_k(3)),
    ("4x farther", _far_k(4)),
    ("low light x0.35", _dark_noisy),
    ("orange-ish floor", _orange_floor),
]


def stress(data_sets, changes=None) -> None:
    """Color segmentation's mean / min IoU on each cone set under each change
    (``changes``: (name, function) pairs, ``STRESS`` by default)."""
    print(f"{'change':20s} " + " ".join(f"{lbl + ' mean':>14s} {'min':>5s}"
                                        for lbl, _, _ in data_sets))
    loaded = [[(cv2.imread(p), t) for p, t in cv_test.load_dataset(d, "cone")]
              for _, _, d in data_sets]
    for name, change in changes or STRESS:
        cells = []
        for rows in loaded:
            scores = []
            for img, truth in rows:
                changed, t = change(img, truth)
                scores.append(cv_test.iou(t, cv_test.ALGORITHMS["color_segmentation"](changed,
                                                                                      None)))
            cells.append(f"{np.mean(scores):14.3f} {np.min(scores):5.3f}")
        print(f"{name:20s} " + " ".join(cells), flush=True)


def map_labels(data_sets, step: float = 0.02) -> None:
    """Per map scrap: its exhaustive best match, the label, and the IoU the match scores."""
    print(f"{'set':8s} {'scrap':16s} {'corr':>5s} {'sx':>4s} {'sy':>4s} {'exact match':>20s} "
          f"{'label':>20s} {'IoU exact':>9s} {'IoU ours':>8s}")
    for label, _, data in data_sets:
        world = cv_test.load_template(data, "map").astype(np.float32)
        exact, ours = [], []
        for path, truth in cv_test.load_dataset(data, "map"):
            scrap = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
            h, w = scrap.shape
            best = (-2.0, 1.0, 1.0, (0, 0), w, h)
            for sx in np.arange(0.40, 1.60 + 1e-9, step):
                for sy in np.arange(0.40, 1.60 + 1e-9, step):
                    tw, th = int(round(w * sx)), int(round(h * sy))
                    if abs(np.log(sx / sy)) > 0.5 or min(tw, th) < 4 \
                            or tw > world.shape[1] or th > world.shape[0]:
                        continue
                    t = cv2.resize(scrap, (tw, th), interpolation=cv2.INTER_AREA if sx < 1
                                   else cv2.INTER_LINEAR).astype(np.float32)
                    _, peak, _, loc = cv2.minMaxLoc(cv2.matchTemplate(world, t,
                                                                      cv2.TM_CCOEFF_NORMED))
                    if np.isfinite(peak) and peak > best[0]:
                        best = (float(peak), sx, sy, loc, tw, th)
            peak, sx, sy, (x, y), tw, th = best
            box = ((x, y), (x + tw - 1, y + th - 1))
            pred = cv_test.ALGORITHMS["template_matching"](cv2.imread(cv_test.template_path(
                data, "map")), scrap)
            exact.append(cv_test.iou(truth, box))
            ours.append(cv_test.iou(truth, pred))
            print(f"{label:8s} {os.path.basename(path):16s} {peak:5.3f} {sx:4.2f} {sy:4.2f} "
                  f"{str(box):>20s} {str(truth):>20s} {exact[-1]:9.3f} {ours[-1]:8.3f}",
                  flush=True)
        print(f"{label:8s} {'mean':16s} {'':5s} {'':4s} {'':4s} {'':20s} {'':20s} "
              f"{np.mean(exact):9.3f} {np.mean(ours):8.3f}")


def main() -> int:
    """Print one line per set and algorithm; optionally write overlays of the worst images."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sets", choices=["all", "dev", "own"], default="all")
    ap.add_argument("--repeat", type=int, default=15,
                    help="interleaved rounds of one timed call per image (default 15)")
    ap.add_argument("--overlays", metavar="DIR", default=None,
                    help="write the worst images per set and algorithm here")
    ap.add_argument("--worst", type=int, default=3, help="how many worst images (--overlays)")
    ap.add_argument("--stress", action="store_true",
                    help="only color segmentation on the cone sets under photo changes")
    ap.add_argument("--robustness", action="store_true",
                    help="only color segmentation on the cone sets under the failure modes of "
                         "real photos (distractors, shade, border cuts, far, dark, orange floor)")
    ap.add_argument("--map-labels", action="store_true",
                    help="only: where each map scrap really is (exhaustive search) against "
                         "its label")
    args = ap.parse_args()
    if args.map_labels:
        map_labels([s for s in sets(args.sets) if s[1] == "map"])
        return 0
    if args.stress or args.robustness:
        stress([s for s in sets(args.sets) if s[1] == "cone"],
               ROBUSTNESS if args.robustness else STRESS)
        return 0
    cv2.setNumThreads(1)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"OpenCV {cv2.__version__}, {cv2.getNumThreads()} thread; load average {load:.2f} "
          f"on {os.cpu_count()} CPUs; ms/img = CPU ms per call, median of {args.repeat} "
          f"interleaved rounds' medians over the images, +- half their p25-p75 spread")
    print(f"{'set':10s} {'algorithm':18s} {'n':>3s} {'mean':>6s} {'median':>6s} {'min':>6s} "
          f"{'ms/img':>7s} {'+-':>5s}  {'staff mean':>10s}  worst images")
    verdicts = []
    for label, kind, data in sets(args.sets):
        k = cv_test.KINDS[kind]
        rows = cv_test.load_dataset(data, kind)
        template = cv_test.load_template(data, kind)  # grayscale, as the course reads it
        images = [cv2.imread(p) for p, _ in rows]
        backdrop = cv2.imread(cv_test.template_path(data, kind)) if k.swap else None
        for name in k.algorithms:
            res, rounds = measure(cv_test.ALGORITHMS[name], images, template, k.swap,
                                  args.repeat)
            scores = [cv_test.iou(truth, pred) for (_, truth), (pred, _) in zip(rows, res)]
            mean, median, low = cv_test.summary(scores)
            ms, spread = round_figure(rounds)
            if label == "cone_dev" and name == "color_segmentation":
                verdicts.append(f"color segmentation on the course photos: {ms:.2f} +- "
                                f"{spread:.2f} ms per photo (median), bound "
                                f"{COLOR_SEGMENTATION_BOUND_MS:g} ms: "
                                + ("within" if ms <= COLOR_SEGMENTATION_BOUND_MS else "OVER"))
            order = np.argsort(scores)[:args.worst]
            worst = ", ".join(f"{os.path.basename(rows[i][0])} {scores[i]:.2f}" for i in order)
            staff = STAFF.get((kind, name)) if label.endswith("_dev") else None
            staff_txt = f"{staff:10.3f}" if staff is not None else f"{'':10s}"
            print(f"{label:10s} {name:18s} {len(rows):3d} {mean:6.3f} {median:6.3f} {low:6.3f} "
                  f"{ms:7.2f} {spread:5.2f}  {staff_txt}  {worst}", flush=True)
            if args.overlays:
                for i in order:
                    shown = backdrop if k.swap else images[i]
                    out = os.path.join(args.overlays, label, name,
                                       os.path.splitext(os.path.basename(rows[i][0]))[0] + ".png")
                    cv_test.save_overlay(shown, rows[i][1], res[i][0], out, scores[i])
    if args.overlays:
        print(f"overlays of the {args.worst} worst images per set and algorithm in {args.overlays}")
    for line in verdicts or ["color segmentation bound not checked: no course photos measured "
                             f"(cone_dev absent at {SHARED}, or --sets own)"]:
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
