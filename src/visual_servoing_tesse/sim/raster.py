"""Scanline fill of convex polygons as a GPU rasterises: a pixel is inside iff its centre is.

Pixel (u, v) has its centre at integer (u, v). OpenCV's polygon fill also paints the
pixels an edge only touches, half a pixel too wide on every side, so the runs of each
row are computed exactly (``row_spans``) and handed to ``cv2.fillConvexPoly`` as a
staircase of integer vertices it draws without adding a pixel (``span_fills``);
``fill_convex`` does both for one polygon; on the points ``grow_by_pixel`` returns it
fills every pixel the polygon touches (``inclusive`` edges). ``face_witnesses`` prepares
a convex solid's edges for finding its projected outline (``Renderer._front_fills``).
"""
from __future__ import annotations

import math

import cv2
import numpy as np

#: [px] a pixel centre this close outside a solid's edge still counts as inside, so the
#: shared edge of two touching solids leaves no unlabelled seam in floating point.
CENTRE_EPS = 1e-7


def fill_convex(labels: np.ndarray, uv: np.ndarray, label: int) -> None:
    """Label the pixels of ``labels`` whose centres lie inside the convex hull of the
    points ``uv`` (N, 2) [px] (pixel (u, v) has its centre at integer (u, v))."""
    # cv2 takes float32 for the hull's vertex indices; the edges use the float64 points.
    hull = cv2.convexHull(np.asarray(uv, np.float32), returnPoints=False)
    if hull is None or len(hull) < 3:
        return
    poly = np.asarray(uv, dtype=float)[hull.ravel()]
    nxt = np.roll(poly, -1, axis=0)
    top_u, top_v, bottom_v, slope = downward_edges(poly[:, 0], poly[:, 1], nxt[:, 0], nxt[:, 1])
    r0 = max(math.ceil(top_v.min() - CENTRE_EPS), 0)
    r1 = min(math.floor(bottom_v.max() + CENTRE_EPS), labels.shape[0] - 1)
    if r0 > r1:
        return
    rows = np.arange(r0, r1 + 1)
    lo, hi = row_spans(rows, top_u, top_v, bottom_v, slope)
    fill = span_fills(rows, lo, hi, [len(rows)], labels.shape[1])[0]
    if fill is not None:
        paint(labels, fill, label)


#: [px] the corners of a pixel's square around its centre
PIXEL_CORNERS = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])


def grow_by_pixel(uv: np.ndarray) -> np.ndarray:
    """(4N, 2) points whose convex hull is that of ``uv`` (N, 2) grown by a pixel's square
    (the Minkowski sum): a pixel's centre lies in it iff the pixel's square touches the
    hull of ``uv``, so ``fill_convex`` on these points fills every pixel the polygon touches."""
    return (np.asarray(uv, dtype=float)[:, None, :] + PIXEL_CORNERS[None]).reshape(-1, 2)


def paint(labels: np.ndarray, fill, label: int) -> None:
    """Draw one ``span_fills`` item with ``label``."""
    if isinstance(fill, np.ndarray):
        cv2.fillConvexPoly(labels, fill, int(label), cv2.LINE_8, 0)
        return
    r0, lo, hi = fill
    c0, c1 = int(lo.min()), int(hi.max())
    if c0 <= c1:
        c = np.arange(c0, c1 + 1, dtype=np.int32)
        np.copyto(labels[r0:r0 + len(lo), c0:c1 + 1], label, where=(c >= lo) & (c <= hi))


def face_witnesses(vertices: np.ndarray, edges: np.ndarray) -> np.ndarray:
    """(E, 2) vertex indices: for each edge of a convex polyhedron, a vertex off the edge on
    each of the two faces that meet there (the same vertex twice for a planar polygon)."""
    p = np.asarray(vertices, dtype=float)
    e = np.asarray(edges, dtype=np.intp)
    tol = 1e-9 * max(float(np.ptp(p, axis=0).max()), 1e-9)     # [m]
    a = p[e[:, 0]]
    rel = p[None, :, :] - a[:, None, :]                          # (E, K, 3) from each edge
    # The plane through edge and candidate vertex k: normal (E, K, 3), and every vertex's
    # distance to it (E, K, K). A face's plane has all the vertices on one side.
    n = np.cross((p[e[:, 1]] - a)[:, None, :], rel)
    n_len = np.linalg.norm(n, axis=2)
    off = n_len > tol * np.linalg.norm(p[e[:, 1]] - a, axis=1)[:, None]
    dist = (n @ rel.transpose(0, 2, 1)) / np.where(off, n_len, 1.0)[:, :, None]
    face = off & ((dist >= -tol).all(axis=2) | (dist <= tol).all(axis=2))
    first = np.argmax(face, axis=1)
    rows = np.arange(len(e))
    other = face & (np.abs(dist[rows, first]) > tol)             # not on the first face
    second = np.where(other.any(axis=1), np.argmax(other, axis=1), first)
    return np.stack([first, second], axis=1)


