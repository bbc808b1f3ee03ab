"""Cone detection by color segmentation (Module 1).

``cd_color_segmentation(img, template)`` finds the orange traffic cone in a BGR
photo and returns its bounding box ``((xmin, ymin), (xmax, ymax))``, or
``((0, 0), (0, 0))`` when there is none.

The pipeline, all vectorised OpenCV:

1. Downscale by 2 (``INTER_AREA``): halves noise and quarters the cost.
2. HSV threshold to a *cone-orange* band: hue 3-30 (OpenCV's 0-180 scale, red-orange to
   orange-yellow), saturation and value both in the upper half. Brown furniture and
   cardboard share the hue but are darker or greyer; white stripes and highlights have low
   saturation and drop out.
3. A small opening removes specks; connected components give candidate pieces.
4. Pieces that overlap horizontally and are separated by a short vertical gap are merged,
   because a cone's white reflective bands split its orange into stacked pieces.
5. Each merged candidate is scored by its area of *strongly* orange pixels, times a
   shape score (a cone is taller than wide, fills about half its box and is wider at the
   bottom than the top). The best candidate wins if it is large enough.
6. The winner's box is refined at full resolution inside a small margin around it.
"""

from typing import List, Tuple

import cv2
import numpy as np

Box = Tuple[Tuple[int, int], Tuple[int, int]]
NO_BOX: Box = ((0, 0), (0, 0))

# Cone-orange in OpenCV HSV (H in [0, 180), S and V in [0, 255]).
HUE_LO = 3  # [OpenCV hue] red-orange
HUE_HI = 30  # [OpenCV hue] orange-yellow (a brightly lit cone drifts yellow)
# Seeds: the fluorescent dye is far more saturated than brown wood or cardboard
# (S >= 80 %: the blue channel is near zero) and the lit face is at least mid-bright.
SAT_SEED = 200
VAL_SEED = 128
# Growing the chosen seed into the whole cone, shaded side included.
HUE_TOL = 3  # [OpenCV hue] pieces of one cone differ in median hue by at most this
GROW_HUE_TOL = 6  # [OpenCV hue] grown pixels lie within this of the seed's median hue
SAT_DROP = 40  # saturation may fall this much below the seed's 5th percentile
VAL_MIN = 40  # shaded cone is dark but keeps its hue and saturation
ROI_MARGIN = 0.5  # growth stays within this fraction of the seed box around it

SCALE = 2  # downscale factor for finding the cone (noise down, cost / 4)
MIN_AREA_FRAC = 2e-4  # smallest cone: fraction of the downscaled image's pixels
MERGE_GAP_FRAC = 0.35  # max vertical gap between stacked pieces, fraction of their height
MERGE_WIDEN = 1.2  # an upper piece's bottom may be at most this much wider than the lower's top
MERGE_NARROW = 0.4  # ... and at least this fraction of it (a thin line is no cone tip)


def seed_mask(hsv: np.ndarray) -> np.ndarray:
    """Mask (uint8, 0/255) of confidently cone-orange pixels of an HSV image."""
    return cv2.inRange(hsv, (HUE_LO, SAT_SEED, VAL_SEED), (HUE_HI, 255, 255))


def cone_mask(img: np.ndarray) -> np.ndarray:
    """Mask (uint8, 0/255) of confidently cone-orange pixels of a BGR image."""
    return seed_mask(cv2.cvtColor(img, cv2.COLOR_BGR2HSV))


