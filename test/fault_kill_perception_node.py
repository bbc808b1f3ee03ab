#!/usr/bin/env python3
"""rostest (fault_kill_perception.test): perception nodes killed mid-run.

``~fault_after`` s (sim) after the car first moves, ``rosnode kill`` each of ``~kill``
(default /cone_detector) in turn; each must be respawned (a new pid) within
``~respawn_limit`` s (wall) and publish again (/relative_cone_box for the detector,
/relative_cone for the others). Then the car must still park, and no other node may have
restarted (the judgement every fault shares: fault_harness.py).
"""
import os
import sys
import time

import rosnode
import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from fault_harness import FaultTest  # noqa: E402
from safety_harness import pid_of  # noqa: E402


class KillPerceptionTest(FaultTest):
    FAULT = "kill"

    def inject(self):
        rec = self.rec
        names = rospy.get_param("~kill", ["/cone_detector"])
        limit = float(rospy.get_param("~respawn_limit", 30.0))
        for name in names:
            old = pid_of(name)
            self.assertIsNotNone(old, f"{name} is not running")
            w_kill, t_kill = time.time(), rospy.get_time()
            _, failed = rosnode.kill_nodes([name])
            self.assertFalse(failed, f"rosnode kill {name} failed")
            self.assertTrue(self.wait_until(lambda n=name, o=old: pid_of(n) not in (None, o),
                                            limit), f"{name} was not respawned in {limit} s")
            w_up, t_up = time.time(), rospy.get_time()
            series = rec.boxes if name == "/cone_detector" else rec.relative_cone
            self.assertTrue(self.wait_until(lambda s=series, t=t_up: any(x > t for x in s),
                                            limit), f"{name} respawned but publishes nothing")
            t_pub = next(x for x in list(series) if x > t_up)
            key = name.strip("/")
            self.report[f"{key}_respawn_wall_s"] = round(w_up - w_kill, 2)
            self.report[f"{key}_respawn_sim_s"] = round(t_up - t_kill, 2)
            self.report[f"{key}_first_output_after_kill_sim_s"] = round(t_pub - t_kill, 2)
            with rec.lock:
                self.report[f"{key}_speed_while_down"] = round(rec.speed or 0.0, 2)
        self.t_resume = rospy.get_time()
        return tuple(names)


if __name__ == "__main__":
    rospy.init_node("fault_test")
    rostest.rosrun("visual_servoing_tesse", "fault_kill_perception", KillPerceptionTest,
                   sys.argv)
