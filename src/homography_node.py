#!/usr/bin/env python3
"""homography_node: image pixels -> points on the ground in base_link_gt (Module 2).

The cone's box (``/relative_cone_box``) or, without boxes, its ground-contact pixel
(``/relative_cone_px``; ``vision.cone.BoxPreference``), and the lane line (``/lane_line``)
become ``/relative_cone`` (the course's), ``/relative_cone_stamped`` (the image's stamp,
``~base_frame``) and ``/cone_marker``, through ``perception.ConePipeline`` /
``LanePipeline`` built from the camera_info the ``CameraInfoGate`` accepts. Each output
answers one fresh input (``clock_skew.StampFreshness``, ``~max_age``); every input that
cannot be right is dropped with a throttled warning. Wiring: docs/architecture.md.
"""
import math
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PointStamped, Vector3
from visualization_msgs.msg import Marker

from visual_servoing_tesse.clock_skew import StampFreshness
from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate
from visual_servoing_tesse.msg import ConeObservation, LaneLine, cone_location
from visual_servoing_tesse.perception import ConePipeline, LanePipeline
from visual_servoing_tesse.ros.node import (CameraInfoUse, StartupWait, quiet_at_shutdown,
                                           run_node)
from visual_servoing_tesse.ros.msgs import cone_marker, detection_from_observation
from visual_servoing_tesse.vision.cone import BoxPreference, detection_problem, pixel_problem
from visual_servoing_tesse.node_params import HomographyNodeParams, read_node_params



