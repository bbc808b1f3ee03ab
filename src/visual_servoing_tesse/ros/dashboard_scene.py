"""The page's small topics, subscribed while a page is open, each message handed to the
state model (``dashboard.state.Scene``) as plain values, timed by the wall clock."""
from __future__ import annotations

import time

import rospy
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Float32

from ..dashboard.state import CarPose
from ..msg import ConeObservation, LaneLine, cone_location
from .msgs import odometry_to_pose


def subscribe_scene(topics, scene, camera) -> list:
    """The subscribers feeding ``scene`` from ``topics`` (``topics.Topics``), and the
    camera_info of ``camera`` (``dashboard_camera.CameraStream``), to whose gate a box's
    image size goes too (it may adopt by it)."""
    s = scene

    def sub(topic, cls, callback, queue_size=5):
        return rospy.Subscriber(topic, cls, callback, queue_size=queue_size)

    def on_odom(msg):
        pose, _problem = odometry_to_pose(msg)
        if pose is not None:
            s.set_pose(CarPose(pose.x, pose.y, pose.yaw), time.time())

    def on_drive(msg):
        who = (getattr(msg, "_connection_header", None) or {}).get("callerid", "?")
        s.set_drive(msg.drive.speed, msg.drive.steering_angle, who, time.time())

    def on_box(m):
        camera.info.corroborate(int(m.image_width), int(m.image_height))
        s.set_cone_box(m.header.stamp.to_sec(), (m.u_min, m.v_min, m.u_max, m.v_max),
                       (m.bottom_u, m.bottom_v), time.time())

    return [
        sub(topics.odometry_topic, Odometry, on_odom),
        sub(topics.drive_topic, AckermannDriveStamped, on_drive),
        sub(topics.cone_topic, cone_location,
            lambda m: s.set_cone((float(m.x_pos), float(m.y_pos)), time.time())),
        sub(topics.lane_line_topic, LaneLine, lambda m: s.set_lane(
            m.header.stamp.to_sec(), float(m.m), float(m.b), time.time())),
        sub(topics.cone_px_topic, PointStamped, lambda m: s.set_cone_pixel(
            m.header.stamp.to_sec(), (m.point.x, m.point.y), time.time())),
        sub(topics.gt_cone_topic, PointStamped,
            lambda m: s.set_cone_truth((m.point.x, m.point.y))),
        sub(topics.gt_lane_topic, Path, lambda m: s.set_lane_truth(
            [(q.pose.position.x, q.pose.position.y) for q in m.poses]), queue_size=1),
        sub(topics.rtf_topic, Float32, lambda m: s.set_rtf(m.data), queue_size=1),
        sub(topics.cone_box_topic, ConeObservation, on_box),
        camera.subscribe_info(),
    ]
