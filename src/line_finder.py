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
from sensor_msgs.msg import CameraInfo, Image
from std_msgs.msg import Header

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.geometry.camera_info import CameraInfoGate, GateLog
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import LaneLine
from visual_servoing_tesse.ros_image import ImageConversionError, image_to_numpy, numpy_to_image
from visual_servoing_tesse.ros_node import (PreviewPublisher, StartupWait, quiet_at_shutdown,
                                           run_node)
from visual_servoing_tesse.throttle import KeyedThrottle
from visual_servoing_tesse.vision.channel_order import ChannelOrderCheck, ChannelOrderWatch
from visual_servoing_tesse.perception import LanePipeline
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
        self.gate = CameraInfoGate(p.camera_mount, p.camera_info_adopt_after)
        self.gate_log = GateLog()         # one warning per kind of camera_info problem
        self.pub_heartbeat = rospy.Publisher(p.lane_heartbeat_topic, Header, queue_size=5)
        self.pub = rospy.Publisher(p.lane_line_topic, LaneLine, queue_size=1)
        self.pub_debug = rospy.Publisher(p.lane_debug_image_topic, Image, queue_size=1)
        self.preview = PreviewPublisher(p.lane_preview_topic, p.preview)
        self.warn = KeyedThrottle(2.0)    # [s] per kind of bad image
        # The palette check needs label colors: a color camera's image has none (paint mode
        # trusts the encoding).
        self.order = (ChannelOrderWatch(ChannelOrderCheck(labels.rgb(n) for n in labels.labels()))
                      if p.color_order == "auto" and p.lane_mask == "label" else None)
        self.found_last = None            # did the last image hold the target label
        rospy.Subscriber(p.camera_info_topic, CameraInfo, self.on_camera_info, queue_size=1)
        rospy.Subscriber(p.image_topic, Image, self.on_image, queue_size=1, buff_size=2 ** 24)
        if p.lane_mask == "paint":
            rospy.loginfo("line_finder: white/yellow road paint on %s -> %s", p.image_topic,
                          p.lane_line_topic)
        else:
            rospy.loginfo("line_finder: label %r %s on %s -> %s", p.lane_semantic_label,
                          self.lane_rgb, p.image_topic, p.lane_line_topic)

    def on_camera_info(self, msg: CameraInfo) -> None:
        self.use(self.gate.offer(msg.K, msg.width, msg.height, rospy.get_time()))

    def use(self, verdict) -> None:
        """Act on the camera_info gate's verdict: a new finder for a newly adopted camera."""
        now = rospy.get_time()
        warning = self.gate_log.problem(verdict, now)
        if warning:
            rospy.logwarn("line_finder: %s", warning)
        if not verdict.adopted:
            return
        cam = verdict.camera
        finder = LanePipeline(self.labels, finder=self.p, camera=cam).finder   # the image half
        with self.lock:
            first, self.finder = self.finder is None, finder
        what = f"camera {cam.width}x{cam.height} fx={cam.k[0, 0]:.1f}"
        if first:
            rospy.loginfo("line_finder: %s", what)
        else:
            warning = self.gate_log.changed(what, now)
            if warning:
                rospy.logwarn("line_finder: %s", warning)

    @quiet_at_shutdown
    def on_image(self, msg: Image) -> None:
        with self.lock:
            finder = self.finder
        if finder is None:
            self.waiting_info.log("line_finder: no camera_info yet on %s; dropping image",
                                  self.p.camera_info_topic)
            return
        try:
            image = image_to_numpy(msg, desired="rgb8")
        except ImageConversionError as exc:   # one warning per kind of problem per 2 s
            if self.warn.due(exc.kind, rospy.get_time()):
                rospy.logwarn("line_finder: dropping image on %s: %s", self.p.image_topic, exc)
            return
        if self.order is not None:    # RGB or BGR data? checked against the palette
            image, note = self.order.apply(image, self.found_last, msg.encoding,
                                           self.p.image_topic)
            if note:
                rospy.logwarn("line_finder: %s", note)
        cam = finder.camera
        if (image.shape[1], image.shape[0]) != (cam.width, cam.height):
            self.use(self.gate.corroborate(image.shape[1], image.shape[0]))
            with self.lock:
                finder = self.finder
            cam = finder.camera
        if (image.shape[1], image.shape[0]) != (cam.width, cam.height):
            rospy.logwarn_throttle(2.0, "line_finder: dropping %dx%d image: camera_info on %s "
                                   "says %dx%d", image.shape[1], image.shape[0],
                                   self.p.camera_info_topic, cam.width, cam.height)
            return
        try:
            line = finder.find(image)
        except Exception as exc:   # a bad frame must not kill the node
            rospy.logwarn_throttle(2.0, "line_finder: no line from this image: %r", exc)
            return
        self.found_last = line is not None
        if line is not None:
            out = LaneLine()
            out.header = msg.header
            out.m, out.b = line.m, line.b
            self.pub.publish(out)
        self.pub_heartbeat.publish(msg.header)
        self.preview.offer(image, msg.header)
        if self.pub_debug.get_num_connections() > 0:
            view = draw_debug(image, finder, line)
            self.pub_debug.publish(numpy_to_image(view, "rgb8", header=msg.header))


def main() -> None:
    run_node("line_finder", LineFinderNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
