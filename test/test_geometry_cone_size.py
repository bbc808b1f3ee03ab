"""The cone's size learned from full views (geometry/cone_size.py), on the simulator's renders."""
import math

import pytest

from visual_servoing_tesse.evaluation.runner import ParkingStart, cone_perception
from visual_servoing_tesse.geometry.cone_size import ConeSizeLearner, fit_view, full_view
from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.robot import default_robot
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
    scale, (x, y) = fit_scale(perception.locator, det)
    assert scale == pytest.approx(1.3, rel=0.05) and math.hypot(x - 3.6, y) < 0.1
    prior_xy = perception.locator.locate(det)
    assert prior_xy[0] > 3.9                             # the prior's size: metres too far
    xy = ConeSizeLearner(perception.locator.dims).locate(perception.locator, det)
    assert math.hypot(xy[0] - 3.6, xy[1]) < 0.1
    _, det = view(PRIOR, 3.6, 0.0)                     # the prior's cone: about its own place
    learner = ConeSizeLearner(perception.locator.dims)
    xy = learner.locate(perception.locator, det)
    assert math.hypot(xy[0] - 3.6, xy[1]) < 0.05
