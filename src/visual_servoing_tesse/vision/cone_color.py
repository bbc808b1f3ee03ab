"""Cone detection by color segmentation (Module 1), for photos and camera frames alike.

The one implementation behind both the course's ``cd_color_segmentation(img, template)``
(computer_vision/color_segmentation.py, BGR photos) and cone_detector's ``color`` mode
(``vision.cone_rgb.ColorConeDetector``, rgb8 frames). ``segment(img, rgb=...)`` finds the
orange traffic cone and returns its box and pixels, or None; ``find_box`` returns only the
box ``((xmin, ymin), (xmax, ymax))`` (xmax/ymax exclusive), ``((0, 0), (0, 0))`` when there
is none. The channel order only changes which OpenCV conversion to HSV is used.

The pipeline (OpenCV calls; Python only loops over a handful of pieces):

1. Downscale by 2 (``INTER_AREA``): less noise, a quarter of the pixels.
2. Seeds: HSV hue 3-30 (OpenCV's 0-180: red-orange to orange-yellow) with saturation
   >= 200 and value >= 128 (in a dark photo: half the value of the brightest saturated
   orange, down to 48, so the threshold follows the exposure). A fluorescent cone is far
   more saturated than brown wood or cardboard of the same hue. Bright, paler highlight
   pixels beside seeds join them.
3. An opening removes specks; outer contours give the pieces.
4. Pieces are joined when they lie side by side (a highlight or shade streak split them:
   a gap of more than 2 px must look like that streak, not like floor between a box and the
   cone) or continue one another vertically (white reflective bands split them): the upper
   piece's bottom about as wide as the lower's top (or a flat base plate's width), centred
   alike, same median hue, and the gap between them short or band-like: mostly white
   (low saturation, lit like the orange) or more of the same orange.
5. Every group is scored by area times a shape score (about as tall as wide or taller,
   fills roughly half its box, clearly narrower at the top): slabs, bands and lines lose; a
   group shaped like no cone at all ranks after every cone-shaped one, whatever its area.
6. The winner is grown into the cone's *own* color (its median hue +- 6, saturation down
   to its dyed pixels' 5th percentile - 40, any value >= 40): connected pixels within a
   window beside it (sideways up to its width or 0.6 of its height, little above) for the
   shaded side and the base; then pieces of that color stacked on it across white bands
   (the tip, sections between bands, a plate), or just above it and lit like it; again
   from the grown cone while that makes it taller. The box edges are refined at full
   resolution.
7. An orange object resting on the apex, wider than the cone just below it, is cut at the
   neck; top rows lying mostly outside the wedge of the cone's fitted straight sides (a shelf
   of its color beside the apex) are dropped; the box is widened by 1 px on each side (the
   saturated color stops that far inside the cone's slanted, antialiased sides).

``find_box`` (photos) looks once more at full size when nothing is found at half size (a far
cone a few pixels wide). The figures behind these choices: docs/module1.md
(``scripts/benchmark_cv.py --robustness`` and ``--stress``).
"""

from typing import List, NamedTuple, Optional, Tuple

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
VAL_SEED_FRAC = 0.5  # in a dark photo: this fraction of the brightest saturated orange's value
VAL_SEED_MIN = 48  # ... but no lower (JPEG noise in black areas has any hue)
SEED_TOP = 0.01  # "brightest": this top fraction of the saturated-orange pixels
# Specular highlights: paler but very bright, same hue; they only bridge or extend seeds.
SAT_HIGHLIGHT = 60
VAL_HIGHLIGHT = 200
BRIDGE = 10  # [px, full resolution] highlight pixels this close to seeds join them
# Growing the chosen seed into the whole cone, shaded side included.
HUE_TOL = 3  # [OpenCV hue] pieces of one cone differ in median hue by at most this
GROW_HUE_TOL = 6  # [OpenCV hue] grown pixels lie within this of the seed's median hue
SAT_DROP = 40  # saturation may fall this much below the seed's 5th percentile
VAL_MIN = 40  # shaded cone is dark but keeps its hue and saturation
# Connected growth stays within these fractions of the seed's size around it: sideways a
# lot (the seed may be only the lit half), little above (nothing of a cone is above its lit
# apex; a cabinet behind it may be), a bit below (a shaded base plate).
ROI_SIDE, ROI_ABOVE, ROI_BELOW = 1.0, 0.05, 0.15
GROW_ROUNDS = 3  # grow again from the grown cone while band joins make it taller

