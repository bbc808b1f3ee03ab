"""Readiness checks of a TESSE setup, ROS-free: the judgements ``scripts/check_tesse.py`` prints.

The script collects messages (images, camera_info, odometry, stamps, tf, the drive
topic's subscribers) and hands arrays and numbers to the functions here; each returns
a ``Check``: status ``ok`` / ``warning`` / ``problem``, one line of what was found, and
for anything but ok what to do about it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, List, Optional, Sequence, Tuple

import numpy as np

OK, WARNING, PROBLEM = "ok", "warning", "problem"
STATUSES = (OK, WARNING, PROBLEM)


@dataclass(frozen=True)
class Check:
    status: str          # ok | warning | problem
    name: str            # short name of what was checked ("seg image", "skew", ...)
    message: str         # what was found
    fix: str = ""        # what to do (empty for ok)

    def __post_init__(self):
        if self.status not in STATUSES:
            raise ValueError(f"status {self.status!r} is not one of {STATUSES}")

    def line(self) -> str:
        """One line: status, name, finding and (unless ok) the fix."""
        text = f"{self.status:<8}{self.name}: {self.message}"
        return f"{text} -> {self.fix}" if self.fix and self.status != OK else text


def exit_code(checks: Iterable[Check]) -> int:
    """1 when any check is a problem, else 0 (warnings do not fail)."""
    return 1 if any(c.status == PROBLEM for c in checks) else 0


def summary(checks: Sequence[Check]) -> str:
    n = {s: sum(c.status == s for c in checks) for s in STATUSES}
    return (f"check_tesse: {n[OK]} ok, {n[WARNING]} warning(s), {n[PROBLEM]} problem(s)"
            + (": fix the problems before starting the stack" if n[PROBLEM] else ""))


# ------------------------------------------------------------------ colors
def color_keys(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) uint8 RGB -> int32 keys r<<16 | g<<8 | b (one comparison per pixel)."""
    rgb = np.asarray(rgb)
    return (rgb[..., 0].astype(np.int32) << 16) | (rgb[..., 1].astype(np.int32) << 8) \
        | rgb[..., 2].astype(np.int32)


@dataclass(frozen=True)
class ChannelOrder:
    sampled: int          # pixels looked at whose color changes when R and B swap
    as_declared: int      # of those, exactly a palette color read as the encoding says
    swapped: int          # ... read with red and blue swapped

    @property
    def fraction_declared(self) -> float:
        return self.as_declared / self.sampled if self.sampled else 0.0

    @property
    def fraction_swapped(self) -> float:
        return self.swapped / self.sampled if self.sampled else 0.0

    def verdict(self, min_fraction: float = 0.05, ratio: float = 3.0) -> str:
        """'declared' (the label is right), 'swapped' (the data has the other order) or
        'unclear' (too few palette colors either way to tell)."""
        if self.sampled < 100:
            return "unclear"
        if self.as_declared >= ratio * self.swapped and self.fraction_declared >= min_fraction:
            return "declared"
        if self.swapped >= ratio * self.as_declared and self.fraction_swapped >= min_fraction:
            return "swapped"
        return "unclear"


def channel_order(rgb: np.ndarray, palette: np.ndarray, stride: int = 4) -> ChannelOrder:
    """Count sampled pixels of ``rgb`` (H, W, 3, read in the order the encoding declares,
    as RGB) that are exactly a palette color, as declared and with R and B swapped.

    Pixels with R == B (white sky, greys) read the same both ways and are not counted.
    """
    px = np.asarray(rgb)[::stride, ::stride].reshape(-1, 3)
    px = px[px[:, 0] != px[:, 2]]
    keys = np.unique(color_keys(np.asarray(palette, dtype=np.uint8).reshape(-1, 3)))
    declared = int(np.isin(color_keys(px), keys).sum())
    swapped = int(np.isin(color_keys(px[:, ::-1]), keys).sum())
    return ChannelOrder(sampled=int(px.shape[0]), as_declared=declared, swapped=swapped)


