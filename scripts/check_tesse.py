#!/usr/bin/env python3
"""Readiness doctor for a TESSE setup: run it with the bridge (or the built-in simulator) up,
before any node of the stack.

    rosrun visual_servoing_tesse check_tesse.py [--csv FULL.csv] [--timeout 5]

It listens for a few seconds and prints one line per check, ``ok`` / ``warning`` /
``problem``, each warning and problem with what to do:

  * every topic the stack needs (params/params_tesse.yaml's names): present, type, md5,
    rate -- the seg image, its camera_info, odometry, ``/clock`` when /use_sim_time is true;
  * the seg image's encoding and channel order against the palette (the label mapping CSV):
    pixels that are exactly a palette color as labelled vs with red and blue swapped;
  * camera_info: K, size, against the images;
  * whether the cone label (cone_detector.yaml's cone_label) and the lane label
    (params_tesse.yaml's lane_semantic_label) are in view;
  * clock skew: header stamps vs this node's clock (ROS time: sim time when /use_sim_time);
  * tf world -> base_link_gt -> the image's camera frame (and the mount vs robot.yaml);
  * the drive topic has a subscriber (the bridge) that accepts our message type.

Exit code: 0 all ok or warnings only, 1 a problem, 2 no ROS master or a bad argument.
It never publishes a command (its drive publisher only lets the subscriber connect).
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import argparse
import os
import socket
import sys
import threading
import time
from typing import Dict, List, Optional, Tuple

from visual_servoing_tesse import readiness as rd
from visual_servoing_tesse.config import PARAMS_DIR, ConfigError, load_yaml
from visual_servoing_tesse.topics import load_topics
from visual_servoing_tesse.labels import LabelError, load_labels
from visual_servoing_tesse.ros.image import ENCODINGS, ImageConversionError, image_to_numpy
from visual_servoing_tesse.readiness import OK, PROBLEM, WARNING, Check

KEEP_IMAGES = 8        # last images kept (converted for the color checks)
MIN_IMAGE_RATE = 10.0  # [Hz] below: warning (TESSE's bridge: about 20 Hz)
MIN_ODOM_RATE = 10.0   # [Hz]


def parse_args(argv) -> argparse.Namespace:
    p = argparse.ArgumentParser(
        prog="check_tesse.py",
        description="Check a TESSE bridge (or the built-in simulator) before starting the "
                    "stack: topics, types, md5 sums, rates, encoding and channel order, "
                    "camera_info, labels in view, clock skew, tf, the drive subscriber. "
                    "Exit 0: ready (warnings allowed), 1: a problem, 2: no master.",
        epilog="Topic names default to params/params_tesse.yaml (the course's keys); labels "
               "to cone_detector.yaml and params_tesse.yaml; frames to homography.yaml, the camera "
               "mount to robot.yaml (homography.yaml's camera).")
    p.add_argument("--params-dir", default=PARAMS_DIR, help="folder of the params/*.yaml")
    p.add_argument("--image-topic", help="seg image (default: seg_cam_topic)")
    p.add_argument("--info-topic", help="its camera_info (default: seg_cam_info_topic)")
    p.add_argument("--odom-topic", help="odometry (default: odometry_topic)")
    p.add_argument("--drive-topic", help="drive commands (default: drive_topic)")
    p.add_argument("--csv", default="", help="label mapping CSV, the palette (default: the "
                   "nodes' default, the course's full mapping at the package root when "
                   "there, else params/tesse_labels.csv)")
    p.add_argument("--cone-label", help="default: cone_detector.yaml's cone_label")
    p.add_argument("--lane-label", help="default: params_tesse.yaml's lane_semantic_label")
    p.add_argument("--world-frame", default="world")
    p.add_argument("--base-frame", help="default: homography.yaml's base_frame")
    p.add_argument("--timeout", type=float, default=5.0,
                   help="[s] wait for a first message / connection / tf (default 5)")
    p.add_argument("--duration", type=float, default=3.0,
                   help="[s] listen this long after a topic's first message (default 3)")
    p.add_argument("--skew", type=float, default=0.3,
                   help="[s] clock skew above this is a warning (default 0.3)")
    args = p.parse_args(argv)
    if args.timeout <= 0 or args.duration <= 0 or args.skew <= 0:
        p.error("--timeout, --duration and --skew must be > 0")
    return args


def settings(args) -> dict:
    """Topic names, labels, frames and mount from the params files, overridden by args."""
    topics = load_topics(args.params_dir)     # params_tesse.yaml (+ topics.yaml)
    cone = load_yaml(os.path.join(args.params_dir, "cone_detector.yaml"))
    hom = load_yaml(os.path.join(args.params_dir, "homography.yaml"))
    robot = load_yaml(os.path.join(args.params_dir, "robot.yaml"))
    try:
        mount = robot["cameras"][hom["camera"]]
        return {
            "image": args.image_topic or topics.seg_cam_topic,
            "info": args.info_topic or topics.seg_cam_info_topic,
            "odom": args.odom_topic or topics.odometry_topic,
            "drive": args.drive_topic or topics.drive_topic,
            "cone_label": args.cone_label or cone["cone_label"],
            "lane_label": args.lane_label or topics.lane_semantic_label,
            "world": args.world_frame,
            "base": args.base_frame or hom["base_frame"],
            "mount": (float(mount["x"]), float(mount["y"]), float(mount["z"])),
        }
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{args.params_dir}: missing or bad key {exc}") from None


def master_state(timeout: float):
    """(master, use_sim_time, publishers{topic: [nodes]}, subscribers, types{topic: type})
    or a Check naming why there is no master. Bounded by ``timeout``."""
    import rosgraph
    uri = rosgraph.get_master_uri()
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        master = rosgraph.Master("/check_tesse")
        master.getPid()
        try:
            use_sim_time = bool(master.getParam("/use_sim_time"))
        except rosgraph.MasterError:      # not set
            use_sim_time = False
        pubs, subs, _ = master.getSystemState()
        types = dict(master.getTopicTypes())
    except (OSError, rosgraph.MasterException) as exc:
        return Check(PROBLEM, "ROS master", f"none reachable at {uri} ({exc})",
                     "start the bridge's launch (or roscore) first, or set ROS_MASTER_URI "
                     "(and ROS_IP) to the machine that runs it")
    finally:
        socket.setdefaulttimeout(old)
    return master, use_sim_time, dict(pubs), dict(subs), types, uri


class Recorder:
    """Raw messages of one topic (rospy.AnyMsg): receipt times, connection header, bytes."""

    def __init__(self, rospy, topic: str, keep: int, cls=None):
        """``cls`` None: rospy.AnyMsg (raw bytes kept); a class: typed (for /clock, which
        rospy itself already subscribes with its type when /use_sim_time is true)."""
        self.rospy, self.topic, self.keep = rospy, topic, keep
        self.lock = threading.Lock()
        self.ros_times: List[float] = []
        self.wall_first: Optional[float] = None
        self.buffs: List[Tuple[float, bytes]] = []     # (ros time, bytes) of the last `keep`
        self.stamps: List[Tuple[float, float]] = []    # (ros receipt time, header stamp)
        self.header: Dict[str, str] = {}
        self.sub = rospy.Subscriber(topic, cls or rospy.AnyMsg, self.callback, queue_size=50,
                                    buff_size=2 ** 25)

    def callback(self, msg) -> None:
        now = self.rospy.get_time()
        with self.lock:
            if self.wall_first is None:
                self.wall_first = time.monotonic()
                self.header = dict(getattr(msg, "_connection_header", {}) or {})
            self.ros_times.append(now)
            buff = getattr(msg, "_buff", None)
            if buff is not None:
                self.buffs.append((now, bytes(buff)))
                del self.buffs[:-self.keep]

    def count(self) -> int:
        with self.lock:
            return len(self.ros_times)


def hint(types: dict, pubs: dict, type_name: str, exclude: str) -> str:
    """' (published sensor_msgs/Image topics: /a, /b)' or ''."""
    others = sorted(t for t, ty in types.items() if ty == type_name and t != exclude
                    and pubs.get(t))
    return f"; published {type_name} topics: {', '.join(others)}" if others else ""


def presence(name: str, topic: str, cls, rec: Recorder, pubs, types, timeout: float,
             param: str, flag: str = "") -> Check:
    """Present, type and md5 of a subscribed topic."""
    publishers = pubs.get(topic, [])
    if rec.count() == 0:
        if not publishers:
            return Check(PROBLEM, name, f"{topic}: no publisher"
                         f"{hint(types, pubs, cls._type, topic)}",
                         f"is the bridge up? Is {param} in params_tesse.yaml the bridge's "
                         f"topic?" + (f" (override: {flag})" if flag else ""))
        return Check(PROBLEM, name, f"{topic}: publisher(s) {', '.join(publishers)} "
                     f"registered but no message in {timeout:g} s",
                     "a node on another machine that this one cannot reach (ROS_IP or "
                     "ROS_HOSTNAME on its machine?), or a publisher that does not publish")
    got_type = rec.header.get("type", "?")
    got_md5 = rec.header.get("md5sum", "?")
    who = rec.header.get("callerid", ", ".join(publishers) or "?")
    if got_type != cls._type:
        return Check(PROBLEM, name, f"{topic} is {got_type} (from {who}), not {cls._type}",
                     f"point {param} at the bridge's {cls._type} topic")
    if got_md5 != cls._md5sum:
        return Check(PROBLEM, name, f"{topic} {got_type} md5 {got_md5} (from {who}), this "
                     f"workspace's is {cls._md5sum}",
                     "the message definitions differ between the machines: build both "
                     "from the same message packages")
    return Check(OK, name, f"{topic} {got_type} from {who}, md5 ok, {rec.count()} msgs")


class Garbled(Exception):
    """A message whose bytes do not deserialise as its declared type."""


def deserialize(cls, buff: bytes):
    import genpy
    msg = cls()
    try:
        msg.deserialize(buff)
    except (genpy.DeserializationError, ValueError, TypeError) as exc:
        raise Garbled(f"a {cls._type} message does not deserialise: {exc}") from None
    return msg


def image_checks(rec: Recorder, labels, s, csv_path) -> Tuple[List[Check], tuple]:
    """Encoding, channel order, labels in view; returns (checks, (width, height, frame))."""
    from sensor_msgs.msg import Image
    with rec.lock:
        buffs = list(rec.buffs)
    msgs = [(t, deserialize(Image, b)) for t, b in buffs]
    out: List[Check] = []
    _, last = msgs[-1]
    info = (int(last.width), int(last.height), last.header.frame_id)
    enc = last.encoding
    if enc not in ENCODINGS or ENCODINGS[enc][0] < 3:
        fix = ("the seg camera must be a color image (rgb8 as TESSE's bridge sends)"
               if enc in ENCODINGS else f"the nodes convert {', '.join(ENCODINGS)}")
        out.append(Check(PROBLEM, "seg image encoding", f"'{enc}'", fix))
        return out, info
    try:
        rgbs = [image_to_numpy(m, "rgb8") for _, m in msgs]
    except ImageConversionError as exc:
        out.append(Check(PROBLEM, "seg image encoding", f"{enc}: {exc}",
                         "the bridge sends malformed images"))
        return out, info
    out.append(Check(OK, "seg image encoding",
                     f"{enc}, {info[0]}x{info[1]}, frame '{info[2]}'"))
    palette = [labels.rgb(n) for n in labels.labels()]
    order = rd.channel_order(rgbs[-1], palette)
    out.append(rd.check_channel_order(order, enc, csv_path))
    if order.verdict() == "swapped":      # judge the labels on what the data really is
        rgbs = [a[:, :, ::-1] for a in rgbs]
    for what, label, fix in (
            ("cone", s["cone_label"], "spawn with /track big_cone_parking (track:=) or drive "
             "so the camera faces the cone; parking needs it in view at the start"),
            ("lane", s["lane_label"], "spawn with /track line_follower_flat or drive onto "
             "a road with the lane line; line following needs it in view")):
        try:
            color = labels.rgb(label)
        except LabelError as exc:
            out.append(Check(PROBLEM, f"{what} label", str(exc),
                             "pass --csv the mapping the nodes use (csv_path)"))
            continue
        pixels = sum(rd.label_pixels(a, color) for a in rgbs)
        out.append(rd.check_label(what, label, color, pixels, len(rgbs), fix))
    return out, info


def run(args) -> int:
    try:
        s = settings(args)
        labels = load_labels(args.csv or None)
    except (ConfigError, LabelError) as exc:
        print(Check(PROBLEM, "settings", str(exc), "fix the file or the argument").line())
        return 2
    state = master_state(args.timeout)
    if isinstance(state, Check):
        print(state.line())
        return 2
    _, use_sim_time, pubs, subs, types, uri = state
    checks: List[Check] = [Check(OK, "ROS master", f"{uri}, /use_sim_time "
                                 f"{'true' if use_sim_time else 'false'}")]
    print(checks[0].line(), flush=True)

    import rospy
    import tf2_ros
    from ackermann_msgs.msg import AckermannDriveStamped
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import CameraInfo, Image

    rospy.init_node("check_tesse", anonymous=True, disable_signals=True)
    recs = {"image": Recorder(rospy, s["image"], KEEP_IMAGES),
            "info": Recorder(rospy, s["info"], 2),
            "odom": Recorder(rospy, s["odom"], 400),
            "clock": Recorder(rospy, "/clock", 1, Clock)}
    tf_buffer = tf2_ros.Buffer()
    tf2_ros.TransformListener(tf_buffer)
    drive_subs = [n for n in subs.get(s["drive"], [])]
    drive_pub = rospy.Publisher(s["drive"], AckermannDriveStamped, queue_size=1) \
        if drive_subs else None

    t0 = time.monotonic()
    while True:
        now = time.monotonic()
        waiting = False
        for rec in recs.values():
            if rec.wall_first is None:
                waiting |= now - t0 < args.timeout
            else:
                waiting |= now - rec.wall_first < args.duration
        if drive_pub is not None and drive_pub.get_num_connections() == 0:
            waiting |= now - t0 < args.timeout
        if not waiting:
            break
        time.sleep(0.05)
    ros_now = rospy.get_time()
    for rec in recs.values():
        rec.sub.unregister()

    # --- the seg image
    rec = recs["image"]
    c = presence("image topic", s["image"], Image, rec, pubs, types, args.timeout,
                 "seg_cam_topic", "--image-topic")
    checks.append(c)
    image_info = None
    image_stamps: List[Tuple[float, float]] = []
    if c.status == OK:
        checks.append(rd.check_rate("image rate", s["image"], rd.rate_hz(rec.ros_times),
                                    MIN_IMAGE_RATE, "about 20 Hz"))
        more, image_info = image_checks(rec, labels, s, labels.source)
        checks.extend(more)
        with rec.lock:
            image_stamps = [(t, deserialize(Image, b).header.stamp.to_sec())
                            for t, b in rec.buffs]
    # --- camera_info
    rec = recs["info"]
    c = presence("camera_info topic", s["info"], CameraInfo, rec, pubs, types, args.timeout,
                 "seg_cam_info_topic", "--info-topic")
    if c.status == PROBLEM and rec.count() == 0:
        c = Check(PROBLEM, c.name, c.message, c.fix + "; without camera_info the "
                  "homography node has no K and publishes nothing")
    checks.append(c)
    if c.status == OK:
        info = deserialize(CameraInfo, rec.buffs[-1][1])
        size = image_info[:2] if image_info else None
        checks.extend(rd.check_camera_info(info.K, int(info.width), int(info.height), size,
                                           info.header.frame_id,
                                           image_info[2] if image_info else ""))
    # --- odometry
    rec = recs["odom"]
    c = presence("odom topic", s["odom"], Odometry, rec, pubs, types, args.timeout,
                 "odometry_topic", "--odom-topic")
    checks.append(c)
    odom_stamps: List[Tuple[float, float]] = []
    if c.status == OK:
        checks.append(rd.check_rate("odom rate", s["odom"], rd.rate_hz(rec.ros_times),
                                    MIN_ODOM_RATE, f">= {MIN_ODOM_RATE:g} Hz"))
        with rec.lock:
            odoms = [(t, deserialize(Odometry, b)) for t, b in rec.buffs]
        odom_stamps = [(t, m.header.stamp.to_sec()) for t, m in odoms]
        last = odoms[-1][1]
        if (last.header.frame_id, last.child_frame_id) != (s["world"], s["base"]):
            checks.append(Check(WARNING, "odom frames", f"'{last.header.frame_id}' -> "
                                f"'{last.child_frame_id}'",
                                f"expected '{s['world']}' -> '{s['base']}' (the control "
                                f"frame): --world-frame / homography.yaml's base_frame"))
    # --- /clock
    rec = recs["clock"]
    if use_sim_time:
        c = presence("clock", "/clock", Clock, rec, pubs, types, args.timeout, "/clock")
        if c.status == PROBLEM and rec.count() == 0:
            c = Check(PROBLEM, "clock", "/use_sim_time is true but no /clock arrives: "
                      "every node's time stands still",
                      "the bridge publishes /clock (use_sim_time:=true on its side), or set "
                      "/use_sim_time false")
        checks.append(c)
    elif rec.count() > 0:
        checks.append(Check(WARNING, "clock", "/clock is published but /use_sim_time is "
                            "false: the nodes run on wall time, the bridge on sim time",
                            "rosparam set /use_sim_time true before starting the nodes"))
    else:
        checks.append(Check(OK, "clock", "no /clock, /use_sim_time false: all on wall time"))
    # --- skew
    if use_sim_time and ros_now <= 0:
        checks.append(Check(WARNING, "clock skew", "not measured: no /clock, no time here",
                            "see the clock check"))
    else:
        checks.append(rd.check_skew(
            [("images", rd.median_offset(*zip(*image_stamps)) if image_stamps else None),
             ("odom", rd.median_offset(*zip(*odom_stamps)) if odom_stamps else None)],
            args.skew, use_sim_time))
    # --- tf
    checks.extend(tf_checks(tf_buffer, s, image_info[2] if image_info else "left_cam",
                            args.timeout))
    # --- drive
    checks.append(drive_check(s["drive"], drive_subs, drive_pub, types, pubs, subs,
                              AckermannDriveStamped))
    for c in checks[1:]:
        print(c.line())
    print(rd.summary(checks))
    rospy.signal_shutdown("check_tesse done")
    return rd.exit_code(checks)


def tf_checks(buffer, s, camera_frame: str, timeout: float) -> List[Check]:
    import rospy
    import tf2_ros
    out = []
    world, base = s["world"], s["base"]
    errors = (tf2_ros.LookupException, tf2_ros.ConnectivityException,
              tf2_ros.ExtrapolationException)
    try:
        buffer.lookup_transform(world, base, rospy.Time(0), rospy.Duration(0.5))
        out.append(Check(OK, "tf world", f"{world} -> {base}"))
    except errors as exc:
        out.append(Check(WARNING, "tf world", f"no {world} -> {base} within "
                         f"{timeout:g} s ({str(exc).splitlines()[0][:120]})",
                         "the bridge publishes it with odometry; rviz needs it (the nodes "
                         "use /tesse/odom)"))
    try:
        tr = buffer.lookup_transform(base, camera_frame, rospy.Time(0), rospy.Duration(0.5))
        t = tr.transform.translation
        out.append(rd.check_mount((t.x, t.y, t.z), s["mount"],
                                  frames=f"{base} -> {camera_frame}"))
    except errors as exc:
        out.append(Check(WARNING, "tf camera", f"no {base} -> {camera_frame} "
                         f"({str(exc).splitlines()[0][:120]})",
                         "the nodes use robot.yaml's camera mount, not tf; rviz needs it"))
    return out


def drive_check(topic: str, drive_subs, pub, types, pubs, subs, cls) -> Check:
    if not drive_subs:
        others = sorted(t for t, nodes in subs.items() if nodes and t != topic
                        and types.get(t) == cls._type)
        where = f"; {cls._type} is subscribed on: {', '.join(others)}" if others else ""
        return Check(PROBLEM, "drive", f"nobody subscribes {topic}: the car will not move"
                     f"{where}",
                     "is the bridge (or simulator) up, and is drive_topic in "
                     "params_tesse.yaml its topic?")
    who = ", ".join(drive_subs)
    if pubs.get(topic):
        return Check(WARNING, "drive", f"{topic} subscribed by {who}, but "
                     f"{', '.join(pubs[topic])} already publish(es) on it",
                     "a controller or teleop left running? Stop it before starting the stack")
    if types.get(topic, cls._type) != cls._type:
        return Check(PROBLEM, "drive", f"{topic} is {types[topic]} (subscriber {who}), not "
                     f"{cls._type}", "the bridge must take AckermannDriveStamped")
    if pub.get_num_connections() == 0:
        return Check(WARNING, "drive", f"{topic} subscriber {who} did not connect to a "
                     f"{cls._type} publisher (md5 {cls._md5sum})",
                     "md5 sums differ (build both machines from the same ackermann_msgs), "
                     "or the subscriber cannot reach this machine (ROS_IP here?)")
    return Check(OK, "drive", f"{topic} subscribed by {who}, {cls._type} md5 ok")


def main() -> int:
    argv = sys.argv[1:]
    try:
        import rospy
        argv = rospy.myargv(sys.argv)[1:]      # drop roslaunch's __name:= etc.
    except ImportError:
        print(Check(PROBLEM, "ROS", "rospy is not importable",
                    "source the workspace (source catkin_ws/devel/setup.bash)").line())
        return 2
    args = parse_args(argv)
    try:
        return run(args)
    except KeyboardInterrupt:
        print("check_tesse: interrupted")
        return 2
    except Garbled as exc:
        print(Check(PROBLEM, "messages", str(exc), "the publisher sends malformed "
                    "messages, or two message definitions share a name and md5").line())
        return 1


if __name__ == "__main__":
    sys.exit(main())
