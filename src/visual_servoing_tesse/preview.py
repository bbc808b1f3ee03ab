"""A small, throttled copy of a perception node's camera frame: the dashboard's live view.

Why the perception node makes it: a second subscriber of the raw camera topic (1 MB per
720x480 frame, 20 a second) makes the camera's publisher copy every frame once more and a
second process receive it, at the very moment the detector's copy is on its way; on a
2-core machine that alone delays the detector by most of a millisecond. The node already
holds the decoded frame, so while (and only while) somebody subscribes its preview topic it
shrinks every frame that is due to ``scale`` (area averaging) and sends it as a JPEG
(``sensor_msgs/CompressedImage``, image_transport's ``<topic>/compressed`` convention), at
most ``rate`` a second by the images' stamps, *after* it published the frame's detection.
No subscriber: one connection count per frame, nothing else.
"""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from .config import field


@dataclass
class PreviewParams:
    rate: float = field(10.0, lo=0.5, hi=30.0, unit="Hz",
                        doc="at most this many previews a second (by the images' stamps)")
    scale: float = field(0.5, lo=0.1, hi=1.0, unit="",
                         doc="of the camera's width and height")
    quality: int = field(70, lo=10, hi=100, unit="", doc="JPEG quality")


def shrink(rgb: np.ndarray, scale: float) -> np.ndarray:
    """The image resized by ``scale`` (<= 1; area averaging, so thin edges stay visible)."""
    if scale >= 1.0:
        return rgb
    h, w = rgb.shape[:2]
    size = (max(1, int(round(w * scale))), max(1, int(round(h * scale))))
    return cv2.resize(rgb, size, interpolation=cv2.INTER_AREA)


def encode_jpeg(rgb: np.ndarray, quality: int = 70) -> bytes:
    """An (H, W, 3) uint8 RGB image as JPEG bytes."""
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR),
                           [int(cv2.IMWRITE_JPEG_QUALITY), int(quality)])
    if not ok:
        raise ValueError("JPEG encoding failed")
    return buf.tobytes()


class PreviewThrottle:
    """Which frames are due: the first, then one per ``1 / rate`` seconds of stamp time,
    keeping the schedule's phase on a steady camera; after a gap, or a stamp that jumps
    back (a restarted simulator), it starts over at that frame."""

    def __init__(self, rate: float):
        self.period = 1.0 / rate
        self.next_due = None

    def due(self, stamp: float) -> bool:
        t = stamp + 1e-3 * self.period      # a stamp a rounding error early counts as due
        nd = self.next_due
        if nd is not None and nd - 2.0 * self.period <= t < nd:
            return False
        on_schedule = nd is not None and nd <= t < nd + self.period
        self.next_due = (nd if on_schedule else stamp) + self.period
        return True