class HomographyNode:
    def __init__(self):
        self.p = p = read_node_params(HomographyNodeParams, rospy.get_param("~", {}),
                                      where=rospy.get_name() + "/")
        # the ground halves of the perception pipelines (perception.py); under self.lock
        self.cone = ConePipeline(None, homography=p)
        self.lane = LanePipeline(None, homography=p)
        self.pub_size = rospy.Publisher(p.topics.cone_size_topic, Vector3, queue_size=1, latch=True)
        self.lock = threading.Lock()
        self.waiting_info = StartupWait()   # INFO at start-up, WARN if it lasts
        self.box_pref = BoxPreference(p.box_preferred_for)
        self.camera_info = CameraInfoUse(
            "homography_node", CameraInfoGate(p.camera_mount, p.camera_info_adopt_after),
            self.adopt, first="built the ", again="rebuilt the ")
        # skew learned from the images' stamps; none too far ahead: it is not older than max_age
        self.fresh = StampFreshness(p.max_age, ahead=math.inf, limit="max_age")
        self.pub_cone = rospy.Publisher(p.topics.cone_topic, cone_location, queue_size=1)
        self.pub_stamped = rospy.Publisher(p.topics.cone_stamped_topic, PointStamped, queue_size=1)
        self.pub_marker = rospy.Publisher(p.topics.cone_marker_topic, Marker, queue_size=1)
        self.camera_info.subscribe(p.camera_info_topic)
        rospy.Subscriber(p.topics.cone_px_topic, PointStamped, self.on_cone_px, queue_size=1)
        self.box_sub = rospy.Subscriber(p.topics.cone_box_topic, ConeObservation, self.on_cone_box,
                                        queue_size=1)
        rospy.Subscriber(p.topics.lane_line_topic, LaneLine, self.on_lane_line, queue_size=1)

    # ------------------------------------------------------------------ inputs
    def adopt(self, cam):
        """A camera the gate adopted (mounted by ``~camera``): its one homography, for both
        pipelines; its description."""
        with self.lock:
            try:
                self.cone.set_camera(cam)
                self.lane.set_camera(cam, self.cone.homography)
            except ValueError as exc:
                rospy.logwarn_throttle(5.0, "homography_node: no homography from camera_info "
                                       "(%dx%d): %s", cam.width, cam.height, exc)
                return None
        k = cam.k
        return (f"homography for {cam.width}x{cam.height}, fx={k[0, 0]:.1f} fy={k[1, 1]:.1f} "
                f"cx={k[0, 2]:.1f} cy={k[1, 2]:.1f}")

    def _ready(self, header, what: str):
        """The camera when the input may be used, else None (and a warning)."""
        with self.lock:
            camera = self.cone.camera
        if camera is None:
            self.waiting_info.log("homography_node: no camera_info yet on %s; dropping %s",
                                  self.p.camera_info_topic, what)
            return None
        if self.p.max_age > 0 and not header.stamp.is_zero():
            now = rospy.get_time()
            if now <= 0.0:
                # use_sim_time before the first /clock: no time to judge the stamp by (and
                # learning the clock skew from it would latch a wrong offset)
                return None
            fresh, note, why = self.fresh.admit(header.stamp.to_sec(), now, True)
            if note:
                rospy.logwarn("homography_node: %s", note)
            if why:
                rospy.logwarn_throttle(2.0, "homography_node: %s %s; dropped", what, why)
            if not fresh:
                return None
        return camera

    def on_cone_box(self, msg) -> None:
        self.box_pref.box(rospy.get_time())
        self.camera_info.corroborate(int(msg.image_width), int(msg.image_height))
        camera = self._ready(msg.header, "cone box")
        if camera is None:
            return
        det = detection_from_observation(msg)
        try:   # learns the cone's size on the way; an unlearned one is not trusted up close
            problem = detection_problem(det, camera.width, camera.height)
            if problem is not None:
                raise ValueError(problem)
            with self.lock:
                xy = self.cone.locate(det)
                learned = self.cone.newly_learned()
        except ValueError as exc:
            rospy.logwarn_throttle(2.0, "homography_node: cone box rejected: %s", exc)
            return
        if learned:
            self.report_size()
        if xy is None:
            rospy.logwarn_throttle(2.0, "homography_node: cone box (%d,%d)-(%d,%d) gives no "
                                   "ground point (at/above the horizon?)", msg.u_min, msg.v_min,
                                   msg.u_max, msg.v_max)
            return
        self.publish(xy, msg.header, cone=True)

    def report_size(self) -> None:
        """The size learner decided: its verdict logged once, the size in use latched."""
        d, learner = self.cone.dims, self.cone.learner
        rospy.loginfo("homography_node: cone size: %s; in use %.3f / %.3f m, published on %s",
                      learner.decision.describe(), d.height, d.r_base,
                      self.pub_size.resolved_name)
        self.pub_size.publish(Vector3(d.height, d.r_base, d.r_top))

    def boxes_preferred(self) -> bool:
        """Does the cone come as boxes too (``vision.cone.BoxPreference``)?"""
        return self.box_pref.preferred(rospy.get_time(), self.box_sub.get_num_connections() > 0)

    def on_cone_px(self, msg: PointStamped) -> None:
        cam = self._ready(msg.header, "cone pixel")
        if cam is None:
            return
        u, v = msg.point.x, msg.point.y
        problem = pixel_problem(u, v, cam.width, cam.height)
        if problem is not None:
            rospy.logwarn_throttle(2.0, "homography_node: cone pixel %s", problem)
            return
        if self.boxes_preferred():
            return      # the same cone comes (or came) as a box: the pixel is not projected
        if self.p.on_hood(cam.k, u, v):
            # the blob ends at the hood: its base is hidden, this row is not its ground
            # contact (metres too far); the controller's tracker keeps the cone meanwhile
            rospy.logwarn_throttle(5.0, "homography_node: cone pixel (%.1f, %.1f) is on the "
                                   "hood's edge (its base is hidden): dropped", u, v)
            return
        with self.lock:
            xy = self.cone.from_ground_contact((u, v))
        if xy is None:
            rospy.logwarn_throttle(2.0, "homography_node: cone pixel (%.1f, %.1f) is at or above "
                                   "the horizon (row %.1f); dropped", u, v, cam.horizon_v())
            return
        self.publish(xy, msg.header, cone=True)

    def on_lane_line(self, msg) -> None:
        if self._ready(msg.header, "lane line") is None:
            return
        m, b = float(msg.m), float(msg.b)
        if not (np.isfinite(m) and np.isfinite(b)):
            rospy.logwarn_throttle(2.0, "homography_node: lane line is not finite (m=%s, b=%s); "
                                   "dropped", m, b)
            return
        with self.lock:
            xy = self.lane.lookahead_point(m, b)
        if xy is None:
            rospy.logwarn_throttle(2.0, "homography_node: lane line v = %.3g u + %.3g has no "
                                   "ground point %.1f m ahead", m, b, self.p.lookahead_distance)
            return
        self.publish(xy, msg.header, cone=False)

    # ------------------------------------------------------------------ outputs
    @quiet_at_shutdown
    def publish(self, xy, header, cone: bool) -> None:
        out = cone_location()
        out.x_pos, out.y_pos = xy
        self.pub_cone.publish(out)
        stamped = PointStamped()
        stamped.header.stamp = header.stamp
        stamped.header.frame_id = self.p.base_frame
        stamped.point.x, stamped.point.y = xy
        self.pub_stamped.publish(stamped)
        if self.pub_marker.get_num_connections() > 0:
            dims = self.cone.dims
            self.pub_marker.publish(cone_marker(xy, header.stamp, self.p.base_frame, cone,
                                                dims.height, dims.r_base))


def main() -> None:
    run_node("homography_node", HomographyNode,
             startup_errors=(ConfigError, ValueError))


if __name__ == "__main__":
    main()
