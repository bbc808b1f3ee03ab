"""Plausibility before trust: which camera_info (K and image size) a node may use.

A camera_info that is finite and pinhole-shaped can still be wrong (a bridge bug, a
misconfigured second camera on the same topic): with fx three times too large a cone
10 m away reads 185 m, and a car that believes it drives on. ``CameraInfoGate``
accepts the first usable camera_info at once when it is plausible for a level pinhole
camera (square-ish pixels, principal point near the image centre), and after that
treats every different one as a *candidate*: held back (the accepted one stays in
use) and reported, until it has persisted for ``adopt_after`` seconds without the
accepted one reappearing (a real camera change), or until arriving images have the
candidate's size and not the accepted one's (a resolution change the images
confirm). It is then adopted, with a warning. ROS-free: the nodes feed it values.

``GateLog`` decides what a node logs of the verdicts: a camera_info that keeps jumping,
or two cameras on one topic whose images flip the adopted one back and forth, is one
warning per kind (unusable, implausible, jumped, changed) per ``period``, each saying
how many like it were not logged.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np

from ..throttle import KeyedThrottle, more_like_it
from .camera import CameraMount, PinholeCamera

#: relative change of an intrinsic that counts as "the same camera_info" (float noise)
SAME_TOLERANCE = 1e-6
#: fy/fx beyond [1/r, r] is not a plausible camera
MAX_ASPECT = 1.2
#: the principal point must lie within this fraction of the size from the image centre
MAX_CENTRE_OFFSET = 0.25


@dataclass(frozen=True)
class GateResult:
    """What ``offer`` decided: the camera to use (None: none yet), and what to log."""
    camera: Optional[PinholeCamera]
    adopted: bool = False           # a new camera was taken into use by this offer
    problem: Optional[str] = None   # why the offered one is not (yet) used: a warning
    kind: Optional[str] = None      # of the problem: "unusable" | "implausible" | "jumped"


def _key(k, width: int, height: int) -> Tuple:
    return (int(width), int(height), tuple(float(v) for v in np.asarray(k).ravel()))


def _describe(cam: PinholeCamera) -> str:
    k = cam.k
    return (f"{cam.width}x{cam.height} fx={k[0, 0]:.1f} fy={k[1, 1]:.1f} "
            f"cx={k[0, 2]:.1f} cy={k[1, 2]:.1f}")


def implausible(cam: PinholeCamera) -> Optional[str]:
    """Why ``cam`` cannot be a level pinhole camera of its image size, or None."""
    k = cam.k
    fx, fy, cx, cy = k[0, 0], k[1, 1], k[0, 2], k[1, 2]
    if not (1.0 / MAX_ASPECT <= fy / fx <= MAX_ASPECT):
        return f"fy/fx = {fy / fx:.2f} (pixels are not square)"
    if abs(cx - cam.width / 2) > MAX_CENTRE_OFFSET * cam.width or \
            abs(cy - cam.height / 2) > MAX_CENTRE_OFFSET * cam.height:
        return (f"principal point ({cx:.1f}, {cy:.1f}) far from the centre of the "
                f"{cam.width}x{cam.height} image")
    return None


class CameraInfoGate:
    """Decides which camera_info to trust; see the module's docstring."""

    def __init__(self, mount: CameraMount, adopt_after: float = 5.0):
        """``mount``: where the camera sits (the node's robot description), given to every
        camera the gate builds."""
        self.mount = mount
        self.adopt_after = adopt_after
        self.camera: Optional[PinholeCamera] = None
        self._key: Optional[Tuple] = None
        self._candidate: Optional[Tuple[Tuple, PinholeCamera, float]] = None  # key, cam, since

    def _same(self, key: Tuple, other: Optional[Tuple]) -> bool:
        if other is None or key[:2] != other[:2]:
            return False
        a, b = np.array(key[2]), np.array(other[2])
        return bool(np.all(np.abs(a - b) <= SAME_TOLERANCE * np.maximum(1.0, np.abs(b))))

    def _adopt(self, key: Tuple, cam: PinholeCamera) -> GateResult:
        self.camera, self._key, self._candidate = cam, key, None
        return GateResult(cam, adopted=True)

    def offer(self, k, width: int, height: int, now: float) -> GateResult:
        """A camera_info arrived at ``now`` [s]."""
        key = _key(k, width, height)
        if self._same(key, self._key):
            self._candidate = None         # the accepted one is back: the candidate did not last
            return GateResult(self.camera)
        try:
            cam = PinholeCamera(key[2], key[0], key[1], self.mount)
        except ValueError as exc:
            return GateResult(self.camera, problem=f"unusable camera_info ({width}x{height}): "
                                                   f"{exc}", kind="unusable")
        if self.camera is None and implausible(cam) is None:
            return self._adopt(key, cam)
        cand = self._candidate
        if cand is None or not self._same(key, cand[0]) or now < cand[2]:
            self._candidate = cand = (key, cam, now)
        held = now - cand[2]
        if held >= self.adopt_after:
            return self._adopt(key, cam)
        why = implausible(cam)
        against = ("no camera accepted yet" if self.camera is None
                   else f"the accepted one is {_describe(self.camera)}")
        return GateResult(self.camera, problem=(
            f"camera_info {_describe(cam)} held back ({why or 'it jumped'}; {against}): "
            f"adopted only if it persists {self.adopt_after:g} s ({held:.1f} s so far)"),
            kind="implausible" if why else "jumped")

    def corroborate(self, width: int, height: int) -> GateResult:
        """An image of this size arrived: adopt the candidate if only it has this size."""
        cand = self._candidate
        if cand is not None and cand[0][:2] == (width, height) and (
                self.camera is None or (self.camera.width, self.camera.height) != (width, height)):
            return self._adopt(cand[0], cand[1])
        return GateResult(self.camera)


class GateLog:
    """What a node logs of its gate's verdicts (see the module's docstring): ``problem``
    and ``changed`` give the line to log now, or None (throttled)."""

    def __init__(self, period: float = 5.0):
        self.throttle = KeyedThrottle(period)   # [s] per kind

    def problem(self, verdict: GateResult, now: float) -> Optional[str]:
        """The warning for a verdict's problem (None: no problem, or not due)."""
        if not verdict.problem:
            return None
        held = self.throttle.report(verdict.kind or "problem", now)
        return None if held is None else verdict.problem + more_like_it(held)

    def changed(self, what: str, now: float) -> Optional[str]:
        """The warning for a camera adopted in place of an earlier one (``what``: the
        node's description of it), or None when one was logged less than a period ago."""
        held = self.throttle.report("changed", now)
        return None if held is None else f"camera_info changed and persisted: {what}" + \
            more_like_it(held)
