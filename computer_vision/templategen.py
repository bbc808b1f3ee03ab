"""The project's own template-matching sets, in the course's cv_test layout.

Two stand-ins for the course's data, so every test and ``cv_test.py citgo|map`` run without it:

* **Logo set** (like ``test_images_citgo``): a square roadside sign (white board, red
  two-tone triangle, a dark word under it) photographed small in a street: sky gradient,
  buildings with windows, a white-and-green billboard as a distractor; the sign scaled
  (25-120 px wide), turned a little in perspective, blurred, noisy and JPEG-compressed. The
  true box is the bounding rectangle of the sign's four corners (inclusive pixels).
* **Map set** (like ``test_images_localization``): a floor plan (grey unknown, white free
  space of rooms and corridors, black walls, some hatching and speckle) and scraps cut from it,
  each resized by 1.0-1.6 with slightly different width and height factors (as the course's
  scraps are). Only distinctive scraps are kept (nothing else in the map correlates above
  0.8 with them). The true box is the cut region in the map (inclusive pixels).

Everything is drawn from ``np.random.default_rng(seed)``: the same seed gives the same files.

    python computer_vision/templategen.py logo OUT_DIR [--count 24] [--seed 0]
    python computer_vision/templategen.py map OUT_DIR [--count 16] [--seed 0]
"""

import argparse
import csv
import os
import sys
from typing import Callable, List, Optional, Tuple

import cv2
import numpy as np

Box = Tuple[Tuple[int, int], Tuple[int, int]]
Progress = Optional[Callable[[int, int], None]]
PHOTO_W, PHOTO_H = 300, 168  # [px] the course's street photos
MAP_W, MAP_H = 865, 650  # [px] the course's basement map
UNKNOWN, FREE, WALL = 205, 255, 0  # map grey levels
UNIQUE_NCC = 0.8  # a scrap correlates less than this with anywhere else in its map


# ---------------------------------------------------------------- logo set

