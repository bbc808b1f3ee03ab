"""A lane's centre line on the ground as one circle or straight line (roads are built of both).

``fit_curve`` is Pratt's algebraic circle fit: the curve
``A (x^2 + y^2) + B x + C y + D = 0`` under ``B^2 + C^2 - 4 A D = 1``, a 4x4
generalised eigenproblem, so a straight line (A = 0) is just another solution and
no radius blows up on a straight road. A quadratic y = p(x) is no substitute: on a
25 m bend seen out to 20 m the parabola is off by metres. ``trimmed_fit`` repeats
the fit without points farther than ``trim`` from the curve.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

# Pratt's constraint matrix (on a = [A, B, C, D]) and its inverse.
_N = np.array([[0.0, 0.0, 0.0, -2.0], [0.0, 1.0, 0.0, 0.0],
               [0.0, 0.0, 1.0, 0.0], [-2.0, 0.0, 0.0, 0.0]])
_N_INV = np.linalg.inv(_N)


@dataclass(frozen=True)
class GroundCurve:
    """``A (x^2 + y^2) + B x + C y + D = 0`` [m], normalised so ``B^2 + C^2 - 4 A D = 1``."""
    a: float
    b: float
    c: float
    d: float

    @property
    def curvature(self) -> float:
        """|1 / radius| [1/m]; 0 for a straight line."""
        return abs(2.0 * self.a)

    def distance(self, x, y) -> np.ndarray:
        """Signed distance [m] of points to the curve (exact for circles and lines)."""
        x, y = np.asarray(x, float), np.asarray(y, float)
        p = self.a * (x * x + y * y) + self.b * x + self.c * y + self.d
        return 2.0 * p / (1.0 + np.sqrt(np.maximum(0.0, 1.0 + 4.0 * self.a * p)))

    def gradient(self, x: float, y: float) -> np.ndarray:
        """Normal direction (unit) at a point on the curve."""
        g = np.array([2.0 * self.a * x + self.b, 2.0 * self.a * y + self.c])
        return g / max(1e-12, float(np.hypot(*g)))

    def meet_range(self, radius: float, near_xy) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """Point of the curve at distance ``radius`` from the origin, ahead (x > 0), and the
        curve's forward unit tangent there; of two such points, the one nearer ``near_xy``.

        None when the curve does not reach that range ahead.
        """
        # On the range circle x^2 + y^2 = r^2 the curve becomes the line B x + C y = -(A r^2 + D).
        rhs = -(self.a * radius * radius + self.d)
        n = math.hypot(self.b, self.c)
        if n < 1e-12:
            return None
        dist = rhs / n               # that line's distance from the origin (signed)
        if abs(dist) > radius:
            return None
        normal = np.array([self.b, self.c]) / n
        foot = dist * normal
        half = math.sqrt(max(0.0, radius * radius - dist * dist))
        along = np.array([-normal[1], normal[0]])
        cands = [foot + half * along, foot - half * along]
        cands = [p for p in cands if p[0] > 0.0]
        if not cands:
            return None
        near = np.asarray(near_xy, float)
        point = min(cands, key=lambda p: float(np.hypot(*(p - near))))
        g = self.gradient(point[0], point[1])
        tangent = np.array([-g[1], g[0]])
        if tangent[0] < 0.0:
            tangent = -tangent
        return point, tangent


    def closest_to_origin(self) -> Tuple[np.ndarray, np.ndarray]:
        """The curve's point nearest the origin (base_link_gt) and the forward tangent there."""
        if abs(self.a) < 1e-12:
            point = -self.d * np.array([self.b, self.c]) / (self.b ** 2 + self.c ** 2)
        else:
            centre = np.array([-self.b, -self.c]) / (2.0 * self.a)
            radius = 1.0 / (2.0 * abs(self.a))
            dist = float(np.hypot(*centre))
            direction = -centre / dist if dist > 1e-12 else np.array([1.0, 0.0])
            point = centre + radius * direction
        g = self.gradient(point[0], point[1])
        tangent = np.array([-g[1], g[0]])
        return point, (-tangent if tangent[0] < 0.0 else tangent)


def fit_curve(x: np.ndarray, y: np.ndarray,
              w: Optional[np.ndarray] = None) -> Optional[GroundCurve]:
    """Pratt's circle fit of points (x, y) [m] (a line when straight), optionally weighted;
    None for < 3 points."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    if len(x) < 3:
        return None
    w = np.ones(len(x)) if w is None else np.asarray(w, float) / max(1e-12, float(np.sum(w)))
    w = w / w.sum()
    # Centre and scale for conditioning; undo afterwards.
    mx, my = float(w @ x), float(w @ y)
    s = max(1e-9, float(np.sqrt(w @ ((x - mx) ** 2 + (y - my) ** 2))))
    xs, ys = (x - mx) / s, (y - my) / s
    z = np.column_stack([xs * xs + ys * ys, xs, ys, np.ones(len(xs))])
    m = (z * w[:, None]).T @ z
    vals, vecs = np.linalg.eig(_N_INV @ m)
    vals, vecs = np.real(vals), np.real(vecs)
    best = None
    for i in np.argsort(vals):
        vec = vecs[:, i]
        norm = float(vec @ _N @ vec)
        if vals[i] >= -1e-12 and norm > 1e-12:
            best = vec / math.sqrt(norm)
            break
    if best is None:
        return None
    a, b, c, d = best
    # Undo the scaling (x' = (x - mx) / s) and the centring.
    a, b, c, d = a / (s * s), b / s, c / s, d
    d = d + a * (mx * mx + my * my) - b * mx - c * my
    b, c = b - 2.0 * a * mx, c - 2.0 * a * my
    norm = b * b + c * c - 4.0 * a * d
    if not norm > 0:
        return None
    k = 1.0 / math.sqrt(norm)
    return GroundCurve(a * k, b * k, c * k, d * k)


def trimmed_fit(x: np.ndarray, y: np.ndarray, trim: float, rounds: int = 3,
                max_curvature: float = math.inf,
                w: Optional[np.ndarray] = None) -> Optional[GroundCurve]:
    """``fit_curve`` repeated without points farther than ``trim`` [m] from the last fit.

    A fit curving more than ``max_curvature`` [1/m] (no road does) is replaced by the
    best straight line through the same points.
    """
    keep = np.ones(len(x), bool)
    curve = None
    for _ in range(rounds):
        if keep.sum() < 3:
            break
        fit = fit_curve(x[keep], y[keep], None if w is None else w[keep])
        if fit is None:
            break
        if fit.curvature > max_curvature:
            fit = fit_line(x[keep], y[keep], None if w is None else w[keep])
        curve = fit
        new_keep = np.abs(curve.distance(x, y)) <= trim
        if np.array_equal(new_keep, keep):
            break
        keep = new_keep
    return curve


def fit_line(x: np.ndarray, y: np.ndarray,
             w: Optional[np.ndarray] = None) -> Optional[GroundCurve]:
    """(Weighted) total-least-squares line as a GroundCurve (A = 0)."""
    pts = np.column_stack([x, y])
    if len(pts) < 2:
        return None
    w = np.ones(len(pts)) if w is None else np.asarray(w, float)
    mean = (w @ pts) / w.sum()
    _, _, vt = np.linalg.svd((pts - mean) * np.sqrt(w)[:, None])
    normal = vt[-1]
    return GroundCurve(0.0, float(normal[0]), float(normal[1]), float(-normal @ mean))
