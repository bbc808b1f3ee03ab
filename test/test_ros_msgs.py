"""ros_msgs: the one drive-command builder and odometry -> pose conversion."""
import math
import types

import pytest

pytest.importorskip("rospy")
pytest.importorskip("ackermann_msgs.msg", reason="workspace not built/sourced: make build")


def test_drive_msg_carries_speed_steer_frame_and_the_given_stamp():
    import rospy
    from visual_servoing_tesse.ros_msgs import drive_msg
    msg = drive_msg(1.5, -0.25, "base_link_gt", rospy.Time.from_sec(12.5))
    assert (msg.drive.speed, msg.drive.steering_angle) == (1.5, -0.25)
    assert msg.header.frame_id == "base_link_gt"
    assert msg.header.stamp.to_sec() == pytest.approx(12.5)


HALF_TURN_QZ, HALF_TURN_QW = math.sin(0.25), math.cos(0.25)      # yaw 0.5 rad


def odom(x=1.0, y=2.0, qz=HALF_TURN_QZ, qw=HALF_TURN_QW):
    position = types.SimpleNamespace(x=x, y=y, z=0.0)
    orientation = types.SimpleNamespace(x=0.0, y=0.0, z=qz, w=qw)
    return types.SimpleNamespace(pose=types.SimpleNamespace(
        pose=types.SimpleNamespace(position=position, orientation=orientation)))


def test_odometry_to_pose():
    from visual_servoing_tesse.ros_msgs import odometry_to_pose
    pose, problem = odometry_to_pose(odom())
    assert problem is None
    assert (pose.x, pose.y) == (1.0, 2.0) and pose.yaw == pytest.approx(0.5)
    pose, problem = odometry_to_pose(odom(x=float("nan")))
    assert pose is None and problem == "non-finite x=nan"
