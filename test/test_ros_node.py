"""quiet_at_shutdown: a publish racing the node's shutdown is swallowed, nothing else;
run_node: a node stopped while it starts exits quietly."""
import pytest

from visual_servoing_tesse.ros import node as ros_node
from visual_servoing_tesse.ros.node import quiet_at_shutdown, shutting_down

rospy = pytest.importorskip("rospy")


@quiet_at_shutdown
def closed_topic():
    raise rospy.ROSException("publish() to a closed topic")


@quiet_at_shutdown
def bug():
    raise ValueError("a real bug")


def test_raises_while_running_and_is_quiet_once_shutdown_is_requested(monkeypatch):
    assert not shutting_down()
    with pytest.raises(rospy.ROSException):
        closed_topic()
    # rospy closes topics while the shutdown is requested, before is_shutdown() is True.
    monkeypatch.setattr(rospy.core, "_in_shutdown", True)
    assert shutting_down()
    assert closed_topic() is None
    with pytest.raises(ValueError):
        bug()


def test_a_node_stopped_while_it_starts_exits_quietly(monkeypatch):
    """run_node: a ROSException from factory() during shutdown (Ctrl-C while the node creates
    its topics) ends it without a traceback; the same exception otherwise still raises."""
    monkeypatch.setattr(rospy, "init_node", lambda name: None)
    monkeypatch.setattr(rospy, "spin", lambda: pytest.fail("spun after a failed start"))

    def factory():
        raise rospy.ROSException("subscriber [/x] has been closed")
    monkeypatch.setattr(ros_node, "shutting_down", lambda: True)
    assert ros_node.run_node("n", factory) is None
    monkeypatch.setattr(ros_node, "shutting_down", lambda: False)
    with pytest.raises(rospy.ROSException):
        ros_node.run_node("n", factory)


def test_ros_log_throttles_per_key_on_the_node_clock(monkeypatch):
    clock, warned = [10.0], []
    monkeypatch.setattr(rospy, "get_time", lambda: clock[0])
    monkeypatch.setattr(rospy, "logwarn", lambda fmt, *a: warned.append(fmt % a))
    log = ros_node.RosLog()
    for text in ("a 1", "a 2", "b 1"):
        log.warn(text, every=2.0, key=text[0])
    log.warn("plain")
    assert warned == ["a 1", "b 1", "plain"]
    clock[0] = 12.5
    log.warn("a 3", every=2.0, key="a")
    assert warned[-1] == "a 3"


def test_guard_timer_calls_fatal_on_a_bug_but_not_on_a_closed_topic_at_shutdown(monkeypatch):
    fatal = []
    ros_node.guard_timer(lambda: None, lambda: fatal.append("ok"))
    assert fatal == []

    def bug():
        raise ValueError("bug")

    ros_node.guard_timer(bug, lambda: fatal.append("bug"))
    ros_node.guard_timer(closed_topic.__wrapped__, lambda: fatal.append("closed"))
    assert fatal == ["bug", "closed"]      # a closed topic while running is a failure too
    monkeypatch.setattr(rospy.core, "_in_shutdown", True)
    ros_node.guard_timer(closed_topic.__wrapped__, lambda: fatal.append("at shutdown"))
    assert fatal == ["bug", "closed"]


def test_releasable_publisher_lets_go_and_takes_back_at_the_master_only(monkeypatch):
    """release/take change the master's registration once each; the Publisher (and so its
    subscribers' connections) is never closed; a master that cannot be reached warns."""
    rosgraph = pytest.importorskip("rosgraph")
    calls, warned = [], []

    class Pub:
        resolved_name, type = "/tesse/drive", "ackermann_msgs/AckermannDriveStamped"

        def __init__(self, topic, msg_class, queue_size):
            calls.append(("advertise", topic))

        def publish(self, msg):
            calls.append(("publish", msg))

        def unregister(self):
            pytest.fail("the publisher was closed")

    class Master:
        down = False

        def __init__(self, caller_id):
            pass

        def unregisterPublisher(self, topic, uri):
            if Master.down:
                raise ConnectionRefusedError("no master")
            calls.append(("unregister", topic, uri))

        def registerPublisher(self, topic, topic_type, uri):
            calls.append(("register", topic, topic_type, uri))

    monkeypatch.setattr(rospy, "Publisher", Pub)
    monkeypatch.setattr(rosgraph, "Master", Master)
    monkeypatch.setattr(rospy, "get_name", lambda: "/drive_watchdog")
    monkeypatch.setattr(rospy, "get_node_uri", lambda: "http://host:1/")
    monkeypatch.setattr(rospy, "logwarn_throttle", lambda period, fmt, *a: warned.append(fmt % a))
    pub = ros_node.ReleasablePublisher("/tesse/drive", object, queue_size=5)
    assert pub.held
    pub.release()
    pub.release()
    assert not pub.held
    pub.take()
    pub.take()
    pub.publish("zero")
    assert calls == [("advertise", "/tesse/drive"),
                     ("unregister", "/tesse/drive", "http://host:1/"),
                     ("register", "/tesse/drive", "ackermann_msgs/AckermannDriveStamped",
                      "http://host:1/"),
                     ("publish", "zero")]
    Master.down = True
    pub.release()
    assert not pub.held and warned == [
        "/drive_watchdog: could not unregister /tesse/drive at the master: no master"]
