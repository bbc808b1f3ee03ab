"""Shared by the course-style nodes (test/course_*_node.py): publishing that ends cleanly
when roslaunch stops the node.

rospy closes a node's topics at shutdown before ``rospy.is_shutdown()`` is true (on every
ros_comm: its pre-shutdown hook closes them, the flag is set after); a callback that
publishes in between raises ROSException ("publish() to a closed topic") and rospy prints
it as a "bad callback" traceback. ``rospy.on_shutdown`` hooks run before the topics close:
after ``QuietShutdown.stop`` no publish starts, and one under way finishes first.
"""
import threading

import rospy


class QuietShutdown:
    def __init__(self):
        self.lock = threading.Lock()
        self.stopped = False
        rospy.on_shutdown(self.stop)

    def stop(self):
        with self.lock:
            self.stopped = True

    def publish(self, pub, msg):
        with self.lock:
            if not self.stopped:
                pub.publish(msg)
