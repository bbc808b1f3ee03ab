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
from sensor_msgs.msg import Image
from std_msgs.msg import Header

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import ConeObservation
from visual_servoing_tesse.ros.msgs import observation_msg
from visual_servoing_tesse.ros.node import (CameraInfoUse, PreviewPublisher, camera_front,
                                           offer_views, quiet_at_shutdown, run_node)
from visual_servoing_tesse.vision.channel_order import ChannelOrderWatch
from visual_servoing_tesse.perception import ConePipeline
from visual_servoing_tesse.vision.cone import draw_debug
from visual_servoing_tesse.node_params import ConeDetectorNodeParams, read_node_params



class ConeDetectorNode:
    def __init__(self):
        self.p = p = read_node_params(ConeDetectorNodeParams, rospy.get_param("~", {}),
                                      where=rospy.get_name() + "/")
        self.labels = labels = load_labels(p.csv_path or None)
        self.cone_rgb = labels.rgb(p.cone_label)
        # (the image half of the cone pipeline, (width, height) of the last usable camera_info
        # or None), swapped as one reference: camera_info and images arrive on different threads
        self.active = (ConePipeline(labels, detector=p), None)
        self.camera_info = CameraInfoUse(
            "cone_detector", CameraInfoGate(p.camera_mount, p.camera_info_adopt_after), self.adopt)
        self.pub_heartbeat = rospy.Publisher(p.topics.cone_heartbeat_topic, Header, queue_size=5)
        self.pub_px = rospy.Publisher(p.topics.cone_px_topic, PointStamped, queue_size=1)
        self.pub_box = rospy.Publisher(p.topics.cone_box_topic, ConeObservation, queue_size=1)
        self.pub_debug = rospy.Publisher(p.topics.cone_debug_image_topic, Image, queue_size=1)
        self.preview = PreviewPublisher(p.topics.cone_preview_topic, p.preview)
        # the channel-order check compares against the label palette: seg images only
        seg = p.color_order == "auto" and p.detector_mode == "seg"
        camera_front(self, "cone_detector", p, ChannelOrderWatch.of_labels(labels) if seg else None,
                     self.pub_heartbeat.publish)
        if p.detector_mode == "color":
            rospy.loginfo("cone_detector: color segmentation (Module 1) on %s -> %s",
                          p.image_topic, p.topics.cone_px_topic)
        else:
            rospy.loginfo("cone_detector: label %r %s on %s -> %s", p.cone_label,
                          labels.rgb(p.cone_label), p.image_topic, p.topics.cone_px_topic)

    def adopt(self, cam) -> str:
        """A camera the gate adopted: the detector searches below its horizon (level
        camera: the principal point's row)."""
        self.active = (ConePipeline(self.labels, detector=self.p, camera=cam),
                       (cam.width, cam.height))
        return (f"{cam.width}x{cam.height} camera, searching below the horizon, "
                f"row {cam.k[1, 2]:.1f}")

    # --- the front end's stage (frame_front.FrameStage)
    def current(self):
        return self.active

    def run(self, pipeline, image):
        return pipeline.detect(image)

    def failed(self, size, exc) -> str:
        return f"detection failed on a {size[0]}x{size[1]} image: {exc!r}"

    def publish(self, det, header) -> None:
        if det is None:
            return      # nothing but the heartbeat for an image without a cone
        # the box first: homography_node prefers it
        self.pub_box.publish(observation_msg(det, header))
        if not det.touches_bottom:
            # the ground contact, only where it shows: a box cut by the hood (or the image
            # bottom) ends above it (a course converter would put the cone metres too far);
            # the box carries such a cone
            out = PointStamped()
            out.header = header
            out.point.x, out.point.y = det.bottom_center_px
            self.pub_px.publish(out)

    @quiet_at_shutdown
    def on_image(self, msg: Image) -> None:
        frame = self.front.frame(msg, rospy.get_time(), self)
        if frame is None:
            return
        offer_views(self.preview, self.pub_debug, frame.image, msg.header,
                    lambda: draw_debug(frame.image, frame.result, frame.pipeline.detector.mask))


def main() -> None:
    run_node("cone_detector", ConeDetectorNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
