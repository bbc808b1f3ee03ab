#!/usr/bin/env python3
"""A student's line finder, written from the handout alone (Module 4): the lane marker's
segmentation color (params_tesse.yaml's lane_semantic_label, its RGB from the mapping CSV),
cropped to a band of road ahead (the sky and the hood masked out), a dilation (the dashed
line), cv2.HoughLinesP, and the segments averaged into one line y = m x + b (image
pixels), published on /lane_line (visual_servoing_tesse/LaneLine, the image's header).
A frame without a line (between two dashes, at a crosswalk) repeats the last line for
up to HOLD (1 s), with the new image's header. Nothing else: no heartbeat, no debug
image. The rostest course_line_finder.test swaps it in for this package's line_finder
(line_follower.launch line_finder:=false). No cv_bridge: the image is read by hand (rgb8
or bgr8).

The average is taken over the segments' end points (a least-squares fit u = f(v) of every
segment end, weighted by length), not over raw (m, b): near-vertical segments have huge,
sign-flipping slopes (REFERENCE.md, known traps).
"""
import os
import sys

import cv2
import numpy as np
import rospy
from sensor_msgs.msg import Image

from visual_servoing_tesse.msg import LaneLine

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from course_harness import QuietShutdown  # noqa: E402

LANE_RGB = (22, 20, 182)      # the mapping CSV's "Decal_Road_Border_left(Clone)"
# The handout's "Original / Cropped": only a band of road some way ahead is kept, from
# below the horizon (a level camera: the image's middle row) down to the hood.
BAND_TOP = 0.56               # [-] of the image height: ~16 m ahead of the car
HOOD_FRACTION = 0.19          # [-] the bottom rows: the car's own hood
HOLD = 1.0                    # [s] no line in a frame: the last one again, this long


class LineFinder:
    def __init__(self):
        self.pub = rospy.Publisher("/lane_line", LaneLine, queue_size=1)
        self.quiet = QuietShutdown()    # no publish once roslaunch stops the node
        self.last = None        # (image stamp [s], (m, b)) of the last line found
        rospy.Subscriber("/tesse/seg_cam/rgb/image_raw", Image, self.image_callback,
                         queue_size=1, buff_size=2 ** 24)

    def image_callback(self, msg):
        img = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
        img = img[:, :msg.width * 3].reshape(msg.height, msg.width, 3)
        if msg.encoding == "bgr8":
            img = img[:, :, ::-1]
        mask = np.all(img == np.array(LANE_RGB, np.uint8), axis=2).astype(np.uint8) * 255
        h = msg.height
        mask[:int(h * BAND_TOP)] = 0
        mask[int(h * (1.0 - HOOD_FRACTION)):] = 0
        mask = cv2.dilate(mask, np.ones((5, 5), np.uint8), iterations=2)
        segs = cv2.HoughLinesP(mask, 1, np.pi / 180, 15, minLineLength=8, maxLineGap=40)
        line = None if segs is None else self.fit(segs)
        stamp = msg.header.stamp.to_sec()
        if line is None:
            # a gap between dashes, a crosswalk: the last line, for a moment
            if self.last is None or stamp - self.last[0] > HOLD:
                return
            line = self.last[1]
        else:
            self.last = (stamp, line)
        out = LaneLine()
        out.header = msg.header
        out.m, out.b = line
        self.quiet.publish(self.pub, out)

    @staticmethod
    def fit(segs):
        """One line (m, b), v = m u + b, from the Hough segments, or None."""
        us, vs, ws = [], [], []
        for u1, v1, u2, v2 in np.asarray(segs, float).reshape(-1, 4):
            w = np.hypot(u2 - u1, v2 - v1)
            us += [u1, u2]
            vs += [v1, v2]
            ws += [w, w]
        if np.ptp(vs) < 2.0:
            return None     # a horizontal smear (a crosswalk): no lane direction
        a, c = np.polyfit(vs, us, 1, w=np.sqrt(ws))     # u = a v + c
        if abs(a) > 3.0:
            return None     # flatter than ~20 deg in the image: not the lane ahead
        if abs(a) < 1e-6:
            a = 1e-6        # vertical in the image: a huge slope
        return 1.0 / a, -c / a                           # v = m u + b


if __name__ == "__main__":
    rospy.init_node("line_finder")
    LineFinder()
    rospy.spin()
