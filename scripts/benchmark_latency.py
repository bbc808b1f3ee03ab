#!/usr/bin/env python3
"""Latency from image stamp to /relative_cone_px arrival, through ROS and the real node.

    source catkin_ws/devel/setup.bash
    .venv/bin/python scripts/benchmark_latency.py [--frames 300] [--rate 20] [--camera rgb]

Uses the ROS master at ROS_MASTER_URI when one is up, else starts its own ``roscore``
on a free port (and stops it at the end). Starts ``cone_detector.py`` (rosrun, the
shipped params, topics under /latency_bench/), publishes seg frames rendered by the
built-in simulator's renderer (cone 3-15 m ahead) stamped with the wall clock right
before ``publish``, and times each /relative_cone_px on arrival: image serialisation,
two TCP hops, conversion, detection and the point's way back. Prints median / p90 /
p99 / max per image size and the in-process cost of conversion + detection, and
exits 1 when a median is over its bound (5 ms at 720x480, 15 ms at 1280x720).
``--camera rgb``: the RGB camera's frames (``Simulator.render_rgb``, lighting seed 0) at
640x360 and the node with the params of camera:=rgb (the color cone detector); bound 10 ms.

``--stages``: no ROS transport, no master: the per-frame work of cone_detector and
homography_node in this process, stage by stage, at 640x360 and 1280x720 (median ms over
``--frames`` frames of the same five cone spots): deserialise (the Image message from its
bytes), convert (``image_to_numpy``), detect (the channel-order watch and the detector),
fit (``ConePipeline.locate``: the box -> the cone's place, the cone-size learner),
publish (serialising the detector's box, pixel and heartbeat and the homography node's
cone_location and stamped point), preview (a subscribed preview: the shrunk JPEG of each
due frame, averaged over all frames; nobody subscribed costs a connection count).
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import math
import os
import shutil
import socket
import subprocess
import sys
import threading
import time
import types

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

from visual_servoing_tesse.labels import load_labels  # noqa: E402
from visual_servoing_tesse.ros.image import image_to_numpy, numpy_to_image  # noqa: E402
from visual_servoing_tesse.sim.simulator import Simulator  # noqa: E402
from visual_servoing_tesse.sim.renderer import CameraParams  # noqa: E402
from visual_servoing_tesse.sim.rgb_renderer import RgbCameraParams  # noqa: E402
from visual_servoing_tesse.geometry.pose import Pose2D  # noqa: E402
from visual_servoing_tesse.geometry.camera import PinholeCamera  # noqa: E402
from visual_servoing_tesse.config import PARAMS_DIR  # noqa: E402
from visual_servoing_tesse.topics import load_topics  # noqa: E402
from visual_servoing_tesse.namespace import launch_namespace  # noqa: E402
from visual_servoing_tesse.perception import ConePipeline  # noqa: E402
from visual_servoing_tesse.node_params import (  # noqa: E402
    ConeDetectorNodeParams, read_node_params)
from visual_servoing_tesse.perception import load_perception_params  # noqa: E402
from visual_servoing_tesse.preview import PreviewParams, PreviewThrottle, encode_jpeg, shrink  # noqa: E402
from visual_servoing_tesse.vision.channel_order import (  # noqa: E402
    ChannelOrderCheck, ChannelOrderWatch)

NODE = "latency_bench_cone_detector"
FLOOR = "latency_bench_floor"     # scripts/latency_floor_node.py: answers each image at once
NS = "/latency_bench"
SIZES = [("640x360", 640, 360, 60.0, 5.0), ("720x480", 720, 480, 60.0, 5.0),
         ("1280x720", 1280, 720, 50.0, 15.0)]
RGB_SIZES = [("640x360", 640, 360, 60.0, 10.0)]
STAGE_SIZES = [("640x360", 640, 360, 60.0), ("1280x720", 1280, 720, 50.0)]
STAGES = ("deserialise", "convert", "detect", "fit", "publish", "preview")
SPOTS = [(3.0, 0.2), (5.0, -1.0), (7.0, 0.0), (10.0, 1.5), (15.0, -1.0)]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def ensure_master(procs: list) -> None:
    import rosgraph
    if rosgraph.is_master_online():
        print(f"using the ROS master at {os.environ.get('ROS_MASTER_URI')}")
        return
    port = free_port()
    os.environ["ROS_MASTER_URI"] = f"http://127.0.0.1:{port}"
    print(f"no ROS master up: starting roscore on port {port}")
    procs.append(subprocess.Popen(["roscore", "-p", str(port)], stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL))
    deadline = time.time() + 20.0
    while not rosgraph.is_master_online():
        if time.time() > deadline:
            raise SystemExit("roscore did not come up in 20 s")
        time.sleep(0.2)


def frames(w: int, h: int, fov: float, labels, rgb: bool = False) -> list:
    """rgb8 images of the cone at each spot, rendered by the simulator (the seg camera's, or
    the RGB camera's), and the camera's K."""
    sim = Simulator("big_cone_parking", labels=labels,
                    camera=CameraParams(width=w, height=h, vfov=math.radians(fov)),
                    rgb_camera=RgbCameraParams(lighting_seed=0))
    cone = np.array(sim.track.cone_xy)
    out = []
    for spot in SPOTS:
        car = cone - np.array(spot)
        sim.reset(Pose2D(float(car[0]), float(car[1]), 0.0))
        out.append(sim.render_rgb() if rgb else sim.render())
    return out, (sim.rgb_camera if rgb else sim.camera).k


def in_process_cost(images, detector, repeats: int = 50) -> float:
    """Median [ms] of Image -> rgb8 array -> detect, without ROS transport."""
    msgs = [numpy_to_image(im, "rgb8", msg=types.SimpleNamespace()) for im in images]
    times = []
    for i in range(repeats):
        t0 = time.perf_counter()
        detector.detect(image_to_numpy(msgs[i % len(msgs)], desired="rgb8"))
        times.append(time.perf_counter() - t0)
    return 1e3 * float(np.median(times))


def stage_breakdown(w: int, h: int, fov: float, labels, n_frames: int) -> dict:
    """Median [ms] per stage of ``STAGES`` (the module docstring's ``--stages``), and their
    per-frame total, over ``n_frames`` frames."""
    import io
    from geometry_msgs.msg import PointStamped
    from sensor_msgs.msg import Image
    from std_msgs.msg import Header
    from visual_servoing_tesse.msg import ConeObservation, cone_location
    images, k = frames(w, h, fov, labels)
    pp = load_perception_params()
    pipe = ConePipeline(labels, pp.cone_detector, pp.homography,
                        PinholeCamera(k, w, h, pp.homography.camera_mount))
    order = ChannelOrderWatch(ChannelOrderCheck(labels.rgb(n) for n in labels.labels()))
    preview, throttle = PreviewParams(), PreviewThrottle(PreviewParams().rate)
    wire = []
    for im in images:
        buf = io.BytesIO()
        numpy_to_image(im, "rgb8").serialize(buf)
        wire.append(buf.getvalue())
    times = {name: [] for name in STAGES + ("total",)}
    found = None
    for i in range(n_frames):
        t = [time.perf_counter()]
        msg = Image()
        msg.deserialize(wire[i % len(wire)])
        msg.header.stamp = rospy_time(i / 20.0)
        t.append(time.perf_counter())
        image = image_to_numpy(msg, desired="rgb8")
        t.append(time.perf_counter())
        image, _ = order.apply(image, found, msg.encoding, "bench")
        det = pipe.detect(image)
        found = det is not None
        t.append(time.perf_counter())
        xy = pipe.locate(det) if det is not None else None
        t.append(time.perf_counter())
        out = io.BytesIO()
        msg.header.serialize(out)
        if det is not None:
            ConeObservation(header=msg.header, u_min=det.bbox[0]).serialize(out)
            px = PointStamped(header=msg.header)
            px.point.x, px.point.y = det.bottom_center_px
            px.serialize(out)
        if xy is not None:
            cone_location(x_pos=xy[0], y_pos=xy[1]).serialize(out)
            stamped = PointStamped(header=Header(stamp=msg.header.stamp, frame_id="base_link_gt"))
            stamped.point.x, stamped.point.y = xy
            stamped.serialize(out)
        t.append(time.perf_counter())
        if throttle.due(msg.header.stamp.to_sec()):
            encode_jpeg(shrink(image, preview.scale), preview.quality)
        t.append(time.perf_counter())
        for name, a, b in zip(STAGES, t[:-1], t[1:]):
            times[name].append(b - a)
        times["total"].append(t[-1] - t[0])
    # preview: the mean (one frame in two is due); the others: the median frame
    return {name: 1e3 * float(np.mean(v) if name == "preview" else np.median(v))
            for name, v in times.items()}


def rospy_time(seconds: float):
    import rospy
    return rospy.Time.from_sec(seconds)


def print_stages(n_frames: int) -> int:
    labels = load_labels()
    print(f"per-frame work in one process, median ms over {n_frames} frames (preview: mean; "
          f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs)")
    print(f"{'image':<10}" + "".join(f"{n:>12}" for n in STAGES) + f"{'total':>10}")
    for name, w, h, fov in STAGE_SIZES:
        ms = stage_breakdown(w, h, fov, labels, n_frames)
        print(f"{name:<10}" + "".join(f"{ms[n]:>12.3f}" for n in STAGES)
              + f"{ms['total']:>10.3f}", flush=True)
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--frames", type=int, default=300, help="frames per image size")
    ap.add_argument("--rate", type=float, default=20.0, help="[Hz] publish rate (TESSE: 20)")
    ap.add_argument("--camera", choices=("seg", "rgb"), default="seg",
                    help="seg camera frames and params (default) or the RGB camera's")
    ap.add_argument("--stages", action="store_true",
                    help="only the in-process per-stage breakdown (no ROS master needed)")
    args = ap.parse_args()
    if args.stages:
        return print_stages(args.frames)
    rgb = args.camera == "rgb"
    found = subprocess.run(["rospack", "find", "visual_servoing_tesse"], capture_output=True,
                           stdin=subprocess.DEVNULL) if shutil.which("rospack") else None
    if found is None or found.returncode != 0:
        raise SystemExit("benchmark_latency: starts cone_detector with rosrun: source the "
                         "workspace first (source catkin_ws/devel/setup.bash)")

    procs: list = []
    try:
        ensure_master(procs)
        import rospy
        from geometry_msgs.msg import PointStamped
        from sensor_msgs.msg import CameraInfo, Image

        # The node's params, as its launch file loads them, with the bench's topics.
        shared = load_topics()
        ns = launch_namespace("cone_detector.yaml", params_dir=PARAMS_DIR,
                              camera="rgb" if rgb else None, csv_path="",
                              seg_cam_topic=f"{NS}/image",
                              seg_cam_info_topic=f"{NS}/camera_info",
                              cone_px_topic=NS + shared.cone_px_topic,
                              cone_box_topic=NS + shared.cone_box_topic,
                              cone_debug_image_topic=NS + shared.cone_debug_image_topic,
                              cone_heartbeat_topic=NS + shared.cone_heartbeat_topic,
                              cone_preview_topic=f"/{NODE}/preview/compressed")
        # camera:=rgb's file over the node's YAML, as the launch files load it, with the
        # bench's topics under the seg camera's keys
        ns["camera_topics"] = "seg_cam"
        params = read_node_params(ConeDetectorNodeParams, ns)
        rospy.init_node("latency_bench", anonymous=True, disable_signals=True)
        rospy.set_param(f"/{NODE}", ns)
        procs.append(subprocess.Popen(["rosrun", "visual_servoing_tesse", "cone_detector.py",
                                       f"__name:={NODE}"], stdin=subprocess.DEVNULL))
        # the floor: the same images through the same transport, answered at once
        procs.append(subprocess.Popen([sys.executable, os.path.join(HERE, "latency_floor_node.py"),
                                       f"__name:={FLOOR}", f"~image:={params.image_topic}"],
                                      stdin=subprocess.DEVNULL))

        arrivals, floor_arrivals = {}, {}
        lock = threading.Lock()

        def on_point(msg: PointStamped, into=arrivals) -> None:
            now = time.time()
            with lock:
                into[msg.header.stamp.to_nsec()] = now

        rospy.Subscriber(params.topics.cone_px_topic, PointStamped, on_point, queue_size=100)
        rospy.Subscriber(f"/{FLOOR}/point", PointStamped,
                         lambda m: on_point(m, floor_arrivals), queue_size=100)
        pub = rospy.Publisher(params.image_topic, Image, queue_size=2)
        pub_info = rospy.Publisher(params.camera_info_topic, CameraInfo, queue_size=1,
                                   latch=True)
        deadline = time.time() + 30.0
        while pub.get_num_connections() < 2 or not rospy.get_published_topics(NS):
            if time.time() > deadline:
                raise SystemExit("cone_detector did not subscribe within 30 s "
                                 "(is the workspace sourced?)")
            time.sleep(0.1)

        labels = load_labels()
        failed = False
        print(f"{'image':<10}{'frames':>7}{'got':>6}{'median':>9}{'p90':>8}{'p99':>8}"
              f"{'max':>8}{'bound':>8}{'compute':>9}{'floor':>8}{'ratio':>7}   [ms]")
        for name, w, h, fov, bound in RGB_SIZES if rgb else SIZES:
            images, k = frames(w, h, fov, labels, rgb)
            info = CameraInfo(width=w, height=h, K=[float(v) for v in k.ravel()])
            info.header.frame_id = "left_cam"
            pub_info.publish(info)
            time.sleep(0.5)
            msgs = [numpy_to_image(im, "rgb8") for im in images]
            for m in msgs:
                m.header.frame_id = "left_cam"
            sent = []
            period = 1.0 / args.rate
            # A few warm-up frames (connection set-up, first allocations) are not counted.
            for i in range(args.frames + 10):
                msg = msgs[i % len(msgs)]
                msg.header.stamp = rospy.Time.from_sec(time.time())
                msg.header.seq = i
                pub.publish(msg)
                if i >= 10:
                    sent.append(msg.header.stamp.to_nsec())
                time.sleep(period)
            time.sleep(0.5)
            with lock:
                lat = [1e3 * (arrivals[s] - s * 1e-9) for s in sent if s in arrivals]
                floor = [1e3 * (floor_arrivals[s] - s * 1e-9) for s in sent
                         if s in floor_arrivals]
            lat = np.array(lat)
            floor_med = float(np.median(floor)) if floor else float("nan")
            cam = PinholeCamera(k, w, h, params.camera_mount)
            cost = in_process_cost(images, ConePipeline(labels, detector=params,
                                                        camera=cam).detector)
            if len(lat) == 0:
                print(f"{name:<10}{len(sent):>7}{0:>6}  no /relative_cone_px arrived")
                failed = True
                continue
            med = float(np.median(lat))
            print(f"{name:<10}{len(sent):>7}{len(lat):>6}{med:>9.2f}"
                  f"{np.percentile(lat, 90):>8.2f}{np.percentile(lat, 99):>8.2f}"
                  f"{lat.max():>8.2f}{bound:>8.1f}{cost:>9.2f}{floor_med:>8.2f}"
                  f"{med / floor_med:>7.2f}")
            failed |= med > bound or len(lat) < 0.95 * len(sent)
        print("FAIL" if failed else "PASS: medians within bounds")
        return 1 if failed else 0
    finally:
        for p in reversed(procs):
            p.terminate()
            try:
                p.wait(10)
            except subprocess.TimeoutExpired:
                p.kill()


if __name__ == "__main__":
    sys.exit(main())
