"""Message builders the nodes share: the drive command (and a releasable drive topic) and
odometry -> pose (rospy and the message classes are imported lazily: the core stays
importable without ROS)."""
from __future__ import annotations

import threading
import time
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


class DriveTopic:
    """A node's drive command publisher that can be released (unregistered, after one zero
    command: TESSE keeps the last one) and taken back, so another driver (a teleop, the
    dashboard) may use the topic while the node stays up. Nothing is published while
    released."""

    def __init__(self, topic: str, frame_id: str):
        self.topic = topic
        self.frame_id = frame_id
        self.lock = threading.Lock()        # the publisher is swapped while releasing
        self.enabled = True
        self.pub = self._advertise()

    def _advertise(self):
        import rospy
        from ackermann_msgs.msg import AckermannDriveStamped
        return rospy.Publisher(self.topic, AckermannDriveStamped, queue_size=1)

    def publish(self, speed: float, steer: float) -> bool:
        """Send one command; False (nothing sent) while released."""
        with self.lock:
            if not self.enabled:
                return False
            self.pub.publish(drive_msg(speed, steer, self.frame_id))
            return True

    def release(self) -> None:
        with self.lock:
            if not self.enabled:
                return
            self.enabled = False
            self.pub.publish(drive_msg(0.0, 0.0, self.frame_id))
        time.sleep(0.2)                 # the zero leaves from the publisher's queue thread
        with self.lock:
            if not self.enabled:
                self.pub.unregister()

    def take(self) -> None:
        with self.lock:
            if not self.enabled:
                self.pub = self._advertise()
                self.enabled = True
