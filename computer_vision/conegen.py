"""Photo-like synthetic cone images with exact boxes, in the course's cv_test layout.

Each image is a low racecar-camera view of a room: a textured wall with furniture,
cardboard and orange-brown distractors, a carpet floor in perspective, and one orange cone
(a small sports cone with a base plate, or a traffic cone with white reflective bands),
shaded by a directional light, with a floor shadow, optional occluder, blur, sensor noise
and JPEG compression. The true box is the bounding rectangle of the cone's visible pixels,
``((x, y), (x + w, y + h))`` (right/bottom exclusive, as ``cv2.boundingRect``).

Everything is drawn from ``np.random.default_rng(seed)``: the same seed gives the same
images. numpy and OpenCV only.

    python computer_vision/conegen.py OUT_DIR [--count 48] [--seed 0]
"""

import argparse
import csv
import os
import sys
from typing import Callable, List, Optional, Tuple

import cv2
import numpy as np

WIDTH, HEIGHT = 640, 360  # [px] the course's photo size
FOCAL = 330.0  # [px] a wide racecar camera at 640 px
CAM_HEIGHT = 0.12  # [m] lens above the floor
Box = Tuple[Tuple[int, int], Tuple[int, int]]


def _hsv_color(h: float, s: float, v: float) -> np.ndarray:
    """BGR float color (0-255) from OpenCV-style HSV (h in [0, 180), s, v in [0, 1])."""
    px = np.uint8([[[int(h) % 180, int(s * 255), int(v * 255)]]])
    return cv2.cvtColor(px, cv2.COLOR_HSV2BGR)[0, 0].astype(np.float32)


def _noise_texture(rng: np.random.Generator, shape: Tuple[int, int], scale: float) -> np.ndarray:
    """Smooth random field in [-1, 1] with features about ``scale`` pixels across."""
    h, w = shape
    sh, sw = max(2, int(h / scale)), max(2, int(w / scale))
    coarse = rng.standard_normal((sh, sw)).astype(np.float32)
    field = cv2.resize(coarse, (w, h), interpolation=cv2.INTER_CUBIC)
    return np.clip(field / 2.5, -1.0, 1.0)


def _background(rng: np.random.Generator, horizon: int) -> np.ndarray:
    """Wall with panels above ``horizon``, speckled carpet below, in float BGR."""
    img = np.zeros((HEIGHT, WIDTH, 3), np.float32)
    wall = _hsv_color(rng.uniform(0, 180), rng.uniform(0.0, 0.15), rng.uniform(0.55, 0.95))
    ys = np.arange(HEIGHT, dtype=np.float32)[:, None, None]
    img[:] = wall * (1.0 - 0.25 * ys / HEIGHT)
    img += 12 * _noise_texture(rng, (HEIGHT, WIDTH), 40)[..., None]
    carpet = _hsv_color(rng.uniform(0, 180), rng.uniform(0.0, 0.2), rng.uniform(0.2, 0.5))
    fy = np.arange(HEIGHT - horizon, dtype=np.float32)[:, None]
    depth_shade = 0.75 + 0.35 * fy / max(1, HEIGHT - horizon)
    floor = np.broadcast_to(carpet * depth_shade[..., None], (HEIGHT - horizon, WIDTH, 3)).copy()
    grain = rng.standard_normal((HEIGHT - horizon, WIDTH)).astype(np.float32)
    floor += (18 * grain + 10 * _noise_texture(rng, (HEIGHT - horizon, WIDTH), 12))[..., None]
    img[horizon:] = floor
    return img


def _rect(img: np.ndarray, x0: int, y0: int, x1: int, y1: int, color: np.ndarray,
          rng: np.random.Generator, texture: float = 10.0) -> None:
    """Fill a textured axis-aligned rectangle in place."""
    x0, x1 = max(0, x0), min(WIDTH, x1)
    y0, y1 = max(0, y0), min(HEIGHT, y1)
    if x1 <= x0 or y1 <= y0:
        return
    tex = texture * _noise_texture(rng, (y1 - y0, x1 - x0), 8)[..., None]
    img[y0:y1, x0:x1] = color + tex


