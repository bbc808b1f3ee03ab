"""Object detection by SIFT + RANSAC and by multi-scale template matching (Module 1).

Both take ``(img, template)`` the way the course's ``cv_test.py`` calls them: BGR or grayscale
arrays in either position (the harness reads the template with ``cv2.imread(path, 0)``, and
for ``map`` it swaps: the grayscale basement map is the image, a color scrap the template).
They return ``((x1, y1), (x2, y2))`` inside the image; ``((0, 0), (0, 0))`` when nothing is
found. They never raise on an odd input (empty, flat, larger template than image).

SIFT (``cd_sift_ransac``):
  * ``cv2.SIFT_create()`` keypoints on both grayscale images; ``BFMatcher(NORM_L2)``, k = 2.
  * Lowe's ratio test at ``RATIO`` = 0.8: on the small, JPEG-compressed logos 0.75 keeps few
    matches (3 of the 7 street photos keep 2-12); 0.8 is Lowe's own cut-off (in his paper it
    drops 90 % of the false matches and under 5 % of the correct ones).
  * ``cv2.findHomography(..., cv2.RANSAC, RANSAC_REPROJ = 4 px)`` needs ``MIN_MATCHES`` = 6
    good matches and ``MIN_INLIERS`` = 5 inliers. The template's corners are projected with
    ``cv2.perspectiveTransform`` and the box is their bounding rectangle.
  * Sanity checks on the homography (``_plausible``): the projected corners form a convex quad
    with the template's orientation kept (no mirror), the area scale lies within
    ``SCALE_RANGE`` = (0.01, 4) of the template's and sides shrink or grow by at most
    ``MAX_SIDE_RATIO`` = 3 relative to each other (a real sign seen in perspective; a degenerate
    fit collapses a side or blows one up).
  * A 4-degree-of-freedom similarity (``cv2.estimateAffinePartial2D``, RANSAC, same threshold)
    is fitted to the same matches too (``MIN_SIMILARITY_INLIERS`` = 4) and checked the same
    way. The simpler model wins unless the homography has ``HOMOGRAPHY_GAIN`` = 1.25x its
    inliers: with 10-30 inliers on a small JPEG logo the 8-DOF fit bends the far corners
    (boxes up to 20 % too tall on the street photos; mean IoU 0.64 with the homography first,
    0.67 this way), while a sign seen in strong perspective gives the homography clearly more.
  * When matches are few (a textureless cone, a map scrap with 2 keypoints, a 30 px logo) it
    falls back to ``cd_template_matching``.

Template matching (``cd_template_matching``):
  * ``cv2.matchTemplate(..., cv2.TM_CCOEFF_NORMED)``: normalised correlation, independent of
    brightness and contrast, scores in [-1, 1] comparable across scales. On gray (the course's
    grayscale template); on the Lab a* channel when both are in color (``_match_channels``).
  * Scales geometric from ``SCALE_MIN`` = 0.2 to ``SCALE_MAX`` = 1.3 in ``N_SCALES`` = 16 steps
    (13 % apart; refinement closes the gap), limited so the scaled template is at least
    ``MIN_TEMPLATE_PX`` = 10 px and fits in the image.
  * Each scale keeps its ``PEAKS_PER_SCALE`` = 3 best peaks, each scored with a margin:
    ``peak + MARGIN_WEIGHT * (peak - best rival)``, rivals being the other peaks farther than
    half the template away. A shrunk template loses its detail and correlates fairly well with
    many places (peaks 0.6-0.7 everywhere at scale 0.2 on the street photos); the true scale
    has one clear peak.
  * Images larger than ``COARSE_MAX_SIDE`` = 400 px (the 865 x 650 map) are scanned at
    1 / ``COARSE_FACTOR`` = 1/3 resolution (9x fewer pixels per correlation); a scale whose
    template would be under ``COARSE_MIN_PX`` = 4 px there is scanned at 1/2, and only
    below that at full resolution (map dev: 35 -> 20 ms per scrap).
  * The ``REFINE_TOP`` = 5 best distinct candidates are refined at full resolution by
    coordinate descent over ``REFINE_STRETCH`` (0.88-1.12: scale, then width, then height
    separately: the map scraps are resized unevenly, up to 12 % between width and height).
    The winner has the best refined correlation plus ``FINAL_MARGIN_WEIGHT`` = 0.5 x margin.
  * The winner's width and height are then polished pixel by pixel (``_polish``: +-1 px
    hill-climb, up to ``POLISH_STEPS`` = 6): the stretch factors are 4 % apart, 1-2 px on a
    30-60 px template. ``map_scrap3`` is a 1:1 crop of the map and is found at its exact
    34 x 22 px (correlation 1.000).
  * Part or whole: when a candidate at least ``WHOLE_SCALE`` = 1.25x larger contains the
    winner's centre and correlates nearly as well (within ``WHOLE_FRAC`` = 0.3 of what the
    winner lacks to 1.0), the larger one is the object and the winner only a part resembling
    it shrunk (the CITGO sign's triangle-on-white corner looks like the whole sign, small).
  * ``MATCH_MIN_SCORE`` = 0.3: a weaker best correlation is no match (``((0, 0), (0, 0))``).
"""