SCALE = 2  # downscale factor for finding the cone (noise down, cost / 4)
MIN_AREA_FRAC = 2e-4  # smallest cone: fraction of the downscaled image's pixels
MIN_SHAPE = 0.05  # a shape score below this is no cone (a slab: two of its three scores ~0)
MERGE_GAP_FRAC = 0.35  # max vertical gap between stacked pieces, fraction of their height
MERGE_GAP_WIDTH = 1.5  # ... or this fraction of the lower piece's top width
MERGE_WIDEN = 1.2  # an upper piece's bottom may be at most this much wider than the lower's top
MERGE_NARROW = 0.4  # ... and at least this fraction of it (a thin line is no cone tip)
MERGE_OFFSET = 1.0  # ... and centred within this fraction of the wider (seeds may be one lit side)
PLATE_FLAT = 0.5  # a base plate is at most this tall for its width, seen from a low camera
SIDE_OVERLAP = 0.5  # side-by-side pieces share this fraction of the shorter one's height
SIDE_GAP_FRAC = 0.25  # ... and are at most this fraction of the wider one's width apart
SIDE_GAP_PX = 2  # [px, downscaled] a wider gap between them must look like a streak:
SIDE_FILL = 0.5  # this fraction of it pale and lit or the same orange (a plate's corner beside
# the cone's base is a wedge: its gap box is partly floor)
# A longer gap between stacked pieces is bridged only when it looks like a reflective band:
# its pixels are white (low saturation, at least this bright relative to the orange) or
# the same orange (a shaded, unseeded bit of the cone).
BAND_GAP_FRAC = 1.0  # max gap, fraction of the two pieces' summed height (a band is ~0.2 of a cone)
SAT_WHITE = 90  # a white band's saturation is at most this
VAL_WHITE_FRAC = 0.6  # ... and its value at least this fraction of the orange's median value
SAT_GAP_ORANGE = 100  # gap pixels this saturated and of the pieces' hue count as cone
BAND_FILL = 0.7  # fraction of the gap's pixels that must be band white or cone orange
BAND_WHITE = 0.3  # ... and white at least
# After growing, pieces of the cone's color cut off by bands are searched this far (fraction
# of the seed's height) above and below it, and this far sideways (fraction of its height:
# the seed may be only the lit edge of a cone about as wide as tall).
STACK_ABOVE, STACK_BELOW, ROI_SIDE_H = 1.5, 1.0, 0.6
EDGE_PX = 1  # [px] box widening per side; the project's own set (exact boxes): median left and
# right edges were 1 px inside the cone, tops and bottoms on it
NECK_SPAN = 0.4  # a neck (an object on the apex) is looked for in this top fraction of the box
NECK_WIDER = 1.3  # ... where what is above is this much wider than the cone just below
SIDE_FIT = (0.35, 0.85)  # the cone's sides are fitted over this part of its height
APEX_TOL = 0.05  # [fraction of the box width, >= 2 px] slack around the fitted sides
APEX_BENT = 0.03  # [fraction of the box width] mean distance of the sides from their lines
APEX_FILL = 0.5  # a top row filling less of the wedge than this, mostly outside it, is no cone
LIT_FRAC = 0.75  # a piece just above joins when its lit face is this bright for the seed's


def seed_mask(hsv: np.ndarray, bridge: int = BRIDGE, top_px: int = 0,
              top: float = SEED_TOP) -> np.ndarray:
    """Mask (uint8, 0/255) of confidently cone-orange pixels of an HSV image.

    A glossy cone's specular streak is bright but paler; highlight pixels lying within
    ``bridge`` pixels (horizontally) of seed pixels join them so the streak does not cut
    the cone in two. ``top_px``, ``top``: see ``seed_value``.
    """
    seeds = cv2.inRange(hsv, (HUE_LO, SAT_SEED, seed_value(hsv, top_px, top)),
                        (HUE_HI, 255, 255))
    near = cv2.dilate(seeds, np.ones((1, 2 * bridge + 1), np.uint8))
    return seeds | (near & highlight_mask(hsv, HUE_LO, HUE_HI))


def seed_value(hsv: np.ndarray, top_px: int = 0, top: float = SEED_TOP) -> int:
    """The seeds' value threshold: ``VAL_SEED``, lower in a dark photo (exposure invariance).

    In a normally exposed photo the cone's lit face is the brightest saturated orange
    (V near 255) and ``VAL_SEED`` keeps dark brown wood out. Under-exposed, or with the cone in
    shadow, everything is darker by one factor: the threshold follows the brightest saturated
    orange (its ``top`` quantile, ``SEED_TOP``, or its ``top_px`` brightest pixels when more:
    in a camera frame a far cone's sunlit cap is a few pixels and no lit face; a cone lit
    from behind shows only a sunlit rim, and ``top`` 0.5 takes its face instead) times
    ``VAL_SEED_FRAC``, down to ``VAL_SEED_MIN``.
    """
    hs = cv2.inRange(hsv, (HUE_LO, SAT_SEED, 0), (HUE_HI, 255, 255))
    n = cv2.countNonZero(hs)
    if n < 16:
        return VAL_SEED
    hist = cv2.calcHist([hsv], [2], hs, [256], [0, 256]).ravel()
    lit = int(np.searchsorted(np.cumsum(hist), n - max(top * n, top_px)))
    return int(np.clip(VAL_SEED_FRAC * lit, VAL_SEED_MIN, VAL_SEED))


def highlight_mask(hsv: np.ndarray, hue_lo: int, hue_hi: int) -> np.ndarray:
    """Mask of bright, paler pixels of the given hue band: specular highlights."""
    return cv2.inRange(hsv, (hue_lo, SAT_HIGHLIGHT, VAL_HIGHLIGHT), (hue_hi, 255, 255))


def to_hsv(img: np.ndarray, rgb: bool = False) -> np.ndarray:
    """OpenCV HSV of a BGR (or, with ``rgb``, RGB) uint8 image."""
    return cv2.cvtColor(img, cv2.COLOR_RGB2HSV if rgb else cv2.COLOR_BGR2HSV)


