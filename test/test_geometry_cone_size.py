"""The cone's size learned from full views (geometry/cone_size.py), on the simulator's renders."""
import math

import numpy as np
import pytest

from visual_servoing_tesse.evaluation.runner import ParkingStart, cone_perception
from visual_servoing_tesse.geometry.cone_size import (EVIDENCE_FACTOR, ConeSizeLearner,
                                                      SizeDecision, fit_view, full_view)
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.robot import ConeDims, default_robot
from visual_servoing_tesse.sim.renderer import CameraParams
from visual_servoing_tesse.sim.simulator import Simulator

LABELS = load_labels()
_C = default_robot().cone
PRIOR = (_C.height, _C.r_base, _C.r_top)      # perception's prior, robot.yaml's cone


def view(shape, x, y=0.3):
    track = ParkingStart("t", cone_in_base=(x, y)).make()
    track.world.set_cone_shape(*shape)
    sim = Simulator(track, labels=LABELS)
    perception = cone_perception(sim, LABELS)
    return perception, perception.detector.detect(sim.render())


@pytest.mark.parametrize("shape", [(0.45, 0.25, 0.06), (0.90, 0.22, 0.05), (1.4, 0.3, 0.05)])
def test_one_full_view_gives_the_size_and_the_place(shape):
    perception, det = view(shape, 7.0)
    assert full_view(det)
    fit = fit_view(perception.locator, det)
    dims, (x, y) = fit.dims, fit.centre
    assert dims.height == pytest.approx(shape[0], rel=0.03)
    assert dims.r_base == pytest.approx(shape[1], rel=0.05)
    assert math.hypot(x - 7.0, y - 0.3) < 0.1


def test_a_hidden_base_is_not_a_full_view():
    _, det = view(PRIOR, 3.0)
    assert det.touches_bottom and not full_view(det)


def test_learner_adopts_a_squat_cone_and_confirms_the_prior():
    for shape, confirmed in (((0.45, 0.25, 0.06), False), (PRIOR, True)):
        perception, _ = view(shape, 9.0)
        learner = ConeSizeLearner(perception.locator.dims)
        got = None
        for i in range(14):
            p, det = view(shape, 9.0 - 0.4 * i)
            got = got or learner.observe(p.locator, det)
        assert got is not None and learner.confirmed is confirmed
        assert got.height == pytest.approx(shape[0], rel=0.1)
        assert got.r_base == pytest.approx(shape[1], rel=0.1)
        if confirmed:
            assert got == perception.locator.dims


def test_far_views_are_not_used():
    perception, det = view((0.45, 0.25, 0.06), 14.0)
    learner = ConeSizeLearner(perception.locator.dims, max_range=10.0)
    for _ in range(20):
        assert learner.observe(perception.locator, det) is None
    assert learner.learned is None


def test_scale_fit_with_the_base_hidden():
    """A tall cone of the prior's shape under the hood: its scale from three edges, and the
    learner's conservative place is near the truth instead of the prior's far one."""
    from visual_servoing_tesse.geometry.cone_size import fit_scale
    perception, det = view(tuple(1.3 * v for v in PRIOR), 3.6, 0.0)
    assert det.touches_bottom
    scale, (x, y), sigma = fit_scale(perception.locator, det)
    assert scale == pytest.approx(1.3, rel=0.05) and math.hypot(x - 3.6, y) < 0.1
    assert 0.3 > EVIDENCE_FACTOR * sigma                # beyond the fit's noise: believed
    prior_xy = perception.locator.locate(det)
    assert prior_xy[0] > 3.9                             # the prior's size: metres too far
    xy = ConeSizeLearner(perception.locator.dims).locate(perception.locator, det)
    assert math.hypot(xy[0] - 3.6, xy[1]) < 0.1
    _, det = view(PRIOR, 3.6, 0.0)                     # the prior's cone: about its own place
    learner = ConeSizeLearner(perception.locator.dims)
    xy = learner.locate(perception.locator, det)
    assert math.hypot(xy[0] - 3.6, xy[1]) < 0.05


@pytest.mark.parametrize("edges", ["inclusive", "antialiased"])
def test_a_renderers_half_pixel_is_not_a_bigger_cone_with_the_base_hidden(edges):
    """No full view yet, the base hidden at the parking range: the scale the box fits is
    within its noise of 1, so the prior's place is kept (taking the nearer place parked the
    inclusive renderer's cone_near start 35 mm long)."""
    from visual_servoing_tesse.geometry.cone_size import fit_scale
    track = ParkingStart("t", cone_in_base=(2.73, 0.05)).make()
    sim = Simulator(track, labels=LABELS, camera=CameraParams(edges=edges))
    perception = cone_perception(sim, LABELS)
    det = perception.detector.detect(sim.render())
    scale, _, sigma = fit_scale(perception.locator, det)
    assert abs(scale - 1.0) < EVIDENCE_FACTOR * sigma
    xy = ConeSizeLearner(perception.locator.dims).locate(perception.locator, det)
    assert xy == perception.locator.locate(det)
    assert math.hypot(xy[0] - 2.73, xy[1] - 0.05) < 0.015