from typing import List, Optional, Tuple

import cv2
import numpy as np

Box = Tuple[Tuple[int, int], Tuple[int, int]]
NO_BOX: Box = ((0, 0), (0, 0))

# SIFT + RANSAC
RATIO = 0.8  # Lowe's ratio test
MIN_MATCHES = 6  # good matches needed to try a homography
MIN_INLIERS = 5  # RANSAC inliers needed to trust it
MIN_SIMILARITY_INLIERS = 4  # inliers for the 4-DOF similarity
RANSAC_REPROJ = 4.0  # [px] inlier threshold
HOMOGRAPHY_GAIN = 1.25  # homography used over the similarity with this many times its inliers
SCALE_RANGE = (0.01, 4.0)  # projected area / template area
MAX_SIDE_RATIO = 3.0  # longest / shortest projected side, relative to the template's

# Template matching
SCALE_MIN, SCALE_MAX, N_SCALES = 0.2, 1.3, 16  # template scales tried (geometric)
MIN_TEMPLATE_PX = 10  # [px] smallest scaled template side worth matching
MARGIN_WEIGHT = 1.0  # weight of (peak - second peak) in a scale's score
FINAL_MARGIN_WEIGHT = 0.5  # weight of the margin when refined candidates compete
WHOLE_SCALE = 1.25  # a candidate this much larger around the best match ...
WHOLE_FRAC = 0.3  # ... and lower in correlation by at most this fraction of what best lacks
MIN_COLOR_STD = 2.0  # a* spread below this (a grey map) is no color: match on gray
MATCH_MIN_SCORE = 0.3  # normalised correlation below this is no match
COARSE_MAX_SIDE = 400  # [px] images larger than this are searched at 1 / COARSE_FACTOR first
COARSE_FACTOR = 3  # coarse scan resolution divisor
COARSE_MIN_PX = 4  # [px] smaller coarse templates: that scale is scanned at full resolution
PEAKS_PER_SCALE = 3  # distinct peaks kept per scale
REFINE_TOP = 5  # best distinct candidates refined at full resolution
REFINE_STRETCH = (0.88, 0.92, 0.96, 1.0, 1.04, 1.08, 1.12)  # scale, then width, height
POLISH_STEPS = 6  # whole-pixel width/height hill-climb steps after the stretch refinement


def _gray(a: Optional[np.ndarray]) -> Optional[np.ndarray]:
    """uint8 grayscale of a gray, BGR or BGRA image; None for anything unusable."""
    if a is None or not isinstance(a, np.ndarray) or a.size == 0:
        return None
    if a.dtype != np.uint8:
        a = np.clip(a, 0, 255).astype(np.uint8)
    if a.ndim == 2:
        return a
    if a.ndim == 3 and a.shape[2] == 1:
        return a[:, :, 0]
    if a.ndim == 3 and a.shape[2] == 3:
        return cv2.cvtColor(a, cv2.COLOR_BGR2GRAY)
    if a.ndim == 3 and a.shape[2] == 4:
        return cv2.cvtColor(a, cv2.COLOR_BGRA2GRAY)
    return None


