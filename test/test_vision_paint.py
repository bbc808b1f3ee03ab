"""Road paint in color frames (vision/paint.py) through the one LaneFinder: worn white and
yellow dashes, shadows and exposure, crosswalk stripes and kerbs that must not be the lane."""
import dataclasses
import math

import numpy as np
import pytest
import synthetic_road as sr
import synthetic_seg as ss

from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography, lane_lookahead
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.perception import LanePipeline, load_perception_params
from visual_servoing_tesse.vision.lane import LabelMask, LaneFinder, LaneFinderParams
from visual_servoing_tesse.vision.paint import PaintMask, PaintMaskParams, keep_runs, row_groups
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

LOOK = 6.0
CAM = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
HOM = GroundHomography(CAM)


def finder(cam=CAM, **paint_kw):
    p = PaintMaskParams(**paint_kw)
    return LaneFinder(PaintMask(p), LaneFinderParams(tangent_at_m=LOOK), camera=cam,
                      corridor=p.corridor())


def lookahead_offset(scene, cam=CAM, hom=HOM, f=None):
    """|offset| [m] from the true centre curve of the lookahead point of the found line."""
    f = f or finder(cam)
    line = f.find(sr.render(cam, scene))
    assert line is not None
    p = lane_lookahead(hom, cam, float(np.float32(line.m)), float(np.float32(line.b)), LOOK)
    assert p is not None
    return sr.lane_offset_at(scene.lane, p)


@pytest.mark.parametrize("paint", ["yellow", "white"])
@pytest.mark.parametrize("style", ["dashed", "double", "solid"])
def test_worn_paint_straight(paint, style):
    lane = ss.Lane(y0=0.4, dashed=style == "dashed", double=style == "double",
                   separation=0.27, gap=4.5, dash_phase=1.0)
    assert lookahead_offset(sr.Scene(lane=lane, paint=paint, seed=3)) <= 0.05


@pytest.mark.parametrize("radius", [25.0, -25.0, 30.0])
def test_worn_dashes_on_bends(radius):
    lane = ss.Lane(y0=0.1, radius=radius, dashed=True, gap=4.5)
    # Kerbs follow the road: keep them out of the way of the bend (3.5 m each side).
    assert lookahead_offset(sr.Scene(lane=lane, kerb_y=(-30.0, 30.0), seed=1)) <= 0.08


@pytest.mark.parametrize("exposure", [0.35, 0.6, 1.0, 1.1])
def test_exposure_and_shadow_do_not_matter(exposure):
    lane = ss.Lane(y0=-0.3, dashed=True, gap=4.5, dash_phase=2.0)
    scene = sr.Scene(lane=lane, paint="white", exposure=exposure, noise=3.0,
                     shadow=(5.0, 9.0, -4.0, 0.2), seed=5)   # across the line, then beside it
    assert lookahead_offset(scene) <= 0.05


def test_crosswalk_stripes_are_not_the_lane():
    # The lane's paint stops at the crosswalk, as on the built-in simulator's road.
    lane = ss.Lane(y0=-0.2, dashed=True, gap=4.5, dash_phase=1.0)
    scene = sr.Scene(lane=lane, paint="white", crosswalk=(8.5, 11.5), seed=2)
    assert lookahead_offset(scene) <= 0.06
    # Only the crosswalk in view: no line from its stripes.
    assert finder().find(sr.render(CAM, dataclasses.replace(scene, lane=None))) is None


@pytest.mark.parametrize("wear", [0.0, 0.5])
def test_worn_crosswalk_alone_gives_no_line(wear):
    """Worn stripes break into fragments as narrow as a line: the row test still knows
    them (many stripes side by side)."""
    scene = sr.Scene(lane=None, paint="white", crosswalk=(6.0, 9.0), wear=wear, seed=7,
                     kerb_y=(-30.0, 30.0))
    image = sr.render(CAM, scene)
    f = finder()
    v0, v1 = f.band_rows(CAM)
    assert not PaintMask(PaintMaskParams()).mask(image, CAM, v0, v1).any()
    wide_open = PaintMaskParams(crosswalk_paint_m=50.0)   # the row test off
    if wear > 0:
        assert PaintMask(wide_open).mask(image, CAM, v0, v1).any()
    assert f.find(image) is None


