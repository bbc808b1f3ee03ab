"""sensor_msgs/Image <-> numpy, by encoding. The one boundary that touches raw image bytes.

No cv_bridge (it is built against Debian's numpy/OpenCV and clashes with PyPI's).
Handles rgb8, bgr8, rgba8, bgra8 and mono8, with row padding (``step``).
"""
from __future__ import annotations

import numpy as np

#: encoding -> (channels, channel order)
ENCODINGS = {
    "rgb8": (3, "rgb"),
    "bgr8": (3, "bgr"),
    "rgba8": (4, "rgba"),
    "bgra8": (4, "bgra"),
    "mono8": (1, "mono"),
}


class ImageConversionError(ValueError):
    """An Image message cannot be converted: unknown encoding, bad size, step or data length."""


def image_to_numpy(msg, desired: str | None = None) -> np.ndarray:
    """Image message -> (H, W, C) uint8 array (H, W for mono8).

    ``desired`` ('rgb8', 'bgr8', 'mono8', ...) converts the channel order; None keeps
    the message's own encoding. The result never aliases the message's buffer.
    """
    enc = msg.encoding
    if enc not in ENCODINGS:
        raise ImageConversionError(
            f"unsupported image encoding {enc!r}; supported: {', '.join(ENCODINGS)}")
    channels, _ = ENCODINGS[enc]
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    if height <= 0 or width <= 0:
        raise ImageConversionError(f"image has zero size ({width}x{height})")
    row_bytes = width * channels
    if step < row_bytes:
        raise ImageConversionError(
            f"image step {step} is smaller than width*channels = {row_bytes} ({enc})")
    data = msg.data
    if isinstance(data, (list, tuple)):
        data = bytes(data)
    if len(data) < step * height:
        raise ImageConversionError(
            f"image data has {len(data)} bytes, expected step*height = {step * height}"
            f" ({width}x{height} {enc})")
    buf = np.frombuffer(data, dtype=np.uint8, count=step * height).reshape(height, step)
    arr = buf[:, :row_bytes].reshape(height, width, channels)
    arr = convert_channels(arr, enc, desired) if desired and desired != enc else arr.copy()
    return arr[:, :, 0] if arr.ndim == 3 and arr.shape[2] == 1 else arr


def convert_channels(arr: np.ndarray, src: str, dst: str) -> np.ndarray:
    """Reorder/convert channels between the supported encodings (returns a new array)."""
    if dst not in ENCODINGS:
        raise ImageConversionError(f"unsupported target encoding {dst!r}")
    if arr.ndim == 2:
        arr = arr[:, :, None]
    _, s_order = ENCODINGS[src]
    _, d_order = ENCODINGS[dst]
    if s_order == "mono":
        out = np.repeat(arr, 3, axis=2) if d_order != "mono" else arr.copy()
        if len(d_order) == 4:
            out = np.dstack([out, np.full(out.shape[:2], 255, np.uint8)])
        return out
    if d_order == "mono":
        idx = [s_order.index(c) for c in "rgb"]
        rgb = arr[:, :, idx].astype(np.float32)
        gray = rgb @ np.array([0.299, 0.587, 0.114], dtype=np.float32)
        return np.clip(np.rint(gray), 0, 255).astype(np.uint8)[:, :, None]
    cols = []
    for c in d_order:
        if c in s_order:
            cols.append(arr[:, :, s_order.index(c)])
        else:  # alpha requested from a 3-channel source
            cols.append(np.full(arr.shape[:2], 255, np.uint8))
    return np.ascontiguousarray(np.stack(cols, axis=2))


def numpy_to_image(arr: np.ndarray, encoding: str, header=None, msg=None):
    """(H, W, C) uint8 array already in ``encoding``'s channel order -> sensor_msgs/Image."""
    if msg is None:
        from sensor_msgs.msg import Image  # imported lazily: the core stays ROS-free
        msg = Image()
    if encoding not in ENCODINGS:
        raise ImageConversionError(f"unsupported image encoding {encoding!r}")
    channels, _ = ENCODINGS[encoding]
    arr = np.asarray(arr)
    if arr.dtype != np.uint8:
        raise ImageConversionError(f"image array must be uint8, got {arr.dtype}")
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[2] != channels or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ImageConversionError(
            f"array of shape {arr.shape} does not fit encoding {encoding} ({channels} channels)")
    if header is not None:
        msg.header = header
    msg.height, msg.width = int(arr.shape[0]), int(arr.shape[1])
    msg.encoding = encoding
    msg.is_bigendian = 0
    msg.step = msg.width * channels
    msg.data = np.ascontiguousarray(arr).tobytes()
    return msg
