"""Property tests (hypothesis) for the vision functions on random seg images of random sizes.

ConeDetector.detect and LaneFinder.find must never raise on an HxWx3/4 uint8 image,
whatever its content, size, the camera's K or the (in-bounds) parameters; a cone box
lies inside the image (and below the horizon when one is given) and agrees with the
mask; a lane line is None or finite.
"""
import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import cameras

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.vision.cone import ConeDetector, ConeDetectorParams
from visual_servoing_tesse.vision.lane import LaneFinder, LaneFinderParams
from visual_servoing_tesse.vision.paint import PaintMask, PaintMaskParams
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

CONE = (194, 253, 94)
LANE = (22, 20, 182)
HOOD = (222, 210, 168)
#: The label colors that matter plus near misses (Guard, crosswalk paint) and the sky.
PALETTE = [CONE, LANE, HOOD, (184, 249, 72), (13, 18, 230), (196, 251, 96), (20, 21, 180),
           (255, 255, 255), (0, 0, 0), (90, 90, 90)]


def seg_image(seed: int, h: int, w: int, channels: int, shapes: int) -> np.ndarray:
    """A random 'segmentation' image: palette blobs, lines and speckle on a palette ground."""
    rng = np.random.default_rng(seed)
    img = np.empty((h, w, 3), np.uint8)
    img[:] = PALETTE[rng.integers(len(PALETTE))]
    for _ in range(shapes):
        color = tuple(int(c) for c in PALETTE[rng.integers(len(PALETTE))])
        kind = rng.integers(4)
        p0 = (int(rng.integers(-w // 2, w + w // 2)), int(rng.integers(-h // 2, h + h // 2)))
        p1 = (int(rng.integers(-w // 2, w + w // 2)), int(rng.integers(-h // 2, h + h // 2)))
        if kind == 0:
            cv2.rectangle(img, p0, p1, color, -1)
        elif kind == 1:
            cv2.line(img, p0, p1, color, int(rng.integers(1, 6)))
        elif kind == 2:
            cv2.circle(img, p0, int(rng.integers(1, max(2, max(h, w) // 3))), color, -1)
        else:
            n = int(rng.integers(1, h * w + 1))
            img[rng.integers(0, h, n), rng.integers(0, w, n)] = color
    if rng.random() < 0.5:   # a hood across the bottom
        img[int(h * rng.uniform(0.6, 1.0)):] = HOOD
    if channels == 4:
        img = np.dstack([img, rng.integers(0, 256, (h, w), dtype=np.uint8)])
    return img


images = st.builds(seg_image, seed=st.integers(0, 2 ** 32 - 1), h=st.integers(1, 96),
                   w=st.integers(1, 128), channels=st.sampled_from([3, 4]),
                   shapes=st.integers(0, 12))

cone_params = st.builds(
    ConeDetectorParams, color_tolerance=st.integers(0, 8), min_area_px=st.integers(1, 50),
    min_fill=st.floats(0.0, 1.0), max_width_over_height=st.floats(0.5, 50.0),
    edge_margin_px=st.integers(0, 20))


@settings(max_examples=300, deadline=None)
@given(image=images, params=cone_params, hood=st.booleans(),
       horizon=st.none() | st.floats(-50.0, 200.0),
       hood_v=st.none() | st.floats(-10.0, 200.0))
def test_cone_detect_never_raises_and_boxes_lie_inside(image, params, hood, horizon, hood_v):
    h, w = image.shape[:2]
    det = ConeDetector(CONE, params, hood_rgb=HOOD if hood else None, hood_v=hood_v,
                       horizon_v=horizon)
    out = det.detect(image)
    assert det.mask.shape == (h, w)
    if out is None:
        return
    u0, v0, u1, v1 = out.bbox
    assert 0 <= u0 <= u1 <= w - 1 and 0 <= v0 <= v1 <= h - 1
    if horizon is not None:
        # the cone stands on the ground: its blob reaches below the horizon (a cone taller
        # than the camera may reach above it)
        assert v1 >= min(h, max(0, int(horizon)))
    assert out.image_size == (w, h)
    bu, bv = out.bottom_center_px
    assert u0 <= bu <= u1 and bv == v1 + 0.5
    cu, cv = out.centroid_px
    assert u0 <= cu <= u1 and v0 <= cv <= v1
    box_area = (u1 - u0 + 1) * (v1 - v0 + 1)
    assert params.min_area_px <= out.area_px <= box_area
    assert out.area_px >= params.min_fill * box_area - 1e-9
    assert np.count_nonzero(det.mask[v0:v1 + 1, u0:u1 + 1]) >= out.area_px
    m = params.edge_margin_px
    assert out.touches_left == (u0 <= m) and out.touches_right == (u1 >= w - 1 - m)
    assert out.touches_top == (v0 <= m)




lane_params = st.builds(
    LaneFinderParams, color_tolerance=st.integers(0, 8), sky_margin_px=st.integers(0, 50),
    fit_far_m=st.floats(3.0, 200.0), dilate_px=st.integers(1, 31),
    hough_threshold=st.integers(1, 40), hough_min_length_px=st.integers(1, 40),
    hough_max_gap_px=st.integers(0, 40), max_heading_deg=st.floats(10.0, 90.0),
    window_m=st.floats(0.05, 3.0), seed_window_m=st.floats(0.1, 5.0),
    curve_min_span_m=st.floats(0.5, 100.0), max_curvature=st.floats(0.0, 10.0),
    tangent_at_m=st.floats(0.5, 100.0), fit_sigma_m=st.floats(0.5, 1000.0),
    min_rows=st.integers(2, 30))


@settings(max_examples=200, deadline=None)
@given(data=st.data(), image=images, default=st.booleans(), hood=st.booleans(),
       with_camera=st.booleans())
def test_lane_find_never_raises_and_lines_are_finite(data, image, default, hood, with_camera):
    h, w = image.shape[:2]
    params = LaneFinderParams() if default else data.draw(lane_params)
    cam = data.draw(cameras(w, h)) if with_camera else PinholeCamera.from_fov(
        w, h, math.radians(60), SEG_MOUNT)
    finder = LaneFinder(LANE, params, camera=cam, hood_rgb=HOOD if hood else None)
    line = finder.find(image)
    if finder.mask is not None:
        assert finder.mask.shape == (h, w)
    if line is not None:
        assert math.isfinite(line.m) and math.isfinite(line.b)


@settings(max_examples=50, deadline=None)
@given(image=images, dw=st.integers(1, 5))
def test_lane_find_on_an_image_of_another_size_raises_value_error(image, dw):
    h, w = image.shape[:2]
    cam = PinholeCamera.from_fov(w + dw, h, math.radians(60), SEG_MOUNT)
    with pytest.raises(ValueError, match="camera is"):
        LaneFinder(LANE, LaneFinderParams(), camera=cam).find(image)


@settings(max_examples=100, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), h=st.integers(24, 160), w=st.integers(24, 200),
       n=st.integers(1, 3))
def test_lane_find_on_drawn_stripes_gives_finite_lines(seed, h, w, n):
    """Lane-colored stripes from the bottom toward the horizon (the Hough and fit paths)."""
    rng = np.random.default_rng(seed)
    img = np.full((h, w, 3), 90, np.uint8)
    cam = PinholeCamera.from_fov(w, h, math.radians(rng.uniform(30, 100)), SEG_MOUNT)
    horizon = int(cam.horizon_v())
    for _ in range(n):
        p0 = (int(rng.integers(0, w)), h - 1)
        p1 = (int(rng.integers(0, w)), int(rng.integers(horizon + 1, h)))
        cv2.line(img, p0, p1, LANE, int(rng.integers(1, 5)))
    line = LaneFinder(LANE, LaneFinderParams(), camera=cam).find(img)
    if line is not None:
        assert math.isfinite(line.m) and math.isfinite(line.b)


@settings(max_examples=100, deadline=None)
@given(data=st.data(), image=images, with_camera=st.booleans(), frames=st.integers(1, 3))
def test_paint_find_never_raises_and_lines_are_finite(data, image, with_camera, frames):
    """The paint mask source (RGB camera) on any image, a few frames in a row (it tracks)."""
    h, w = image.shape[:2]
    cam = data.draw(cameras(w, h)) if with_camera else PinholeCamera.from_fov(
        w, h, math.radians(60), SEG_MOUNT)
    p = PaintMaskParams(near_m=data.draw(st.floats(0.0, 10.0)),
                        max_width_m=data.draw(st.floats(0.1, 2.0)))
    finder = LaneFinder(PaintMask(p), LaneFinderParams(), camera=cam, corridor=p.corridor())
    for _ in range(frames):
        line = finder.find(image)
        if line is not None:
            assert math.isfinite(line.m) and math.isfinite(line.b)
        if finder.mask is not None:
            assert finder.mask.shape == (h, w)
