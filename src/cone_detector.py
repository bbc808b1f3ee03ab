#!/usr/bin/env python3
"""cone_detector: the cone in the camera image -> /relative_cone_px and /relative_cone_box.

The camera (``seg_cam_topic``, or ``rgb_cam_topic`` with ``camera_topics: rgb_cam``) goes
through ``frame_front.FrameFront``; the cone is found by ``detector_mode`` (``seg``: the
cone label's color, ``vision.cone.ConeDetector``; ``color``: Module 1's color
segmentation, ``vision.cone_rgb.ColorConeDetector``), below the horizon of the camera the
``CameraInfoGate`` adopted (the whole image before one is). Per image with a cone: the box
(ConeObservation) and, while its base shows, the box's bottom centre (PointStamped [px],
the image's header); per usable frame the heartbeat; ``/cone_debug_img`` and the preview
only while subscribed. Bad input is dropped with a throttled warning; bad params exit 2 at start-up.
Wiring: docs/architecture.md.
"""
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import Image

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import ConeObservation
from visual_servoing_tesse.ros.msgs import observation_msg
from visual_servoing_tesse.ros.node import camera_frame, camera_front, quiet_at_shutdown, run_node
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
        t = p.topics
        self.pub_px = rospy.Publisher(t.cone_px_topic, PointStamped, queue_size=1)
        self.pub_box = rospy.Publisher(t.cone_box_topic, ConeObservation, queue_size=1)
        # the channel-order check compares against the label palette: seg images only
        seg = p.color_order == "auto" and p.detector_mode == "seg"
        camera_front(self, "cone_detector", p, ChannelOrderWatch.of_labels(labels) if seg else None,
                     t.cone_heartbeat_topic, t.cone_debug_image_topic, t.cone_preview_topic)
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
        camera_frame(self, msg, lambda f: draw_debug(f.image, f.result, f.pipeline.detector.mask))


def main() -> None:
    run_node("cone_detector", ConeDetectorNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