# --- the decision rule: the evidence must beat the prior by more than the fit's noise


def approach(shape, edges, xs=tuple(9.0 - 0.4 * i for i in range(14)), y=0.3):
    """A learner fed the views of a drive up to a cone of ``shape`` on ``edges``."""
    track = ParkingStart("t", cone_in_base=(xs[0], y)).make()
    track.world.set_cone_shape(*shape)
    sim = Simulator(track, labels=LABELS, camera=CameraParams(edges=edges))
    perception = cone_perception(sim, LABELS)
    learner = ConeSizeLearner(perception.locator.dims)
    cx, cy = track.world.cone_xy
    for x in xs:
        sim.reset(Pose2D(cx - x, cy - y, 0.0))
        learner.observe(perception.locator, perception.detector.detect(sim.render()))
    return learner


@pytest.mark.parametrize("edges", ["inclusive", "antialiased"])
def test_another_edge_convention_keeps_the_prior(edges):
    """Boundary fill (half a pixel fatter) or anti-aliased edges: the fit is a few percent
    off and within its own noise, so the prior (the truth) stays."""
    learner = approach(PRIOR, edges)
    d = learner.decision
    assert d is not None and not d.adopted and learner.confirmed
    assert learner.learned == learner.prior
    assert max(d.z) < 1.5 < EVIDENCE_FACTOR
    assert "kept the prior" in d.describe()


@pytest.mark.parametrize("edges", ["centre", "inclusive", "antialiased"])
@pytest.mark.parametrize("shape", [(0.45, 0.25, 0.06), (0.90, 0.22, 0.05)])
def test_truly_other_cones_are_still_adopted(shape, edges):
    learner = approach(shape, edges)
    d = learner.decision
    assert d is not None and d.adopted and not learner.confirmed
    assert max(d.z) > 2 * EVIDENCE_FACTOR
    assert learner.learned.height == pytest.approx(shape[0], rel=0.04)
    assert learner.learned.r_base == pytest.approx(shape[1], rel=0.06)
    assert "adopted the fit" in d.describe()


def test_the_issues_fit_is_within_its_noise():
    """#24: 10 views of another stand-in fitted 0.731 / 0.189 m for the 0.71 / 0.18 m cone
    (prior = truth); with 1 px per edge at 5-9 m that is about 1.4 / 0.9 sigma: kept. The
    squat cone's fit is 16 sigmas off: adopted."""
    learner = ConeSizeLearner(ConeDims(0.71, 0.18, 0.04))
    rng = np.random.default_rng(0)
    sig = np.column_stack([np.linspace(0.019, 0.010, 10), np.linspace(0.014, 0.007, 10)])
    wide = np.column_stack([0.731 + 0.004 * rng.standard_normal(10),
                            0.189 + 0.003 * rng.standard_normal(10), sig])
    d = learner.weigh(wide)
    assert isinstance(d, SizeDecision) and not d.adopted
    assert d.z[0] == pytest.approx(1.4, abs=0.3) and d.z[1] == pytest.approx(0.9, abs=0.3)
    squat = np.column_stack([np.full(10, 0.45), np.full(10, 0.25), sig])
    assert learner.weigh(squat).adopted


def test_a_fits_sigma_shrinks_with_range():
    """1 px of edge through the fit: about 2 % of the height at 9 m, half that at 5 m."""
    sigmas = []
    for x in (9.0, 5.0):
        perception, det = view(PRIOR, x)
        fit = fit_view(perception.locator, det)
        sigmas.append(fit.sigma)
    assert 0.01 < sigmas[0][0] / PRIOR[0] < 0.04
    assert sigmas[1][0] < 0.7 * sigmas[0][0] and sigmas[1][1] < 0.7 * sigmas[0][1]


@pytest.mark.parametrize("edges, offset, adopted", [("centre", 0.5, False),
                                                    ("inclusive", 0.0, True),
                                                    ("antialiased", 1.0, True)])
