#!/usr/bin/env python3
"""The transport floor of scripts/benchmark_latency.py: answers each image at once.

Subscribes ``~image`` (sensor_msgs/Image, the same buffer size as cone_detector) and
publishes a geometry_msgs/PointStamped with the image's header on ``~point`` for every
one: what a detector that costs nothing would show, through the same rospy transport.
"""
import rospy
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import Image


def main() -> None:
    rospy.init_node("latency_floor")
    pub = rospy.Publisher("~point", PointStamped, queue_size=1)

    def on_image(msg: Image) -> None:
        out = PointStamped()
        out.header = msg.header
        pub.publish(out)

    rospy.Subscriber("~image", Image, on_image, queue_size=1, buff_size=2 ** 24)
    rospy.spin()


if __name__ == "__main__":
    main()
