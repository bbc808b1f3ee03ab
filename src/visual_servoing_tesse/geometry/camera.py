"""Pinhole camera model and the base_link -> optical-frame extrinsic.

Frames: ``base_link_gt`` is x forward, y left, z up (REP 103), origin at the body
centre on the ground. The optical frame is x right, y down, z forward. Pixels are
(u, v) with u to the right and v down, origin at the top-left pixel's centre.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from visual_servoing_tesse.config import field

# Rotation taking base-frame axes to optical-frame axes (camera level, looking along +x).
R_BASE_TO_OPTICAL = np.array([[0.0, -1.0, 0.0],
                              [0.0, 0.0, -1.0],
                              [1.0, 0.0, 0.0]])


@dataclass(frozen=True)
class CameraMount:
    """Where the camera sits on the car, in base_link_gt [m]. Level, looking straight ahead.

    The robot's cameras are in params/robot.yaml (``robot.Robot.cameras``). The bounds
    (checked when read from params) keep it on a car: above the ground and within 10 m
    of the body centre.
    """
    x: float = field(lo=-10.0, hi=10.0, unit="m", doc="forward of the body centre")
    y: float = field(lo=-10.0, hi=10.0, unit="m", doc="to the left")
    z: float = field(lo=0.01, hi=10.0, unit="m", doc="above the ground")

    def __post_init__(self):
        if not all(math.isfinite(v) for v in (self.x, self.y, self.z)) or not self.z > 0.0:
            raise ValueError(f"camera mount ({self.x}, {self.y}, {self.z}) m must be finite "
                             "and above the ground (z > 0)")

    def extrinsic(self) -> np.ndarray:
        """3x4 [R|t] with p_optical = R p_base + t."""
        t = -R_BASE_TO_OPTICAL @ np.array([self.x, self.y, self.z])
        return np.hstack([R_BASE_TO_OPTICAL, t[:, None]])


def intrinsics_from_fov(width: int, height: int, vfov_rad: float) -> np.ndarray:
    """3x3 K for square pixels, the principal point at the image centre."""
    if width <= 0 or height <= 0 or not (0.0 < vfov_rad < math.pi):
        raise ValueError(f"bad camera size {width}x{height} or vertical FOV {vfov_rad} rad")
    f = (height / 2.0) / math.tan(vfov_rad / 2.0)
    return np.array([[f, 0.0, (width - 1) / 2.0],
                     [0.0, f, (height - 1) / 2.0],
                     [0.0, 0.0, 1.0]])


def validate_k(k) -> np.ndarray:
    """K as a 3x3 float array; ValueError when it is not a usable pinhole matrix.

    Usable: 9 finite numbers, fx, fy > 0, no vertical skew and a bottom row (0, 0, 1)
    (the horizon row is then cy, which the perception relies on).
    """
    try:
        k = np.asarray(k, dtype=float).reshape(3, 3)
    except (TypeError, ValueError):
        raise ValueError(f"camera matrix K must be 9 numbers, got {k!r}") from None
    if (not np.all(np.isfinite(k)) or not (k[0, 0] > 0 and k[1, 1] > 0)
            or abs(k[2, 2] - 1.0) > 1e-6 or np.any(np.abs(k[[1, 2, 2], [0, 0, 1]]) > 1e-9)):
        raise ValueError(f"camera matrix K is not a valid pinhole matrix: {k.ravel().tolist()}")
    return k


@dataclass
class PinholeCamera:
    """K plus mount: projects base-frame points to pixels and back-projects pixels to rays.

    The mount is the caller's (a robot description's camera, ``robot.Robot.camera``)."""
    k: np.ndarray
    width: int
    height: int
    mount: CameraMount

    def __post_init__(self):
        if not (int(self.width) > 0 and int(self.height) > 0):
            raise ValueError(f"camera size {self.width}x{self.height} must be positive")
        self.width, self.height = int(self.width), int(self.height)
        self.k = validate_k(self.k)
        self.k_inv = np.linalg.inv(self.k)
        self.extrinsic = self.mount.extrinsic()
        self.rotation = self.extrinsic[:, :3]
        self.center_base = np.array([self.mount.x, self.mount.y, self.mount.z])

    @classmethod
    def from_fov(cls, width: int, height: int, vfov_rad: float,
                 mount: CameraMount) -> PinholeCamera:
        """K from the vertical FOV, at ``mount``."""
        return cls(intrinsics_from_fov(width, height, vfov_rad), width, height, mount)

    def project(self, points_base) -> np.ndarray:
        """(N,3) base-frame points -> (N,2) pixels. Points behind the camera give NaN."""
        p = np.atleast_2d(np.asarray(points_base, dtype=float))
        cam = p @ self.rotation.T + self.extrinsic[:, 3]
        uvw = cam @ self.k.T
        with np.errstate(divide="ignore", invalid="ignore"):
            uv = uvw[:, :2] / uvw[:, 2:3]
        uv[cam[:, 2] <= 1e-9] = np.nan
        return uv

    def rays_base(self, pixels) -> np.ndarray:
        """(N,2) pixels -> (N,3) ray directions in base_link (not normalised; x = depth)."""
        uv = np.atleast_2d(np.asarray(pixels, dtype=float))
        homog = np.hstack([uv, np.ones((len(uv), 1))])
        return (homog @ self.k_inv.T) @ self.rotation   # R^T applied to each optical ray

    def intersect_plane(self, pixels, height: float = 0.0) -> np.ndarray:
        """(N,2) pixels -> (N,3) base-frame points where their rays meet the plane z = height.

        Rows whose ray does not go toward the plane (at or above the horizon for the
        ground) are NaN.
        """
        rays = self.rays_base(pixels)
        dz = rays[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            s = (height - self.center_base[2]) / dz
            pts = self.center_base + s[:, None] * rays
        pts[~(s > 0)] = np.nan
        return pts

    def horizon_v(self) -> float:
        """Image row of the horizon (rays parallel to the ground), for a level camera."""
        return float(self.k[1, 2])
