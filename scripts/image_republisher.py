#!/usr/bin/env python3
"""Republish a sensor_msgs/Image in another encoding (e.g. TESSE's rgb8 as bgr8).

Useful to check that a node handles both encodings, and the wiring test of the
image boundary. Params: ~encoding (target, default bgr8). Topics: in -> out.
"""
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)
import rospy
from sensor_msgs.msg import Image

from visual_servoing_tesse.ros.image import (ENCODINGS, ImageConversionError, image_to_numpy,
                                             numpy_to_image)


def main() -> None:
    rospy.init_node("image_republisher")
    encoding = rospy.get_param("~encoding", "bgr8")
    if encoding not in ENCODINGS:
        rospy.logfatal("~encoding %r is not one of %s", encoding, ", ".join(ENCODINGS))
        raise SystemExit(2)
    pub = rospy.Publisher("out", Image, queue_size=2)

    def callback(msg: Image) -> None:
        try:
            arr = image_to_numpy(msg, desired=encoding)
        except ImageConversionError as exc:
            rospy.logwarn_throttle(2.0, "image_republisher: dropping image: %s", exc)
            return
        pub.publish(numpy_to_image(arr, encoding, header=msg.header))

    rospy.Subscriber("in", Image, callback, queue_size=2, buff_size=2 ** 24)
    rospy.spin()


if __name__ == "__main__":
    main()