def check_channel_order(order: ChannelOrder, encoding: str, csv_path: str) -> Check:
    fd, fs = 100 * order.fraction_declared, 100 * order.fraction_swapped
    counts = (f"{fd:.0f}% of sampled pixels are palette colors read as {encoding}, "
              f"{fs:.0f}% read with red and blue swapped")
    verdict = order.verdict()
    if verdict == "declared":
        return Check(OK, "channel order", f"{encoding} matches the palette ({counts})")
    other = {"rgb8": "bgr8", "bgr8": "rgb8", "rgba8": "bgra8", "bgra8": "rgba8"}.get(
        encoding, "the other order")
    if verdict == "swapped":
        return Check(WARNING, "channel order",
                     f"images are labelled {encoding} but their data is {other} ({counts})",
                     "fix the encoding the bridge writes (the public tesse-ros-bridge labels "
                     "RGB data bgr8); cone_detector and line_finder cope (color_order: auto, "
                     "one warning), tools that trust the label show every color swapped")
    return Check(WARNING, "channel order",
                 f"cannot tell the channel order ({counts}, {order.sampled} pixels sampled)",
                 f"is this the segmentation camera? If it is, the palette {csv_path} lacks "
                 f"most of the scene's labels: pass --csv the course's full "
                 f"tesse_windridge_city_scene_segmentation_mapping.csv")


def label_pixels(rgb: np.ndarray, color: Tuple[int, int, int]) -> int:
    """Pixels of ``rgb`` (H, W, 3 RGB) exactly ``color``."""
    r, g, b = (int(c) for c in color)
    return int(np.count_nonzero(color_keys(rgb) == ((r << 16) | (g << 8) | b)))


def check_label(what: str, label: str, color, pixels: int, images: int, fix: str) -> Check:
    name = f"{what} label"
    found = f"'{label}' {tuple(int(c) for c in color)}"
    if pixels > 0:
        return Check(OK, name, f"{found}: {pixels} px in the last {images} image(s)")
    return Check(WARNING, name, f"{found} is not in view (0 px in {images} image(s))", fix)


# ------------------------------------------------------------------ camera_info
def check_camera_info(k: Sequence[float], width: int, height: int,
                      image_size: Optional[Tuple[int, int]],
                      info_frame: str = "", image_frame: str = "") -> List[Check]:
    """K and size sanity, and agreement with the images (``image_size`` = (width, height))."""
    out: List[Check] = []
    k = [float(v) for v in k] if k is not None else []
    fix_k = "the homography node reads K from camera_info: the bridge must fill it"
    if len(k) != 9 or not all(math.isfinite(v) for v in k):
        return [Check(PROBLEM, "camera_info K", f"K is not 9 finite numbers: {k}", fix_k)]
    fx, fy, cx, cy = k[0], k[4], k[2], k[5]
    if width <= 0 or height <= 0:
        out.append(Check(PROBLEM, "camera_info K", f"size {width}x{height}", fix_k))
        return out
    bad = []
    if fx <= 0 or fy <= 0:
        bad.append(f"fx={fx:g} fy={fy:g} must be > 0")
    if not (0 < cx < width and 0 < cy < height):
        bad.append(f"principal point ({cx:g}, {cy:g}) outside the {width}x{height} image")
    if abs(k[8] - 1.0) > 1e-6 or any(abs(k[i]) > 1e-6 for i in (3, 6, 7)):
        bad.append(f"K's last row is {k[6:9]}, K[1][0]={k[3]:g} (expected 0 0 1 and 0)")
    if bad:
        out.append(Check(PROBLEM, "camera_info K", "; ".join(bad), fix_k))
    else:
        vfov = math.degrees(2 * math.atan(height / 2 / fy))
        text = f"fx={fx:.1f} fy={fy:.1f} cx={cx:.1f} cy={cy:.1f}, vertical FOV {vfov:.1f} deg"
        if abs(fx - fy) > 0.05 * max(fx, fy):
            out.append(Check(WARNING, "camera_info K", f"{text}: fx and fy differ by more "
                             f"than 5%", "check the bridge's camera params"))
        else:
            out.append(Check(OK, "camera_info K", text))
    if image_size is None:
        out.append(Check(WARNING, "camera_info size", f"{width}x{height}; no image to compare",
                         "see the seg image check"))
    elif tuple(image_size) != (width, height):
        out.append(Check(PROBLEM, "camera_info size",
                         f"camera_info says {width}x{height}, images are "
                         f"{image_size[0]}x{image_size[1]}",
                         "camera_info and images must come from the same camera settings "
                         "(seg_cam_info_topic in params_tesse.yaml?)"))
    else:
        if info_frame != image_frame:
            out.append(Check(WARNING, "camera_info frame",
                             f"camera_info frame '{info_frame}', images '{image_frame}'",
                             "they should be the same camera frame"))
        out.append(Check(OK, "camera_info size", f"{width}x{height}, as the images"))
    return out


