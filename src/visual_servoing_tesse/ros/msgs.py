"""Message builders the nodes share: the drive command (and a releasable drive topic),
odometry -> pose, ConeObservation <-> ConeDetection, the cone marker (rospy and the message
classes are imported lazily: the core stays importable without ROS)."""
from __future__ import annotations

import threading
import time
from typing import Optional, Tuple

from ..geometry.pose import Pose2D, odometry_pose
from ..vision.cone import ConeDetection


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
    """A node's drive command publisher that can be released (unregistered at the master
    after one zero command: TESSE keeps the last one; ``ros.node.ReleasablePublisher``) and
    taken back, so another driver (a teleop, the dashboard) may use the topic while the
    node stays up. Nothing is published while released."""

    def __init__(self, topic: str, frame_id: str):
        from ackermann_msgs.msg import AckermannDriveStamped

        from .node import ReleasablePublisher
        self.topic = topic
        self.frame_id = frame_id
        self.lock = threading.Lock()        # release() waits for the zero outside it
        self.enabled = True
        self.pub = ReleasablePublisher(topic, AckermannDriveStamped, queue_size=1)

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
        # the zero leaves from the publisher's queue thread before the master tells roscpp
        # subscribers (they drop an unlisted publisher's connection)
        time.sleep(0.2)
        with self.lock:
            if not self.enabled:
                self.pub.release()

    def take(self) -> None:
        with self.lock:
            if not self.enabled:
                self.pub.take()
                self.enabled = True


def observation_msg(det: ConeDetection, header):
    """ConeDetection -> visual_servoing_tesse/ConeObservation with the image's header."""
    from ..msg import ConeObservation
    msg = ConeObservation()
    msg.header = header
    msg.image_width, msg.image_height = det.image_size
    msg.u_min, msg.v_min, msg.u_max, msg.v_max = det.bbox
    msg.bottom_u, msg.bottom_v = det.bottom_center_px
    msg.centroid_u, msg.centroid_v = det.centroid_px
    msg.area_px = det.area_px
    msg.touches_bottom, msg.touches_left = det.touches_bottom, det.touches_left
    msg.touches_right, msg.touches_top = det.touches_right, det.touches_top
    return msg


def detection_from_observation(msg) -> ConeDetection:
    """ConeObservation -> ConeDetection (the locator's input)."""
    return ConeDetection(
        bbox=(msg.u_min, msg.v_min, msg.u_max, msg.v_max),
        bottom_center_px=(msg.bottom_u, msg.bottom_v), area_px=msg.area_px,
        centroid_px=(msg.centroid_u, msg.centroid_v),
        image_size=(msg.image_width, msg.image_height), touches_bottom=msg.touches_bottom,
        touches_left=msg.touches_left, touches_right=msg.touches_right,
        touches_top=msg.touches_top)


def cone_marker(xy, stamp, frame_id: str, cone: bool, height: float, r_base: float):
    """visualization_msgs/Marker of a point in ``frame_id``: the cone (``cone``: a cylinder
    ``height`` [m] tall, ``r_base`` [m] radius) or the lane's lookahead point (a sphere)."""
    import rospy
    from visualization_msgs.msg import Marker
    m = Marker()
    m.header.frame_id = frame_id
    m.header.stamp = stamp
    shape = Marker.CYLINDER if cone else Marker.SPHERE
    m.ns, m.id, m.type, m.action = "relative_cone", 0, shape, Marker.ADD
    h = height if cone else 0.2
    m.pose.position.x, m.pose.position.y, m.pose.position.z = xy[0], xy[1], h / 2
    m.pose.orientation.w = 1.0
    d = 2 * r_base if cone else 0.3
    m.scale.x, m.scale.y, m.scale.z = d, d, h
    m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.5, 0.0, 0.9
    m.lifetime = rospy.Duration(0.5)
    return m
