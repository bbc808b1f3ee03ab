"""Pinhole camera and mount: K from FOV, projection, back-projection, the extrinsic."""
import math

import numpy as np
import pytest

from visual_servoing_tesse.geometry.camera import (CameraMount, PinholeCamera,
                                                   intrinsics_from_fov, validate_k)
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera


def test_extrinsic_matches_reference():
    assert SEG_MOUNT == CameraMount(1.50, 0.05, 1.03)       # the handout's, robot.yaml
    np.testing.assert_allclose(SEG_MOUNT.extrinsic(), [[0, -1, 0, 0.05],
                                                      [0, 0, -1, 1.03],
                                                      [1, 0, 0, -1.5]])


def test_k_from_fov_tesse_default():
    k = intrinsics_from_fov(720, 480, math.radians(60))
    assert k[0, 0] == pytest.approx(415.692, abs=1e-3)
    assert k[1, 1] == k[0, 0]
    assert (k[0, 2], k[1, 2]) == (359.5, 239.5)
    with pytest.raises(ValueError):
        intrinsics_from_fov(0, 480, 1.0)


def test_validate_k_rejects_zero_and_nan():
    with pytest.raises(ValueError):
        validate_k(np.zeros((3, 3)))
    bad = intrinsics_from_fov(64, 48, 1.0)
    bad[0, 2] = np.nan
    with pytest.raises(ValueError):
        validate_k(bad)


@pytest.mark.parametrize("w,h,fov", [(720, 480, 60), (640, 360, 60), (1280, 720, 50)])
def test_ground_round_trip(w, h, fov):
    cam = PinholeCamera.from_fov(w, h, math.radians(fov), SEG_MOUNT)
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(3, 30, 50), rng.uniform(-5, 5, 50), np.zeros(50)])
    uv = cam.project(pts)
    back = cam.intersect_plane(uv, 0.0)
    np.testing.assert_allclose(back, pts, atol=1e-9)


def test_known_pixel_and_horizon():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    f = cam.k[0, 0]
    # a point on the camera's axis line, 3.5 m ahead of the camera, on the ground
    u, v = cam.project([[5.0, 0.05, 0.0]])[0]
    assert u == pytest.approx(359.5)
    assert v == pytest.approx(239.5 + f * 1.03 / 3.5)
    # a point 1 m to the left appears left of centre
    assert cam.project([[5.0, 1.05, 0.0]])[0, 0] < 359.5
    assert cam.horizon_v() == 239.5
    assert np.isnan(cam.intersect_plane([[360.0, 200.0]])).all()   # above the horizon
    assert np.isnan(cam.project([[1.0, 0.0, 0.0]])).all()          # behind the camera


@pytest.mark.parametrize("change", [
    {(0, 0): 0.0}, {(1, 1): -400.0}, {(2, 2): 0.0}, {(2, 0): 0.1}, {(1, 0): 3.0},
    {(0, 2): np.inf}, {(1, 2): np.nan},
])
def test_validate_k_rejects_unusable_matrices(change):
    k = intrinsics_from_fov(64, 48, 1.0)
    for idx, v in change.items():
        k[idx] = v
    with pytest.raises(ValueError, match="not a valid pinhole"):
        validate_k(k)


def test_validate_k_rejects_wrong_length():
    with pytest.raises(ValueError, match="9 numbers"):
        validate_k([1.0, 2.0])


def test_camera_rejects_zero_size_and_a_mount_underground():
    k = intrinsics_from_fov(64, 48, 1.0)
    with pytest.raises(ValueError, match="must be positive"):
        PinholeCamera(k, 0, 48, SEG_MOUNT)
    with pytest.raises(ValueError, match="above the ground"):
        CameraMount(1.5, 0.05, -1.03)
    with pytest.raises(ValueError, match="finite"):
        CameraMount(float("nan"), 0.05, 1.03)


def test_the_mount_is_the_callers():
    """No default mount: a camera sits where its caller's robot description puts it."""
    k = intrinsics_from_fov(64, 48, 1.0)
    with pytest.raises(TypeError):
        PinholeCamera(k, 64, 48)
    with pytest.raises(TypeError):
        PinholeCamera.from_fov(64, 48, 1.0)
    low = CameraMount(0.5, 0.0, 0.3)
    assert PinholeCamera.from_fov(64, 48, 1.0, low).mount == low


def test_camera_does_not_import_the_robot_description():
    """geometry/camera.py is below robot.py (which builds CameraMounts): no import back."""
    import inspect

    from visual_servoing_tesse.geometry import camera, camera_info
    for module in (camera, camera_info):
        assert "robot" not in {n.split(".")[-1] for n in _imports(inspect.getsource(module))}


def _imports(source):
    import ast
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            yield node.module or ""
        elif isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
