"""The demo's video: seg-camera frames with the detector's box, the lane line and the target.

``annotate`` draws on one RGB frame; ``VideoSink`` collects annotated frames and writes an
MP4 (OpenCV's mp4v, in every opencv-python build) and a small GIF (Pillow, which
matplotlib brings) for pages that cannot play video.
"""
from __future__ import annotations

import math
import os
from typing import List, Optional, Sequence, Tuple

import cv2
import numpy as np

BOX_RGB = (255, 0, 0)          # detector box: red
LINE_RGB = (255, 0, 255)       # lane line: magenta
TARGET_RGB = (0, 255, 255)     # target point (cone centre / lookahead point): cyan
TEXT_RGB = (0, 0, 0)


def annotate(image_rgb: np.ndarray, box: Optional[Sequence[int]] = None,
             line: Optional[Tuple[float, float]] = None,
             target_px: Optional[Tuple[float, float]] = None,
             text: Sequence[str] = ()) -> np.ndarray:
    """A copy of ``image_rgb`` with the box (u_min, v_min, u_max, v_max), the image line
    y = m x + b (``line`` = (m, b), pixels), the target pixel and text lines drawn on it."""
    out = np.ascontiguousarray(image_rgb).copy()
    h, w = out.shape[:2]
    thick = max(1, round(h / 240))
    if box is not None:
        u0, v0, u1, v1 = (int(round(c)) for c in box)
        cv2.rectangle(out, (u0, v0), (u1, v1), BOX_RGB, thick + 1)
    if line is not None and all(math.isfinite(c) for c in line):
        m, b = line
        # sample by row: x = (y - b) / m stays finite for the near-vertical lane line
        if abs(m) > 1e-6:
            p0 = ((0 - b) / m, 0.0)
            p1 = ((h - 1 - b) / m, float(h - 1))
        else:
            p0, p1 = (0.0, b), (float(w - 1), b)
        ok, q0, q1 = cv2.clipLine((0, 0, w, h), _int(p0), _int(p1))
        if ok:
            cv2.line(out, q0, q1, LINE_RGB, thick + 1, cv2.LINE_AA)
    if target_px is not None and all(math.isfinite(c) for c in target_px):
        cv2.drawMarker(out, _int(target_px), TARGET_RGB, cv2.MARKER_CROSS, 8 * thick + 8,
                       thick + 1)
        cv2.circle(out, _int(target_px), 3 * thick + 3, TARGET_RGB, thick)
    scale = 0.45 * h / 480 * 1.4
    for i, line_text in enumerate(text):
        org = (8, int((i + 1) * 24 * h / 480))
        cv2.putText(out, line_text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255),
                    thick + 2, cv2.LINE_AA)
        cv2.putText(out, line_text, org, cv2.FONT_HERSHEY_SIMPLEX, scale, TEXT_RGB, thick,
                    cv2.LINE_AA)
    return out


def _int(p) -> Tuple[int, int]:
    x, y = p
    big = 1 << 20
    return int(np.clip(round(x), -big, big)), int(np.clip(round(y), -big, big))


class VideoSink:
    """Collects RGB frames; ``write`` saves an MP4 and optionally a down-sampled GIF."""

    def __init__(self, fps: float = 20.0, max_frames: int = 4000) -> None:
        self.fps = fps
        self.max_frames = max_frames
        self.frames: List[np.ndarray] = []

    def add(self, frame_rgb: np.ndarray) -> None:
        if len(self.frames) < self.max_frames:
            self.frames.append(frame_rgb)

    def __len__(self) -> int:
        return len(self.frames)

    def write_mp4(self, path: str) -> str:
        if not self.frames:
            raise ValueError("no frames to write")
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        h, w = self.frames[0].shape[:2]
        writer = cv2.VideoWriter(path, cv2.VideoWriter_fourcc(*"mp4v"), self.fps, (w, h))
        if not writer.isOpened():
            raise RuntimeError(f"OpenCV cannot open an mp4v video writer for {path}")
        try:
            for f in self.frames:
                writer.write(cv2.cvtColor(cv2.resize(f, (w, h)), cv2.COLOR_RGB2BGR))
        finally:
            writer.release()
        return path

    def write_gif(self, path: str, width: int = 360, every: int = 4) -> str:
        from PIL import Image  # Pillow comes with matplotlib
        if not self.frames:
            raise ValueError("no frames to write")
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        h, w = self.frames[0].shape[:2]
        size = (width, int(round(h * width / w)))
        frames = [Image.fromarray(cv2.resize(f, size, interpolation=cv2.INTER_AREA))
                  for f in self.frames[::every]]
        frames[0].save(path, save_all=True, append_images=frames[1:], loop=0,
                       duration=int(1000 * every / self.fps), optimize=True)
        return path
