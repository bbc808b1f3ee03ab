"""quiet_at_shutdown: a publish racing the node's shutdown is swallowed, nothing else."""
import pytest

from visual_servoing_tesse.ros_node import quiet_at_shutdown, shutting_down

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