def test_kerb_alone_is_not_the_lane():
    scene = sr.Scene(lane=None, kerb_y=(-1.8, 3.5), seed=4)
    image = sr.render(CAM, scene)
    f = finder()
    assert f.find(image) is None
    # The mask sees the kerb (light, narrow): it is the corridor that keeps it out.
    v0, v1 = f.band_rows(CAM)
    assert PaintMask(PaintMaskParams()).mask(image, CAM, v0, v1).any()


def test_kerb_beside_the_lane_does_not_pull_the_fit():
    lane = ss.Lane(y0=0.1, dashed=True, gap=4.5)
    assert lookahead_offset(sr.Scene(lane=lane, kerb_y=(-1.6, 3.5), seed=6)) <= 0.05


def test_tracking_follows_the_lane_past_a_crosswalk():
    """Frame by frame toward a crosswalk (the finder keeps its last fit): always a line,
    always on the lane."""
    f = finder()
    for k, x0 in enumerate(np.arange(16.0, 4.0, -1.0)):
        lane = ss.Lane(y0=0.25, dashed=True, gap=4.5, dash_phase=(16.0 - x0) + 1.0)
        scene = sr.Scene(lane=lane, paint="yellow", crosswalk=(x0, x0 + 3.0), seed=10 + k)
        assert lookahead_offset(scene, f=f) <= 0.08, f"crosswalk at {x0} m"


def test_other_camera_sizes():
    cam = PinholeCamera.from_fov(640, 360, math.radians(60), SEG_MOUNT)
    lane = ss.Lane(y0=0.3, dashed=True, gap=4.5, dash_phase=1.0)
    assert lookahead_offset(sr.Scene(lane=lane), cam=cam,
                            hom=GroundHomography(cam), f=finder(cam)) <= 0.05


def test_no_paint_no_line_and_bad_input():
    assert finder().find(sr.render(CAM, sr.Scene(lane=None, kerb_y=(-30.0, 30.0)))) is None
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        PaintMask(PaintMaskParams()).mask(np.zeros((48, 72), np.uint8), CAM, 0, 48)


def test_keep_runs_by_width_per_row():
    mask = np.zeros((2, 12), bool)
    mask[0, 1:3] = mask[0, 5:11] = True       # widths 2 and 6
    mask[1, 0:4] = True                       # width 4
    kept = keep_runs(mask, np.array([1.0, 5.0]), np.array([3.0, 8.0]))
    np.testing.assert_array_equal(kept[0], mask[0] & (np.arange(12) < 4))
    assert not kept[1].any()


def test_row_groups_cover_the_rows_in_order():
    scale = np.linspace(10.0, 100.0, 50)
    groups = row_groups(scale, step=1.2)
    assert groups[0][0] == 0 and groups[-1][1] == 50
    assert all(a[1] == b[0] for a, b in zip(groups, groups[1:]))
    assert all(scale[b - 1] <= 1.2 * scale[a] for a, b in groups)


def test_lane_pipeline_picks_the_mask_from_the_params():
    """Seg (default): the label mask, no tracking; the rgb and zed camera files: paint."""
    labels = load_labels()
    seg = LanePipeline(labels, load_perception_params().line_finder, camera=CAM)
    assert isinstance(seg.finder.source, LabelMask) and seg.finder.corridor is None
    for camera in ("rgb", "zed"):
        lf = load_perception_params(camera=camera).line_finder
        pipe = LanePipeline(labels, lf, camera=CAM)
        assert isinstance(pipe.finder.source, PaintMask) and pipe.finder.corridor is not None
    assert load_perception_params(camera="zed").line_finder.paint.near_m == 0.0
