#!/usr/bin/env python3
"""rostest node: a camera view without a cone publishes no cone.

Counts cone_detector's ``~heartbeat`` (one per usable frame) and everything on
/relative_cone_px and /relative_cone_box until ``~frames`` heartbeats arrived (within
``~timeout`` s of wall time); asserts the heartbeats came and no cone was published.
"""
import os
import sys
import threading
import unittest

import rospy
import rostest
from geometry_msgs.msg import PointStamped
from std_msgs.msg import Header

from visual_servoing_tesse.msg import ConeObservation

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until  # noqa: E402


class NoConeTest(unittest.TestCase):
    def test_no_cone_is_published(self):
        lock = threading.Lock()
        count = {"beat": 0, "px": 0, "box": 0}

        def counter(key):
            def cb(_msg):
                with lock:
                    count[key] += 1
            return cb

        rospy.Subscriber("/cone_detector/heartbeat", Header, counter("beat"), queue_size=50)
        rospy.Subscriber("/relative_cone_px", PointStamped, counter("px"), queue_size=50)
        rospy.Subscriber("/relative_cone_box", ConeObservation, counter("box"), queue_size=50)
        frames = int(rospy.get_param("~frames", 40))
        wait_until(lambda: count["beat"] >= frames, float(rospy.get_param("~timeout", 90.0)),
                   step=0.1)
        with lock:
            got = dict(count)
        self.assertGreaterEqual(got["beat"], frames,
                                f"only {got['beat']} heartbeats: the detector saw no frames")
        self.assertEqual(got["px"], 0, f"{got['px']} /relative_cone_px without a cone")
        self.assertEqual(got["box"], 0, f"{got['box']} /relative_cone_box without a cone")


if __name__ == "__main__":
    rospy.init_node("perception_no_cone_test")
    rostest.rosrun("visual_servoing_tesse", "perception_no_cone_test", NoConeTest)