def _match_channels(img, template) -> Tuple[Optional[np.ndarray], Optional[np.ndarray]]:
    """What template matching correlates: Lab a* when both are in color and show color, else gray.

    The course's harness passes a grayscale template, so matching is on gray. Given a color
    template (``cv_test.py --color-template``), the red-green opponent channel a* lifts a
    fluorescent cone or a red emblem off a grey room, whatever the lighting (cone dev photos:
    mean IoU 0.01 on gray, 0.64 on a*; CITGO photos 0.71 -> 0.75). A grey map has a flat a*:
    gray then.
    """
    if all(isinstance(a, np.ndarray) and a.ndim == 3 and a.shape[2] == 3 and a.size
           for a in (img, template)):
        pair = [cv2.cvtColor(np.clip(a, 0, 255).astype(np.uint8), cv2.COLOR_BGR2LAB)[:, :, 1]
                for a in (img, template)]
        if min(float(c.std()) for c in pair) >= MIN_COLOR_STD:
            return pair[0], pair[1]
    return _gray(img), _gray(template)


def _clip_box(x0: float, y0: float, x1: float, y1: float, shape) -> Box:
    """Integer box clipped into an image of ``shape``; NO_BOX when nothing is left."""
    h, w = shape[:2]
    ix0, iy0 = int(np.clip(np.floor(x0), 0, w - 1)), int(np.clip(np.floor(y0), 0, h - 1))
    ix1, iy1 = int(np.clip(np.ceil(x1), 0, w - 1)), int(np.clip(np.ceil(y1), 0, h - 1))
    if ix1 <= ix0 or iy1 <= iy0:
        return NO_BOX
    return ((ix0, iy0), (ix1, iy1))


# ---------------------------------------------------------------- SIFT + RANSAC

_SIFT = None


def _sift() -> "cv2.SIFT":
    """OpenCV's SIFT detector, made once (>= 4.4: main module; older contrib: xfeatures2d)."""
    global _SIFT
    if _SIFT is None:
        if hasattr(cv2, "SIFT_create"):
            _SIFT = cv2.SIFT_create()
        else:  # pragma: no cover - OpenCV < 4.4
            _SIFT = cv2.xfeatures2d.SIFT_create()
    return _SIFT


def _corners(w: int, h: int) -> np.ndarray:
    """The template's corners, clockwise from top-left, shaped for perspectiveTransform."""
    return np.float32([[0, 0], [w - 1, 0], [w - 1, h - 1], [0, h - 1]]).reshape(-1, 1, 2)


def _plausible(quad: np.ndarray, w: int, h: int) -> bool:
    """Whether projected template corners (4 x 2) look like a real view of the template."""
    if not np.all(np.isfinite(quad)):
        return False
    # Convex and not mirrored: every turn has the sign of the template's (clockwise in image
    # coordinates, y down: positive cross products).
    edges = np.roll(quad, -1, axis=0) - quad
    cross = edges[:, 0] * np.roll(edges, -1, axis=0)[:, 1] - edges[:, 1] * np.roll(edges, -1,
                                                                                  axis=0)[:, 0]
    if not np.all(cross > 0):
        return False
    area = 0.5 * abs(float(np.dot(quad[:, 0], np.roll(quad[:, 1], -1))
                           - np.dot(quad[:, 1], np.roll(quad[:, 0], -1))))
    scale = area / float(max(1, (w - 1) * (h - 1)))
    if not SCALE_RANGE[0] <= scale <= SCALE_RANGE[1]:
        return False
    sides = np.hypot(edges[:, 0], edges[:, 1]) / np.array([w - 1, h - 1, w - 1, h - 1],
                                                          np.float64).clip(1)
    return float(sides.max() / max(sides.min(), 1e-9)) <= MAX_SIDE_RATIO


