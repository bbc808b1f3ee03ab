#!/usr/bin/env python3
"""cone_detector: the cone in the camera image -> /relative_cone_px (and /relative_cone_box).

Subscribes the camera (``~seg_cam_topic``, or ``~rgb_cam_topic`` with ``~camera_topics``
rgb_cam; rgb8, bgr8, rgba8 or bgra8) and finds the cone by ``~detector_mode``: ``seg``
(default), the cone label's exact color in the seg image
(``vision.cone.ConeDetector``); ``color``, Module 1's color segmentation on an RGB camera
(``vision.cone_rgb.ColorConeDetector``, the code of computer_vision/color_segmentation.py;
the hood is placed from K). camera_info's K gives the horizon row: the cone (lower than the
camera) is searched below it only; until camera_info arrives the whole image is searched.
Per image with a cone:

  /relative_cone_px   geometry_msgs/PointStamped  the box's bottom centre (u, v) in
                      x, y: the cone's ground contact, as the course defines it; header
                      = the image's header (stamp and frame_id). Only while the base
                      shows: not for a box the hood or the image bottom cuts (its lowest
                      row is not the ground contact: a course converter would put the
                      cone metres too far; the box carries that cone)
  /relative_cone_box  visual_servoing_tesse/ConeObservation  box, blob and which edges
                      the hood or border cut (for the close-range estimate)
  /cone_debug_img     sensor_msgs/Image rgb8: mask, box, point (only with subscribers)
  /cone_detector/heartbeat  std_msgs/Header, the image's: one per frame that was usable (a
                      cone or a clean "no cone"), the controller's camera watchdog
  /cone_detector/preview/compressed  sensor_msgs/CompressedImage: the frame shrunk to a
                      small JPEG, at most ~preview/rate a second, only while subscribed
                      (the dashboard's live view, so it need not subscribe the raw camera;
                      preview.py)

Nothing but the heartbeat is published for an image without a cone. A camera_info
that differs from the accepted one is held back until it persists
(``geometry.camera_info.CameraInfoGate``). Bad input never stops the node:
an image it cannot convert (encoding, zero size, step, short data) or whose size
disagrees with camera_info, and camera_info with an unusable K or size, are dropped
with one throttled warning per kind. Bad params or mapping CSV: it exits at start-up
(code 2) with one message naming the key or file.
"""
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate, GateLog
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import ConeObservation
from visual_servoing_tesse.ros_image import ImageConversionError, image_to_numpy, numpy_to_image
from visual_servoing_tesse.ros_node import PreviewPublisher, quiet_at_shutdown, run_node
from visual_servoing_tesse.throttle import KeyedThrottle
from visual_servoing_tesse.vision.channel_order import ChannelOrderCheck, ChannelOrderWatch
from visual_servoing_tesse.perception import ConePipeline
from visual_servoing_tesse.vision.cone import draw_debug
from visual_servoing_tesse.node_params import ConeDetectorNodeParams, read_node_params



def observation_msg(det, header):
    """ConeDetection -> ConeObservation with the image's header."""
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


