"""The course's node contract (issue #23), the ROS-free parts: the tracker keeps a cone
hidden under the hood (``hidden_range``), the controller's camera image topic from the
camera file, the homography node's hood edge (a box-less cone pixel there is no ground
contact), and the image stamp read from the wire bytes (the controller's clock skew
without heartbeats). The nodes' wiring: test_launch_bring_your_own.py and the
course_*.test rostests."""
import math
import struct

import numpy as np
import pytest

from visual_servoing_tesse.config import PARAMS_DIR, ConfigError
from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.params import controller_params, load_controller_params
from visual_servoing_tesse.geometry.camera import intrinsics_from_fov
from visual_servoing_tesse.geometry.pose import Pose2D
from visual_servoing_tesse.namespace import launch_namespace
from visual_servoing_tesse.perception import load_perception_params
from visual_servoing_tesse.ros.image import serialized_stamp
from visual_servoing_tesse.topics import load_topics


def seen_then_silent(x: float, silent: float, hold: bool = True):
    """A controller (``hold_hidden``: the course's perception) that saw the cone x m ahead
    at t=0 (car at rest, images alive), then no measurement for ``silent`` s; returns its
    target then."""
    p = load_controller_params()
    c = Controller(p)
    assert c.hold_hidden is False           # our perception, the offline runner: as ever
    c.hold_hidden = hold
    t = 0.0
    while t <= silent + 1e-9:
        c.on_odometry(t, Pose2D(0.0, 0.0, 0.0))
        c.on_frame(t)
        if t == 0.0:
            assert c.on_target(t, x, 0.0)
        c.step(t)
        t = round(t + 0.05, 3)
    return c.step(silent).target, p


def test_a_cone_under_the_hood_is_kept_without_measurements():
    p = load_controller_params()
    lost = p.tracker.lost_timeout + 1.0
    near = p.tracker.hidden_range - 0.5
    target, _ = seen_then_silent(near, lost)
    assert target is not None
    np.testing.assert_allclose(target, (near, 0.0), atol=1e-6)
    far, _ = seen_then_silent(p.tracker.hidden_range + 0.5, lost)
    assert far is None                        # beyond: forgotten after lost_timeout
    ours, _ = seen_then_silent(near, lost, hold=False)
    assert ours is None                       # our box detector would still measure it
    # the default: the hood edge of the seg camera (1.50 m ahead, 1.03 m up, hood edge
    # tan 0.3592 below the axis) plus the cone's base radius, with a margin
    hood = 1.50 + 1.03 / 0.3592 + p.safety.cone_radius
    assert hood <= p.tracker.hidden_range <= hood + 0.2


def test_the_controllers_image_topic_follows_the_camera_file():
    t = load_topics()
    ns = launch_namespace("parking.yaml", params_dir=PARAMS_DIR)
    assert controller_params(ns).node.image_topic == t.seg_cam_topic
    rgb = controller_params(launch_namespace("parking.yaml", params_dir=PARAMS_DIR,
                                             camera="rgb")).node
    assert rgb.image_topic == t.rgb_cam_topic
    assert rgb.topics.cone_topic == t.cone_topic == "/relative_cone"
    with pytest.raises(ConfigError, match="camera_topics must be one of"):
        load_controller_params(camera_topics="ir_cam")
    # a camera file's other keys are the perception's: not unknown to the controller
    load_controller_params(detector_mode="color", lane_mask="paint", camera="left_cam",
                           hood_top=10.0)


def test_the_homography_nodes_hood_edge():
    h = load_perception_params().homography
    k = intrinsics_from_fov(720, 480, math.radians(60.0))
    edge = k[1, 2] + k[1, 1] * h.hood_top          # centre column
    assert 385.0 < edge < 392.0                    # the hood: the bottom ~19 % of the image
    assert h.on_hood(k, k[0, 2], edge - 1.0)       # the blob ends at the hood: base hidden
    assert not h.on_hood(k, k[0, 2], edge - 10.0)
    side = k[0, 2] + 300.0                         # the edge curves down to the sides
    assert not h.on_hood(k, side, edge)
    zed = load_perception_params(camera="zed").homography
    assert zed.hood_top == 10.0 and not zed.on_hood(k, k[0, 2], 479.0)   # no hood


def test_serialized_stamp():
    buff = struct.pack("<3I", 7, 12, 500_000_000) + b"\x00" * 40
    assert serialized_stamp(buff) == pytest.approx(12.5)
    assert serialized_stamp(struct.pack("<3I", 7, 0, 0)) is None     # unstamped
    assert serialized_stamp(b"\x01\x02") is None                      # truncated


def driving_controller(speed: float = 2.0):
    """A controller (the course's perception) on a car driving straight at ``speed`` from
    x=0, odometry and frames every 0.05 s up to t=2; returns it and pose(t)."""
    c = Controller(load_controller_params())
    c.hold_hidden = True
    t = 0.0
    while t <= 2.0 + 1e-9:
        c.on_odometry(t, Pose2D(speed * t, 0.0, 0.0))
        c.on_frame(t)
        t = round(t + 0.05, 3)
    return c


def test_the_course_point_is_dated_by_its_converters_stamped_input():
    """The skeleton's converter publishes the point of its last /relative_cone_px on its next
    10 Hz tick: the pixel's image stamp dates it, not its arrival (the point is 0.15-0.8 s
    old at 2x real time; dated 0.05 s old, the cone was placed up to 1.2 m too far)."""
    p = load_controller_params()
    c = driving_controller()
    # no stamped input ever seen: arrival - measurement_latency, as before
    assert c.course_time(2.0) == pytest.approx(2.0 - p.node.measurement_latency)
    # the cone at x=10: the image of t=1.6 saw it 10 - 3.2 m ahead; its point arrives at 2.0
    c.on_course_source(1.6, 1.75)
    assert c.course_time(2.0) == pytest.approx(1.6)
    assert c.on_course_target(2.0, 10.0 - 2.0 * 1.6, 0.0)
    np.testing.assert_allclose(c.tracker.world(), (10.0, 0.0), atol=1e-6)
    # an input arriving in the point's own clock tick may not have reached the converter
    c.on_course_source(1.7, 2.0)
    assert c.course_time(2.0) == pytest.approx(1.6)
    assert c.course_time(2.05) == pytest.approx(1.7)
    # stale (older than max_stamp_age): dropped, never re-dated as fresh
    c.on_course_source(2.0 - p.node.max_stamp_age - 0.1, 1.95)
    assert c.course_time(2.0) is None
    count = c.tracker.count
    assert not c.on_course_target(2.0, 5.0, 0.0)
    assert c.tracker.count == count


def test_a_course_point_within_hidden_range_is_dropped():
    """With the course's perception the cone's base is under the hood within hidden_range:
    the lowest pixel is the hood's edge, its ground point farther than the cone."""
    p = load_controller_params()
    c = driving_controller()
    c.on_course_source(1.95, 1.98)
    near = p.tracker.hidden_range - 0.05
    assert not c.on_course_target(2.0, near, 0.0)
    assert not c.tracker.has_estimate
    assert c.on_course_target(2.0, p.tracker.hidden_range + 0.5, 0.0)
    ours = driving_controller()
    ours.hold_hidden = False        # our perception: measured up close, nothing dropped
    assert ours.on_course_target(2.0, near, 0.0)