def downward_edges(ua, va, ub, vb):
    """Edges (ua, va)-(ub, vb) as (top u, top v, bottom v, slope du/dv; 0 when level)."""
    down = va <= vb
    top_u = np.where(down, ua, ub)
    top_v = np.minimum(va, vb)
    bottom_v = np.maximum(va, vb)
    dv = bottom_v - top_v
    with np.errstate(divide="ignore", invalid="ignore"):
        slope = np.where(dv > 0, (np.where(down, ub, ua) - top_u) / dv, 0.0)
    return top_u, top_v, bottom_v, slope


def row_spans(rows, top_u, top_v, bottom_v, slope, eps: float = CENTRE_EPS):
    """Runs [lo, hi] of the columns whose pixel centres lie inside a polygon, per row.

    ``rows`` (N,) are pixel rows; the polygon's edges (E,) are given by ``downward_edges``. A
    row's run spans its leftmost to its rightmost edge crossing, rounded inward to pixel
    centres (with ``eps`` [px] of slack outward). lo > hi (maybe infinite): an empty row.
    """
    r = np.asarray(rows, dtype=float)[:, None]
    d = r - top_v
    cross = (d >= -eps) & (r <= bottom_v + eps)
    at = top_u + d * slope
    lo = np.ceil(np.where(cross, at, np.inf).min(axis=1) - eps)
    hi = np.floor(np.where(cross, at, -np.inf).max(axis=1) + eps)
    return lo, hi


def span_fills(rows, lo, hi, counts, width: int) -> list:
    """Drawable forms of row-run outlines: one item per outline, ``counts`` rows each.

    ``rows`` (T,) are pixel rows inside the image, ``lo``/``hi`` (T,) their runs from
    ``row_spans``. Each item is None (no pixel centre inside), or a (K, 2) int32 polygon
    through pixel centres whose ``cv2.fillConvexPoly(img, poly, color, cv2.LINE_8, 0)``
    paints exactly the runs (a staircase: one vertex per run end, plus one per step, so
    each outline segment is a run along a row or a diagonal or vertical step of one pixel,
    and OpenCV's outline drawing adds nothing outside), or, when the runs do not chain
    (an empty row between full ones, or runs of consecutive rows that do not touch: a
    sliver), (first row, lo, hi) with (R, 1) int32 columns clipped to the image.
    """
    w = int(width)
    # Clipping both ends to a band around the image keeps each run's pixels in the image.
    lo = np.clip(lo, -w, 2 * w).astype(np.int32)
    hi = np.clip(hi, -w, 2 * w).astype(np.int32)
    rows = np.asarray(rows, dtype=np.int32)
    counts = np.asarray(counts, dtype=np.intp)
    first = np.cumsum(counts) - counts
    owner = np.repeat(first, counts)                  # each row's outline, by first row
    t = np.arange(len(rows))
    # Empty rows at an outline's ends (a pointed top or bottom between two pixel rows)
    # become copies of the nearest full row: repeated vertices draw nothing more.
    full = lo <= hi
    begin = np.minimum.reduceat(np.where(full, t, len(t)), first)
    end = np.maximum.reduceat(np.where(full, t, -1), first)
    src = np.clip(t, np.repeat(begin, counts), np.repeat(end, counts))
    lo, hi, rows = lo[src], hi[src], rows[src]
    nxt = np.minimum(t + 1, np.repeat(first + counts - 1, counts))   # next row, or itself
    lo_n, hi_n, rows_n = lo[nxt], hi[nxt], rows[nxt]
    linked = (lo <= hi) & (lo_n - 1 <= hi) & (lo - 1 <= hi_n)
    chains = np.logical_and.reduceat(linked, first)
    # Left chain down: the run's end, then the step to the next row's run end (on the row
    # the step lies in). The right chain likewise, laid out bottom-up after the left one.
    right = lo_n >= lo
    px = np.where(right, np.maximum(lo, lo_n - 1), np.maximum(lo_n, lo - 1))
    py = np.where(right, rows, rows_n)
    inward = hi_n <= hi
    qx = np.where(inward, np.minimum(hi, hi_n + 1), np.minimum(hi_n, hi + 1))
    qy = np.where(inward, rows, rows_n)
    pairs = np.empty((2 * len(rows), 4), np.int32)      # two vertices per entry
    pairs[owner + t] = np.stack([lo, rows, px, py], axis=1)
    pairs[3 * owner + 2 * np.repeat(counts, counts) - 1 - t] = np.stack([qx, qy, hi, rows], 1)
    verts = pairs.reshape(-1, 2)
    out = []
    for f, m, b, e, ok in zip(first.tolist(), counts.tolist(), begin.tolist(), end.tolist(),
                              chains.tolist()):
        if b > e:
            out.append(None)
        elif ok:
            out.append(verts[4 * f:4 * (f + m)])
        else:
            out.append((int(rows[b]), np.clip(lo[b:e + 1], 0, w)[:, None],
                        np.clip(hi[b:e + 1], -1, w - 1)[:, None]))
    return out
