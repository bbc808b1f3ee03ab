#!/usr/bin/env python3
"""A student's parking controller, written from the handout alone (Module 3, steps 2-3):
/relative_cone (visual_servoing_tesse/cone_location, base_link_gt, no header) in, a
proportional law out on /tesse/drive (ackermann_msgs/AckermannDriveStamped): speed from the
distance error (backing up when too near), pure-pursuit steering towards the cone (reversed
when backing up), zero once parked; /parking_error (x_error, y_error, distance_error) for
rqt_plot. One command per /relative_cone message, nothing else: no odometry, no tracker,
no watchdog, no safety envelope. The rostest course_parking_controller.test swaps it in for
this package's parking_controller (parking.launch controller:=false).
"""
import math
import os
import sys

import rospy
from ackermann_msgs.msg import AckermannDriveStamped

from visual_servoing_tesse.msg import cone_location, parking_error

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from course_harness import QuietShutdown  # noqa: E402

WHEELBASE = 2.7          # [m] the TESSE car
BUMPER = 2.2             # [m] front bumper ahead of base_link_gt
PARKING_DISTANCE = 0.53  # [m] cone centre ahead of the bumper (1.5-2 ft)
K_SPEED = 0.8            # [1/s] speed per metre of distance error
MAX_SPEED = 2.0          # [m/s]
MAX_STEER = 0.698        # [rad] 40 deg
TOLERANCE = 0.04         # [m] parked when the distance error is within this ...
ANGLE_TOLERANCE = 0.05   # [rad] ... and the cone this near straight ahead


class ParkingController:
    def __init__(self):
        self.drive_pub = rospy.Publisher("/tesse/drive", AckermannDriveStamped, queue_size=10)
        self.error_pub = rospy.Publisher("/parking_error", parking_error, queue_size=10)
        self.quiet = QuietShutdown()    # no publish once roslaunch stops the node
        rospy.Subscriber("/relative_cone", cone_location, self.relative_cone_callback,
                         queue_size=1)

    def relative_cone_callback(self, msg):
        x, y = msg.x_pos, msg.y_pos
        distance = math.hypot(x, y)
        angle = math.atan2(y, x)
        error = distance - (BUMPER + PARKING_DISTANCE)
        speed = max(-MAX_SPEED, min(MAX_SPEED, K_SPEED * error))
        steer = math.atan2(2.0 * WHEELBASE * math.sin(angle), max(distance, 0.1))
        if speed < 0.0:
            steer = -steer          # backing up turns the nose towards the cone
        if abs(error) < TOLERANCE:
            speed = 0.0
            if abs(angle) > ANGLE_TOLERANCE:
                speed = -0.5        # near enough but not facing it: back up and turn in
                steer = -steer
        out = AckermannDriveStamped()
        out.header.stamp = rospy.Time.now()
        out.header.frame_id = "base_link_gt"
        out.drive.speed = speed
        out.drive.steering_angle = max(-MAX_STEER, min(MAX_STEER, steer))
        self.quiet.publish(self.drive_pub, out)
        self.quiet.publish(self.error_pub, parking_error(x, y, distance))


if __name__ == "__main__":
    rospy.init_node("parking_controller")
    ParkingController()
    rospy.spin()
