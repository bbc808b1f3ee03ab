#!/usr/bin/env python3
"""rostest (fault_malformed_images.test): malformed input mid-run.

``~fault_after`` s (sim) after the car first moves, ``~mixed_duration`` s of bad input on
top of the simulator's: Images with truncated data, a wrong step, unknown encodings, zero
size, or a size that disagrees with camera_info; camera_info with a zero / NaN K or zero
size; NaN, infinite, off-image and above-horizon cone pixels; cone boxes off the image or
from another size; NaN / infinite lane lines; NaN, infinite and 1e20 m cone positions on
/relative_cone_stamped (the controller's input). Perception must keep giving
/relative_cone meanwhile. Then ``~garbage_duration`` s with the simulator's camera off and
only malformed images on the topic: that is no camera, and the car must stop as for an
outage. The warnings of both phases must be throttled, and the car must still park (the
judgement every fault shares: fault_harness.py).
"""
import os
import sys

import rospy
import rostest
from geometry_msgs.msg import PointStamped
from sensor_msgs.msg import CameraInfo, Image

from visual_servoing_tesse.msg import ConeObservation, LaneLine

sys.path.insert(0, os.path.dirname(os.path.realpath(__file__)))
from fault_harness import FaultTest  # noqa: E402
from safety_harness import INJECTOR  # noqa: E402

NAN, INF = float("nan"), float("inf")


def bad_images(width: int, height: int, with_wrong_size: bool):
    """Malformed Image messages, one per kind (size = the camera's, from camera_info)."""
    def img(**kw):
        msg = Image(**kw)
        msg.header.frame_id = INJECTOR
        msg.header.stamp = rospy.Time.now()
        return msg
    row = width * 3
    out = [
        img(height=height, width=width, encoding="rgb8", step=row, data=bytes(1000)),
        img(height=height, width=width, encoding="rgb8", step=row // 2,
            data=bytes(row // 2 * height)),
        img(height=4, width=4, encoding="32FC1", step=16, data=bytes(64)),
        img(height=4, width=4, encoding="yuv422", step=8, data=bytes(32)),
        img(height=0, width=0, encoding="rgb8", step=0, data=b""),
        img(height=height, width=0, encoding="rgb8", step=0, data=b""),
    ]
    if with_wrong_size:   # well formed, but not the camera's size: all cone-colored
        small = bytes([194, 253, 94]) * (64 * 48)
        out.append(img(height=48, width=64, encoding="rgb8", step=64 * 3, data=small))
    return out


def bad_infos(width: int, height: int):
    k_nan = [NAN, 0.0, width / 2, 0.0, NAN, height / 2, 0.0, 0.0, 1.0]
    k_good = [400.0, 0.0, width / 2, 0.0, 400.0, height / 2, 0.0, 0.0, 1.0]
    out = [CameraInfo(width=width, height=height, K=[0.0] * 9),
           CameraInfo(width=width, height=height, K=k_nan),
           CameraInfo(width=0, height=0, K=k_good)]
    for info in out:
        info.header.frame_id = INJECTOR
    return out


class MalformedImagesTest(FaultTest):
    FAULT = "malformed"

    def inject(self):
        rec = self.rec
        width, height = self.camera_size()
        self.make_injectors()
        px_bad = [(NAN, 300.0), (INF, 300.0), (300.0, -INF), (width / 2, 10.0),
                  (width / 2, height * 0.25), (-500.0, height - 1.0), (1e9, 1e9)]
        lines = [(NAN, 0.0), (INF, 100.0), (1.0, NAN), (-INF, INF)]

        def box(**kw):
            msg = ConeObservation(image_width=width, image_height=height, u_min=10, v_min=300,
                                  u_max=20, v_max=320, bottom_u=15.0, bottom_v=320.5,
                                  centroid_u=15.0, centroid_v=310.0, area_px=100)
            for k, v in kw.items():
                setattr(msg, k, v)
            msg.header.frame_id = INJECTOR
            msg.header.stamp = rospy.Time.now()
            return msg

        def pixel(u, v):
            msg = PointStamped()
            msg.header.frame_id, msg.header.stamp = INJECTOR, rospy.Time.now()
            msg.point.x, msg.point.y = u, v
            return msg

        def line(mm, b):
            msg = LaneLine(m=mm, b=b)
            msg.header.frame_id, msg.header.stamp = INJECTOR, rospy.Time.now()
            return msg

        def mixed():
            out = [(self.pub_image, i) for i in bad_images(width, height, True)]
            out += [(self.pub_info, i) for i in bad_infos(width, height)]
            out += [(self.pub_px, pixel(u, v)) for u, v in px_bad]
            out += [(self.pub_line, line(a, b)) for a, b in lines]
            out += [(self.pub_box, box(image_width=width // 2)),
                    (self.pub_box, box(u_max=width + 5)),
                    (self.pub_box, box(v_min=500, v_max=400)),
                    (self.pub_box, box(bottom_u=NAN))]
            out += [(self.pub_cone, pixel(NAN, 0.0)), (self.pub_cone, pixel(INF, -INF)),
                    (self.pub_cone, pixel(1e20, 0.0))]   # the controller's input, in metres
            return out

        def garbage():
            return [(self.pub_image, i) for i in bad_images(width, height, False)]

        with rec.lock:
            n_cone0 = len(rec.relative_cone)
        t0 = rospy.get_time()
        n = self.inject_round_robin(float(rospy.get_param("~mixed_duration", 3.0)), mixed,
                                    rate_hz=60.0)
        t1 = rospy.get_time()
        with rec.lock:
            n_cone = len(rec.relative_cone) - n_cone0
        self.report["mixed_injected_msgs"] = n
        self.report["mixed_relative_cone_msgs"] = n_cone
        self.assertGreater(n_cone, 0, "no /relative_cone while bad input came with good")
        self.assertEqual(rec.nonfinite, 0, "non-finite drive command during bad input")
        # The simulator's camera off, only garbage on the image topic: no camera.
        t_off = self.set_camera(False)
        n = self.inject_round_robin(float(rospy.get_param("~garbage_duration", 2.5)), garbage,
                                    rate_hz=20.0)
        t_on = self.set_camera(True)
        self.report["garbage_injected_msgs"] = n
        self.assertTrue(self.wait_until(lambda: rec.first_info_after(t_on) is not None, 20.0),
                        "images did not come back")
        self.check_stopped(t_off, t_on, "garbage")
        self.warn_window = (t0, rospy.get_time())
        self.report["mixed_sim_s"] = round(t1 - t0, 2)
        self.t_resume = t_on
        return ()


if __name__ == "__main__":
    rospy.init_node("fault_test")
    rostest.rosrun("visual_servoing_tesse", "fault_malformed_images", MalformedImagesTest,
                   sys.argv)
