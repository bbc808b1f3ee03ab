"""Property tests (hypothesis) for the ground homography on random cameras and mounts.

For any valid K (random size, focal lengths, principal point, aspect) and any level
CameraMount, GroundHomography must agree with the pinhole model (PinholeCamera) and
round-trip: ground -> pixel -> ground, and pixel (below the horizon) -> ground -> pixel.
Pixels at or above the horizon, and non-finite ones, give no ground point.
"""
import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from strategies import cameras

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography


#: cv2.findHomography's fit is good to about 1e-6 of the coordinates: [px] and [-].
PX_TOL, REL_TOL = 1e-3, 1e-5
NEAREST_CALIBRATION_M = 2.0   # [m] ahead of the camera: ground_calibration_points' first row


def assert_pixels_close(uv, expected):
    """Within PX_TOL plus REL_TOL of the pixel's size (far off-image pixels are large)."""
    uv, expected = np.asarray(uv, float), np.asarray(expected, float)
    err = float(np.hypot(*(uv - expected)))
    assert err <= PX_TOL + REL_TOL * float(np.hypot(*expected)), (uv, expected, err)


def ground_tolerance(cam: PinholeCamera, xy) -> float:
    """[m] PX_TOL on the ground (near the horizon a pixel spans depth^2 / (f z) metres,
    depth = the point's distance ahead of the camera), plus REL_TOL of the coordinates
    the fit works in: the larger of the point's range from the camera and its distance
    from base_link_gt's origin (a point just ahead of the camera but far to the side of a
    wide camera, or a camera mounted far forward, carries the fit's relative error of that
    size, not of its small forward depth). The fit is never better than REL_TOL of its
    calibration grid's nearest row (2 m ahead): points nearer are extrapolated."""
    x, y = float(xy[0]), float(xy[1])
    depth = x - cam.mount.x
    scale = max(math.hypot(depth, y - cam.mount.y), math.hypot(x, y), NEAREST_CALIBRATION_M)
    return 2 * REL_TOL * scale + PX_TOL * depth ** 2 / (cam.k[1, 1] * cam.mount.z)


@settings(max_examples=300, deadline=None)
@given(cam=cameras(), depth=st.floats(0.5, 60.0), side=st.floats(-1.0, 1.0))
def test_ground_pixel_ground_round_trip(cam, depth, side):
    """A ground point ahead of the camera (within +-45 deg) -> pixel -> the same point."""
    hom = GroundHomography(cam)
    xy = (cam.mount.x + depth, cam.mount.y + side * depth)
    uv = hom.ground_to_pixel(xy)
    assert uv is not None
    assert_pixels_close(uv, cam.project([[xy[0], xy[1], 0.0]])[0])
    # Within horizon_margin_px (0.5 px) of the horizon no ground point is trusted (None).
    assume(uv[1] - cam.horizon_v() > hom.horizon_margin_px + PX_TOL)
    back = hom.pixel_to_ground(uv)
    assert back is not None
    tol = ground_tolerance(cam, xy)
    np.testing.assert_allclose(back, xy, atol=tol)
    np.testing.assert_allclose(back, cam.intersect_plane([uv])[0, :2], atol=tol)


@settings(max_examples=300, deadline=None)
@given(cam=cameras(), fu=st.floats(0.0, 1.0), fv=st.floats(0.0, 1.0))
def test_pixel_ground_pixel_round_trip_below_the_horizon(cam, fu, fv):
    hom = GroundHomography(cam)
    v_min = cam.horizon_v() + 1.0            # a pixel clear of the horizon
    assume(v_min < cam.height - 1.0)
    uv = (fu * (cam.width - 1.0), v_min + fv * (cam.height - 1.0 - v_min))
    xy = hom.pixel_to_ground(uv)
    assert xy is not None
    assert xy[0] > cam.mount.x                # in front of the camera
    truth = cam.intersect_plane([uv])[0, :2]
    np.testing.assert_allclose(xy, truth, atol=ground_tolerance(cam, truth))
    assert_pixels_close(hom.ground_to_pixel(xy), uv)


@settings(max_examples=200, deadline=None)
@given(cam=cameras(), fu=st.floats(0.0, 1.0), above=st.floats(0.0, 2000.0),
       bad=st.sampled_from([math.nan, math.inf, -math.inf]))
def test_at_or_above_horizon_and_non_finite_pixels_give_nothing(cam, fu, above, bad):
    hom = GroundHomography(cam)
    u = fu * (cam.width - 1.0)
    assert hom.pixel_to_ground((u, cam.horizon_v() - above)) is None
    assert hom.pixel_to_ground((bad, cam.height - 1.0)) is None
    assert hom.pixel_to_ground((u, bad)) is None
    behind = (cam.mount.x - 1.0, cam.mount.y)
    assert hom.ground_to_pixel(behind) is None