def _ends(piece: np.ndarray) -> np.ndarray:
    """(top width, top centre x, bottom width, bottom centre x) of a cropped binary blob."""
    h = piece.shape[0]
    k = max(1, h // 6)
    cols = np.arange(piece.shape[1])
    out = []
    for band in (piece[:k], piece[-k:]):
        counts = band.sum(axis=0)
        total = counts.sum()
        width = total / band.shape[0]
        centre = float((counts * cols).sum() / total) if total else piece.shape[1] / 2
        out += [width, centre]
    return np.array(out)


def _merge_stacked(stats: np.ndarray, ends: np.ndarray, hues: np.ndarray) -> List[List[int]]:
    """Group component indices that continue one another vertically like a cone's pieces.

    Piece ``u`` above piece ``l`` join when the gap between them is short, ``u``'s bottom
    is no wider than ``l``'s top (a cone narrows upward), the two are centred alike and
    share a hue (one material).
    ``ends`` rows are ``_ends`` in image coordinates (centres offset by the box's x).
    """
    n = len(stats)
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    y0 = stats[:, 1]
    y1 = y0 + stats[:, 3]
    for u in range(n):
        for lo in range(n):
            if u == lo or y1[u] > y0[lo] + 1:
                continue
            gap = y0[lo] - y1[u]
            if gap > MERGE_GAP_FRAC * max(stats[u, 3], stats[lo, 3]):
                continue
            top_w, top_c = ends[lo, 0], ends[lo, 1]
            bot_w, bot_c = ends[u, 2], ends[u, 3]
            if not MERGE_NARROW * top_w - 1 <= bot_w <= MERGE_WIDEN * top_w + 1:
                continue
            if abs(bot_c - top_c) > 0.5 * top_w + 1 or abs(hues[u] - hues[lo]) > HUE_TOL:
                continue
            parent[find(u)] = find(lo)
    groups: dict = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def _shape_score(piece: np.ndarray) -> float:
    """How cone-like a binary blob (cropped to its box) is, in (0, 1]."""
    h, w = piece.shape
    fill = float(np.count_nonzero(piece)) / (h * w)
    aspect = h / w
    # Taller than wide (an upright cone is ~1.2-2 high per width); tolerate cut-off cones.
    s_aspect = min(1.0, aspect / 0.8) if aspect < 0.8 else min(1.0, 3.5 / aspect)
    # A triangle-ish silhouette fills about half its box; a slab fills all of it.
    s_fill = 1.0 - min(1.0, abs(fill - 0.55) / 0.55)
    # Wider at the bottom than the top.
    rows = np.count_nonzero(piece, axis=1)
    third = max(1, h // 3)
    top, bottom = rows[:third].mean(), rows[-third:].mean()
    s_taper = 1.0 if bottom >= top else 0.5
    return max(0.05, s_aspect) * max(0.2, s_fill) * s_taper


def _best_seed(hsv: np.ndarray) -> np.ndarray | None:
    """Boolean mask of the most cone-like group of seed pixels of an HSV image, or None."""
    seeds = cv2.morphologyEx(seed_mask(hsv), cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    n, labels, stats, _ = cv2.connectedComponentsWithStats(seeds, connectivity=8)
    min_area = MIN_AREA_FRAC * seeds.size
    keep = [i for i in range(1, n) if stats[i, 4] >= max(4, min_area / 4)]
    if not keep:
        return None
    stats_k = stats[keep]
    ends = np.array([
        _ends(labels[y:y + h, x:x + w] == i) + (0, x, 0, x)
        for i, (x, y, w, h) in zip(keep, stats_k[:, :4])
    ])
    hue = hsv[:, :, 0]
    hues = np.array([np.median(hue[labels == i]) for i in keep])
    best, best_score = None, 0.0
    for group in _merge_stacked(stats_k, ends, hues):
        area = int(stats_k[group, 4].sum())
        if area < min_area:
            continue
        x0 = int(stats_k[group, 0].min())
        y0 = int(stats_k[group, 1].min())
        x1 = int((stats_k[group, 0] + stats_k[group, 2]).max())
        y1 = int((stats_k[group, 1] + stats_k[group, 3]).max())
        ids = np.array([keep[g] for g in group])
        piece = np.isin(labels[y0:y1, x0:x1], ids)
        score = area * _shape_score(piece)
        if score > best_score:
            best, best_score = np.isin(labels, ids), score
    return best


def _grow(hsv: np.ndarray, seed: np.ndarray) -> np.ndarray:
    """Grow a seed (bool, same size) into the pixels that share the seed's own color.

    A cone is one material: its shaded side keeps the lit side's hue and saturation and
    only loses value. Clutter of a similar orange usually differs in hue or saturation.
    Returns the bool mask of grown components that touch the seed.
    """
    hs = hsv[seed]
    h_mid = int(np.median(hs[:, 0]))
    s_lo = np.percentile(hs[:, 1], 5)
    lo = (max(0, h_mid - GROW_HUE_TOL), max(0, int(s_lo) - SAT_DROP), VAL_MIN)
    hi = (min(179, h_mid + GROW_HUE_TOL), 255, 255)
    grown = cv2.inRange(hsv, lo, hi)
    n, labels = cv2.connectedComponents(grown, connectivity=8)
    touched = np.unique(labels[seed & (grown > 0)])
    touched = touched[touched > 0]
    return np.isin(labels, touched) | seed


def cd_color_segmentation(img: np.ndarray, template: np.ndarray | None = None) -> Box:
    """Bounding box ((xmin, ymin), (xmax, ymax)) of the orange cone in a BGR image.

    ``template`` is unused (kept for the course's signature). Returns ``((0, 0), (0, 0))``
    when no cone-orange region is found. xmax/ymax are exclusive, as ``cv2.boundingRect``.
    """
    h, w = img.shape[:2]
    small = cv2.resize(img, (w // SCALE, h // SCALE), interpolation=cv2.INTER_AREA)
    seed = _best_seed(cv2.cvtColor(small, cv2.COLOR_BGR2HSV))
    if seed is None:
        return NO_BOX
    sx, sy, sw, sh = (v * SCALE for v in cv2.boundingRect(seed.astype(np.uint8)))
    mx, my = int(ROI_MARGIN * sw) + SCALE, int(ROI_MARGIN * sh) + SCALE
    x0, y0 = max(0, sx - mx), max(0, sy - my)
    x1, y1 = min(w, sx + sw + mx), min(h, sy + sh + my)
    roi_hsv = cv2.cvtColor(img[y0:y1, x0:x1], cv2.COLOR_BGR2HSV)
    full_seed = np.zeros((h, w), np.uint8)
    full_seed[: seed.shape[0] * SCALE, : seed.shape[1] * SCALE] = cv2.resize(
        seed.astype(np.uint8), None, fx=SCALE, fy=SCALE, interpolation=cv2.INTER_NEAREST)
    roi_seed = full_seed[y0:y1, x0:x1] > 0
    roi_seed &= seed_mask(roi_hsv) > 0
    if not roi_seed.any():
        return ((sx, sy), (sx + sw, sy + sh))
    cone = _grow(roi_hsv, roi_seed)
    bx, by, bw, bh = cv2.boundingRect(cone.astype(np.uint8))
    return ((x0 + bx, y0 + by), (x0 + bx + bw, y0 + by + bh))