def cone_mask(img: np.ndarray, rgb: bool = False) -> np.ndarray:
    """Mask (uint8, 0/255) of confidently cone-orange pixels of a BGR (or RGB) image."""
    return seed_mask(to_hsv(img, rgb))


def _ends(piece: np.ndarray) -> np.ndarray:
    """(top width, top centre x, bottom width, bottom centre x) of a cropped binary blob.

    Widths are the widest row among the first / last few rows, so a ragged edge row
    (antialiasing, JPEG) does not make a flat cut look like a point.
    """
    h = piece.shape[0]
    k = max(2, h // 3)
    cols = np.arange(piece.shape[1])
    out = []
    for band in (piece[:k], piece[-k:]):
        counts = band.sum(axis=0)
        total = counts.sum()
        width = float(band.sum(axis=1).max())
        centre = float((counts * cols).sum() / total) if total else piece.shape[1] / 2
        out += [width, centre]
    return np.array(out)


def _union_groups(n: int, pairs) -> List[List[int]]:
    """Connected groups of ``range(n)`` under the joined ``pairs`` (union-find)."""
    parent = list(range(n))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    for i, j in pairs:
        parent[find(i)] = find(j)
    groups: dict = {}
    for i in range(n):
        groups.setdefault(find(i), []).append(i)
    return list(groups.values())


def _side_pairs(stats: np.ndarray, hues: np.ndarray, vals: np.ndarray, hsv: np.ndarray):
    """Pieces side by side at the same height and hue: a cone split by a highlight or shade.

    A gap wider than ``SIDE_GAP_PX`` must look like that streak (``band_gap`` without the
    white part: pale and lit, a specular highlight, or the same orange shaded); floor or
    wall between two orange things (a box standing beside the cone) keeps them apart.
    """
    x0, y0 = stats[:, 0], stats[:, 1]
    x1, y1 = x0 + stats[:, 2], y0 + stats[:, 3]
    for i in range(len(stats)):
        for j in range(i + 1, len(stats)):
            overlap = min(y1[i], y1[j]) - max(y0[i], y0[j])
            if overlap < SIDE_OVERLAP * min(stats[i, 3], stats[j, 3]):
                continue
            gap = max(x0[i], x0[j]) - min(x1[i], x1[j])
            if gap > SIDE_GAP_FRAC * max(stats[i, 2], stats[j, 2]) + 1 \
                    or abs(hues[i] - hues[j]) > HUE_TOL:
                continue
            rows = (int(max(y0[i], y0[j])), int(min(y1[i], y1[j])))
            cols = (int(min(x1[i], x1[j])), int(max(x0[i], x0[j])))
            if gap <= SIDE_GAP_PX or band_gap(hsv, rows, cols, 0.5 * (hues[i] + hues[j]),
                                              min(vals[i], vals[j]), 0.0, SIDE_FILL, True):
                yield i, j


def band_gap(hsv: np.ndarray, rows: Tuple[int, int], cols: Tuple[int, int], hue: float,
             val: float, min_white: float = BAND_WHITE, fill: float = BAND_FILL,
             glossy: bool = False) -> bool:
    """Whether ``hsv[rows, cols]`` looks like a cone's white band (or more of its orange).

    A reflective band is white: low saturation and, lit like the orange beside it, at least
    ``VAL_WHITE_FRAC`` of the orange's median value ``val``. Unseeded orange of the cone's
    ``hue`` (a shaded or blurred bit) counts too; the wall, the floor and dark furniture
    between two orange things do not. At least ``fill`` of the gap must be white or orange,
    ``min_white`` white; with ``glossy`` a specular highlight counts as orange.
    """
    (y0, y1), (x0, x1) = rows, cols
    if y1 <= y0:
        return True
    if x1 <= x0:
        return False
    gap = hsv[y0:y1, x0:x1].reshape(-1, 3).astype(np.int16)
    white = (gap[:, 1] <= SAT_WHITE) & (gap[:, 2] >= VAL_WHITE_FRAC * val)
    orange = (np.abs(gap[:, 0] - hue) <= GROW_HUE_TOL) & (gap[:, 1] >= SAT_GAP_ORANGE)
    if glossy:  # a specular streak: very bright, paler, of any orange (it drifts yellow)
        orange |= ((gap[:, 0] >= HUE_LO) & (gap[:, 0] <= HUE_HI) & (gap[:, 1] >= SAT_HIGHLIGHT)
                   & (gap[:, 2] >= VAL_HIGHLIGHT))
    return (np.count_nonzero(white | orange) >= fill * len(gap)
            and np.count_nonzero(white) >= min_white * len(gap))


def _stack_gap(upper: np.ndarray, u_ends: np.ndarray, lower: np.ndarray, l_ends: np.ndarray):
    """How box ``upper`` (x, y, w, h) may continue down into box ``lower``, if at all.

    ``*_ends`` are ``_ends`` in image coordinates. The upper piece's bottom is not much
    narrower than the lower's top (a thin line is no cone tip) and the two are centred
    alike, and the upper bottom is no wider than the lower's top (a cone narrows upward),
    except that a flat lower piece right below (a base plate, partly hidden behind the
    cone) need only be as wide as the upper bottom. A gap longer than short (about as tall
    as the cone is wide there, or a fair part of the pieces' height) may be up to
    ``BAND_GAP_FRAC`` of the pieces' height. Returns None, or (gap rows, gap columns,
    whether the gap is short).
    """
    top_w, top_c = l_ends[0], l_ends[1]
    bot_w, bot_c = u_ends[2], u_ends[3]
    y1 = int(upper[1] + upper[3])
    gap = int(lower[1]) - y1
    if gap < -1 or bot_w < MERGE_NARROW * top_w - 1 \
            or abs(bot_c - top_c) > MERGE_OFFSET * max(top_w, bot_w) + 1:
        return None
    short = gap <= max(MERGE_GAP_FRAC * max(upper[3], lower[3]), MERGE_GAP_WIDTH * top_w) + 1
    plate = short and lower[3] <= PLATE_FLAT * lower[2]
    if bot_w > MERGE_WIDEN * (max(top_w, lower[2]) if plate else top_w) + 1:
        return None
    if not short and gap > BAND_GAP_FRAC * (upper[3] + lower[3]) + 1:
        return None
    half = 0.5 * min(top_w, bot_w)
    cols = (int(max(0, min(top_c, bot_c) - half)), int(max(top_c, bot_c) + half) + 1)
    return (y1, y1 + max(0, gap)), cols, short


def _stacked_pairs(stats: np.ndarray, ends: np.ndarray, hues: np.ndarray, vals: np.ndarray,
                   hsv: np.ndarray):
    """Pieces that continue one another vertically like a cone cut by white bands.

    Piece ``u`` above piece ``l`` join when they share a hue (one material) and fit
    ``_stack_gap``; a long gap must also look like a band (``band_gap``).
    """
    y0 = stats[:, 1]
    y1 = y0 + stats[:, 3]
    for u in range(len(stats)):
        for lo in range(len(stats)):
            if u == lo or y1[u] > y0[lo] + 1 or abs(hues[u] - hues[lo]) > HUE_TOL:
                continue
            fit = _stack_gap(stats[u], ends[u], stats[lo], ends[lo])
            if fit is not None and (fit[2] or band_gap(
                    hsv, fit[0], fit[1], 0.5 * (hues[u] + hues[lo]), min(vals[u], vals[lo]))):
                yield u, lo


def _merge(stats: np.ndarray, groups: List[List[int]]):
    """Stats (G x 5: box and area) of each group of rows of ``stats`` and its labels."""
    out = np.zeros((len(groups), 5), np.int64)
    ids = []
    for g, members in enumerate(groups):
        s = stats[members]
        x0, y0 = s[:, 0].min(), s[:, 1].min()
        out[g] = (x0, y0, (s[:, 0] + s[:, 2]).max() - x0, (s[:, 1] + s[:, 3]).max() - y0,
                  s[:, 4].sum())
        ids.append(s[:, 5])
    return out, ids


def _group_mask(labels: np.ndarray, ids: np.ndarray, x: int, y: int, w: int, h: int):
    """Boolean mask of the pixels labelled any of ``ids`` in the box (x, y, w, h)."""
    crop = labels[y:y + h, x:x + w]
    if len(ids) == 1:
        return crop == ids[0]
    return np.isin(crop, ids)


def _describe(labels: np.ndarray, stats: np.ndarray, ids: List[np.ndarray], hsv: np.ndarray):
    """Per group: ``_ends`` in image coordinates, the median hue and the median value."""
    ends, hues, vals = [], [], []
    for (x, y, w, h), group_ids in zip(stats[:, :4], ids):
        piece = _group_mask(labels, group_ids, x, y, w, h)
        ends.append(_ends(piece) + (0, x, 0, x))
        hue, val = np.median(hsv[y:y + h, x:x + w][piece][:, ::2], axis=0)
        hues.append(hue)
        vals.append(val)
    return np.array(ends), np.array(hues), np.array(vals)


def _ramp(x: float, lo0: float, lo1: float, hi1: float, hi0: float) -> float:
    """Trapezoid membership: 0 outside [lo0, hi0], 1 on [lo1, hi1], linear between."""
    if x <= lo0 or x >= hi0:
        return 0.0
    if x < lo1:
        return (x - lo0) / (lo1 - lo0)
    if x > hi1:
        return (hi0 - x) / (hi0 - hi1)
    return 1.0


def _shape_score(piece: np.ndarray) -> float:
    """How cone-like a binary blob (cropped to its box) is, in (0, 1].

    A cone (or its lit half, or the part left by the image border) is about as tall as wide
    or taller, fills roughly half its box, and is clearly narrower at the top than at the
    bottom. Slabs of furniture and cardboard fill their box and do not taper.
    """
    h, w = piece.shape
    fill = float(np.count_nonzero(piece)) / (h * w)
    rows = np.count_nonzero(piece, axis=1)
    third = max(1, h // 3)
    taper = rows[:third].mean() / max(1e-6, rows[-third:].mean())
    s_aspect = _ramp(h / w, 0.2, 0.6, 4.0, 12.0)
    s_fill = _ramp(fill, 0.05, 0.3, 0.75, 1.0)
    s_taper = _ramp(taper, -1.0, 0.0, 0.6, 1.0)
    return max(0.1, s_aspect) * max(0.1, s_fill) * max(0.1, s_taper)


class Candidate(NamedTuple):
    """A group of seed pieces at the downscaled size: box (x, y, w, h), area and score.

    ``labels`` is the (shared) label image of the seed pieces, ``ids`` this group's labels.
    """

    box: Tuple[int, int, int, int]
    area: int
    shape: float
    score: float
    ids: np.ndarray
    labels: np.ndarray

    def mask(self, x0: int = 0, y0: int = 0, x1: Optional[int] = None,
             y1: Optional[int] = None) -> np.ndarray:
        """Boolean mask of this group within ``labels[y0:y1, x0:x1]``."""
        return np.isin(self.labels[y0:y1, x0:x1], self.ids)


def candidates(hsv: np.ndarray, scale: int = SCALE, min_area_frac: float = MIN_AREA_FRAC,
               seed_top_px: int = 0, seed_top: float = SEED_TOP) -> List[Candidate]:
    """Every merged group of seed pixels of an HSV image (downscaled by ``scale``), best
    score first (those shaped like no cone, ``MIN_SHAPE``, after the others); groups smaller
    than ``min_area_frac`` of the pixels are no cone."""
    seeds = seed_mask(hsv, max(1, BRIDGE // scale), seed_top_px, seed_top)
    if scale <= 2:  # coarser images are already despeckled by the area-averaging resize
        seeds = cv2.morphologyEx(seeds, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    # Pieces by their outer contours (cheaper than labelling every pixel); holes are filled.
    contours, _ = cv2.findContours(seeds, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    min_area = min_area_frac * seeds.size
    labels = np.zeros(seeds.shape, np.int32)
    rows = []
    for c in contours:
        # Pixel count of a filled contour ~ polygon area + half its perimeter + 1.
        area = cv2.contourArea(c) + cv2.arcLength(c, True) / 2 + 1
        if area >= max(4, min_area / 4):
            rows.append(cv2.boundingRect(c) + (int(area), len(rows) + 1))
            cv2.drawContours(labels, [c], -1, len(rows), -1)
    if not rows:
        return []
    stats = np.array(rows, np.int64)  # x, y, w, h, area, label
    keep = stats[:, 5]
    ends, hues, vals = _describe(labels, stats, [np.array([i]) for i in keep], hsv)
    side = _union_groups(len(stats), _side_pairs(stats, hues, vals, hsv))
    stats, side_ids = _merge(stats, side)
    if len(side) < len(keep):  # some pieces were joined: describe the joined ones again
        ends, hues, vals = _describe(labels, stats, side_ids, hsv)
    out = []
    for group in _union_groups(len(stats), _stacked_pairs(stats, ends, hues, vals, hsv)):
        s = stats[group]
        area = int(s[:, 4].sum())
        if area < min_area:
            continue
        x0, y0 = int(s[:, 0].min()), int(s[:, 1].min())
        x1, y1 = int((s[:, 0] + s[:, 2]).max()), int((s[:, 1] + s[:, 3]).max())
        ids = np.concatenate([side_ids[g] for g in group])
        cand = Candidate((x0, y0, x1 - x0, y1 - y0), area, 0.0, 0.0, ids, labels)
        shape = _shape_score(_group_mask(labels, ids, x0, y0, x1 - x0, y1 - y0))
        out.append(cand._replace(shape=shape, score=area * shape))
    # A blob that is no cone at all (a slab filling its box, not narrower on top) loses to
    # any cone-shaped one, whatever its size: a glare spot or a shadow may have cut the cone
    # down to a few small pieces, and a big orange box may stand in the room.
    return sorted(out, key=lambda c: (c.shape < MIN_SHAPE, -c.score))


def _window(box: Tuple[int, int, int, int], shape,
            above: float = ROI_ABOVE) -> Tuple[Tuple[int, int, int, int], Tuple[int, int]]:
    """Where to grow a seed box (x, y, w, h): the window (x0, y0, x1, y1) and its core rows.

    Sideways a lot (the seed may be only the lit edge of a cone about as wide as tall);
    above and below far enough to find sections cut off by bands (``STACK_*``); connected
    growth only within the core rows: little above (nothing of a cone is above its lit
    apex; a cabinet behind it may be; ``above`` of its height), a bit below (a shaded
    base plate).
    """
    sx, sy, sw, sh = box
    mx = int(max(ROI_SIDE * sw, ROI_SIDE_H * sh)) + 1
    x0, x1 = max(0, sx - mx), min(shape[1], sx + sw + mx)
    y0 = max(0, sy - int(STACK_ABOVE * sh) - 1)
    y1 = min(shape[0], sy + sh + int(STACK_BELOW * sh) + 1)
    core = (max(0, sy - int(above * sh) - 1 - y0), sy + sh + int(ROI_BELOW * sh) + 1 - y0)
    return (x0, y0, x1, y1), core


def _color_model(hs: np.ndarray) -> Tuple[Tuple[int, ...], Tuple[int, ...]]:
    """inRange bounds of the cone's own color, learnt from its seed pixels (N x 3 HSV).

    A cone is one material: its shaded side keeps the lit side's hue and saturation and
    only loses value. Clutter of a similar orange usually differs in hue or saturation.
    """
    k = len(hs) // 20
    h_mid = int(np.partition(hs[:, 0], len(hs) // 2)[len(hs) // 2])  # median hue
    s_lo = int(np.partition(hs[:, 1], k)[k])  # 5th percentile of saturation
    lo = (max(0, h_mid - GROW_HUE_TOL), max(0, s_lo - SAT_DROP), VAL_MIN)
    return lo, (min(179, h_mid + GROW_HUE_TOL), 255, 255)


def _grow(hsv: np.ndarray, seed: np.ndarray, lo, hi, val: float, bridge: int,
          rows: Tuple[int, int]) -> Tuple[np.ndarray, bool]:
    """The cone grown from its seed (bool mask, same size as ``hsv``); whether bands joined.

    Pixels of the seed's own color connected to it within ``rows`` (nothing of a cone is
    above its lit apex; a cabinet behind it may be), then pieces of that color anywhere in
    the window that continue it across a white band, or below it (``_join_bands``).
    """
    seed8 = seed.astype(np.uint8) * 255
    # Highlights count only beside the seed, within its rows (a streak runs down the cone).
    near = cv2.dilate(seed8, np.ones((1, 2 * bridge + 1), np.uint8))
    color = cv2.inRange(hsv, lo, hi) | (highlight_mask(hsv, lo[0], hi[0]) & near) | seed8
    r0, r1 = rows
    n, labels = cv2.connectedComponents(color[r0:r1], connectivity=8)
    lut = np.zeros(n, bool)
    lut[labels[seed[r0:r1]]] = True
    lut[0] = False
    cone = seed.copy()
    cone[r0:r1] |= lut[labels]
    color[cone] = 0
    # A band is lit like the orange beside it: with the seed only a sunlit sliver of a
    # cone in shade, that is the grown cone's (shaded) value, not the seed's.
    val = min(val, float(np.median(hsv[..., 2][cone])))
    return _join_bands(hsv, cone, color, 0.5 * (lo[0] + hi[0]), val)


def _join_bands(hsv: np.ndarray, cone: np.ndarray, rest: np.ndarray, hue: float,
                val: float) -> Tuple[np.ndarray, bool]:
    """Add to ``cone`` the pieces of ``rest`` stacked on it across white bands (or touching).

    A seed is often only one band-free section of a traffic cone (or only its lit stripe):
    the tip above the top band and the sections between bands are found here, a few rounds
    so that a tip beyond a middle section is reached too.
    """
    gx, gy, gw, gh = cv2.boundingRect(cone.astype(np.uint8))
    if gw == 0 or not (rest[:gy + 1, gx:gx + gw].any() or rest[gy + gh - 1:, gx:gx + gw].any()):
        return cone, False  # nothing above or below the cone in its columns
    n, labels, stats, _ = cv2.connectedComponentsWithStats(rest, connectivity=8)
    px, py, pw, ph, area = stats.T
    todo = set(np.flatnonzero(area >= 3)) - {0}
    found = False
    for rounds in range(3):
        if rounds:
            gx, gy, gw, gh = cv2.boundingRect(cone.astype(np.uint8))
        # Pieces above or below the cone in its columns.
        near = (px < gx + gw) & (px + pw > gx) & ((py + ph <= gy + 1) | (py >= gy + gh - 1))
        near = [i for i in np.flatnonzero(near) if i in todo]
        if not near:
            break
        g_box = np.array([gx, gy, gw, gh])
        g_ends = _ends(cone[gy:gy + gh, gx:gx + gw]) + (0, gx, 0, gx)
        joined = []
        for i in near:
            x, y, w, h = stats[i, :4]
            piece = labels[y:y + h, x:x + w] == i
            p_ends = _ends(piece) + (0, x, 0, x)
            if y + h <= gy + 1:
                # Above: across a band, or close and lit like the seed (the cone's upper
                # part is no darker than its lit face; a wooden cabinet behind the tip is).
                fit = _stack_gap(stats[i, :4], p_ends, g_box, g_ends)
                if fit is None:
                    continue
                if fit[2]:
                    lit = np.percentile(hsv[y:y + h, x:x + w, 2][piece], 75)
                    if lit >= LIT_FRAC * val:
                        joined.append(i)
                        continue
                if fit[0][1] > fit[0][0] and band_gap(hsv, fit[0], fit[1], hue, val):
                    joined.append(i)
                continue
            fit = _stack_gap(g_box, g_ends, stats[i, :4], p_ends)
            if fit is not None and (fit[2] or band_gap(hsv, fit[0], fit[1], hue, val)):
                joined.append(i)
        if not joined:
            break
        lut = np.zeros(n, bool)
        lut[joined] = True
        cone = cone | lut[labels]
        todo -= set(joined)
        found = True
    return cone, found


def _as_color(img, scale: int = SCALE) -> Optional[np.ndarray]:
    """The 3-channel uint8 image to segment (alpha dropped); None for input with no color
    (grayscale, empty, tiny)."""
    if not isinstance(img, np.ndarray) or img.ndim != 3 or min(img.shape[:2]) < 2 * scale:
        return None
    if img.shape[2] == 4:
        img = img[:, :, :3]
    if img.shape[2] != 3:
        return None
    return img if img.dtype == np.uint8 else np.clip(img, 0, 255).astype(np.uint8)


class Segmentation(NamedTuple):
    """The cone found by ``segment``: its box and its pixels at full resolution.

    ``box`` is ((xmin, ymin), (xmax, ymax)), max exclusive, widened by ``EDGE_PX`` on the
    left and right (Module 1's box); ``mask`` (uint8 0/255, ``roi``-sized) holds the cone's
    own-colored pixels inside ``roi`` = (x0, y0, x1, y1), the unwidened pixel extent.
    """

    box: Box
    mask: np.ndarray
    roi: Tuple[int, int, int, int]


def find_box(img: np.ndarray, rgb: bool = False) -> Box:
    """Box ((xmin, ymin), (xmax, ymax)) of the orange cone, ``NO_BOX`` when there is none.

    Looked for at half size first; when nothing is found there, once more at full size with
    the same smallest cone in pixels (a far cone a few pixels wide does not survive the
    halving and the despeckling). Camera frames call ``segment`` with their own scale.
    """
    found = segment(img, rgb)
    if found is None:  # a far cone may be too small for the half-size search: look at full size
        found = segment(img, rgb, scale=1, min_area_frac=MIN_AREA_FRAC / SCALE ** 2)
    return NO_BOX if found is None else found.box


def segment(img: np.ndarray, rgb: bool = False, min_bottom: int = 0, scale: int = SCALE,
            min_area_frac: float = MIN_AREA_FRAC, seed_top_px: int = 0,
            seed_top: float = SEED_TOP) -> Optional[Segmentation]:
    """The orange cone in a BGR image (RGB with ``rgb``), or None.

    ``min_bottom`` [px, full resolution]: only pieces reaching below this row can be the
    cone (a camera frame's horizon: a cone stands on the ground). ``scale``: the downscale
    factor the cone is looked for at (photos: 2; a small camera frame with far cones: 1);
    ``min_area_frac``: the smallest cone, as a fraction of the downscaled image's pixels;
    ``seed_top_px``, ``seed_top``: see ``seed_value`` (photos: 0, ``SEED_TOP``).
    Input with no color (grayscale, empty, tiny) has no cone.
    """
    img = _as_color(img, scale)
    if img is None:
        return None
    h, w = img.shape[:2]
    small = img if scale == 1 else cv2.resize(img, (w // scale, h // scale),
                                              interpolation=cv2.INTER_AREA)
    hsv = to_hsv(small, rgb)
    found = candidates(hsv, scale, min_area_frac, seed_top_px, seed_top)
    if min_bottom > 0:
        found = [c for c in found if (c.box[1] + c.box[3]) * scale > min_bottom]
    if not found:
        return None
    best = found[0]
    box = best.box
    x, y, bw, bh = box
    pixels = hsv[y:y + bh, x:x + bw][best.mask(x, y, x + bw, y + bh)]
    # The color model from the dyed pixels only: with highlights in it (glare, an overexposed
    # photo) its saturation floor drops to the carpet's and the growth runs over the floor.
    dyed = pixels[pixels[:, 1] >= SAT_SEED]
    lo, hi = _color_model(dyed if len(dyed) >= 20 else pixels)
    val = float(np.median(pixels[:, 2]))  # the lit face's value, for bands and pieces above
    seed = None
    # Grow the seed into the cone's own color inside a window around it (downscaled). A
    # small seed may be one section of a banded cone: grow again from what was found while
    # band joins keep making it taller.
    for rounds in range(GROW_ROUNDS):
        # Later rounds start from a grown cone whose top is known: no margin above it.
        (x0, y0, x1, y1), core_rows = _window(box, hsv.shape, ROI_ABOVE if rounds == 0 else 0)
        inside = best.mask(x0, y0, x1, y1) if seed is None else seed[y0:y1, x0:x1]
        cone, banded = _grow(hsv[y0:y1, x0:x1], inside, lo, hi, val,
                             max(1, BRIDGE // scale), core_rows)
        bx, by, bw, bh = cv2.boundingRect(cone.astype(np.uint8))
        bx, by = x0 + bx, y0 + by
        box = (bx, by, bw, bh)
        if not banded:
            break
        seed = np.zeros(hsv.shape[:2], bool)
        seed[y0:y1, x0:x1] = cone
    # Refine the edges at full resolution: cone-colored pixels under the (dilated) blob.
    blob = cv2.dilate(cone[by - y0:by - y0 + bh, bx - x0:bx - x0 + bw].astype(np.uint8),
                      np.ones((3, 3), np.uint8))
    fx0, fy0 = bx * scale, by * scale
    fx1, fy1 = min(w, (bx + bw) * scale), min(h, (by + bh) * scale)
    under = np.repeat(np.repeat(blob, scale, axis=0), scale, axis=1)[: fy1 - fy0, : fx1 - fx0]
    roi = to_hsv(img[fy0:fy1, fx0:fx1], rgb)
    fine = (cv2.inRange(roi, lo, hi) | highlight_mask(roi, lo[0], hi[0])) & (under * 255)
    pts = cv2.findNonZero(fine)
    if pts is None:
        return Segmentation(((fx0, fy0), (fx1, fy1)), fine, (fx0, fy0, fx1, fy1))
    rx, ry, rw, rh = cv2.boundingRect(pts)
    cut = _neck(fine[ry:ry + rh, rx:rx + rw])
    if fy0 + ry > 0:  # a cone cut by the top border shows no apex
        cut = max(cut, _beside_apex(fine[ry:ry + rh, rx:rx + rw]))
    if cut:  # something wider sits on the apex: keep the cone below the neck
        pts = cv2.findNonZero(fine[ry + cut:ry + rh, rx:rx + rw])
        if pts is not None:
            nx, ny, nw, nh = cv2.boundingRect(pts)
            rx, ry, rw, rh = rx + nx, ry + cut + ny, nw, nh
    # The saturated color stops about a pixel inside the cone's slanted, antialiased sides
    # (JPEG keeps color at half resolution): widen the box by EDGE_PX on each side.
    x0, x1 = max(0, fx0 + rx - EDGE_PX), min(w, fx0 + rx + rw + EDGE_PX)
    mask = np.ascontiguousarray(fine[ry:ry + rh, rx:rx + rw])
    return Segmentation(((x0, fy0 + ry), (x1, fy0 + ry + rh)), mask,
                        (fx0 + rx, fy0 + ry, fx0 + rx + rw, fy0 + ry + rh))


def _beside_apex(mask: np.ndarray) -> int:
    """Rows to drop from the top of a cone's mask when an orange object touches it off its axis.

    A cone's sides are straight: lines fitted to the mask's left and right edges over the
    body (``SIDE_FIT`` of its height, below the tip and above a base plate) give the wedge
    it fills at every row. Top rows (within ``NECK_SPAN``) whose pixels lie mostly outside
    that wedge and span less than ``APEX_FILL`` of it are something behind the tip (a shelf
    of the cone's color beside the apex, which ``_neck`` misses when it is no wider than
    the cone); the first row that does not look like that is the apex.
    """
    h, w = mask.shape
    if h < 16:
        return 0
    cols = mask > 0
    any_row = cols.any(axis=1)
    first = cols.argmax(axis=1)
    last = w - 1 - cols[:, ::-1].argmax(axis=1)
    top = max(2, int(NECK_SPAN * h))
    if not any_row[:top].all():  # a tip above a white band: the band join has vetted it
        return 0
    ys = np.arange(int(SIDE_FIT[0] * h), int(SIDE_FIT[1] * h))
    ys = ys[any_row[ys]]
    if len(ys) < 6:
        return 0
    # Least-squares lines x = a + b y through the left and the right edges.
    yc = ys - ys.mean()
    den = float(yc @ yc)
    y = np.arange(top) - ys.mean()
    tol = max(2.0, APEX_TOL * w)
    a_lo, b_lo = first[ys].mean(), (yc @ first[ys]) / den
    a_hi, b_hi = last[ys].mean(), (yc @ last[ys]) / den
    # Only straight sides that close in upward are a cone's (not a blob flooded into the
    # floor, or a cone hidden behind something).
    bent = max(np.abs(first[ys] - a_lo - b_lo * yc).mean(),
               np.abs(last[ys] - a_hi - b_hi * yc).mean())
    if b_lo > 0 or b_hi < 0 or bent > max(1.0, APEX_BENT * w):
        return 0
    lo = np.floor(a_lo + y * b_lo - tol)[:, None]
    hi = np.ceil(a_hi + y * b_hi + tol)[:, None]
    x = np.arange(w)[None, :]
    inside = cols[:top] & (x >= lo) & (x <= hi)
    n_in = inside.sum(axis=1)
    n_all = cols[:top].sum(axis=1)
    # The cone's own row is solid: a glare spot or a yellowed, sunlit apex only makes holes.
    span = np.where(n_in > 0, w - inside[:, ::-1].argmax(axis=1) - inside.argmax(axis=1), 0)
    wedge = np.maximum(3, hi[:, 0] - lo[:, 0] + 1)
    cone = (n_all == 0) | (span >= APEX_FILL * wedge) | (n_in >= n_all - n_in)
    return int(cone.argmax()) if cone.any() else 0


def _neck(mask: np.ndarray) -> int:
    """Rows to drop from the top of a cone's mask when an orange object touches its apex.

    A cone is narrowest at its apex and widens downward; a white band only removes rows (the
    tip above it is narrower than the section below). When, in the upper ``NECK_SPAN`` of the
    mask, some row is narrower than everything above it and what lies above is clearly wider
    than the cone just below that row (a cabinet or box behind the tip), cut there.
    """
    h = mask.shape[0]
    if h < 8:
        return 0
    cols = mask > 0
    any_row = cols.any(axis=1)
    first = np.where(any_row, cols.argmax(axis=1), 0)
    last = np.where(any_row, cols.shape[1] - 1 - cols[:, ::-1].argmax(axis=1), -1)
    width = np.where(any_row, last - first + 1, 0)
    span = max(2, int(NECK_SPAN * h))
    neck = 1 + int(np.argmin(width[1:span]))
    above = int(width[:neck].max())
    k = max(2, h // 10)
    below = float(np.median(width[neck + 1:neck + 1 + k])) if neck + 1 < h else 0.0
    if below > 0 and above > NECK_WIDER * below + 2:
        return neck
    return 0
