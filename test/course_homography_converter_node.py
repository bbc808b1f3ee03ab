#!/usr/bin/env python3
"""The course skeleton's HomographyConverter, completed as the handout asks (Module 2): a
homography from the seg camera's K (camera_info) and the handout's mount (1.50 m ahead,
0.05 m left, 1.03 m up, level) by cv2.findHomography on four ground points; /relative_cone_px
and /lane_line in, /relative_cone (visual_servoing_tesse/cone_location, no header) out.
As in the skeleton, the main loop republishes the last point at 10 Hz forever (REFERENCE.md:
"a stale target"), and the cone's point is the pixel's ground point as it is. No stamped
point, no marker. The rostests of course_*.test swap it in for this package's
homography_node (homography:=false).
"""
import os
import sys

import cv2
import numpy as np
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo

from visual_servoing_tesse.msg import LaneLine, cone_location

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from course_harness import QuietShutdown  # noqa: E402

PTS_GROUND_PLANE = np.array([[5.0, 1.0], [5.0, -1.0], [15.0, 3.0], [15.0, -3.0]])  # [m]
# base_link_gt -> camera optical frame (x right, y down, z forward): the handout's mount
EXTRINSIC = np.array([[0.0, -1.0, 0.0, 0.05],
                      [0.0, 0.0, -1.0, 1.03],
                      [1.0, 0.0, 0.0, -1.50]])
LOOKAHEAD = 6.0   # [m] lane mode: the row of the line this far ahead


class HomographyConverter:
    def __init__(self):
        self.h = None
        self.current = None
        self.cone_pub = rospy.Publisher("/relative_cone", cone_location, queue_size=1)
        self.quiet = QuietShutdown()    # no publish once roslaunch stops the node
        rospy.Subscriber("/tesse/seg_cam/camera_info", CameraInfo, self.seg_cam_info_callback,
                         queue_size=1)
        rospy.Subscriber("/relative_cone_px", PointStamped, self.cone_detection_callback,
                         queue_size=1)
        rospy.Subscriber("/lane_line", LaneLine, self.lane_callback, queue_size=1)

    def seg_cam_info_callback(self, msg):
        k = np.array(msg.K).reshape(3, 3)
        pts = np.hstack([PTS_GROUND_PLANE, np.zeros((4, 1)), np.ones((4, 1))])
        cam = k @ (EXTRINSIC @ pts.T)
        px = (cam[:2] / cam[2]).T
        self.h, _ = cv2.findHomography(px.astype(np.float32),
                                       PTS_GROUND_PLANE.astype(np.float32))
        self.k = k

    def transform(self, u, v):
        p = self.h @ np.array([u, v, 1.0])
        return p[0] / p[2], p[1] / p[2]

    def cone_detection_callback(self, msg):
        if self.h is not None:
            self.current = self.transform(msg.point.x, msg.point.y)

    def lane_callback(self, msg):
        if self.h is None or msg.m == 0.0:
            return
        # the image row of the ground LOOKAHEAD m ahead (level camera), the line's u there
        v = self.k[1, 2] + self.k[1, 1] * 1.03 / (LOOKAHEAD - 1.50)
        self.current = self.transform((v - msg.b) / msg.m, v)


if __name__ == "__main__":
    rospy.init_node("homography_converter")
    converter = HomographyConverter()
    rate = rospy.Rate(10)
    while not rospy.is_shutdown():
        if converter.current is not None:
            out = cone_location()
            out.x_pos, out.y_pos = converter.current
            converter.quiet.publish(converter.cone_pub, out)
        try:
            rate.sleep()
        except rospy.ROSInterruptException:
            break
