#!/usr/bin/env python3
"""rostest node of controller_pause.test: pause and resume a respawning controller.

1. The car drives toward the cone (parking.launch's controller, cone_far start).
2. POST /api/controller stop on the dashboard: the answer is "pause"; the controller's
   latched ~phase says paused, /parking_controller no longer publishes its commands and
   /drive_watchdog then releases /tesse/drive (the master's list), the car comes to rest
   and stays there, and the node is still the same one (not killed and respawned).
3. A teleop-like command on /tesse/drive moves the car (nobody overrides it).
4. POST start: the answer is "resume"; the controller drives again (the watchdog takes
   /tesse/drive back) and parks the car in
   the 0.46-0.61 m window.
"""
import functools
import json
import math
import os
import sys
import threading
import time
import unittest
import urllib.error
import urllib.request

import rosgraph
import rospy
import rostest
from ackermann_msgs.msg import AckermannDriveStamped
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation.metrics import ParkingCriteria, parking_outcome
from visual_servoing_tesse.topics import load_topics

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from node_helpers import wait_until as poll  # noqa: E402

# [s] their predicates ask the dashboard or the browser: polled at 5 Hz
wait_until = functools.partial(poll, step=0.2)

NODE = "/parking_controller"
WATCHDOG = "/drive_watchdog"
TOPICS = load_topics()
# the lab's window from robot.yaml's bumper, as make evaluate
CRITERIA = ParkingCriteria.for_controller(load_controller_params())


class ControllerPause(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("controller_pause_test")
        cls.lock = threading.Lock()
        cls.speed = cls.cone = cls.pose = None
        rospy.Subscriber("/tesse/odom", Odometry, cls.on_odom, queue_size=5)
        rospy.Subscriber("/tesse_sim/ground_truth/cone", PointStamped, cls.on_cone, queue_size=5)
        cls.drive = rospy.Publisher("/tesse/drive", AckermannDriveStamped, queue_size=1)
        cls.master = rosgraph.Master("/controller_pause_test")
        cls.url = wait_until(lambda: rospy.get_param("/dashboard/url", ""), 120.0,
                             "the dashboard's URL")

    @classmethod
    def on_odom(cls, msg):
        v = msg.twist.twist.linear
        p = msg.pose.pose.position
        with cls.lock:
            cls.speed, cls.pose = math.hypot(v.x, v.y), (p.x, p.y)

    @classmethod
    def on_cone(cls, msg):
        with cls.lock:
            cls.cone = (msg.point.x, msg.point.y)

    def post(self, action):
        req = urllib.request.Request(self.url.rstrip("/") + "/api/controller",
                                     data=json.dumps({"action": action}).encode(),
                                     method="POST", headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=15) as r:
                return r.status, json.loads(r.read().decode())
        except urllib.error.HTTPError as e:
            return e.code, e.read().decode()

    def publishes(self, topic, node):
        pubs = self.master.getSystemState()[0]
        return any(t == topic and node in nodes for t, nodes in pubs)

    def drives(self):
        """The controller publishes its commands (to the drive watchdog)."""
        return self.publishes(TOPICS.controller_drive_topic, NODE)

    def holds(self):
        """The drive watchdog publishes the vehicle's drive topic."""
        return self.publishes(TOPICS.drive_topic, WATCHDOG)

    def phase(self):
        return rospy.wait_for_message(NODE + "/phase", String, timeout=5.0).data

    def at_rest(self):
        speed = self.state()[0]
        return speed is not None and speed < 0.05

    def state(self):
        with self.lock:
            return self.speed, self.pose, self.cone

    def test_pause_teleop_resume(self):
        wait_until(lambda: (self.state()[0] or 0.0) > 0.5, 120.0, "the car to drive to the cone")
        pid = self.master.lookupNode(NODE)      # a respawned node has another URI
        # The dashboard connects to the controller's reconfigure server once a second.
        status, answer = wait_until(lambda: (lambda r: r[0] == 200 and r)(self.post("stop")),
                                    30.0, "the dashboard to take stop")
        self.assertEqual(answer.get("action"), "pause", answer)
        wait_until(lambda: self.phase() == "paused", 10.0, "phase paused")
        wait_until(lambda: not self.drives(), 10.0, "the controller's command topic released")
        wait_until(lambda: not self.holds(), 10.0, "the drive topic released by the watchdog")
        self.assertFalse(self.publishes(TOPICS.drive_topic, NODE))
        wait_until(self.at_rest, 15.0, "the car to stop")
        rest = self.state()[1]
        time.sleep(2.0)
        self.assertLess(math.dist(self.state()[1], rest), 0.05, "the paused car moved")
        self.assertEqual(self.master.lookupNode(NODE), pid, "the controller was restarted")
        # teleop drives the paused car (1 m/s straight for 1 s, then zero)
        start = self.state()[1]
        for _ in range(20):
            msg = AckermannDriveStamped()
            msg.header.stamp = rospy.Time.now()
            msg.drive.speed = 1.0
            self.drive.publish(msg)
            time.sleep(0.05)
        self.drive.publish(AckermannDriveStamped())
        wait_until(lambda: math.dist(self.state()[1], start) > 0.2, 10.0,
                   "the teleop command to move the paused car")
        self.assertEqual(self.phase(), "paused")
        status, answer = self.post("start")
        self.assertEqual(status, 200, answer)
        self.assertEqual(answer.get("action"), "resume", answer)
        wait_until(self.drives, 10.0, "the controller to publish its commands again")
        wait_until(self.holds, 10.0, "the watchdog to take the drive topic back")
        wait_until(lambda: self.phase() == "parked", 120.0, "the resumed controller to park")
        wait_until(self.at_rest, 15.0, "the car at rest")
        speed, _, cone = self.state()
        ok, why = parking_outcome(cone, speed, CRITERIA)
        self.assertTrue(ok, f"not parked after resuming: {why}")
        self.assertEqual(self.master.lookupNode(NODE), pid, "the controller was restarted")


if __name__ == "__main__":
    rostest.rosrun("visual_servoing_tesse", "controller_pause", ControllerPause)
