"""Ground homography (Module 2) and the lane lookahead point."""
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visual_servoing_tesse.geometry.camera import CameraMount, PinholeCamera
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.geometry.homography import (LANE_SLOPE_MAX, GroundHomography,
                                                       lane_lookahead, line_from_u_of_v)

CAMERAS = [(720, 480, 60), (640, 360, 60), (1280, 720, 50)]


def make(w=720, h=480, fov=60, mount=None):
    cam = PinholeCamera.from_fov(w, h, math.radians(fov),
                                 mount or default_robot().camera())   # None: robot.yaml's
    return cam, GroundHomography(cam)


@pytest.mark.parametrize("w,h,fov", CAMERAS)
def test_ground_pixel_ground_round_trip(w, h, fov):
    cam, hom = make(w, h, fov)
    rng = np.random.default_rng(4)
    xy = np.column_stack([rng.uniform(2.0, 40.0, 200), rng.uniform(-8.0, 8.0, 200)])
    uv = hom.grounds_to_pixel(xy)
    # cv2.findHomography is good to ~1e-6 relative: a thousandth of a pixel, < 1 mm at 40 m.
    np.testing.assert_allclose(uv, cam.project(np.column_stack([xy, np.zeros(200)])), atol=2e-3)
    np.testing.assert_allclose(hom.pixels_to_ground(uv), xy, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("w,h,fov", CAMERAS)
def test_pixel_to_ground_agrees_with_ray_casting(w, h, fov):
    cam, hom = make(w, h, fov)
    v, u = np.mgrid[int(cam.horizon_v()) + 2:h:17, 0:w:23]
    uv = np.column_stack([u.ravel(), v.ravel()]).astype(float)
    np.testing.assert_allclose(hom.pixels_to_ground(uv), cam.intersect_plane(uv)[:, :2],
                               rtol=3e-5, atol=1e-4)


@settings(max_examples=50, deadline=None)
@given(x=st.floats(0.3, 60.0), y=st.floats(-10.0, 10.0),
       mx=st.floats(-1.0, 2.0), my=st.floats(-1.0, 1.0), mz=st.floats(0.5, 2.0))
def test_round_trip_any_mount(x, y, mx, my, mz):
    cam, hom = make(mount=CameraMount(mx, my, mz))
    gx = mx + x
    uv = hom.ground_to_pixel((gx, y))
    assert uv is not None
    back = hom.pixel_to_ground(uv)
    assert back is not None
    assert back == pytest.approx((gx, y), rel=1e-6, abs=1e-6)


def test_handout_mount_known_pixel():
    cam, hom = make()
    # Straight ahead of the camera, 10 m away: the centre column, f*h/d below the centre.
    uv = hom.ground_to_pixel((1.5 + 10.0, 0.05))
    assert uv == pytest.approx((359.5, 239.5 + 415.692 * 1.03 / 10.0), abs=1e-3)


def test_rejects_horizon_above_and_nan():
    cam, hom = make()
    hv = cam.horizon_v()
    assert hom.pixel_to_ground((360.0, hv)) is None
    assert hom.pixel_to_ground((360.0, hv - 30.0)) is None
    assert hom.pixel_to_ground((10.0, 0.0)) is None
    assert hom.pixel_to_ground((float("nan"), 400.0)) is None
    assert hom.pixel_to_ground((360.0, float("inf"))) is None
    assert hom.pixel_to_ground((360.0, hv + 1.0)) is not None
    assert hom.ground_to_pixel((1.0, 0.0)) is None   # behind the camera (camera at x = 1.5)


def test_line_from_u_of_v_vertical_is_finite_and_float32_safe():
    m, b = line_from_u_of_v(0.0, 359.5)
    assert abs(m) == LANE_SLOPE_MAX and math.isfinite(b)
    m32, b32 = np.float32(m), np.float32(b)
    # Evaluated by row, as the convention says, the float32 line stays on the column.
    for v in (250.0, 400.0, 479.0):
        assert (v - float(b32)) / float(m32) == pytest.approx(359.5, abs=0.05)
    m, b = line_from_u_of_v(0.5, 100.0)   # u = 0.5 v + 100  ->  v = 2 u - 200
    assert (m, b) == pytest.approx((2.0, -200.0))


@pytest.mark.parametrize("w,h,fov", CAMERAS)
@pytest.mark.parametrize("lateral", [0.05, 0.0, 1.0, -2.0])
def test_lookahead_on_straight_ground_line(w, h, fov, lateral):
    cam, hom = make(w, h, fov)
    # The image of the ground line y = lateral, from two projected points.
    uv = hom.grounds_to_pixel([(5.0, lateral), (15.0, lateral)])
    a = (uv[1, 0] - uv[0, 0]) / (uv[1, 1] - uv[0, 1])
    m, b = line_from_u_of_v(a, uv[0, 0] - a * uv[0, 1])
    m, b = float(np.float32(m)), float(np.float32(b))   # what LaneLine carries
    for look in (4.0, 6.0, 10.0):
        p = lane_lookahead(hom, cam, m, b, look)
        assert p is not None
        assert p == pytest.approx((math.sqrt(look ** 2 - lateral ** 2), lateral), abs=2e-3)


def test_lookahead_degenerate_and_unreachable():
    cam, hom = make()
    assert lane_lookahead(hom, cam, float("nan"), 0.0, 6.0) is None
    assert lane_lookahead(hom, cam, 1.0, 0.0, -1.0) is None
    # A horizontal image line at or above the horizon sees no ground.
    assert lane_lookahead(hom, cam, 0.0, cam.horizon_v() - 5.0, 6.0) is None
    # A ground line 8 m to the side is not reached by a 6 m lookahead circle.
    uv = hom.grounds_to_pixel([(5.0, 8.0), (15.0, 8.0)])
    a = (uv[1, 0] - uv[0, 0]) / (uv[1, 1] - uv[0, 1])
    m, b = line_from_u_of_v(a, uv[0, 0] - a * uv[0, 1])
    assert lane_lookahead(hom, cam, m, b, 6.0) is None


def test_a_principal_point_on_the_horizon_row_zero_still_maps():
    """Pixel (0, 0) on the horizon (principal point at the corner, level camera): the
    homography's h[2, 2] is 0 and OpenCV 4.8's fit returns 1e16 entries; the map holds."""
    cam = PinholeCamera(k=np.array([[165.0, 0, 0], [0, 165.0, 0], [0, 0, 1]]), width=16,
                        height=165, mount=CameraMount(x=0.0, y=0.0, z=1.0))
    hom = GroundHomography(cam)
    x, y = hom.pixel_to_ground((0.0, 82.5))           # 1 m high, f 165 px: 2 m ahead
    assert abs(x - 2.0) < 1e-9 and abs(y) < 1e-9
    assert hom.pixel_to_ground((0.0, 0.2)) is None    # within the horizon margin
    uv = hom.grounds_to_pixel([[5.0, 1.0]])[0]
    assert np.allclose(uv, cam.project(np.array([[5.0, 1.0, 0.0]]))[0], atol=1e-6)