def sift_match(img: np.ndarray, template: np.ndarray) -> Tuple[Optional[Box], str]:
    """SIFT box of the template in the image, and how it was found.

    The second value is ``"homography"``, ``"similarity"``, or the reason there is no box
    (``"few matches"``, ``"implausible"``), which ``cd_sift_ransac`` answers by falling back
    to template matching.
    """
    image, tmpl = _gray(img), _gray(template)
    if image is None or tmpl is None:
        return None, "bad input"
    sift = _sift()
    kp_t, des_t = sift.detectAndCompute(tmpl, None)
    if des_t is None or len(kp_t) < MIN_MATCHES:
        return None, "few matches"
    kp_i, des_i = sift.detectAndCompute(image, None)
    if des_i is None or len(kp_i) < 2:
        return None, "few matches"
    pairs = cv2.BFMatcher(cv2.NORM_L2).knnMatch(des_t, des_i, k=2)
    good = [p[0] for p in pairs if len(p) == 2 and p[0].distance < RATIO * p[1].distance]
    if len(good) < MIN_MATCHES:
        return None, "few matches"
    src = np.float32([kp_t[m.queryIdx].pt for m in good]).reshape(-1, 1, 2)
    dst = np.float32([kp_i[m.trainIdx].pt for m in good]).reshape(-1, 1, 2)
    th, tw = tmpl.shape
    fits = []  # (inliers, kind, box) of each plausible model
    hom, inl = cv2.findHomography(src, dst, cv2.RANSAC, RANSAC_REPROJ)
    if hom is not None and inl is not None and int(inl.sum()) >= MIN_INLIERS:
        quad = cv2.perspectiveTransform(_corners(tw, th), hom).reshape(-1, 2)
        if _plausible(quad, tw, th):
            fits.append((int(inl.sum()), "homography", quad))
    sim, inl = cv2.estimateAffinePartial2D(src, dst, method=cv2.RANSAC,
                                           ransacReprojThreshold=RANSAC_REPROJ)
    if sim is not None and inl is not None and int(inl.sum()) >= MIN_SIMILARITY_INLIERS:
        quad = cv2.transform(_corners(tw, th), sim).reshape(-1, 2)
        if _plausible(quad, tw, th):
            fits.append((int(inl.sum()), "similarity", quad))
    # The simpler similarity wins unless the homography explains clearly more matches: with
    # 10-30 inliers on a small JPEG logo, the 8-DOF fit bends the far corners (boxes 20 % too
    # tall on the street photos) while 4 DOF cannot.
    fits.sort(key=lambda f: (f[0] * (1.0 if f[1] == "homography" else HOMOGRAPHY_GAIN), f[1]),
              reverse=True)
    for _, kind, quad in fits:
        box = _clip_box(*quad.min(axis=0), *quad.max(axis=0), image.shape)
        if box != NO_BOX:
            return box, kind
    return None, "implausible"


def cd_sift_ransac(img: np.ndarray, template: np.ndarray) -> Box:
    """SIFT + ratio test + RANSAC homography box; template matching when matches are few."""
    box, _how = sift_match(img, template)
    if box is not None:
        return box
    return cd_template_matching(img, template)


# ---------------------------------------------------------------- template matching

class _Peak:
    """One candidate: score, peak correlation, margin, template size (w, h), top-left (x, y).

    ``w``, ``h``, ``x``, ``y`` are at 1 / ``factor`` of the full resolution; ``scale`` is the
    template's scale at full resolution.
    """

    __slots__ = ("score", "ncc", "margin", "w", "h", "x", "y", "scale", "factor", "scan_ncc")

    def __init__(self, ncc: float, margin: float, w: int, h: int, x: int, y: int,
                 scale: float, factor: float = 1.0, scan_ncc: Optional[float] = None):
        self.ncc, self.margin = ncc, margin
        self.scan_ncc = ncc if scan_ncc is None else scan_ncc  # as first found by the scan
        self.score = ncc + MARGIN_WEIGHT * margin
        self.w, self.h, self.x, self.y = w, h, x, y
        self.scale, self.factor = scale, factor


