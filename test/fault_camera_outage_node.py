#!/usr/bin/env python3
"""rostest (fault_camera_outage.test): a camera outage mid-run.

``~fault_after`` s (sim) after the car first moves, /tesse_sim/camera_enabled false for
``~outage`` s: no image, no camera_info, odometry goes on. The car must be commanded zero
speed within image_timeout + 2 control ticks + ``~stop_slack`` of the last image, be at
rest soon after, and stay so until images return; then it must still park (the judgement
every fault shares: fault_harness.py).
"""
import os
import sys

import rospy
import rostest

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from fault_harness import FaultTest  # noqa: E402


class CameraOutageTest(FaultTest):
    FAULT = "outage"

    def inject(self):
        rec = self.rec
        duration = float(rospy.get_param("~outage", 3.0))
        t_off = self.set_camera(False)
        self.wait_sim(t_off + duration)
        t_on = self.set_camera(True)
        self.assertTrue(self.wait_until(lambda: rec.first_info_after(t_on) is not None, 20.0),
                        "images did not come back")
        last_img, back = rec.outage(t_off, t_on)
        gap = back - last_img
        self.report["outage_image_gap_s"] = round(gap, 2)
        self.assertGreaterEqual(gap, duration - 0.2, "the camera did not go off")
        self.check_stopped(t_off, t_on, "outage")
        self.t_resume = t_on
        return ()


if __name__ == "__main__":
    rospy.init_node("fault_test")
    rostest.rosrun("visual_servoing_tesse", "fault_camera_outage", CameraOutageTest, sys.argv)
