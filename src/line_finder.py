#!/usr/bin/env python3
"""line_finder: the road's centre marker in the camera image -> /lane_line (Module 4).

Subscribes the camera on ``seg_cam_topic`` (``rgb_cam_topic`` with ``camera_topics:
rgb_cam``; rgb8 or bgr8) and its camera_info (K: the fit works on the ground, so it needs
the camera), masks the lane (``lane_mask: label``, the
default: ``lane_semantic_label``'s color from the CSV in the seg image; ``lane_mask: paint``:
white or yellow road paint in an RGB image, ``vision.paint``) and reduces it to one
``LaneLine`` (``vision.lane.LaneFinder``): y = m x + b in image
pixels, the header the image's. The line is the centre marker's tangent at the
lookahead range; a near-vertical line has a large |m| (evaluate it by row,
x = (y - b) / m, see ``geometry.homography``). ``/lane_debug_img`` (with subscribers)
shows the dilated mask, the Hough segments and the line.

Per usable frame (a line or a clean "no line") it publishes the image's header on
``/line_finder/heartbeat`` (std_msgs/Header), the controller's camera watchdog. While
somebody subscribes ``/line_finder/preview/compressed`` (the dashboard's live view) it also
sends the frame shrunk to a small JPEG (sensor_msgs/CompressedImage, at most
``~preview/rate`` a second; preview.py). A camera_info that
differs from the accepted one is held back until it persists
(``geometry.camera_info.CameraInfoGate``).

Bad input never stops the node: images before the first camera_info, images it
cannot convert or whose size disagrees with camera_info, and camera_info with an
unusable K or size are dropped with one throttled warning per kind. Bad params or
mapping CSV: it exits at start-up (code 2) naming the key or file.
"""
import threading

import cv2
import numpy as np
import rospy
from sensor_msgs.msg import Image
from std_msgs.msg import Header

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import LaneLine
from visual_servoing_tesse.ros.node import (CameraInfoUse, PreviewPublisher, StartupWait,
                                           camera_front, offer_views, quiet_at_shutdown,
                                           run_node)
from visual_servoing_tesse.vision.channel_order import ChannelOrderWatch
from visual_servoing_tesse.perception import lane_finder
from visual_servoing_tesse.vision.lane import LaneFinder
from visual_servoing_tesse.node_params import LineFinderNodeParams, read_node_params


def draw_debug(image_rgb: np.ndarray, finder: LaneFinder, line) -> np.ndarray:
    out = image_rgb[:, :, :3] // 3
    if finder.mask is not None:
        out[finder.mask > 0] = (255, 255, 255)
    if finder.segments is not None:
        for u0, v0, u1, v1 in finder.segments:
            cv2.line(out, (int(u0), int(v0)), (int(u1), int(v1)), (0, 255, 0), 1)
    if line is not None:
        h = out.shape[0]
        vs = np.array([0.0, h - 1.0])
        us = (vs - line.b) / line.m
        if np.all(np.isfinite(us)) and np.all(np.abs(us) < 1e6):
            cv2.line(out, (int(us[0]), 0), (int(us[1]), h - 1), (255, 0, 0), 2)
    return out


class LineFinderNode:
    def __init__(self):
        self.p = p = read_node_params(LineFinderNodeParams, rospy.get_param("~", {}),
                                      where=rospy.get_name() + "/")
        self.labels = labels = load_labels(p.csv_path or None)
        self.lane_rgb = labels.rgb(p.lane_semantic_label)
        self.lock = threading.Lock()
        self.waiting_info = StartupWait()   # INFO at start-up, WARN if it lasts
        self.finder = None
        self.camera_info = CameraInfoUse(
            "line_finder", CameraInfoGate(p.camera_mount, p.camera_info_adopt_after), self.adopt)
        self.pub_heartbeat = rospy.Publisher(p.topics.lane_heartbeat_topic, Header, queue_size=5)
        self.pub = rospy.Publisher(p.topics.lane_line_topic, LaneLine, queue_size=1)
        self.pub_debug = rospy.Publisher(p.topics.lane_debug_image_topic, Image, queue_size=1)
        self.preview = PreviewPublisher(p.topics.lane_preview_topic, p.preview)
        # The palette check needs label colors: a color camera's image has none (paint mode
        # trusts the encoding).
        seg = p.color_order == "auto" and p.lane_mask == "label"
        camera_front(self, "line_finder", p, ChannelOrderWatch.of_labels(labels) if seg else None,
                     self.pub_heartbeat.publish)
        if p.lane_mask == "paint":
            rospy.loginfo("line_finder: white/yellow road paint on %s -> %s", p.image_topic,
                          p.topics.lane_line_topic)
        else:
            rospy.loginfo("line_finder: label %r %s on %s -> %s", p.lane_semantic_label,
                          self.lane_rgb, p.image_topic, p.topics.lane_line_topic)

    def adopt(self, cam) -> str:
        """A camera the gate adopted (mounted by ``~camera``): a finder for it."""
        finder = lane_finder(self.labels, self.p, cam)
        with self.lock:
            self.finder = finder
        return f"camera {cam.width}x{cam.height} fx={cam.k[0, 0]:.1f}"

    # --- the front end's stage (frame_front.FrameStage)
    def current(self):
        with self.lock:
            finder = self.finder
        return finder, (finder.camera.width, finder.camera.height)

    def run(self, finder, image):
        return finder.find(image)

    def failed(self, size, exc) -> str:
        return f"no line from this image: {exc!r}"

    def publish(self, line, header) -> None:
        if line is not None:
            out = LaneLine()
            out.header = header
            out.m, out.b = line.m, line.b
            self.pub.publish(out)

    @quiet_at_shutdown
    def on_image(self, msg: Image) -> None:
        with self.lock:
            waiting = self.finder is None
        if waiting:
            self.waiting_info.log("line_finder: no camera_info yet on %s; dropping image",
                                  self.p.camera_info_topic)
            return
        frame = self.front.frame(msg, rospy.get_time(), self)
        if frame is None:
            return
        offer_views(self.preview, self.pub_debug, frame.image, msg.header,
                    lambda: draw_debug(frame.image, frame.pipeline, frame.result))


def main() -> None:
    run_node("line_finder", LineFinderNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