def _peaks(res: np.ndarray, w: int, h: int, k: int) -> List[Tuple[float, float, int, int]]:
    """Up to ``k`` (peak, margin, x, y) of a w x h template's response, each margin being
    the peak minus the best response farther than half the template from it."""
    rest = res.copy()
    dx, dy = max(1, w // 2), max(1, h // 2)
    found = []
    for _ in range(k + 1):
        _, peak, _, (x, y) = cv2.minMaxLoc(rest)
        if peak <= -1.0 or not np.isfinite(peak):
            break
        found.append((float(peak), x, y))
        rest[max(0, y - dy):y + dy + 1, max(0, x - dx):x + dx + 1] = -1.0
    out = []
    for i, (peak, x, y) in enumerate(found[:k]):
        rivals = [p for j, (p, _, _) in enumerate(found) if j != i]
        # No room for a rival (the template nearly fills the image): no evidence either way.
        out.append((peak, peak - max(rivals) if rivals else 0.0, x, y))
    return out


def _scan(image: np.ndarray, tmpl: np.ndarray, scales: np.ndarray, factor: float,
          k: int) -> List[_Peak]:
    """The ``k`` best peaks per scale of ``tmpl`` resized by ``scale / factor`` over ``image``."""
    ih, iw = image.shape
    th, tw = tmpl.shape
    out = []
    for s in scales:
        w, h = int(round(tw * s / factor)), int(round(th * s / factor))
        if min(w, h) < (COARSE_MIN_PX if factor > 1 else MIN_TEMPLATE_PX) or w > iw or h > ih:
            continue
        interp = cv2.INTER_AREA if w < tw else cv2.INTER_LINEAR
        t = cv2.resize(tmpl, (w, h), interpolation=interp)
        if float(cv2.meanStdDev(t)[1][0, 0]) < 1.0:  # a flat template correlates with nothing
            continue
        res = cv2.matchTemplate(image, t, cv2.TM_CCOEFF_NORMED)
        out += [_Peak(p, m, w, h, x, y, float(s), factor) for p, m, x, y in _peaks(res, w, h, k)]
    return out


def _match_at(image: np.ndarray, tmpl: np.ndarray, w: int, h: int, cx: float, cy: float,
              pad: int) -> Optional[Tuple[float, int, int]]:
    """(peak, x, y) of ``tmpl`` resized to w x h within ``pad`` px of top-left (cx, cy)."""
    ih, iw = image.shape
    if min(w, h) < 4 or w > iw or h > ih:
        return None
    x0, y0 = int(max(0, cx - pad)), int(max(0, cy - pad))
    x1, y1 = int(min(iw, cx + w + pad)), int(min(ih, cy + h + pad))
    if x1 - x0 < w or y1 - y0 < h:
        return None
    t = cv2.resize(tmpl, (w, h), interpolation=cv2.INTER_AREA if w < tmpl.shape[1]
                   else cv2.INTER_LINEAR)
    if float(cv2.meanStdDev(t)[1][0, 0]) < 1.0:
        return None
    res = cv2.matchTemplate(image[y0:y1, x0:x1], t, cv2.TM_CCOEFF_NORMED)
    _, peak, _, (x, y) = cv2.minMaxLoc(res)
    return (float(peak), x0 + x, y0 + y) if np.isfinite(peak) else None


def _refine(image: np.ndarray, tmpl: np.ndarray, cand: _Peak) -> _Peak:
    """Full-resolution search near a candidate: its scale, then width and height separately.

    Coordinate descent over ``REFINE_STRETCH`` factors (scale, then width, then height), each
    step searching a few pixels around the current position. The candidate keeps its margin
    (how distinct it was among its scale's peaks); its correlation becomes the best found.
    """
    th, tw = tmpl.shape
    fx = fy = 1.0
    x, y = cand.x * cand.factor, cand.y * cand.factor
    pad = int(2 * cand.factor) + 2
    best: Optional[Tuple[float, int, int, int, int]] = None  # peak, x, y, w, h
    for step in ("scale", "width", "height"):
        base = (fx, fy)
        for f in REFINE_STRETCH:
            gx, gy = {"scale": (base[0] * f, base[1] * f), "width": (base[0] * f, base[1]),
                      "height": (base[0], base[1] * f)}[step]
            w, h = int(round(tw * cand.scale * gx)), int(round(th * cand.scale * gy))
            found = _match_at(image, tmpl, w, h, x, y, pad)
            if found is not None and (best is None or found[0] > best[0]):
                best, fx, fy = (found[0], found[1], found[2], w, h), gx, gy
        if best is not None:
            x, y, pad = best[1], best[2], 2  # later steps search around the refined position
    if best is None:
        return cand
    return _Peak(best[0], cand.margin, best[3], best[4], best[1], best[2], cand.scale, 1.0,
                 cand.scan_ncc)


def _polish(image: np.ndarray, tmpl: np.ndarray,
            best: Tuple[float, int, int, int, int]) -> Tuple[float, int, int, int, int]:
    """Hill-climb the refined (peak, x, y, w, h) over whole pixels of width and height.

    The stretch factors are 4 % apart: 1-2 px on a 30-60 px template, which is 5-10 % of
    IoU at that size. Each step tries the width and the height one pixel larger or smaller
    (position searched within 1 px) and keeps the best, until none correlates better or
    ``POLISH_STEPS`` are spent. A map scrap cut from the map at 1:1 is found at its exact
    size this way (correlation 1.0: ``map_scrap3``).
    """
    for _ in range(POLISH_STEPS):
        peak, x, y, w, h = best
        moved = False
        for dw, dh in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            found = _match_at(image, tmpl, w + dw, h + dh, x, y, 1)
            if found is not None and found[0] > best[0] + 1e-6:
                best, moved = (found[0], found[1], found[2], w + dw, h + dh), True
        if not moved:
            break
    return best


def _distinct(peaks: List[_Peak], n: int) -> List[_Peak]:
    """The ``n`` best-scoring peaks whose boxes do not mostly overlap a better one's."""
    kept: List[_Peak] = []
    for p in peaks:
        box = _full_box(p)
        if all(_overlap(box, _full_box(k)) < 0.5 for k in kept):
            kept.append(p)
            if len(kept) == n:
                break
    return kept


def _full_box(p: _Peak) -> Tuple[float, float, float, float]:
    f = p.factor
    return (p.x * f, p.y * f, (p.x + p.w) * f, (p.y + p.h) * f)


def _overlap(a, b) -> float:
    """Intersection over union of two (x0, y0, x1, y1) boxes."""
    iw = min(a[2], b[2]) - max(a[0], b[0])
    ih = min(a[3], b[3]) - max(a[1], b[1])
    if iw <= 0 or ih <= 0:
        return 0.0
    inter = iw * ih
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


def _whole(best: _Peak, peaks: List[_Peak]) -> Optional[_Peak]:
    """A larger match around ``best`` nearly as good: the whole object, of which ``best`` is
    a part that resembles the whole shrunk (a logo's emblem, a map's corner)."""
    f = best.factor
    cx, cy = best.x * f + best.w * f / 2, best.y * f + best.h * f / 2
    around = [p for p in peaks if p.scale >= WHOLE_SCALE * best.scale
              and p.ncc >= best.scan_ncc - WHOLE_FRAC * (1.0 - best.scan_ncc)
              and p.x * p.factor <= cx <= (p.x + p.w) * p.factor
              and p.y * p.factor <= cy <= (p.y + p.h) * p.factor]
    return max(around, key=lambda p: p.scale) if around else None


def cd_template_matching(img: np.ndarray, template: np.ndarray,
                         scales: Optional[np.ndarray] = None) -> Box:
    """Best multi-scale normalised correlation of the template; see the module doc."""
    image, tmpl = _match_channels(img, template)
    if image is None or tmpl is None or min(tmpl.shape) < 2:
        return NO_BOX
    ih, iw = image.shape
    th, tw = tmpl.shape
    if scales is None:
        lo = max(SCALE_MIN, MIN_TEMPLATE_PX / min(th, tw))
        hi = min(SCALE_MAX, iw / tw, ih / th)
        if hi < lo:
            return NO_BOX
        scales = np.geomspace(lo, hi, N_SCALES) if hi > lo else np.array([lo])
    scales = np.asarray(scales, np.float64)
    if max(ih, iw) > COARSE_MAX_SIDE:
        # A pyramid: each scale is scanned at the coarsest of 1/3, 1/2 and full resolution
        # where the scaled template still has COARSE_MIN_PX on its short side (a 10 px
        # template at full resolution costs 9x the pixels of the same scan at 1/3).
        peaks = []
        todo = np.ones(len(scales), bool)
        for factor in (float(COARSE_FACTOR), 2.0, 1.0):
            ok = todo & ((scales * min(th, tw) / factor >= COARSE_MIN_PX) | (factor == 1.0))
            if ok.any():
                level = image if factor == 1.0 else cv2.resize(
                    image, (int(iw // factor), int(ih // factor)), interpolation=cv2.INTER_AREA)
                peaks += _scan(level, tmpl, scales[ok], factor, PEAKS_PER_SCALE)
            todo &= ~ok
    else:
        peaks = _scan(image, tmpl, scales, 1.0, PEAKS_PER_SCALE)
    if not peaks:
        return NO_BOX
    peaks.sort(key=lambda p: -p.score)
    best = max((_refine(image, tmpl, p) for p in _distinct(peaks, REFINE_TOP)),
               key=lambda p: p.ncc + FINAL_MARGIN_WEIGHT * p.margin)
    whole = _whole(best, peaks)
    if whole is not None:
        best = _refine(image, tmpl, whole)
    if best.ncc < MATCH_MIN_SCORE:
        return NO_BOX
    peak, x, y, w, h = _polish(image, tmpl, (best.ncc, best.x, best.y, best.w, best.h))
    best = _Peak(peak, best.margin, w, h, x, y, best.scale, 1.0, best.scan_ncc)
    return _clip_box(best.x, best.y, best.x + best.w - 1, best.y + best.h - 1, image.shape)
