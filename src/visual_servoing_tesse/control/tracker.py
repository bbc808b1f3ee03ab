"""Keep the cone when it leaves the view: a world-frame estimate fed by measurements + odometry.

The cone does not move, so its position in the odometry frame is a constant that
every measurement (taken in base_link_gt at some car pose) observes. A Kalman
filter on that constant averages the measurements with range-dependent noise
(near ones are trusted more), a small process noise lets it follow odometry
drift, and a gate rejects outliers, re-initialising after ``reset_after``
consecutive rejections (the cone was moved, or the first fix was wrong).
``relative(pose)`` re-expresses the estimate in the car's current frame, so the
control law keeps a target up close, where the hood hides the cone, and between
images.
"""
from __future__ import annotations

import bisect
import math
from typing import List, Optional, Tuple

import numpy as np

from ..geometry.pose import Pose2D
from .params import TrackerParams


class OdometryHistory:
    """Recent (time, pose) samples, to look the pose up at a measurement's (earlier) time."""

    def __init__(self, span: float = 2.0):
        self.span = span
        self._t: List[float] = []
        self._p: List[Pose2D] = []

    def add(self, t: float, pose: Pose2D) -> None:
        if self._t and t < self._t[-1]:      # time went backwards (sim restart): start over
            self._t, self._p = [], []
        self._t.append(t)
        self._p.append(pose)
        cut = bisect.bisect_left(self._t, t - self.span)
        if cut > 0:
            del self._t[:cut], self._p[:cut]

    def latest(self) -> Optional[Tuple[float, Pose2D]]:
        return (self._t[-1], self._p[-1]) if self._t else None

    def oldest(self) -> Optional[float]:
        """The earliest time the history covers (None when empty)."""
        return self._t[0] if self._t else None

    def at(self, t: float) -> Optional[Pose2D]:
        """Pose interpolated at t (clamped to the stored span); None when empty."""
        if not self._t:
            return None
        i = bisect.bisect_left(self._t, t)
        if i <= 0:
            return self._p[0]
        if i >= len(self._t):
            return self._p[-1]
        t0, t1 = self._t[i - 1], self._t[i]
        a = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        p0, p1 = self._p[i - 1], self._p[i]
        dyaw = math.atan2(math.sin(p1.yaw - p0.yaw), math.cos(p1.yaw - p0.yaw))
        return Pose2D(p0.x + a * (p1.x - p0.x), p0.y + a * (p1.y - p0.y), p0.yaw + a * dyaw)


class ConeTracker:
    """Kalman estimate of a static point in the world frame."""

    def __init__(self, params: TrackerParams):
        self.params = params
        self.inits = 0          # how many tracks were started (a re-init starts a new one)
        self.reset()

    def reset(self) -> None:
        self.mean: Optional[np.ndarray] = None
        self.cov = np.eye(2)
        self.last_time: Optional[float] = None      # of the last accepted measurement
        self._filter_time: Optional[float] = None
        self.rejects = 0
        self.count = 0

    @property
    def has_estimate(self) -> bool:
        return self.mean is not None

    def measurement_cov(self, px: float, py: float, pose: Pose2D) -> np.ndarray:
        """World-frame covariance of a measurement at (px, py) in the car frame."""
        p = self.params
        r = math.hypot(px, py)
        s_r = p.sigma_range + p.sigma_range_per_m2 * r * r
        s_t = max(r, 0.1) * p.sigma_bearing
        bearing = pose.yaw + math.atan2(py, px)
        c, s = math.cos(bearing), math.sin(bearing)
        rot = np.array([[c, -s], [s, c]])
        return rot @ np.diag([s_r * s_r, s_t * s_t]) @ rot.T

    def update(self, t: float, pose: Pose2D, px: float, py: float) -> bool:
        """Fuse a measurement (px, py) in base_link_gt taken at ``pose``; False if rejected."""
        if not (math.isfinite(px) and math.isfinite(py)):
            return False
        z = np.array(pose.point_to_world(px, py))
        r_cov = self.measurement_cov(px, py, pose)
        if self.mean is None:
            self._init(t, z, r_cov)
            return True
        if not np.all(np.isfinite(z)):
            return False
        self._predict(t)
        s_cov = self.cov + r_cov
        innov = z - self.mean
        try:
            s_inv = np.linalg.inv(s_cov)
        except np.linalg.LinAlgError:
            return False      # a degenerate covariance (absurd input): drop, keep the estimate
        d2 = float(innov @ s_inv @ innov)
        if not math.isfinite(d2) or d2 > self.params.gate_sigma ** 2:
            self.rejects += 1
            if self.rejects >= self.params.reset_after:
                self._init(t, z, r_cov)
                return True
            return False
        gain = self.cov @ s_inv
        self.mean = self.mean + gain @ innov
        self.cov = (np.eye(2) - gain) @ self.cov
        self.cov = 0.5 * (self.cov + self.cov.T)
        self.rejects = 0
        self.last_time = t
        self.count += 1
        return True

    def _init(self, t: float, z: np.ndarray, r_cov: np.ndarray) -> None:
        self.inits += 1
        self.mean, self.cov = z, r_cov
        self.last_time = self._filter_time = t
        self.rejects = 0
        self.count = 1

    def _predict(self, t: float) -> None:
        if self._filter_time is not None and t > self._filter_time:
            self.cov = self.cov + np.eye(2) * self.params.process_noise * (t - self._filter_time)
        self._filter_time = t if self._filter_time is None else max(t, self._filter_time)

    def lost(self, t: float) -> bool:
        """No estimate, or none refreshed within lost_timeout."""
        if self.mean is None:
            return True
        return self.last_time is not None and t - self.last_time > self.params.lost_timeout

    def world(self) -> Optional[Tuple[float, float]]:
        return None if self.mean is None else (float(self.mean[0]), float(self.mean[1]))

    def relative(self, pose: Pose2D) -> Optional[Tuple[float, float]]:
        """The estimate in the car frame at ``pose``; None without an estimate."""
        if self.mean is None:
            return None
        return pose.point_to_base(float(self.mean[0]), float(self.mean[1]))
