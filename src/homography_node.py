#!/usr/bin/env python3
"""homography_node: image pixels -> points on the ground in base_link_gt (Module 2).

Builds ``GroundHomography`` from camera_info's K and the camera mount (``~robot``'s
camera ``~camera``: params/robot.yaml, the handout's mount) by projecting ground points and
``cv2.findHomography``. A camera_info whose K or size differs from the accepted one is
held back and reported (``geometry.camera_info.CameraInfoGate``) until it persists for
``~camera_info_adopt_after`` seconds (or cone boxes arrive from images of its size),
then adopted with a warning and the homography rebuilt.

  /relative_cone_box  (ConeObservation)  -> /relative_cone: the cone's centre, from all
                      of its box (ground contact far away, top and width up close)
  /relative_cone_px   (PointStamped)     -> /relative_cone: ground contact through the
                      homography, moved back by the cone's base radius to its centre;
                      ignored while a box publisher is connected or boxes arrive (they
                      carry the same cone, right even when the hood hides its base);
                      without boxes (a student's detector) a pixel on the hood's edge
                      (``~hood_top``) is dropped: the cone's base is hidden there
  /lane_line          (LaneLine)         -> /relative_cone: the point on the line at
                      ``~lookahead_distance`` from base_link_gt
  /relative_cone_stamped  geometry_msgs/PointStamped: the same point in ``~base_frame``
                      with the image's stamp (what parking_controller subscribes to)
  /cone_marker        visualization_msgs/Marker of the last point, in ``~base_frame``

Each output answers one fresh input: nothing is republished, inputs older than
``~max_age`` are dropped, and pixels at/above the horizon are rejected with a
throttled warning. So is every other input that cannot be right: camera_info with
an unusable K or size (the last good one stays), non-finite or off-image cone
pixels, cone boxes from an image of another size or outside it, non-finite lane
lines, and anything before the first camera_info. Bad params: it exits at start-up
(code 2) naming the key.
"""
import threading

import numpy as np
import rospy
from geometry_msgs.msg import PointStamped, Vector3
from sensor_msgs.msg import CameraInfo
from visualization_msgs.msg import Marker

from visual_servoing_tesse.clock_skew import ClockSkew
from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate, GateLog
from visual_servoing_tesse.msg import ConeObservation, LaneLine, cone_location
from visual_servoing_tesse.perception import ConePipeline, LanePipeline
from visual_servoing_tesse.ros_node import StartupWait, quiet_at_shutdown, run_node
from visual_servoing_tesse.vision.cone import ConeDetection
from visual_servoing_tesse.node_params import HomographyNodeParams, read_node_params



def detection_from_msg(msg) -> ConeDetection:
    """ConeObservation -> ConeDetection (the locator's input)."""
    return ConeDetection(
        bbox=(msg.u_min, msg.v_min, msg.u_max, msg.v_max),
        bottom_center_px=(msg.bottom_u, msg.bottom_v), area_px=msg.area_px,
        centroid_px=(msg.centroid_u, msg.centroid_v),
        image_size=(msg.image_width, msg.image_height), touches_bottom=msg.touches_bottom,
        touches_left=msg.touches_left, touches_right=msg.touches_right,
        touches_top=msg.touches_top)


def box_problem(msg, cam: PinholeCamera):
    """Why a ConeObservation cannot come from ``cam``'s image, or None when it can."""
    size = (int(msg.image_width), int(msg.image_height))
    if size != (cam.width, cam.height):
        return f"from a {size[0]}x{size[1]} image, camera_info says {cam.width}x{cam.height}"
    if not (0 <= msg.u_min <= msg.u_max < cam.width and 0 <= msg.v_min <= msg.v_max < cam.height):
        return (f"box ({msg.u_min},{msg.v_min})-({msg.u_max},{msg.v_max}) is not inside the "
                f"{cam.width}x{cam.height} image")
    floats = (msg.bottom_u, msg.bottom_v, msg.centroid_u, msg.centroid_v)
    if not all(np.isfinite(v) for v in floats):
        return f"non-finite pixel in {floats}"
    return None


