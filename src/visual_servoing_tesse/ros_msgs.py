"""Message builders the nodes share: the drive command and odometry -> pose (rospy and the
message classes are imported lazily: the core stays importable without ROS)."""
from __future__ import annotations

from typing import Optional, Tuple

from .geometry.pose import Pose2D, odometry_pose


def drive_msg(speed: float, steer: float, frame_id: str, stamp=None):
    """ackermann_msgs/AckermannDriveStamped: ``speed`` [m/s], ``steer`` [rad], stamped
    ``stamp`` (a rospy.Time; None: this node's clock now)."""
    import rospy
    from ackermann_msgs.msg import AckermannDriveStamped
    msg = AckermannDriveStamped()
    msg.header.stamp = rospy.Time.now() if stamp is None else stamp
    msg.header.frame_id = frame_id
    msg.drive.speed = speed
    msg.drive.steering_angle = steer
    return msg


def odometry_to_pose(msg) -> Tuple[Optional[Pose2D], Optional[str]]:
    """nav_msgs/Odometry -> (pose in its frame, None), or (None, why) for a non-finite one
    (``geometry.pose.odometry_pose``)."""
    p, q = msg.pose.pose.position, msg.pose.pose.orientation
    return odometry_pose(p.x, p.y, q.x, q.y, q.z, q.w)
