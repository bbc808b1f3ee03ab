#!/usr/bin/env python3
"""A student's cone detector, written from the handout alone (Module 3, step 1): the cone's
exact segmentation color, the mask's largest contour, its bounding box's bottom centre on
/relative_cone_px (geometry_msgs/PointStamped, the image's header). Nothing else: no
heartbeat, no box, no debug image. The rostests of course_*.test swap it in for this
package's cone_detector (parking.launch cone_detector:=false) to show the course's topics
are enough. Topic names and the color are the course's (params_tesse.yaml, the CSV's
``model`` row); no cv_bridge: the image is read by hand (rgb8 or bgr8).
"""
import os
import sys

import cv2
import numpy as np
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import Image

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from course_harness import QuietShutdown  # noqa: E402

CONE_RGB = (194, 253, 94)     # the mapping CSV's "model" (the cone)


class ConeDetector:
    def __init__(self):
        self.pub = rospy.Publisher("/relative_cone_px", PointStamped, queue_size=1)
        self.quiet = QuietShutdown()    # no publish once roslaunch stops the node
        rospy.Subscriber("/tesse/seg_cam/rgb/image_raw", Image, self.image_callback,
                         queue_size=1, buff_size=2 ** 24)

    def image_callback(self, msg):
        img = np.frombuffer(msg.data, np.uint8).reshape(msg.height, msg.step)
        img = img[:, :msg.width * 3].reshape(msg.height, msg.width, 3)
        if msg.encoding == "bgr8":
            img = img[:, :, ::-1]
        mask = np.all(img == np.array(CONE_RGB, np.uint8), axis=2).astype(np.uint8)
        contours, _ = cv2.findContours(mask, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        if not contours:
            return
        x, y, w, h = cv2.boundingRect(max(contours, key=cv2.contourArea))
        out = PointStamped()
        out.header = msg.header
        # the bottom centre of the box: the pixel where the cone meets the ground
        out.point.x, out.point.y = x + w / 2.0, float(y + h - 1)
        self.quiet.publish(self.pub, out)


if __name__ == "__main__":
    rospy.init_node("cone_detector")
    ConeDetector()
    rospy.spin()
