"""The simulator's state as ROS messages: what ``scripts/tesse_sim_node.py`` publishes.

Message building only (no publishers, no clock): each function takes the simulator's
plain values and the frame names and returns a message, so the node stays a loop of
"what is due -> build -> publish". Unlike the rest of ``sim/`` this module needs ROS
(it imports the message classes); images themselves are built by ``ros/image.py``.
"""
from __future__ import annotations

import math

from geometry_msgs.msg import Point, PointStamped, PoseStamped, Quaternion, TransformStamped
from nav_msgs.msg import Odometry, Path
from sensor_msgs.msg import CameraInfo
from std_msgs.msg import Header
from visualization_msgs.msg import Marker, MarkerArray

#: the optical frame (x right, y down, z forward) in base_link (x forward, y left, z up)
OPTICAL_IN_BASE = Quaternion(-0.5, 0.5, -0.5, 0.5)


def yaw_quaternion(yaw: float) -> Quaternion:
    return Quaternion(0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def camera_info(cam, frame_id: str) -> CameraInfo:
    """CameraInfo of a ``PinholeCamera`` (no distortion), in its optical frame."""
    k = cam.k
    info = CameraInfo()
    info.header.frame_id = frame_id
    info.width, info.height = cam.width, cam.height
    info.distortion_model = "plumb_bob"
    info.D = [0.0] * 5
    info.K = [float(v) for v in k.ravel()]
    info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    info.P = [k[0, 0], 0.0, k[0, 2], 0.0, 0.0, k[1, 1], k[1, 2], 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


def camera_transform(mount, stamp, base_frame: str, camera_frame: str) -> TransformStamped:
    """The static transform base -> the camera's optical frame at a ``CameraMount``."""
    tf = TransformStamped()
    tf.header.stamp = stamp
    tf.header.frame_id, tf.child_frame_id = base_frame, camera_frame
    tf.transform.translation.x, tf.transform.translation.y = mount.x, mount.y
    tf.transform.translation.z = mount.z
    tf.transform.rotation = OPTICAL_IN_BASE
    return tf


def lane_path(lane, stamp, world_frame: str, every: int = 4) -> Path:
    """The lane's centre line (a ``tracks`` polyline with ``points`` and ``yaw``)."""
    path = Path()
    path.header = Header(stamp=stamp, frame_id=world_frame)
    for (x, y), yaw in zip(lane.points[::every], lane.yaw[::every]):
        ps = PoseStamped(header=path.header)
        ps.pose.position.x, ps.pose.position.y = float(x), float(y)
        ps.pose.orientation = yaw_quaternion(float(yaw))
        path.poses.append(ps)
    return path


def odometry(state, body_velocity, stamp, world_frame: str, base_frame: str):
    """``(Odometry, TransformStamped, PoseStamped)`` of the car at ``state`` (x, y, yaw)
    moving at ``body_velocity`` (vx, vy, wz in its own frame)."""
    vx, vy, wz = body_velocity
    q = yaw_quaternion(state.yaw)
    odom = Odometry()
    odom.header.stamp, odom.header.frame_id = stamp, world_frame
    odom.child_frame_id = base_frame
    odom.pose.pose.position.x, odom.pose.pose.position.y = state.x, state.y
    odom.pose.pose.orientation = q
    odom.twist.twist.linear.x, odom.twist.twist.linear.y = vx, vy
    odom.twist.twist.angular.z = wz
    tf = TransformStamped()
    tf.header = odom.header
    tf.child_frame_id = base_frame
    tf.transform.translation.x, tf.transform.translation.y = state.x, state.y
    tf.transform.rotation = q
    pose = PoseStamped(header=odom.header)
    pose.pose = odom.pose.pose
    return odom, tf, pose


def point_stamped(xy, stamp, frame_id: str) -> PointStamped:
    pt = PointStamped(header=Header(stamp=stamp, frame_id=frame_id))
    pt.point.x, pt.point.y = float(xy[0]), float(xy[1])
    return pt


def markers(world, vehicle, world_frame: str, base_frame: str) -> MarkerArray:
    """rviz markers: the car (its ``VehicleParams`` box, in base), the cone and the road
    edges of a ``scene`` world (in the world frame)."""
    out = MarkerArray()
    car = Marker(type=Marker.CUBE, ns="tesse_sim/car", id=0, action=Marker.ADD,
                 frame_locked=True)
    car.header.frame_id = base_frame
    car.scale.x, car.scale.y = 2 * vehicle.bumper_offset, 2 * vehicle.half_width
    car.scale.z = 1.3
    car.pose.position.z = 0.65
    car.pose.orientation.w = 1.0
    car.color.r, car.color.g, car.color.b, car.color.a = 0.87, 0.82, 0.66, 0.8
    out.markers.append(car)
    if world.cone_xy is not None:
        cone = Marker(type=Marker.CYLINDER, ns="tesse_sim/ground_truth_cone", id=1,
                      action=Marker.ADD)
        cone.header.frame_id = world_frame
        cone.pose.position.x, cone.pose.position.y = world.cone_xy
        height, r_base, _ = world.cone_shape
        cone.pose.position.z = height / 2
        cone.pose.orientation.w = 1.0
        cone.scale.x = cone.scale.y = 2 * r_base
        cone.scale.z = height
        cone.color.r, cone.color.g, cone.color.b, cone.color.a = 0.76, 0.99, 0.37, 1.0
        out.markers.append(cone)
    for i, road in enumerate(world.roads):
        for j, d in enumerate((-road.half_width, road.half_width)):
            edge = Marker(type=Marker.LINE_STRIP, ns="tesse_sim/road_edges",
                          id=10 + 2 * i + j, action=Marker.ADD)
            edge.header.frame_id = world_frame
            edge.pose.orientation.w = 1.0
            edge.scale.x = 0.1
            edge.color.r = edge.color.g = edge.color.b = 0.6
            edge.color.a = 1.0
            pts = road.path.points[::8]
            yaw = road.path.yaw[::8]
            edge.points = [Point(float(x - d * math.sin(th)), float(y + d * math.cos(th)), 0.0)
                           for (x, y), th in zip(pts, yaw)]
            out.markers.append(edge)
    return out
