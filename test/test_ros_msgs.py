"""ros.msgs: the one drive-command builder and odometry -> pose conversion."""
import math
import types

import pytest

pytest.importorskip("rospy")
pytest.importorskip("ackermann_msgs.msg", reason="workspace not built/sourced: make build")


def test_drive_msg_carries_speed_steer_frame_and_the_given_stamp():
    import rospy
    from visual_servoing_tesse.ros.msgs import drive_msg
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
    from visual_servoing_tesse.ros.msgs import odometry_to_pose
    pose, problem = odometry_to_pose(odom())
    assert problem is None
    assert (pose.x, pose.y) == (1.0, 2.0) and pose.yaw == pytest.approx(0.5)
    pose, problem = odometry_to_pose(odom(x=float("nan")))
    assert pose is None and problem == "non-finite x=nan"


def test_a_cone_observation_round_trips_to_the_same_detection():
    pytest.importorskip("visual_servoing_tesse.msg", reason="workspace not built/sourced")
    from std_msgs.msg import Header
    from visual_servoing_tesse.ros.msgs import detection_from_observation, observation_msg
    from visual_servoing_tesse.vision.cone import ConeDetection
    det = ConeDetection(bbox=(10, 20, 30, 40), bottom_center_px=(20.0, 40.5), area_px=100,
                        centroid_px=(20.0, 30.0), image_size=(64, 48), touches_bottom=True,
                        touches_left=False, touches_right=True, touches_top=False)
    assert detection_from_observation(observation_msg(det, Header())) == det


def test_cone_marker_shapes():
    pytest.importorskip("visualization_msgs.msg")
    import rospy
    from visualization_msgs.msg import Marker
    from visual_servoing_tesse.ros.msgs import cone_marker
    cone = cone_marker((2.0, 1.0), rospy.Time(3), "base_link_gt", True, 0.5, 0.2)
    assert cone.type == Marker.CYLINDER and cone.scale.z == 0.5 and cone.scale.x == 0.4
    lane = cone_marker((2.0, 1.0), rospy.Time(3), "base_link_gt", False, 0.5, 0.2)
    assert lane.type == Marker.SPHERE and lane.pose.position.z == pytest.approx(0.1)
