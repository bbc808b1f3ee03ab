"""Line following's cross-track estimate: the car's signed distance to the line it has seen."""
import math

import pytest

from visual_servoing_tesse.control.line_errors import SeenLane, signed_distance_to_polyline
from visual_servoing_tesse.geometry.pose import Pose2D


def test_left_of_the_line_is_positive_and_the_ends_extend():
    line = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]
    assert signed_distance_to_polyline(line, 1.5, 0.3) == pytest.approx(0.3)
    assert signed_distance_to_polyline(line, 1.5, -0.2) == pytest.approx(-0.2)
    # behind the first point seen (the car, at start) and beyond the last: the end lines
    assert signed_distance_to_polyline(line, -5.0, 0.4) == pytest.approx(0.4)
    assert signed_distance_to_polyline(line, 9.0, -0.1) == pytest.approx(-0.1)


def test_nearest_segment_on_a_bend():
    arc = [(10 * math.sin(a), 10 - 10 * math.cos(a)) for a in [i * 0.05 for i in range(30)]]
    # a point 0.5 m inside the left bend (towards the centre (0, 10)) is left of the line
    a = 0.7
    x, y = 9.5 * math.sin(a), 10 - 9.5 * math.cos(a)
    assert signed_distance_to_polyline(arc, x, y) == pytest.approx(0.5, abs=0.01)


def test_unusable_input_gives_none():
    assert signed_distance_to_polyline([(0.0, 0.0)], 0.0, 1.0) is None
    assert signed_distance_to_polyline([(0.0, 0.0), (0.0, 0.0)], 0.0, 1.0) is None
    assert signed_distance_to_polyline([(0.0, 0.0), (1.0, 0.0)], math.nan, 1.0) is None


def test_seen_lane_collects_new_points_only_and_answers_for_a_pose():
    lane = SeenLane(spacing=0.25, length=5.0)
    assert lane.update(None, Pose2D(0.0, 0.0, 0.0)) is None
    for i in range(40):
        lane.update((0.1 * i, 5.0 + 0.5 * i, 1.0), None)
        lane.update((0.1 * i, 5.0 + 0.5 * i, 1.0), None)      # the same measurement again
    assert len(lane.points) == lane.max_points == 20          # the last 5 m of points
    assert lane.points[-1] == (5.0 + 0.5 * 39, 1.0)
    assert lane.update((9.0, 24.6, 1.0), Pose2D(20.0, 0.2, 0.3)) == pytest.approx(-0.8)
    lane.update((9.1, math.inf, 1.0), None)
    assert all(math.isfinite(v) for p in lane.points for v in p)
    lane.clear()
    assert lane.update(None, Pose2D(0.0, 0.0, 0.0)) is None


def test_the_seen_line_covers_the_car_only_past_its_first_point():
    from visual_servoing_tesse.control.line_errors import SeenLane, past_first
    from visual_servoing_tesse.geometry.pose import Pose2D
    pts = [(5.0, 0.0), (6.0, 0.0), (7.0, 0.1)]
    assert not past_first(pts, 0.0, 0.3) and past_first(pts, 5.0, 0.3)
    assert past_first(pts, 6.5, -0.2) and not past_first(pts[:1], 6.0, 0.0)
    lane = SeenLane()
    for i, p in enumerate(pts):
        lane.update((float(i),) + p, None)
    assert not lane.covers(Pose2D(1.0, 0.0, 0.0)) and lane.covers(Pose2D(5.5, 0.0, 0.0))
    assert not lane.covers(None)