def test_the_renderers_edge_offset_is_learned_and_parks_the_range(edges, offset, adopted):
    """The views that kept the prior size also tell where the box edges lie; with that
    offset the range at the parking target (base hidden: from the top and width) has no
    bias left on any convention, only the pixels' quantisation (+-6 mm)."""
    track = ParkingStart("t", cone_in_base=(9.0, 0.3)).make()
    sim = Simulator(track, labels=LABELS, camera=CameraParams(edges=edges))
    perception = cone_perception(sim, LABELS)
    cx, cy = track.world.cone_xy
    for x in np.linspace(9.0, 4.0, 14):
        sim.reset(Pose2D(cx - x, cy - 0.3, 0.0))
        perception(sim.render())
    edge = perception.learner.decision.edge
    assert edge.adopted is adopted and edge.in_use == pytest.approx(offset, abs=0.15)
    assert perception.locator.edge_offset_px == edge.in_use
    perception.set_camera(perception.camera)         # a camera_info change keeps it
    assert perception.locator.edge_offset_px == edge.in_use
    assert perception.learner.confirmed              # the size stays the prior's
    target = 2.73                                    # [m] 0.53 m gap + the bumper's 2.2 m
    errors = []
    for dx in np.linspace(-0.03, 0.03, 13):
        sim.reset(Pose2D(cx - target - dx, cy, 0.0))
        xy = perception(sim.render())
        assert perception.last_detection.touches_bottom
        errors.append(xy[0] - target - dx)
    assert abs(np.mean(errors)) < 0.002 and np.max(np.abs(errors)) < 0.008


@pytest.mark.parametrize("edges, at_rest, offset, adopted", [("centre", 9.45, 0.5, False),
                                                             ("inclusive", 9.70, 0.0, True)])
def test_a_start_at_rest_is_one_view_and_nearer_views_decide_the_edges(edges, at_rest, offset,
                                                                       adopted):
    """The car waits at a start whose one box fits an offset far from the truth (centre at
    9.45 m: +0.88 px; inclusive at 9.70 m: +0.22 px). Twelve images of that box are one
    view, not twelve (the same pixels' error: counted twelve times they adopted +0.88 px on
    the pixel-centre renderer and kept 0.5 on the inclusive one); the drive-up's views then
    decide, and the offset in use is the renderer's."""
    track = ParkingStart("t", cone_in_base=(at_rest, 0.3)).make()
    sim = Simulator(track, labels=LABELS, camera=CameraParams(edges=edges))
    perception = cone_perception(sim, LABELS)
    cx, cy = track.world.cone_xy
    sim.reset(Pose2D(cx - at_rest, cy - 0.3, 0.0))
    image = sim.render()
    for _ in range(12):
        perception(image)
    assert perception.learner.decision is None and len(perception.learner._dets) == 1
    for x in np.arange(at_rest - 0.2, 4.0, -0.2):
        sim.reset(Pose2D(cx - x, cy - 0.3, 0.0))
        perception(sim.render())
    learner = perception.learner
    assert learner.confirmed and learner.learned == learner.prior
    assert learner.decision.edge.adopted is adopted      # what was last decided (logged)
    edge = learner.weigh_edges(perception.locator, learner.prior, learner._dets)
    assert edge.views >= 20 and edge.adopted is adopted      # the window's views agree
    assert perception.locator.edge_offset_px == pytest.approx(offset, abs=0.1)
    assert "box edges" in learner.decision.describe()


@pytest.mark.parametrize("edges, adopted, near", [("centre", False, 0.75), ("inclusive", True, 0.1),
                                                  ("antialiased", True, 1.1)])
def test_with_no_full_view_the_hidden_views_decide_the_edges(edges, adopted, near):
    """A start too near for a full view (cone_near): the base-hidden views' left, top and
    right edges fit a prior-size cone's centre and the edge offset; the offset is adopted
    beyond 3 sigmas (inclusive, anti-aliased: cone_near parked -9 / +11 mm with 0.5 px),
    the pixel-centre renderer's is kept; the size stays undecided (the prior in use)."""
    from visual_servoing_tesse.geometry.cone_size import HiddenEdgeDecision, hidden_view
    learner, got = None, None
    for i in range(11):
        track = ParkingStart("t", cone_in_base=(4.0 - 0.1 * i, 0.1)).make()
        sim = Simulator(track, labels=LABELS, camera=CameraParams(edges=edges))
        p = cone_perception(sim, LABELS)
        det = p.detector.detect(sim.render())
        assert hidden_view(det)
        learner = learner or ConeSizeLearner(p.locator.dims)
        got = learner.adapt(p.locator, det) or got
    assert learner.learned is None and learner.watching
    assert isinstance(learner.decision, HiddenEdgeDecision)
    edge = learner.hidden_edge
    assert edge.adopted is adopted and edge.offset == pytest.approx(near, abs=0.2)
    assert (got is not None) and got.dims == learner.prior
    assert got.edge_offset_px == pytest.approx(near if adopted else 0.5, abs=0.2)
    assert "base hidden" in learner.decision.describe()
