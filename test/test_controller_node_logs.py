"""parking_controller's status log: start-up waits and a lane's end at INFO (once), a stop
after that at WARN. Drives ParkingControllerNode.log_status with rospy's log calls caught."""
import importlib.util
import os
import types

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
pytest.importorskip("rospy")
pytest.importorskip("ackermann_msgs.msg", reason="workspace not built/sourced: make build")
pytest.importorskip("visual_servoing_tesse.msg", reason="workspace not built/sourced")


@pytest.fixture
def node_module():
    spec = importlib.util.spec_from_file_location(
        "parking_controller_node", os.path.join(REPO, "src", "parking_controller.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture
def logs(node_module, monkeypatch):
    got = []
    rospy = node_module.rospy
    monkeypatch.setattr(rospy, "get_name", lambda: "/parking_controller")
    monkeypatch.setattr(rospy, "loginfo", lambda text, *a: got.append(("INFO", text % a)))
    monkeypatch.setattr(rospy, "logwarn", lambda text, *a: got.append(("WARN", text % a)))
    monkeypatch.setattr(rospy, "logwarn_throttle",
                        lambda _p, text, *a: got.append(("WARN", text % a if a else text)))
    return got


def fake_node(mode):
    node = types.SimpleNamespace(mode=mode, target_timeout=0.5, heartbeat_topic="/hb",
                                 target_topic="/relative_cone_stamped")
    return types.SimpleNamespace(params=types.SimpleNamespace(node=node),
                                 name="/parking_controller", seen={"image": False, "target": False},
                                 stop_logged=None, lane_lost_at=None)


def run(module, node, events):
    for now, status in events:
        module.ParkingControllerNode.log_status(node, now, types.SimpleNamespace(status=status))


def test_line_follow_start_up_is_info_and_the_lane_end_is_logged_once(node_module, logs):
    node = fake_node("line_follow")
    events = [(0.1 * i, "no_image") for i in range(5)] + \
             [(0.5 + 0.1 * i, "no_target") for i in range(5)] + \
             [(1.0 + 0.05 * i, "ok") for i in range(100)] + \
             [(6.0 + 0.05 * i, "no_target") for i in range(10)] + \
             [(6.5 + 0.05 * i, "ok") for i in range(10)] + \
             [(7.0 + 0.05 * i, "no_target") for i in range(100)]
    run(node_module, node, events)
    assert logs == [
        ("INFO", "/parking_controller: waiting for the first usable camera frame on /hb"),
        ("INFO", "/parking_controller: waiting for the first lane point on /relative_cone_stamped"),
        ("WARN", "/parking_controller: lost the lane line for 1.0 s mid-lane "
                 "(stopped meanwhile)"),
        ("INFO", "/parking_controller: lane ended (no lane line in view for 2.5 s): stopped "
                 "until one is seen")]


def test_parking_cone_lost_after_seen_is_a_warning(node_module, logs):
    node = fake_node("parking")
    run(node_module, node, [(0.0, "no_target"), (0.1, "no_target"), (0.2, "ok"),
                            (0.3, "no_target")])
    assert logs == [
        ("INFO", "/parking_controller: waiting for the first cone on /relative_cone_stamped"),
        ("WARN", "/parking_controller: stopped: no_target")]
