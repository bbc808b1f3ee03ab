"""parking_controller's status log: start-up waits and a lane's end at INFO (once), a stop
after that at WARN. Drives ParkingControllerNode.log_status with rospy's log calls caught."""
import types

import pytest

pytest.importorskip("rospy")
pytest.importorskip("ackermann_msgs.msg", reason="workspace not built/sourced: make build")
pytest.importorskip("visual_servoing_tesse.msg", reason="workspace not built/sourced")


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
                                 target_topic="/relative_cone_stamped", image_topic="/img")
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
        ("INFO", "/parking_controller: waiting for the first usable camera frame on /hb (or, while "
         "none has come, an image on /img)"),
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


# --- inputs that must not pass silently, nor count (issue 22)
class FakeController:
    def __init__(self):
        self.frames, self.odometry = [], []

    def on_frame(self, now):
        self.frames.append(now)

    def on_odometry(self, t, pose):
        self.odometry.append((t, pose))


@pytest.fixture
def inputs_node(node_module, monkeypatch):
    """A ParkingControllerNode's input half: real StampFreshness, a recording controller, the
    clock at 100 s; its warnings (with their throttle periods) in ``node.warned``."""
    import threading
    from visual_servoing_tesse.clock_skew import StampFreshness
    rospy = node_module.rospy
    warned = []
    monkeypatch.setattr(rospy, "get_time", lambda: 100.0)
    monkeypatch.setattr(rospy, "logwarn", lambda text, *a: warned.append((None, text % a)))
    monkeypatch.setattr(rospy, "logwarn_throttle",
                        lambda period, text, *a: warned.append((period, text % a if a else text)))
    params = types.SimpleNamespace(node=types.SimpleNamespace(
        max_stamp_age=0.5, measurement_latency=0.1, heartbeat_topic="/cone_detector/heartbeat",
        odometry_topic="/tesse/odom"))
    node = types.SimpleNamespace(name="/parking_controller", params=params,
                                 fresh=StampFreshness(0.5, limit="max_stamp_age"),
                                 lock=threading.Lock(), controller=FakeController(),
                                 warned=warned, heartbeat_seen=True, stamped_seen=True)
    return node


def odom_msg(x=0.0, y=0.0, qz=0.0, qw=1.0, stamp=100.0):
    from nav_msgs.msg import Odometry
    import rospy
    msg = Odometry()
    msg.header.stamp = rospy.Time.from_sec(stamp)
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    msg.pose.pose.orientation.z, msg.pose.pose.orientation.w = qz, qw
    return msg


def test_nan_odometry_is_dropped_with_a_throttled_warning(node_module, inputs_node):
    on_odom = node_module.ParkingControllerNode.on_odom
    on_odom(inputs_node, odom_msg(x=1.0, y=2.0))
    assert len(inputs_node.controller.odometry) == 1 and inputs_node.warned == []
    t, pose = inputs_node.controller.odometry[0]
    assert (pose.x, pose.y, pose.yaw) == (1.0, 2.0, 0.0)
    for bad in (odom_msg(x=float("nan")), odom_msg(qz=float("inf")),
                odom_msg(y=float("-inf"), qw=float("nan"))):
        on_odom(inputs_node, bad)
    assert len(inputs_node.controller.odometry) == 1, "a NaN pose reached the tracker"
    assert len(inputs_node.warned) == 3
    assert all(period is not None and period > 0 for period, _ in inputs_node.warned), \
        "every NaN odometry warning must be throttled"
    assert inputs_node.warned[0][1] == \
        "/parking_controller: odometry on /tesse/odom dropped: non-finite x=nan"
    assert "non-finite y=-inf, qw=nan" in inputs_node.warned[2][1]


def test_a_heartbeat_stamped_zero_does_not_keep_the_camera_watchdog_alive(node_module,
                                                                           inputs_node):
    import rospy
    from std_msgs.msg import Header
    on_heartbeat = node_module.ParkingControllerNode.on_heartbeat
    on_heartbeat(inputs_node, Header(stamp=rospy.Time.from_sec(99.98)))
    assert inputs_node.controller.frames == [100.0], "a fresh stamped frame counts"
    for _ in range(20):
        on_heartbeat(inputs_node, Header(stamp=rospy.Time(0)))
    assert inputs_node.controller.frames == [100.0], "a heartbeat stamped 0 counted as a frame"
    assert len(inputs_node.warned) == 20 and all(p == inputs_node.warned[0][0]
                                                 for p, _ in inputs_node.warned)
    assert inputs_node.warned[0][0] is not None and inputs_node.warned[0][0] >= 2.0, \
        "the stamp-0 warning must be throttled"
    assert "stamp 0 on /cone_detector/heartbeat does not count" in inputs_node.warned[0][1]