class HomographyNode:
    def __init__(self):
        self.p = p = read_node_params(HomographyNodeParams, rospy.get_param("~", {}),
                                      where=rospy.get_name() + "/")
        # the ground halves of the perception pipelines (perception.py); under self.lock
        self.cone = ConePipeline(None, homography=p)
        self.lane = LanePipeline(None, homography=p)
        self.pub_size = rospy.Publisher(p.cone_size_topic, Vector3, queue_size=1, latch=True)
        self.lock = threading.Lock()
        self.waiting_info = StartupWait()   # INFO at start-up, WARN if it lasts
        self.last_box_time = None   # rospy.Time a box last arrived (wall/sim clock)
        self.gate = CameraInfoGate(p.camera_mount, p.camera_info_adopt_after)
        self.gate_log = GateLog()           # one warning per kind of camera_info problem
        self.skew = ClockSkew()     # learned from the inputs' (the images') stamps
        self.last_now = -1.0
        self.pub_cone = rospy.Publisher(p.cone_topic, cone_location, queue_size=1)
        self.pub_stamped = rospy.Publisher(p.cone_stamped_topic, PointStamped, queue_size=1)
        self.pub_marker = rospy.Publisher(p.cone_marker_topic, Marker, queue_size=1)
        rospy.Subscriber(p.camera_info_topic, CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber(p.cone_px_topic, PointStamped, self.on_cone_px, queue_size=1)
        self.box_sub = rospy.Subscriber(p.cone_box_topic, ConeObservation, self.on_cone_box,
                                        queue_size=1)
        rospy.Subscriber(p.lane_line_topic, LaneLine, self.on_lane_line, queue_size=1)

    # ------------------------------------------------------------------ inputs
    def on_camera_info(self, msg: CameraInfo) -> None:
        self.use(self.gate.offer(msg.K, msg.width, msg.height, rospy.get_time()))

    def use(self, verdict) -> None:
        """Act on the camera_info gate's verdict: rebuild on a newly adopted camera."""
        now = rospy.get_time()
        warning = self.gate_log.problem(verdict, now)
        if warning:
            rospy.logwarn("homography_node: %s", warning)
        if not verdict.adopted:
            return
        cam = verdict.camera
        with self.lock:
            first = self.cone.camera is None
            try:
                self.cone.set_camera(cam)
                self.lane.set_camera(cam)
            except ValueError as exc:
                rospy.logwarn_throttle(5.0, "homography_node: no homography from camera_info "
                                       "(%dx%d): %s", cam.width, cam.height, exc)
                return
        k = cam.k
        what = (f"homography for {cam.width}x{cam.height}, fx={k[0, 0]:.1f} fy={k[1, 1]:.1f} "
                f"cx={k[0, 2]:.1f} cy={k[1, 2]:.1f}")
        if first:
            rospy.loginfo("homography_node: built the %s", what)
        else:
            warning = self.gate_log.changed("rebuilt the " + what, now)
            if warning:
                rospy.logwarn("homography_node: %s", warning)

    def _ready(self, header, what: str):
        """The camera when the input may be used, else None (and a warning)."""
        with self.lock:
            camera = self.cone.camera
        if camera is None:
            self.waiting_info.log("homography_node: no camera_info yet on %s; dropping %s",
                                  self.p.camera_info_topic, what)
            return None
        if self.p.max_age > 0 and not header.stamp.is_zero():
            now, stamp = rospy.get_time(), header.stamp.to_sec()
            if now <= 0.0:
                # use_sim_time before the first /clock: no time to judge the stamp by (and
                # learning the clock skew from it would latch a wrong offset)
                return None
            if now < self.last_now - 1e-3:
                self.skew.reset()           # the clock went back (restarted simulator)
            self.last_now = now
            note = self.skew.observe(stamp, now)
            if note:
                rospy.logwarn("homography_node: %s", note)
            age = self.skew.age(stamp, now)
            if age > self.p.max_age:
                if self.skew.learning:
                    return None     # the first inputs: skew or staleness not told apart yet
                rospy.logwarn_throttle(2.0, "homography_node: %s is %.2f s old (> max_age %.2f); "
                                       "dropped", what, age, self.p.max_age)
                return None
        return camera

    def on_cone_box(self, msg) -> None:
        self.last_box_time = rospy.Time.now()
        self.use(self.gate.corroborate(int(msg.image_width), int(msg.image_height)))
        camera = self._ready(msg.header, "cone box")
        if camera is None:
            return
        problem = box_problem(msg, camera)
        if problem is not None:
            rospy.logwarn_throttle(2.0, "homography_node: cone box rejected: %s", problem)
            return
        try:   # learns the cone's size on the way; an unlearned one is not trusted up close
            with self.lock:
                xy = self.cone.locate(detection_from_msg(msg))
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
        self.publish(xy, msg.header, Marker.CYLINDER)

    def report_size(self) -> None:
        """The learner decided (the prior kept, or a size adopted): log the verdict with its
        figures once, publish the size in use latched."""
        d, learner = self.cone.dims, self.cone.learner
        rospy.loginfo("homography_node: cone size: %s; in use %.3f / %.3f m, published on %s",
                      learner.decision.describe(), d.height, d.r_base,
                      self.pub_size.resolved_name)
        self.pub_size.publish(Vector3(d.height, d.r_base, d.r_top))

    def boxes_preferred(self) -> bool:
        """Does the cone come as boxes too? A box publisher is connected, or a box was recent.

        The pixel and the box of one image travel on two connections and may arrive in
        either order; with the cone's base under the hood the pixel alone is wrong by
        metres, so it is used only when no detector publishes boxes.
        """
        if self.box_sub.get_num_connections() > 0:
            return True
        return self.last_box_time is not None and self.p.box_preferred_for > 0 and (
            rospy.Time.now() - self.last_box_time).to_sec() < self.p.box_preferred_for

    def on_cone_px(self, msg: PointStamped) -> None:
        cam = self._ready(msg.header, "cone pixel")
        if cam is None:
            return
        u, v = msg.point.x, msg.point.y
        if not (np.isfinite(u) and np.isfinite(v)):
            rospy.logwarn_throttle(2.0, "homography_node: cone pixel is not finite (%s, %s)", u, v)
            return
        if not (-1.0 <= u <= cam.width and -1.0 <= v <= cam.height):
            rospy.logwarn_throttle(2.0, "homography_node: cone pixel (%.1f, %.1f) is outside the "
                                   "%dx%d image; dropped", u, v, cam.width, cam.height)
            return
        if not self.boxes_preferred() and self.p.on_hood(cam.k, u, v):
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
        if self.boxes_preferred():
            return      # the same cone comes (or came) as a box
        self.publish(xy, msg.header, Marker.CYLINDER)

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
        self.publish(xy, msg.header, Marker.SPHERE)

    # ------------------------------------------------------------------ outputs
    @quiet_at_shutdown
    def publish(self, xy, header, shape: int) -> None:
        out = cone_location()
        out.x_pos, out.y_pos = xy
        self.pub_cone.publish(out)
        stamped = PointStamped()
        stamped.header.stamp = header.stamp
        stamped.header.frame_id = self.p.base_frame
        stamped.point.x, stamped.point.y = xy
        self.pub_stamped.publish(stamped)
        if self.pub_marker.get_num_connections() > 0:
            self.pub_marker.publish(self.marker(xy, header.stamp, shape))

    def marker(self, xy, stamp, shape: int) -> Marker:
        m = Marker()
        m.header.frame_id = self.p.base_frame
        m.header.stamp = stamp
        m.ns, m.id, m.type, m.action = "relative_cone", 0, shape, Marker.ADD
        dims = self.cone.dims
        h = dims.height if shape == Marker.CYLINDER else 0.2
        m.pose.position.x, m.pose.position.y, m.pose.position.z = xy[0], xy[1], h / 2
        m.pose.orientation.w = 1.0
        d = 2 * dims.r_base if shape == Marker.CYLINDER else 0.3
        m.scale.x, m.scale.y, m.scale.z = d, d, h
        m.color.r, m.color.g, m.color.b, m.color.a = 1.0, 0.5, 0.0, 0.9
        m.lifetime = rospy.Duration(0.5)
        return m


def main() -> None:
    run_node("homography_node", HomographyNode,
             startup_errors=(ConfigError, ValueError))


if __name__ == "__main__":
    main()