# ------------------------------------------------------------------ time
def rate_hz(times: Sequence[float]) -> float:
    """Messages per second from receipt times [s] (0 with fewer than 2). Times <= 0 are
    dropped: on sim time, messages that arrive before the first /clock read time 0."""
    times = [t for t in times if t > 0]
    if len(times) < 2:
        return 0.0
    span = float(times[-1]) - float(times[0])
    return (len(times) - 1) / span if span > 0 else 0.0


def median_offset(received: Sequence[float], stamps: Sequence[float]) -> Optional[float]:
    """Median of (this node's time at receipt - header stamp) [s]; positive = stamps behind."""
    d = [r - s for r, s in zip(received, stamps) if r > 0 and s > 0]
    return float(np.median(d)) if d else None


def check_skew(offsets: Sequence[Tuple[str, Optional[float]]], threshold: float,
               use_sim_time: bool) -> Check:
    """Clock skew from (what, median offset) pairs, e.g. [('images', 1.5), ('odom', 1.5)]."""
    known = [(w, o) for w, o in offsets if o is not None]
    if not known:
        return Check(WARNING, "clock skew", "no stamped messages to compare",
                     "see the topic checks above")
    clock = "this node's clock (sim time from /clock)" if use_sim_time \
        else "this node's clock (wall time)"
    parts = ", ".join(f"{w} {o:+.3f} s" for w, o in known)
    worst = max((o for _, o in known), key=abs)
    if abs(worst) <= threshold:
        return Check(OK, "clock skew", f"receipt time - stamp: {parts} (within {threshold:g} s)")
    side = "behind" if worst > 0 else "ahead of"
    # Every stream off by about the worst one is named (one clock apart: all of them are).
    alike = [w for w, o in known if abs(o - worst) <= threshold]
    what = " and ".join(alike) if len(alike) <= 2 else ", ".join(alike)
    return Check(WARNING, "clock skew",
                 f"{what} are {abs(worst):.1f} s {side} {clock} ({parts})",
                 "clocks of two machines apart (sync them: chrony/ntp), or use_sim_time on "
                 "one side only? (rosparam get /use_sim_time on both, and the bridge's "
                 "use_sim_time arg)")


def check_rate(name: str, topic: str, hz: float, minimum: float, expected: str) -> Check:
    if hz <= 0:
        return Check(PROBLEM, name, f"{topic}: fewer than 2 messages, no rate",
                     "see the presence check")
    if hz < minimum:
        return Check(WARNING, name, f"{topic}: {hz:.1f} Hz (expected {expected})",
                     "a loaded machine, a slow network between machines, or the bridge's "
                     "frame_rate")
    return Check(OK, name, f"{topic}: {hz:.1f} Hz")


# ------------------------------------------------------------------ tf
def check_mount(translation: Sequence[float], mount: Sequence[float], tol: float = 0.05,
                frames: str = "") -> Check:
    """tf base -> camera translation vs the nodes' camera mount (robot.yaml) [m]."""
    t = np.asarray(translation, float)
    m = np.asarray(mount, float)
    text = f"{frames} at ({t[0]:.2f}, {t[1]:.2f}, {t[2]:.2f}) m"
    if np.max(np.abs(t - m)) <= tol:
        return Check(OK, "tf camera", f"{text}, as robot.yaml's camera mount")
    return Check(WARNING, "tf camera",
                 f"{text}; robot.yaml's camera mount is ({m[0]:.2f}, {m[1]:.2f}, "
                 f"{m[2]:.2f}) m",
                 "the nodes use the camera mount, not tf: measure the camera and set "
                 "its mount (params/robot.yaml cameras:)")