def _furniture(img: np.ndarray, rng: np.random.Generator, horizon: int) -> None:
    """Dark furniture, cardboard and orange-ish distractors standing above the floor."""
    for _ in range(rng.integers(3, 7)):  # dark/grey furniture
        w, h = rng.integers(40, 200), rng.integers(60, horizon + 20)
        x = rng.integers(-40, WIDTH)
        color = _hsv_color(rng.uniform(0, 180), rng.uniform(0, 0.3), rng.uniform(0.05, 0.45))
        _rect(img, x, horizon + 15 - h, x + w, horizon + 15, color, rng)
    for _ in range(rng.integers(1, 4)):  # cardboard: orange hue, low saturation
        w, h = rng.integers(30, 90), rng.integers(25, 70)
        x, y = rng.integers(0, WIDTH - 30), rng.integers(0, horizon - 20)
        color = _hsv_color(rng.uniform(14, 22), rng.uniform(0.4, 0.65), rng.uniform(0.5, 0.8))
        _rect(img, x, y, x + w, y + h, color, rng)
    for _ in range(rng.integers(1, 3)):  # brown wooden cabinet: saturated but dark
        w, h = rng.integers(25, 80), rng.integers(20, 60)
        x, y = rng.integers(0, WIDTH - 25), rng.integers(horizon // 3, horizon - 5)
        color = _hsv_color(rng.uniform(15, 22), rng.uniform(0.7, 0.88), rng.uniform(0.35, 0.6))
        _rect(img, x, y, x + w, y + h, color, rng)
    if rng.random() < 0.5:  # a long orange band on the wall (a desk edge)
        y = rng.integers(horizon // 4, horizon - 30)
        color = _hsv_color(rng.uniform(12, 22), rng.uniform(0.65, 0.85), rng.uniform(0.5, 0.75))
        x = rng.integers(0, WIDTH // 2)
        _rect(img, x, y, x + rng.integers(150, 400), y + rng.integers(8, 22), color, rng)
    if rng.random() < 0.5:  # a printed box with orange graphics (vertical strokes)
        x, y = rng.integers(0, WIDTH - 40), rng.integers(horizon // 2, horizon)
        color = _hsv_color(rng.uniform(8, 16), rng.uniform(0.6, 0.85), rng.uniform(0.45, 0.7))
        for k in range(rng.integers(2, 5)):
            _rect(img, x + 8 * k, y - 60, x + 8 * k + 3, y, color, rng, texture=20)


def _cone_geometry(rng: np.random.Generator, horizon: int, kind: str):
    """Pick a cone pose: (centre x, base y, height, base half-width, top half-width) [px]."""
    height_m, r_base, r_top = (0.23, 0.085, 0.02) if kind == "sports" else (0.45, 0.12, 0.025)
    dist = rng.uniform(0.45, 2.8)  # [m] ahead of the camera
    scale = FOCAL / dist
    base_y = horizon + CAM_HEIGHT * scale
    if base_y > HEIGHT + 40:
        base_y = HEIGHT + rng.uniform(0, 40)  # very close: base below the frame
    h = height_m * scale
    r = rng.random()
    if r < 0.15:  # cut by the left or right border
        half = r_base * scale
        cx = rng.choice([-1, 1]) * rng.uniform(0.3, 1.0) * half
        cx = cx if cx > 0 else WIDTH + cx
    else:
        cx = rng.uniform(0.08, 0.92) * WIDTH
    return float(cx), float(base_y), float(h), r_base * scale, r_top * scale


def _draw_cone(img: np.ndarray, rng: np.random.Generator, horizon: int) -> np.ndarray:
    """Render a shaded cone in place; returns its coverage mask (float 0-1)."""
    kind = "sports" if rng.random() < 0.5 else "traffic"
    cx, by, h, rb, rt = _cone_geometry(rng, horizon, kind)
    ty = by - h
    # Coverage of the conical body, antialiased by drawing at 4x.
    ss = 4
    big = np.zeros((HEIGHT * ss, WIDTH * ss), np.uint8)
    body = np.array([[cx - rt, ty], [cx + rt, ty], [cx + rb, by], [cx - rb, by]])
    cv2.fillPoly(big, [np.round(body * ss).astype(np.int32)], 255)
    cv2.ellipse(big, (int(cx * ss), int(by * ss)), (int(rb * ss), int(rb * 0.25 * ss)), 0, 0,
                180, 255, -1)
    if kind == "sports":  # square base plate seen from low: a wide flat trapezoid
        pw, ph = rb * 1.5, max(2.0, rb * 0.22)
        plate = np.array([[cx - pw * 0.85, by - ph], [cx + pw * 0.85, by - ph],
                          [cx + pw, by + ph * 0.3], [cx - pw, by + ph * 0.3]])
        cv2.fillPoly(big, [np.round(plate * ss).astype(np.int32)], 255)
    cover = cv2.resize(big, (WIDTH, HEIGHT), interpolation=cv2.INTER_AREA) / 255.0
    # Per-pixel shading from the normalised position across the cone (-1 left, +1 right).
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    frac = np.clip((ys - ty) / max(h, 1.0), 0.0, 1.0)
    half = rt + (rb - rt) * frac
    t = np.clip((xs - cx) / np.maximum(half, 1.0), -1.0, 1.0)
    light = rng.uniform(-1.2, 1.2)  # light direction around the cone [rad]
    normal = np.arcsin(t)
    lam = np.clip(np.cos(normal - light), 0.0, 1.0)
    ambient = rng.uniform(0.3, 0.55)
    spec = rng.uniform(0.0, 0.35) * lam ** 20
    hue = rng.uniform(6, 16)
    sat = rng.uniform(0.85, 1.0)
    val = np.clip(ambient + (1.0 - ambient) * lam, 0, 1)
    hsv = np.empty((HEIGHT, WIDTH, 3), np.float32)
    hsv[..., 0] = hue + 4 * spec / 0.35 + 2 * (val - 0.7)  # highlights drift yellow
    hsv[..., 1] = sat * (1.0 - 1.5 * spec) * 255
    hsv[..., 2] = np.clip(val + spec, 0, 1) * 255 * rng.uniform(0.8, 1.0)
    if kind == "traffic":  # white reflective bands at fixed fractions of the height
        for lo, hi in ((0.22, 0.36), (0.48, 0.60)):
            band = (frac >= lo) & (frac < hi)
            hsv[..., 1][band] = rng.uniform(0.0, 0.12) * 255
            hsv[..., 2][band] = np.clip(0.55 + 0.45 * val[band], 0, 1) * 240
    cone_bgr = cv2.cvtColor(np.clip(hsv, 0, 255).astype(np.uint8), cv2.COLOR_HSV2BGR)
    a = cover[..., None]
    img[:] = img * (1 - a) + cone_bgr.astype(np.float32) * a
    return cover


def _shadow(img: np.ndarray, rng: np.random.Generator, mask: np.ndarray) -> None:
    """Darken the floor beside the cone's base, a blurred ellipse on the light's far side."""
    pts = cv2.findNonZero((mask > 0.5).astype(np.uint8))
    if pts is None:
        return
    x, y, w, h = cv2.boundingRect(pts)
    sh = np.zeros(mask.shape, np.float32)
    side = rng.choice([-1, 1])
    cv2.ellipse(sh, (int(x + w / 2 + side * w * 0.5), int(y + h)), (int(w * 0.9), max(2, h // 10)),
                0, 0, 360, 1.0, -1)
    sh = cv2.GaussianBlur(sh, (0, 0), max(1.0, w / 10)) * (1 - mask)
    img *= (1 - rng.uniform(0.3, 0.6) * sh)[..., None]


def _occluder(img: np.ndarray, rng: np.random.Generator, mask: np.ndarray) -> np.ndarray:
    """Sometimes put a dark object (a wheel, a cable) in front of the cone; returns the mask."""
    pts = cv2.findNonZero((mask > 0.5).astype(np.uint8))
    if pts is None or rng.random() > 0.25:
        return mask
    x, y, w, h = cv2.boundingRect(pts)
    occ = np.zeros(mask.shape, np.uint8)
    if rng.random() < 0.5:  # a round dark wheel from one side
        cx = x + (w if rng.random() < 0.5 else 0)
        cv2.circle(occ, (int(cx), int(y + h * rng.uniform(0.5, 0.9))), int(w * 0.35), 255, -1)
    else:  # a dark cable across
        p0 = (int(x - w * 0.3), int(y + h * rng.uniform(0.3, 0.8)))
        p1 = (int(x + w * 1.3), int(y + h * rng.uniform(0.3, 0.8)))
        cv2.line(occ, p0, p1, 255, max(2, int(h * 0.06)))
    color = _hsv_color(0, 0, rng.uniform(0.05, 0.2))
    o = (occ > 0)
    img[o] = color
    return mask * (~o)


def _camera(img: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Exposure, white balance, vignetting, blur, noise and 8-bit quantisation."""
    img = img * rng.uniform(0.75, 1.25) * rng.uniform(0.9, 1.1, size=3).astype(np.float32)
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH].astype(np.float32)
    r2 = ((xs - WIDTH / 2) / WIDTH) ** 2 + ((ys - HEIGHT / 2) / HEIGHT) ** 2
    img *= (1 - rng.uniform(0.1, 0.4) * r2)[..., None]
    sigma = rng.uniform(0.0, 1.3)
    if sigma > 0.3:
        img = cv2.GaussianBlur(img, (0, 0), sigma)
    img += rng.normal(0, rng.uniform(1, 5), img.shape).astype(np.float32)
    return np.clip(img, 0, 255).astype(np.uint8)


def render_scene(rng: np.random.Generator) -> Tuple[np.ndarray, Box]:
    """One photo-like BGR image (HEIGHT x WIDTH, before JPEG) and its cone box."""
    horizon = int(rng.uniform(0.5, 0.62) * HEIGHT)
    for _ in range(20):
        img = _background(rng, horizon)
        _furniture(img, rng, horizon)
        mask = _draw_cone(img, rng, horizon)
        _shadow(img, rng, mask)
        mask = _occluder(img, rng, mask)
        pts = cv2.findNonZero((mask > 0.5).astype(np.uint8))
        if pts is not None and len(pts) >= 30:
            break
    x, y, w, h = cv2.boundingRect(pts)
    return _camera(img, rng), ((x, y), (x + w, y + h))


def render_template(seed: int = 0) -> np.ndarray:
    """A clean, evenly lit sports cone on white, cropped: the dataset's cone_template.png."""
    rng = np.random.default_rng(seed)
    for _ in range(50):
        img = np.full((HEIGHT, WIDTH, 3), 245.0, np.float32)
        mask = _draw_cone(img, rng, int(0.55 * HEIGHT))
        pts = cv2.findNonZero((mask > 0.5).astype(np.uint8))
        if pts is None:
            continue
        x, y, w, h = cv2.boundingRect(pts)
        if 60 <= h <= 200 and x > 0 and x + w < WIDTH and y + h < HEIGHT:
            return img[y:y + h, x:x + w].astype(np.uint8)
    raise RuntimeError("could not render a template cone")


def generate_dataset(out_dir: str, count: int = 48, seed: int = 0, quality: Tuple[int, int] =
                     (60, 92), progress: Optional[Callable[[int, int], None]] = None) -> str:
    """Write ``out_dir/test_images_cone/`` (JPEGs, CSV, template); returns the CSV path."""
    rng = np.random.default_rng(seed)
    folder = os.path.join(out_dir, "test_images_cone")
    os.makedirs(folder, exist_ok=True)
    rows: List[Tuple[str, str]] = []
    for i in range(1, count + 1):
        img, ((x0, y0), (x1, y1)) = render_scene(rng)
        name = f"test{i}.jpg"
        q = int(rng.integers(quality[0], quality[1] + 1))
        cv2.imwrite(os.path.join(folder, name), img, [cv2.IMWRITE_JPEG_QUALITY, q])
        rows.append((f"./test_images_cone/{name}", f"(({x0},{y0}), ({x1}, {y1}))"))
        if progress is not None:
            progress(i, count)
    cv2.imwrite(os.path.join(folder, "cone_template.png"), render_template(seed))
    csv_path = os.path.join(folder, "test_images_cone.csv")
    with open(csv_path, "w", newline="") as f:
        csv.writer(f).writerows(rows)
    return csv_path


def main(argv: Optional[List[str]] = None) -> int:
    """CLI: regenerate a dataset folder."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out_dir")
    ap.add_argument("--count", type=int, default=48)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    def show(i: int, n: int) -> None:
        print(f"\rgenerating cone images {i}/{n}", end="" if i < n else "\n", file=sys.stderr)

    print(generate_dataset(args.out_dir, args.count, args.seed, progress=show))
    return 0


if __name__ == "__main__":
    sys.exit(main())