def render_logo(size: int = 140) -> np.ndarray:
    """The sign: white board with a grey frame, a two-tone red triangle, a dark blue word."""
    h = int(size * 0.97)
    img = np.full((h, size, 3), 235, np.uint8)
    cv2.rectangle(img, (0, 0), (size - 1, h - 1), (90, 90, 90), max(2, size // 40))
    rows = np.arange(h)[:, None]
    img[(rows % 4 == 0).repeat(size, axis=1)] = 215  # the board's horizontal slats
    apex = (size // 2, int(0.1 * h))
    left, right = (int(0.14 * size), int(0.66 * h)), (int(0.86 * size), int(0.66 * h))
    inner = (size // 2, int(0.5 * h))
    cv2.fillPoly(img, [np.array([apex, left, right], np.int32)], (40, 40, 200))
    cv2.fillPoly(img, [np.array([apex, inner, right], np.int32)], (30, 30, 150))
    cv2.fillPoly(img, [np.array([left, inner, right], np.int32)], (50, 50, 230))
    cv2.putText(img, "KITGO", (int(0.1 * size), int(0.9 * h)), cv2.FONT_HERSHEY_DUPLEX,
                size / 150.0, (110, 50, 20), max(1, size // 45), cv2.LINE_AA)
    return img


def _street(rng: np.random.Generator) -> np.ndarray:
    """Sky gradient over a row of buildings with windows, and sometimes a billboard."""
    ys = np.linspace(0, 1, PHOTO_H, dtype=np.float32)[:, None, None]
    top = np.float32([rng.uniform(150, 220), rng.uniform(110, 170), rng.uniform(60, 120)])
    img = np.broadcast_to(top + (np.float32([235, 220, 200]) - top) * ys,
                          (PHOTO_H, PHOTO_W, 3)).copy()
    x = -int(rng.integers(0, 30))
    while x < PHOTO_W:
        w = int(rng.integers(30, 90))
        top_y = int(rng.integers(PHOTO_H // 3, PHOTO_H - 20))
        color = np.float32(rng.uniform(40, 170, 3))
        img[top_y:, max(0, x):x + w] = color
        for wy in range(top_y + 4, PHOTO_H - 4, 9):  # windows
            for wx in range(max(0, x) + 3, min(PHOTO_W, x + w) - 4, 8):
                img[wy:wy + 4, wx:wx + 4] = color * rng.uniform(0.4, 1.4)
        x += w
    if rng.random() < 0.6:  # a white-and-green billboard with "text"
        bw, bh = int(rng.integers(50, 110)), int(rng.integers(20, 40))
        bx, by = int(rng.integers(0, PHOTO_W - bw)), int(rng.integers(PHOTO_H // 3, PHOTO_H - bh))
        img[by:by + bh, bx:bx + bw] = (60, 140, 30)
        for ty in range(by + 4, by + bh - 4, 6):
            img[ty:ty + 2, bx + 5:bx + bw - 5] = 230
    return img


def render_logo_scene(rng: np.random.Generator, logo: np.ndarray) -> Tuple[np.ndarray, Box]:
    """One street photo (uint8 BGR, before JPEG) with the sign and its inclusive box."""
    img = _street(rng)
    lh, lw = logo.shape[:2]
    w = float(rng.uniform(25, 120))
    h = w * lh / lw * rng.uniform(0.9, 1.1)
    x0 = rng.uniform(5, PHOTO_W - w - 5)
    y0 = rng.uniform(3, max(4.0, PHOTO_H * 0.75 - h))
    quad = np.float32([[x0, y0], [x0 + w, y0], [x0 + w, y0 + h], [x0, y0 + h]])
    quad += rng.uniform(-0.08, 0.08, (4, 2)).astype(np.float32) * np.float32([w, h])
    src = np.float32([[0, 0], [lw - 1, 0], [lw - 1, lh - 1], [0, lh - 1]])
    hom = cv2.getPerspectiveTransform(src, quad)
    cx = int(quad[:, 0].mean())  # the sign's steel frame under it
    cv2.rectangle(img, (cx - 3, int(quad[2:, 1].max())), (cx + 3, PHOTO_H), (60, 60, 60), -1)
    warped = cv2.warpPerspective(logo, hom, (PHOTO_W, PHOTO_H), flags=cv2.INTER_AREA)
    mask = cv2.warpPerspective(np.full((lh, lw), 255, np.uint8), hom, (PHOTO_W, PHOTO_H))
    a = (mask.astype(np.float32) / 255.0)[..., None]
    img = img * (1 - a) + warped.astype(np.float32) * a * rng.uniform(0.75, 1.1)
    img = img * rng.uniform(0.8, 1.2) + rng.uniform(-20, 20)
    sigma = rng.uniform(0.0, 1.0)
    if sigma > 0.3:
        img = cv2.GaussianBlur(img, (0, 0), sigma)
    img += rng.normal(0, rng.uniform(1, 5), img.shape)
    x_min, y_min = np.floor(quad.min(axis=0)).astype(int)
    x_max, y_max = np.ceil(quad.max(axis=0)).astype(int)
    box = ((max(0, int(x_min)), max(0, int(y_min))),
           (min(PHOTO_W - 1, int(x_max)), min(PHOTO_H - 1, int(y_max))))
    return np.clip(img, 0, 255).astype(np.uint8), box


def generate_logo_dataset(out_dir: str, count: int = 24, seed: int = 0,
                          progress: Progress = None) -> str:
    """Write ``out_dir/test_images_citgo/`` (JPEGs, test_citgo.csv, citgo_template.png)."""
    rng = np.random.default_rng(seed)
    folder = os.path.join(out_dir, "test_images_citgo")
    os.makedirs(folder, exist_ok=True)
    logo = render_logo()
    cv2.imwrite(os.path.join(folder, "citgo_template.png"), logo)
    rows = []
    for i in range(1, count + 1):
        img, ((x0, y0), (x1, y1)) = render_logo_scene(rng, logo)
        name = f"citgo{i}.jpeg"
        cv2.imwrite(os.path.join(folder, name), img,
                    [cv2.IMWRITE_JPEG_QUALITY, int(rng.integers(60, 92))])
        rows.append((f"./test_images_citgo/{name}", f"(({x0},{y0}), ({x1}, {y1}))"))
        if progress is not None:
            progress(i, count)
    path = os.path.join(folder, "test_citgo.csv")
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)
    return path


# ---------------------------------------------------------------- map set

def render_map(rng: np.random.Generator) -> np.ndarray:
    """A floor plan (uint8 BGR): grey unknown, white rooms and corridors, black walls."""
    free = np.zeros((MAP_H, MAP_W), np.uint8)
    for _ in range(int(rng.integers(5, 8))):  # long corridors
        if rng.random() < 0.5:
            y, x = int(rng.integers(60, MAP_H - 100)), int(rng.integers(0, MAP_W // 2))
            free[y:y + int(rng.integers(25, 45)), x:x + int(rng.integers(300, MAP_W))] = 255
        else:
            x, y = int(rng.integers(60, MAP_W - 100)), int(rng.integers(0, MAP_H // 2))
            free[y:y + int(rng.integers(250, MAP_H)), x:x + int(rng.integers(25, 45))] = 255
    for _ in range(int(rng.integers(10, 18))):  # rooms and alcoves
        x, y = int(rng.integers(0, MAP_W - 40)), int(rng.integers(0, MAP_H - 40))
        free[y:y + int(rng.integers(10, 70)), x:x + int(rng.integers(10, 90))] = 255
    for _ in range(int(rng.integers(2, 4))):  # diagonal passages
        p0 = (int(rng.integers(100, MAP_W - 100)), int(rng.integers(100, MAP_H - 100)))
        p1 = (p0[0] + int(rng.integers(-150, 150)), p0[1] + int(rng.integers(-150, 150)))
        cv2.line(free, p0, p1, 255, int(rng.integers(18, 35)))
    img = np.full((MAP_H, MAP_W), UNKNOWN, np.uint8)
    img[free > 0] = FREE
    walls = cv2.morphologyEx(free, cv2.MORPH_GRADIENT, np.ones((3, 3), np.uint8)) > 0
    img[walls & (free > 0)] = WALL
    for _ in range(int(rng.integers(3, 6))):  # hatching (stairs) and scan speckle
        x, y = int(rng.integers(0, MAP_W - 80)), int(rng.integers(0, MAP_H - 30))
        for k in range(int(rng.integers(3, 8))):
            cv2.line(img, (x + 12 * k, y), (x + 12 * k + 8, y + 10), WALL, 1)
    speckle = rng.random((MAP_H, MAP_W)) < 0.002
    img[speckle & (free > 0)] = 120
    return cv2.cvtColor(img, cv2.COLOR_GRAY2BGR)


def cut_scrap(rng: np.random.Generator, world: np.ndarray) -> Tuple[np.ndarray, Box]:
    """A scrap with structure cut from the map and resized; its inclusive box in the map."""
    gray = cv2.cvtColor(world, cv2.COLOR_BGR2GRAY)
    for _ in range(200):
        w, h = int(rng.integers(25, 70)), int(rng.integers(20, 50))
        x, y = int(rng.integers(0, MAP_W - w)), int(rng.integers(0, MAP_H - h))
        crop = gray[y:y + h, x:x + w]
        if (crop == WALL).mean() < 0.04 or (crop == FREE).mean() < 0.2:
            continue
        # Unique, as a scrap a person would pick to localise: nothing else in the map looks
        # like it (a plain straight corridor wall is everywhere).
        res = cv2.matchTemplate(gray, crop, cv2.TM_CCOEFF_NORMED)
        res[max(0, y - h // 2):y + h // 2 + 1, max(0, x - w // 2):x + w // 2 + 1] = -1
        if res.max() < UNIQUE_NCC:
            break
    s = rng.uniform(1.0, 1.6)
    sw, sh = s * rng.uniform(0.95, 1.05), s * rng.uniform(0.95, 1.05)
    scrap = cv2.resize(world[y:y + h, x:x + w], (int(round(w * sw)), int(round(h * sh))),
                       interpolation=cv2.INTER_LINEAR)
    return scrap, ((x, y), (x + w - 1, y + h - 1))


def generate_map_dataset(out_dir: str, count: int = 16, seed: int = 0,
                         progress: Progress = None) -> str:
    """Write ``out_dir/test_images_localization/`` (map, scraps, test_localization.csv)."""
    rng = np.random.default_rng(seed)
    folder = os.path.join(out_dir, "test_images_localization")
    os.makedirs(folder, exist_ok=True)
    world = render_map(rng)
    cv2.imwrite(os.path.join(folder, "basement_fixed.png"), world)
    rows = []
    for i in range(1, count + 1):
        scrap, ((x0, y0), (x1, y1)) = cut_scrap(rng, world)
        name = f"map_scrap{i}.png"
        cv2.imwrite(os.path.join(folder, name), scrap)
        rows.append((f"./test_images_localization/{name}", f"(({x0},{y0}), ({x1},{y1}))"))
        if progress is not None:
            progress(i, count)
    path = os.path.join(folder, "test_localization.csv")
    with open(path, "w", newline="") as f:
        csv.writer(f).writerows(rows)
    return path


def main(argv: Optional[List[str]] = None) -> int:
    """CLI: regenerate a logo or map dataset folder."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("kind", choices=["logo", "map"])
    ap.add_argument("out_dir")
    ap.add_argument("--count", type=int, default=None)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    if args.kind == "logo":
        print(generate_logo_dataset(args.out_dir, args.count or 24, args.seed))
    else:
        print(generate_map_dataset(args.out_dir, args.count or 16, args.seed))
    return 0


if __name__ == "__main__":
    sys.exit(main())
