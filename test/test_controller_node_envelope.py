"""parking_controller's part of the envelope (issue #22), with rospy's calls caught: a
target with a stale stamp is dropped (not re-dated as fresh), its arrival time reaches the
controller (the measured latency), the reaction time is published and an adopted weaker
braking is a WARN."""
import math
import threading
import types

import pytest

pytest.importorskip("rospy")
pytest.importorskip("ackermann_msgs.msg", reason="workspace not built/sourced: make build")
pytest.importorskip("visual_servoing_tesse.msg", reason="workspace not built/sourced")

from visual_servoing_tesse.clock_skew import StampFreshness  # noqa: E402
from visual_servoing_tesse.control.controller import Controller  # noqa: E402
from visual_servoing_tesse.control.params import load_controller_params  # noqa: E402

PARAMS = load_controller_params()


@pytest.fixture
def logs(node_module, monkeypatch):
    got = []
    rospy = node_module.rospy
    monkeypatch.setattr(rospy, "get_time", lambda: 10.0)
    monkeypatch.setattr(rospy, "logwarn", lambda text, *a: got.append(text % a))
    monkeypatch.setattr(rospy, "logwarn_throttle",
                        lambda _p, text, *a: got.append(text % a if a else text))
    return got


def fake_node(node_module):
    fresh = StampFreshness(PARAMS.node.max_stamp_age, limit="max_stamp_age")
    fresh.skew.offset = 0.0                  # learned: the stamps are on this clock
    published = []
    node = types.SimpleNamespace(
        params=PARAMS, name="/parking_controller", lock=threading.Lock(), fresh=fresh,
        controller=Controller(PARAMS),
        reaction_pub=types.SimpleNamespace(publish=lambda m: published.append(m.data)),
        published=published, stamped_seen=True)      # (issue #23's course-topic fallback)
    node.stamp_time = lambda stamp, now: node_module.ParkingControllerNode.stamp_time(
        node, stamp, now)
    node.plausible = lambda x, y, topic: node_module.ParkingControllerNode.plausible(
        node, x, y, topic)
    return node


def target(node_module, x, stamp):
    msg = node_module.PointStamped()
    msg.point.x, msg.point.y = x, 0.0
    msg.header.stamp = node_module.rospy.Time.from_sec(stamp)
    return msg


def test_a_stale_target_is_dropped_and_a_fresh_one_carries_its_arrival(node_module, logs):
    node = fake_node(node_module)
    on_target = node_module.ParkingControllerNode.on_target
    on_target(node, target(node_module, 8.0, 10.0 - 2.0))          # 2 s old: stale
    assert node.controller._raw is None
    assert any("2.00 s old" in line and "dropped" in line for line in logs)
    on_target(node, target(node_module, 8.0, 10.0 - 0.1))          # fresh
    assert node.controller._raw == pytest.approx((9.9, 8.0, 0.0))
    assert node.controller.latencies.value() == pytest.approx(0.1)


def test_reaction_time_is_published_and_an_adopted_braking_warned(node_module, logs):
    node = fake_node(node_module)
    node.controller.braking.note = "observed braking 2.00 +- 0.01 m/s^2 ..."
    out = types.SimpleNamespace(reaction_time=0.25, speed_limit=2.0, law_speed=1.0)
    node_module.ParkingControllerNode.log_envelope(node, out)
    assert node.published == [0.25]
    assert logs == ["/parking_controller: observed braking 2.00 +- 0.01 m/s^2 ..."]
    slow = types.SimpleNamespace(reaction_time=0.9, speed_limit=1.0, law_speed=2.0)
    node_module.ParkingControllerNode.log_envelope(node, slow)
    assert "reaction time 0.90 s" in logs[-1] and "caps the speed at 1.00 m/s" in logs[-1]
    nan = types.SimpleNamespace(reaction_time=math.nan, speed_limit=0.0, law_speed=0.0)
    node_module.ParkingControllerNode.log_envelope(node, nan)
    assert node.published == [0.25, 0.9]
