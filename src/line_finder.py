#!/usr/bin/env python3
"""line_finder: the road's centre marker in the camera image -> /lane_line (Module 4).

The camera (``seg_cam_topic``, or ``rgb_cam_topic`` with ``camera_topics: rgb_cam``) goes
through ``frame_front.FrameFront`` once camera_info's camera is adopted (the fit works on
the ground); the lane is masked by ``lane_mask`` (``label``: ``lane_semantic_label``'s
color in the seg image; ``paint``: white or yellow road paint, ``vision.paint``) and
reduced to one ``LaneLine``, y = m x + b in image pixels (the centre marker's tangent at
the lookahead range; a near-vertical line has a large |m|), the image's header. Per
usable frame the heartbeat; ``/lane_debug_img`` and the preview only while subscribed.
Bad input is dropped with a throttled warning; bad params exit 2 at start-up.
Wiring: docs/architecture.md.
"""
import threading

import cv2
import numpy as np
import rospy
from sensor_msgs.msg import Image

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.msg import LaneLine
from visual_servoing_tesse.ros.node import (StartupWait, camera_frame, camera_front,
                                           quiet_at_shutdown, run_node)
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
        t = p.topics
        self.pub = rospy.Publisher(t.lane_line_topic, LaneLine, queue_size=1)
        # The palette check needs label colors: a color camera's image has none (paint mode
        # trusts the encoding).
        seg = p.color_order == "auto" and p.lane_mask == "label"
        camera_front(self, "line_finder", p, ChannelOrderWatch.of_labels(labels) if seg else None,
                     t.lane_heartbeat_topic, t.lane_debug_image_topic, t.lane_preview_topic)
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
        camera_frame(self, msg, lambda f: draw_debug(f.image, f.pipeline, f.result))


def main() -> None:
    run_node("line_finder", LineFinderNode,
             startup_errors=(ConfigError, LabelError, ValueError))


if __name__ == "__main__":
    main()
