"""Line following's own cross-track estimate: how far base_link_gt is from the lane line.

In ``mode: line_follow`` /parking_error holds the lookahead point's offsets (4-7 m ahead
on the line), not the car's distance to the line. The controller never sees the line
under the car (the camera's nearest visible ground is about 4.4 m ahead), but it has seen
that stretch before: each lookahead point, placed in the odometry frame when it arrives,
is a point of the line. ``SeenLane`` keeps those points as a polyline, and the car's
cross-track error is its signed distance to it (``signed_distance_to_polyline``), the
same convention as the simulator's ``/tesse_sim/ground_truth/cross_track_error``:
metres, positive when the car is left of the line.
"""
from __future__ import annotations

import math
from typing import List, Optional, Sequence, Tuple

Point = Tuple[float, float]


def signed_distance_to_polyline(points: Sequence[Point], x: float, y: float) -> Optional[float]:
    """Signed distance [m] of (x, y) to the polyline ``points`` (in driving order), positive
    left of it. Before the first or past the last point the end segment's line is used.
    None for fewer than two distinct points or non-finite input."""
    if not (math.isfinite(x) and math.isfinite(y)) or len(points) < 2:
        return None
    best: Optional[Tuple[float, float]] = None      # (distance, signed)
    last = len(points) - 2
    for i in range(last + 1):
        (ax, ay), (bx, by) = points[i], points[i + 1]
        dx, dy = bx - ax, by - ay
        length2 = dx * dx + dy * dy
        if length2 < 1e-12:
            continue
        u = ((x - ax) * dx + (y - ay) * dy) / length2
        # the end segments extend as lines: the car is usually behind the first point seen
        lo = -math.inf if i == 0 else 0.0
        hi = math.inf if i == last else 1.0
        u = min(max(u, lo), hi)
        px, py = ax + u * dx, ay + u * dy
        dist = math.hypot(x - px, y - py)
        side = dx * (y - ay) - dy * (x - ax)         # > 0: left of the segment's direction
        signed = math.copysign(dist, side) if dist > 0.0 else 0.0
        if best is None or dist < best[0]:
            best = (dist, signed)
    return None if best is None else best[1]


def past_first(points: Sequence[Point], x: float, y: float) -> bool:
    """Is (x, y) past the polyline's first point along its first segment? Before it the
    distance extends that segment back to the car, and the noise of the first points seen
    tilts it (tenths of a metre on the RGB camera)."""
    if len(points) < 2:
        return False
    (ax, ay), (bx, by) = points[0], points[1]
    return (x - ax) * (bx - ax) + (y - ay) * (by - ay) >= 0.0


class SeenLane:
    """The lane line as the lookahead points drew it (odometry frame), newest last."""

    def __init__(self, spacing: float = 0.25, length: float = 40.0):
        self.spacing = spacing          # [m] a new point closer than this to the last is skipped
        self.max_points = max(2, int(length / spacing))
        self.points: List[Point] = []
        self._last_t: Optional[float] = None

    def covers(self, pose) -> bool:
        """Has the car reached the stretch of line it has seen (``past_first``)?"""
        return pose is not None and past_first(self.points, pose.x, pose.y)

    def clear(self) -> None:
        self.points.clear()
        self._last_t = None

    def update(self, point: Optional[Tuple[float, float, float]], pose) -> Optional[float]:
        """Add ``point`` = (t, wx, wy), the latest lookahead point in the world (ignored when
        already added or None), and return the cross-track error of ``pose`` (a Pose2D or
        None), or None while it cannot be told."""
        if point is not None and point[0] != self._last_t:
            self._last_t, wx, wy = point
            near = bool(self.points) and math.hypot(wx - self.points[-1][0],
                                                    wy - self.points[-1][1]) < self.spacing
            if not near and math.isfinite(wx) and math.isfinite(wy):
                self.points.append((wx, wy))
                del self.points[:-self.max_points]
        if pose is None:
            return None
        return signed_distance_to_polyline(self.points, pose.x, pose.y)
