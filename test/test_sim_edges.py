"""The simulator's edge conventions (sim.yaml camera/edges, rgb_camera/blur) render as specified."""
import cv2
import numpy as np
import pytest

from visual_servoing_tesse.config import ConfigError, from_mapping
from visual_servoing_tesse.evaluation.runner import ParkingStart
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.sim.raster import fill_convex, grow_by_pixel
from visual_servoing_tesse.sim.renderer import AA_SAMPLES, CameraParams
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams
from visual_servoing_tesse.sim.scene import L_CONE
from visual_servoing_tesse.sim.simulator import Simulator

LABELS = load_labels()


def sim_at(edges="centre", x=6.0, y=0.4, rgb=None):
    track = ParkingStart("t", cone_in_base=(x, y)).make()
    return Simulator(track, labels=LABELS, camera=CameraParams(edges=edges),
                     rgb_camera=rgb or RgbCameraParams())


def touches(poly: np.ndarray, shape) -> np.ndarray:
    """Brute force, separating axes: does each pixel's square meet the convex polygon?"""
    h, w = shape
    vv, uu = np.mgrid[0:h, 0:w].astype(float)
    corners = np.array([[-0.5, -0.5], [0.5, -0.5], [0.5, 0.5], [-0.5, 0.5]])
    edges = np.roll(poly, -1, axis=0) - poly
    axes = np.vstack([[1.0, 0.0], [0.0, 1.0], np.column_stack([-edges[:, 1], edges[:, 0]])])
    meet = np.ones((h, w), bool)
    for a in axes:
        p = poly @ a
        c = uu[..., None] * a[0] + vv[..., None] * a[1] + (corners @ a)[None, None, :]
        meet &= (c.min(axis=2) <= p.max() + 1e-9) & (c.max(axis=2) >= p.min() - 1e-9)
    return meet


@pytest.mark.parametrize("seed", range(6))
def test_inclusive_fill_is_every_pixel_the_polygon_touches(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform([3, 3], [37, 27], size=(7, 2))
    hull = cv2.convexHull(pts.astype(np.float32), returnPoints=False).ravel()
    poly = pts[hull]
    got = np.zeros((30, 40), np.uint8)
    fill_convex(got, grow_by_pixel(poly), 1)
    np.testing.assert_array_equal(got == 1, touches(poly, got.shape))
    centre = np.zeros_like(got)
    fill_convex(centre, poly, 1)
    assert np.all(got[centre == 1] == 1) and (got == 1).sum() > (centre == 1).sum()


def test_centre_is_the_default_and_bad_values_fail():
    assert CameraParams().edges == "centre" and RgbCameraParams().blur == 0.0
    with pytest.raises(ConfigError):
        CameraParams(edges="fuzzy")


def test_inclusive_cone_is_half_a_pixel_fatter_with_exact_colors():
    centre = sim_at("centre").render_labels() == L_CONE
    sim = sim_at("inclusive")
    incl = sim.render_labels() == L_CONE
    assert np.all(incl[centre])                        # nothing lost
    grown = cv2.dilate(centre.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert np.all(grown[incl])                         # at most one pixel added around
    rows, cols = np.nonzero(centre)
    rows_i, cols_i = np.nonzero(incl)
    for a, b in ((cols.min(), cols_i.min()), (rows.min(), rows_i.min())):
        assert a - b in (0, 1)
    for a, b in ((cols.max(), cols_i.max()), (rows.max(), rows_i.max())):
        assert b - a in (0, 1)
    # width of every row: about one pixel more (half a pixel on each side)
    added = incl.sum(axis=1)[np.unique(rows)] - centre.sum(axis=1)[np.unique(rows)]
    assert 0.6 <= added.mean() <= 1.4
    img = sim.render()
    palette = {tuple(c) for c in sim.renderer.palette.tolist()}
    assert {tuple(c) for c in np.unique(img.reshape(-1, 3), axis=0).tolist()} <= palette


def test_antialiased_pixels_are_the_mean_of_their_samples():
    sim = sim_at("antialiased")
    r = sim.renderer
    img = sim.render().astype(float)
    n = AA_SAMPLES
    fine = r._fine.render_labels(sim.pose)
    h, w = r.height, r.width
    blocks = fine.reshape(h, n, w, n).transpose(0, 2, 1, 3).reshape(h, w, n * n)
    mean = r.palette[blocks].astype(float).mean(axis=2)
    np.testing.assert_allclose(img, mean, atol=0.51)
    pure = np.all(blocks == blocks[..., :1], axis=2)
    np.testing.assert_array_equal(img[pure], r.palette[blocks[pure, 0]])
    # the cone's blended pixels sit on its border in the pixel-centre image
    cone_any = np.any(blocks == L_CONE, axis=2)
    mixed_cone = cone_any & ~pure
    assert mixed_cone.sum() > 20
    centre = sim_at("centre").render_labels() == L_CONE
    border = cv2.dilate(centre.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool) & \
        ~cv2.erode(centre.astype(np.uint8), np.ones((3, 3), np.uint8)).astype(bool)
    assert np.all(border[mixed_cone])
    # the supersampled camera's pixels centre inside the coarse ones: K scales exactly
    k, kf = r.camera.k, r._fine.camera.k
    np.testing.assert_allclose(kf[0, 0], n * k[0, 0])
    np.testing.assert_allclose(kf[:2, 2], n * (k[:2, 2] + 0.5) - 0.5)
    # labels stay the pixel-centre ones
    np.testing.assert_array_equal(r.render_labels(sim.pose), sim_at("centre").render_labels())


def test_rgb_blur_is_a_gaussian_of_its_sigma():
    quiet = dict(noise=0.0)
    sharp = sim_at(rgb=RgbCameraParams(**quiet)).render_rgb()
    blurred = sim_at(rgb=RgbCameraParams(blur=1.0, **quiet)).render_rgb()
    np.testing.assert_array_equal(blurred, cv2.GaussianBlur(sharp, (0, 0), 1.0))
    assert not np.array_equal(sharp, blurred)
    with pytest.raises(ConfigError):
        from_mapping(RgbCameraParams, {"blur": -1.0}, where="~rgb_camera")


def test_rgb_camera_takes_the_seg_cameras_edges():
    rgb = RgbCameraParams()
    assert rgb.camera_params(CameraParams(edges="inclusive")).edges == "inclusive"
    assert rgb.camera_params(CameraParams(edges="antialiased")).edges == "centre"
