"""Lane line reduction: dashed, double, vertical, bends, crosswalk paint; the ground curve fit."""
import math

import numpy as np
import pytest
import synthetic_seg as ss

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import (LANE_SLOPE_MAX, GroundHomography,
                                                       lane_lookahead)
from visual_servoing_tesse.vision.ground_curve import fit_curve, trimmed_fit
from visual_servoing_tesse.vision.lane import LaneFinder, LaneFinderParams
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

LOOK = 6.0
CAM = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
HOM = GroundHomography(CAM)


def finder(cam=CAM, **kw):
    return LaneFinder(ss.LANE, LaneFinderParams(tangent_at_m=LOOK, **kw), camera=cam,
                      hood_rgb=ss.HOOD)


def lookahead_error(lane, cam=CAM, hom=HOM, **render_kw):
    line = finder(cam).find(ss.render(cam, lane=lane, **render_kw))
    assert line is not None
    m, b = float(np.float32(line.m)), float(np.float32(line.b))   # as LaneLine carries them
    p = lane_lookahead(hom, cam, m, b, LOOK)
    assert p is not None
    off, _ = lane.offset_and_s(np.array([p[0]]), np.array([p[1]]))
    assert math.hypot(*p) == pytest.approx(LOOK, abs=1e-3)
    return abs(float(off[0])), line


@pytest.mark.parametrize("y0", [0.05, 0.6, -1.2])
@pytest.mark.parametrize("style", ["dashed", "double", "solid"])
def test_straight_lines(style, y0):
    lane = ss.Lane(y0=y0, dashed=style == "dashed", double=style == "double",
                   separation=0.27, gap=4.5)
    err, _ = lookahead_error(lane)
    assert err <= 0.03


@pytest.mark.parametrize("radius", [25.0, -25.0])
@pytest.mark.parametrize("style", ["dashed", "double"])
def test_bends_of_25_m(style, radius):
    lane = ss.Lane(y0=0.05, radius=radius, dashed=style == "dashed", double=style == "double",
                   separation=0.27, gap=4.5)
    err, _ = lookahead_error(lane)
    assert err <= 0.05


def test_double_line_gives_the_middle_not_a_border():
    # Wide apart so that one border is 0.35 m from the centre.
    lane = ss.Lane(y0=0.8, double=True, separation=0.7)
    err, _ = lookahead_error(lane)
    assert err <= 0.03


def test_car_on_the_line_gives_a_vertical_line():
    lane = ss.Lane(y0=0.05)    # right under the camera: the image column of the centre
    err, line = lookahead_error(lane)
    assert err <= 0.01
    assert abs(line.m) >= 1000.0 or abs(line.m) == LANE_SLOPE_MAX
    assert line.u_at(400.0) == pytest.approx(CAM.k[0, 2], abs=0.5)


def test_crosswalk_paint_is_ignored():
    lane = ss.Lane(y0=0.3, dashed=True, gap=4.5)
    err, _ = lookahead_error(lane, crosswalk=(5.0, 9.0))
    assert err <= 0.03
    assert finder().find(ss.render(CAM, crosswalk=(5.0, 9.0))) is None


def test_no_lane_no_line():
    assert finder().find(ss.render(CAM)) is None
    assert finder().find(ss.render(CAM, lookalikes=True)) is None


@pytest.mark.parametrize("w,h,fov", [(640, 360, 60), (1280, 720, 50)])
def test_other_sizes_and_fov(w, h, fov):
    cam = PinholeCamera.from_fov(w, h, math.radians(fov), SEG_MOUNT)
    hom = GroundHomography(cam)
    for lane in (ss.Lane(y0=-0.5, dashed=True, gap=4.5, radius=25.0),
                 ss.Lane(y0=0.4, double=True, separation=0.27)):
        err, _ = lookahead_error(lane, cam, hom)
        assert err <= 0.05


def test_finder_rejects_bad_input():
    with pytest.raises(ValueError):
        finder().find(np.zeros((480, 720), np.uint8))
    with pytest.raises(ValueError):
        finder().find(np.zeros((360, 640, 3), np.uint8))   # not the camera's size


# --- the ground curve -------------------------------------------------------------------------
def test_circle_fit_is_exact_on_a_circle_and_a_line():
    t = np.linspace(0.1, 0.8, 40)
    x, y = 25.0 * np.sin(t), 25.0 * (1 - np.cos(t)) + 0.3
    curve = fit_curve(x, y)
    assert curve.curvature == pytest.approx(1 / 25.0, rel=1e-6)
    np.testing.assert_allclose(curve.distance(x, y), 0.0, atol=1e-7)
    xl = np.linspace(3, 20, 30)
    line = fit_curve(xl, 0.2 * xl - 1.0)
    assert line.curvature < 1e-9
    np.testing.assert_allclose(line.distance(xl, 0.2 * xl - 1.0), 0.0, atol=1e-7)
    # Distance is metric: 0.5 m to the side of the line.
    n = np.array([-0.2, 1.0]) / math.hypot(0.2, 1.0)
    assert abs(line.distance(10 + 0.5 * n[0], 1.0 + 0.5 * n[1])) == pytest.approx(0.5, rel=1e-6)


def test_trimmed_fit_drops_outliers_and_meets_the_range():
    rng = np.random.default_rng(0)
    x = np.linspace(4, 20, 60)
    y = np.full(60, 1.0) + rng.normal(0, 0.01, 60)
    y[::10] += 3.0       # another marker's pixels
    curve = trimmed_fit(x, y, trim=0.5)
    point, tangent = curve.meet_range(6.0, (4.0, 1.0))
    assert point == pytest.approx((math.sqrt(35.0), 1.0), abs=0.02)
    assert tangent == pytest.approx((1.0, 0.0), abs=0.01)
    assert curve.meet_range(0.5, (4.0, 1.0)) is None
    point, _ = curve.closest_to_origin()
    assert point == pytest.approx((0.0, 1.0), abs=0.02)
