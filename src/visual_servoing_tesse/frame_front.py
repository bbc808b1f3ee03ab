"""The per-frame front end of the perception nodes (cone_detector, line_finder).

One camera image goes: convert (``ros.image.image_to_numpy``, to rgb8) -> channel-order
check (``vision.channel_order``, when the node has one) -> size check against camera_info
(a different size is first offered to the camera_info gate, ``corroborate``) -> the node's
pipeline -> its results -> the heartbeat. Every problem drops the frame (no heartbeat)
with one throttled warning per kind; nothing raises out of ``frame``. ROS-free: the node
passes the message, its clock, a warning function and a heartbeat function.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Optional, Protocol, Tuple

import numpy as np

from .ros.image import ImageConversionError, image_to_numpy
from .throttle import KeyedThrottle
from .vision.channel_order import ChannelOrderWatch

Size = Tuple[int, int]     # (width, height) [px]


class FrameStage(Protocol):
    """What a perception node plugs into the front end."""

    def current(self) -> Tuple[Any, Optional[Size]]:
        """The pipeline to run and the image size camera_info says (None: any size)."""

    def run(self, pipeline: Any, image: np.ndarray) -> Any:
        """The pipeline's result for one RGB image (None: nothing found)."""

    def failed(self, size: Size, exc: Exception) -> str:
        """The warning (without the node's name) when ``run`` raised."""

    def publish(self, result: Any, header: Any) -> None:
        """Publish a result (called for None too: the node decides what None sends)."""


@dataclass
class Frame:
    """One frame that went through: the RGB image, the pipeline that ran and its result."""
    image: np.ndarray
    pipeline: Any
    result: Any


class FrameFront:
    """convert -> channel order -> size -> pipeline -> heartbeat for one node's camera."""

    def __init__(self, name: str, image_topic: str, camera_info_topic: str,
                 order: Optional[ChannelOrderWatch], warn: Callable[[str], None],
                 heartbeat: Callable[[Any], None], corroborate: Callable[[int, int], None],
                 period: float = 2.0):
        self.name = name                        # the node's name, the warnings' prefix
        self.image_topic = image_topic
        self.camera_info_topic = camera_info_topic
        self.order = order
        self.warn = warn
        self.heartbeat = heartbeat              # called with the image's header
        self.corroborate = corroborate          # (width, height) of an unexpected image
        self.throttle = KeyedThrottle(period)   # [s] one warning per kind per period
        self.found_last: Optional[bool] = None  # did the last frame's pipeline find something

    def _warn(self, kind, now: float, text: str) -> None:
        if self.throttle.due(kind, now):
            self.warn(f"{self.name}: {text}")

    def frame(self, msg, now: float, stage: FrameStage) -> Optional[Frame]:
        """Run one sensor_msgs/Image through; the Frame, or None when it was dropped."""
        try:
            image = image_to_numpy(msg, desired="rgb8")
        except ImageConversionError as exc:
            self._warn(("convert", exc.kind), now,
                       f"dropping image on {self.image_topic}: {exc}")
            return None
        if self.order is not None:    # RGB or BGR data? checked against the palette
            image, note = self.order.apply(image, self.found_last, msg.encoding,
                                           self.image_topic)
            if note:
                self.warn(f"{self.name}: {note}")
        size = (image.shape[1], image.shape[0])
        pipeline, expected = stage.current()
        if expected is not None and size != expected:
            self.corroborate(*size)
            pipeline, expected = stage.current()
        if expected is not None and size != expected:
            self._warn("size", now, f"dropping {size[0]}x{size[1]} image: camera_info on "
                       f"{self.camera_info_topic} says {expected[0]}x{expected[1]}")
            return None
        try:
            result = stage.run(pipeline, image)
        except Exception as exc:   # noqa: BLE001 - a bad frame must not kill the node
            self._warn("run", now, stage.failed(size, exc))
            return None
        self.found_last = result is not None
        stage.publish(result, msg.header)
        self.heartbeat(msg.header)
        return Frame(image, pipeline, result)
