"""The cone's centre from its box: homography route far away, box-edge geometry up close."""
import math

import numpy as np
import pytest
import synthetic_seg as ss

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.cone_range import ConeLocator
from visual_servoing_tesse.robot import default_robot
from visual_servoing_tesse.vision.cone import ConeDetection, ConeDetector, ConeDetectorParams

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

CAMERAS = [(720, 480, 60), (640, 360, 60), (1280, 720, 50)]


def detect(cam, xy):
    img = ss.render(cam, cone=xy)
    return ConeDetector(ss.CONE, ConeDetectorParams(), hood_rgb=ss.HOOD).detect(img)


def test_edges_of_the_model_in_closed_form():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    loc = ConeLocator(cam)
    d = loc.dims
    assert d == default_robot().cone          # the prior: robot.yaml's cone
    x0, y0 = 8.0, 0.05            # straight ahead of the camera
    left, top, right, bottom = loc.predicted_edges(x0, y0)
    f, cy, cx = cam.k[1, 1], cam.k[1, 2], cam.k[0, 2]
    assert bottom == pytest.approx(cy + f * 1.03 / (x0 - d.r_base - 1.5), abs=1e-3)
    assert top == pytest.approx(cy + f * (1.03 - d.height) / (x0 + d.r_top - 1.5), abs=1e-3)
    depth = x0 - 1.5
    half = math.asin(d.r_base / depth)
    assert right - cx == pytest.approx(f * math.tan(half), rel=2e-3)   # 96-gon base circle
    assert cx - left == pytest.approx(f * math.tan(half), rel=2e-3)


def test_ground_contact_route_is_exact_on_exact_edges():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    loc = ConeLocator(cam, refine=False)
    for x0, y0 in [(6.0, 0.05), (10.0, 1.0), (15.0, -2.0)]:
        left, _, right, bottom = loc.predicted_edges(x0, y0)
        est = loc.from_ground_contact((0.5 * (left + right), bottom))
        assert est == pytest.approx((x0, y0), abs=0.01 * math.hypot(x0, y0) / 15.0 + 0.005)


@pytest.mark.parametrize("w,h,fov", CAMERAS)
@pytest.mark.parametrize("xy", [(5.5, 0.0), (7.0, 1.5), (10.0, -1.0), (15.0, 0.5)])
def test_far_cone_with_visible_base(w, h, fov, xy):
    cam = PinholeCamera.from_fov(w, h, math.radians(fov), SEG_MOUNT)
    det = detect(cam, xy)
    assert det is not None and not det.touches_bottom
    rng = math.hypot(*xy)
    for refine in (False, True):
        est = ConeLocator(cam, refine=refine).locate(det)
        assert math.hypot(est[0] - xy[0], est[1] - xy[1]) <= 0.03 * rng


@pytest.mark.parametrize("w,h,fov", CAMERAS)
@pytest.mark.parametrize("xy", [(2.6, 0.0), (2.8, 0.3), (3.2, -0.4), (3.8, 0.0)])
def test_close_cone_with_hidden_base(w, h, fov, xy):
    cam = PinholeCamera.from_fov(w, h, math.radians(fov), SEG_MOUNT)
    det = detect(cam, xy)
    assert det is not None and det.touches_bottom
    loc = ConeLocator(cam)
    est = loc.locate(det)
    assert est is not None
    assert math.hypot(est[0] - xy[0], est[1] - xy[1]) <= 0.03
    # The homography route would read the hood line as the ground contact: metres off.
    naive = loc.from_ground_contact(det.bottom_center_px)
    assert naive is None or naive[0] > xy[0] + 0.5


def test_close_cone_cut_by_the_image_side():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    xy = (3.0, 1.35)    # the left part is out of the frame
    det = detect(cam, xy)
    assert det is not None and det.touches_left and det.touches_bottom
    est = ConeLocator(cam).locate(det)
    assert math.hypot(est[0] - xy[0], est[1] - xy[1]) <= 0.05


def test_locate_rejects_a_detection_of_another_size():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    det = ConeDetection((10, 10, 20, 30), (15.0, 30.5), 150, (15.0, 20.0), (640, 360),
                        False, False, False, False)
    with pytest.raises(ValueError):
        ConeLocator(cam).locate(det)


def test_a_cone_taller_than_the_camera_is_no_start_up_error():
    from visual_servoing_tesse.geometry.camera import CameraMount
    cam = PinholeCamera.from_fov(720, 480, 1.0, CameraMount(1.5, 0.05, 0.5))
    loc = ConeLocator(cam)                       # the prior cone's top is above the camera
    assert loc.from_top_edge(300.0, 360.0) is None   # no depth from a top above the horizon
    edges = loc.predicted_edges(6.0, 0.0)
    assert edges is not None and edges[1] < cam.k[1, 2] < edges[3]   # straddles the horizon


def test_width_only_fallback():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    loc = ConeLocator(cam, refine=False)
    left, _, right, _ = loc.predicted_edges(6.0, 0.05)
    est = loc.from_width(left, right)
    assert est == pytest.approx((6.0, 0.05), abs=0.05)
    assert np.isfinite(est).all()


def _clip_below_loop(poly, v_occ):
    """Sutherland-Hodgman against one row, vertex by vertex: the reference."""
    out = []
    n = len(poly)
    for i in range(n):
        a, b = poly[i], poly[(i + 1) % n]
        a_in, b_in = a[1] <= v_occ, b[1] <= v_occ
        if a_in:
            out.append(a)
        if a_in != b_in:
            t = (v_occ - a[1]) / (b[1] - a[1])
            out.append(a + t * (b - a))
    return np.array(out).reshape(-1, 2)


def test_clip_below_matches_the_vertex_loop_exactly():
    import cv2
    from visual_servoing_tesse.geometry.cone_range import _clip_below
    rng = np.random.default_rng(3)
    for _ in range(200):
        pts = rng.uniform(0.0, 100.0, (12, 2)).astype(np.float32)
        poly = cv2.convexHull(pts).reshape(-1, 2).astype(np.float64)
        v_occ = float(rng.uniform(-10.0, 110.0))
        np.testing.assert_array_equal(_clip_below(poly, v_occ), _clip_below_loop(poly, v_occ))
