"""sensor_msgs/Image <-> numpy, by encoding. The one boundary that touches raw image bytes.

No cv_bridge (it is built against Debian's numpy/OpenCV and clashes with PyPI's).
Handles rgb8, bgr8, rgba8, bgra8 and mono8, with row padding (``step``).

``image_problem`` says what is wrong with an Image's layout (encoding, size, step,
data length) without converting it; ``serialized_image_problem`` does the same on
the wire bytes of a message received as ``rospy.AnyMsg`` (a node that only watches
the camera's liveness need not deserialise a megabyte per frame).

``numpy_to_compressed`` / ``compressed_to_numpy``: sensor_msgs/CompressedImage (JPEG) <->
an RGB array, for the perception nodes' preview that the dashboard shows (preview.py).
"""
from __future__ import annotations

import struct
from typing import Optional, Tuple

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
    """An Image message cannot be converted: unknown encoding, bad size, step or data length.

    ``kind`` is one of ``PROBLEM_KINDS`` (or "other"): a node can throttle its warnings
    per kind, so one kind of garbage does not hide another in the log.
    """

    def __init__(self, message: str, kind: str = "other"):
        super().__init__(message)
        self.kind = kind


#: What can be wrong with an Image's layout.
PROBLEM_KINDS = ("encoding", "size", "step", "data")


def _problem(height: int, width: int, step: int, encoding: str,
             data_len: int) -> Optional[Tuple[str, str]]:
    """(kind, reason) when an Image with this layout cannot be converted, else None."""
    if encoding not in ENCODINGS:
        return "encoding", (f"unsupported image encoding {encoding[:40]!r}; "
                            f"supported: {', '.join(ENCODINGS)}")
    channels, _ = ENCODINGS[encoding]
    if height <= 0 or width <= 0:
        return "size", f"image has zero size ({width}x{height})"
    row_bytes = width * channels
    if step < row_bytes:
        return "step", (f"image step {step} is smaller than width*channels = {row_bytes} "
                        f"({encoding})")
    if data_len < step * height:
        return "data", (f"image data has {data_len} bytes, expected step*height = "
                        f"{step * height} ({width}x{height} {encoding})")
    return None


def image_problem(height: int, width: int, step: int, encoding: str,
                  data_len: int) -> Optional[str]:
    """Why an Image with this layout cannot be converted, or None when it can."""
    problem = _problem(height, width, step, encoding, data_len)
    return None if problem is None else problem[1]


_U32 = struct.Struct("<I")


def serialized_stamp(buff: bytes) -> Optional[float]:
    """[s] the header stamp of a serialised stamped message (an Image's wire bytes:
    seq, stamp secs, nsecs first), None when truncated or zero. Never copies the pixels."""
    try:
        _seq, secs, nsecs = struct.unpack_from("<3I", buff, 0)
    except struct.error:
        return None
    return None if secs == 0 and nsecs == 0 else secs + nsecs * 1e-9


def serialized_image_problem(buff: bytes) -> Optional[str]:
    """``image_problem`` of a serialised sensor_msgs/Image (its wire bytes), or None when fine.

    Reads only the fields before ``data`` (header, height, width, encoding,
    is_bigendian, step) and ``data``'s length prefix; never copies the pixels.
    """
    try:
        off = 12                                          # header: seq, stamp secs, nsecs
        (n,) = _U32.unpack_from(buff, off)                # header.frame_id
        off += 4 + n
        height, width = struct.unpack_from("<II", buff, off)
        off += 8
        (n,) = _U32.unpack_from(buff, off)                # encoding
        encoding = bytes(buff[off + 4:off + 4 + n]).decode("utf-8", "replace")
        off += 4 + n + 1                                  # + is_bigendian
        (step,) = _U32.unpack_from(buff, off)
        (data_len,) = _U32.unpack_from(buff, off + 4)
    except struct.error:
        return f"truncated Image message ({len(buff)} bytes)"
    available = len(buff) - (off + 8)
    if data_len > available:
        return f"Image message says {data_len} data bytes, carries {available}"
    return image_problem(height, width, step, encoding, data_len)


def image_to_numpy(msg, desired: Optional[str] = None) -> np.ndarray:
    """Image message -> (H, W, C) uint8 array (H, W for mono8).

    ``desired`` ('rgb8', 'bgr8', 'mono8', ...) converts the channel order; None keeps
    the message's own encoding. The result never aliases the message's buffer.
    ImageConversionError (with ``image_problem``'s reason) when it cannot be converted.
    """
    enc = msg.encoding
    height, width, step = int(msg.height), int(msg.width), int(msg.step)
    data = msg.data
    if isinstance(data, (list, tuple)):
        data = bytes(data)
    problem = _problem(height, width, step, enc, len(data))
    if problem is not None:
        raise ImageConversionError(problem[1], kind=problem[0])
    channels, _ = ENCODINGS[enc]
    row_bytes = width * channels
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


#: CompressedImage.format of the JPEGs made here (image_transport's compressed plugin
#: writes "<source encoding>; jpeg compressed <coded encoding>")
JPEG_FORMAT = "rgb8; jpeg compressed bgr8"


def numpy_to_compressed(rgb: np.ndarray, header=None, quality: int = 70, msg=None):
    """(H, W, 3) uint8 RGB array -> sensor_msgs/CompressedImage holding a JPEG."""
    from ..preview import encode_jpeg
    if msg is None:
        from sensor_msgs.msg import CompressedImage  # lazily: the core stays ROS-free
        msg = CompressedImage()
    arr = np.asarray(rgb)
    if arr.dtype != np.uint8 or arr.ndim != 3 or arr.shape[2] != 3 or arr.size == 0:
        raise ImageConversionError(f"a JPEG needs an (H, W, 3) uint8 RGB array, got "
                                   f"{arr.dtype} {arr.shape}")
    try:
        data = encode_jpeg(arr, quality)
    except Exception as exc:     # ValueError, or cv2.error on an odd array
        raise ImageConversionError(f"JPEG encoding failed: {exc}") from None
    if header is not None:
        msg.header = header
    msg.format = JPEG_FORMAT
    msg.data = data
    return msg


def compressed_to_numpy(msg) -> np.ndarray:
    """sensor_msgs/CompressedImage (JPEG or PNG, color or mono) -> (H, W, 3) uint8 RGB."""
    import cv2
    fmt = (msg.format or "").lower()
    if "jpeg" not in fmt and "jpg" not in fmt and "png" not in fmt:
        raise ImageConversionError(f"unsupported CompressedImage format {msg.format!r} "
                                   f"(jpeg or png)")
    data = np.frombuffer(bytes(msg.data), dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        raise ImageConversionError(f"CompressedImage ({msg.format}, {data.size} bytes) "
                                   f"does not decode")
    # imdecode gives BGR; a coded rgb8 (the format's last word) would already be RGB
    coded = fmt.rsplit(" ", 1)[-1] if "compressed" in fmt else "bgr8"
    return image if coded == "rgb8" else cv2.cvtColor(image, cv2.COLOR_BGR2RGB)