class ConeDetectorNode:
    def __init__(self):
        self.p = p = read_node_params(ConeDetectorNodeParams, rospy.get_param("~", {}),
                                      where=rospy.get_name() + "/")
        self.labels = labels = load_labels(p.csv_path or None)
        self.cone_rgb = labels.rgb(p.cone_label)
        # (the image half of the cone pipeline, (width, height) of the last usable camera_info
        # or None), swapped as one reference: camera_info and images arrive on different threads
        self.current = (ConePipeline(labels, detector=p), None)
        self.gate = CameraInfoGate(adopt_after=p.camera_info_adopt_after)
        self.gate_log = GateLog()         # one warning per kind of camera_info problem
        self.pub_heartbeat = rospy.Publisher(p.cone_heartbeat_topic, Header, queue_size=5)
        self.pub_px = rospy.Publisher(p.cone_px_topic, PointStamped, queue_size=1)
        self.pub_box = rospy.Publisher(p.cone_box_topic, ConeObservation, queue_size=1)
        self.pub_debug = rospy.Publisher(p.cone_debug_image_topic, Image, queue_size=1)
        self.preview = PreviewPublisher(p.cone_preview_topic, p.preview)
        self.warn = KeyedThrottle(2.0)    # [s] per kind of bad image
        # the channel-order check compares against the label palette: seg images only
        self.order = (ChannelOrderWatch(ChannelOrderCheck(labels.rgb(n) for n in labels.labels()))
                      if p.color_order == "auto" and p.detector_mode == "seg" else None)
        self.found_last = None            # did the last image hold the target label
        rospy.Subscriber(p.camera_info_topic, CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber(p.image_topic, Image, self.on_image, queue_size=1, buff_size=2 ** 24)
        if p.detector_mode == "color":
            rospy.loginfo("cone_detector: color segmentation (Module 1) on %s -> %s",
                          p.image_topic, p.cone_px_topic)
        else:
            rospy.loginfo("cone_detector: label %r %s on %s -> %s", p.cone_label,
                          labels.rgb(p.cone_label), p.image_topic, p.cone_px_topic)

    def on_camera_info(self, msg: CameraInfo) -> None:
        self.use(self.gate.offer(msg.K, msg.width, msg.height, rospy.get_time()))

    def use(self, verdict) -> None:
        """Act on the camera_info gate's verdict: a new detector for a newly adopted camera."""
        now = rospy.get_time()
        warning = self.gate_log.problem(verdict, now)
        if warning:
            rospy.logwarn("cone_detector: %s", warning)
        if not verdict.adopted:
            return
        cam = verdict.camera
        first = self.current[1] is None
        # the detector searches below the horizon (level camera: the principal point's row)
        self.current = (ConePipeline(self.labels, detector=self.p, camera=cam),
                        (cam.width, cam.height))
        what = (f"{cam.width}x{cam.height} camera, searching below the horizon, "
                f"row {cam.k[1, 2]:.1f}")
        if first:
            rospy.loginfo("cone_detector: %s", what)
        else:
            warning = self.gate_log.changed(what, now)
            if warning:
                rospy.logwarn("cone_detector: %s", warning)

    @quiet_at_shutdown
    def on_image(self, msg: Image) -> None:
        try:
            image = image_to_numpy(msg, desired="rgb8")
        except ImageConversionError as exc:   # one warning per kind of problem per 2 s
            if self.warn.due(exc.kind, rospy.get_time()):
                rospy.logwarn("cone_detector: dropping image on %s: %s", self.p.image_topic, exc)
            return
        if self.order is not None:    # RGB or BGR data? checked against the palette
            image, note = self.order.apply(image, self.found_last, msg.encoding,
                                           self.p.image_topic)
            if note:
                rospy.logwarn("cone_detector: %s", note)
        size = (image.shape[1], image.shape[0])
        if self.current[1] is not None and size != self.current[1]:
            self.use(self.gate.corroborate(*size))
        pipeline, expected = self.current
        if expected is not None and size != expected:
            rospy.logwarn_throttle(2.0, "cone_detector: dropping %dx%d image: camera_info on %s "
                                   "says %dx%d", size[0], size[1], self.p.camera_info_topic,
                                   *expected)
            return
        try:
            det = pipeline.detect(image)
        except Exception as exc:   # a bad frame must not kill the node
            rospy.logwarn_throttle(2.0, "cone_detector: detection failed on a %dx%d image: %r",
                                   size[0], size[1], exc)
            return
        self.found_last = det is not None
        if det is not None:
            # the box first: homography_node prefers it
            self.pub_box.publish(observation_msg(det, msg.header))
            if not det.touches_bottom:
                # the ground contact, only where it shows: a box cut by the hood (or the
                # image bottom) ends above it (a course converter would put the cone metres
                # too far); the box carries such a cone
                out = PointStamped()
                out.header = msg.header
                out.point.x, out.point.y = det.bottom_center_px
                self.pub_px.publish(out)
        self.pub_heartbeat.publish(msg.header)
        self.preview.offer(image, msg.header)
        if self.pub_debug.get_num_connections() > 0:
            view = draw_debug(image, det, pipeline.detector.mask)
            self.pub_debug.publish(numpy_to_image(view, "rgb8", header=msg.header))


def main() -> None:
    run_node("cone_detector", ConeDetectorNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
