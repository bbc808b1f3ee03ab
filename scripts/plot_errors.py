#!/usr/bin/env python3
"""Headless rqt_plot: record numeric topics (live or from a rosbag) and write PNG + CSV.

  plot_errors.py                          # live /parking_error until Ctrl-C
  plot_errors.py --duration 30 --out results/plots/run1
  plot_errors.py --bag run.bag --topics /parking_error
  roslaunch visual_servoing_tesse parking.launch plot:=true   # the whole run, from its start
Live recording keeps what it has on Ctrl-C: the CSV and plot are written on shutdown.
Several topics: one CSV and PNG per topic, and PREFIX_all.png with all of them.
"""
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)
import argparse
import os
import sys
import threading
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "src"))
# Run unsourced (`.venv/bin/python scripts/plot_errors.py`), the workspace's generated
# messages (visual_servoing_tesse/parking_error) are found in its devel space all the same.
DEVEL_PY = os.path.join(REPO, "catkin_ws", "devel", "lib", "python3", "dist-packages")
if os.path.isdir(DEVEL_PY) and DEVEL_PY not in sys.path:
    sys.path.append(DEVEL_PY)

from visual_servoing_tesse.topics import load_topics  # noqa: E402
from visual_servoing_tesse.evaluation.timeseries import (  # noqa: E402
    SeriesRecorder, numeric_fields, plot_series)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    error = load_topics().parking_error_topic
    p.add_argument("--topics", default=error,
                   help=f"comma-separated topics of numeric messages (default {error})")
    p.add_argument("--bag", help="read from this rosbag instead of live topics")
    p.add_argument("--duration", type=float, default=0.0,
                   help="live: stop after this many seconds (0 = until Ctrl-C)")
    p.add_argument("--out", default="results/plots/errors",
                   help="output prefix: writes PREFIX.csv and PREFIX.png")
    p.add_argument("--ylabel", default="error [m]")
    return p.parse_args(argv)


def write(recorders, out, ylabel):
    """One CSV and PNG per topic; returns the files written."""
    written = []
    for topic, rec in recorders.items():
        if not len(rec):
            print(f"plot_errors: no messages on {topic}; nothing written for it", file=sys.stderr)
            continue
        stem = out if len(recorders) == 1 else f"{out}_{topic.strip('/').replace('/', '_')}"
        rec.write_csv(stem + ".csv")
        t = rec.relative_times()
        plot_series(t, {f"{topic}/{f}": rec.column(f) for f in rec.fields()}, stem + ".png",
                    title=f"{topic} ({len(rec)} messages)", ylabel=ylabel)
        written += [stem + ".csv", stem + ".png"]
    used = {t: r for t, r in recorders.items() if len(r)}
    if len(used) > 1:   # and all of them on one time axis, e.g. an estimate and its truth
        t0 = min(r.times[0] for r in used.values())
        series, times = {}, {}
        for topic, rec in used.items():
            for f in rec.fields():
                series[f"{topic}/{f}"] = rec.column(f)
                times[f"{topic}/{f}"] = [t - t0 for t in rec.times]
        plot_series([], series, out + "_all.png", title=", ".join(used), ylabel=ylabel,
                    series_times=times)
        written.append(out + "_all.png")
    return written


def from_bag(path, topics):
    import rosbag
    recorders = {t: SeriesRecorder() for t in topics}
    with rosbag.Bag(path) as bag:
        for topic, msg, stamp in bag.read_messages(topics=topics):
            recorders[topic].add(stamp.to_sec(), numeric_fields(msg))
    return recorders


class NoMaster(Exception):
    """Ctrl-C before any ROS master came up: nothing was recorded."""


class Unusable(Exception):
    """A topic's message type cannot be loaded (one line for the user)."""


def master_answers(uri: str, timeout: float = 2.0) -> bool:
    """Does a ROS master answer at ``uri`` within ``timeout`` seconds? Unlike
    rosgraph.is_master_online(), the call cannot block for ever (a port that accepts but
    never answers) and does not swallow KeyboardInterrupt (its bare except)."""
    import socket
    import xmlrpc.client
    old = socket.getdefaulttimeout()
    socket.setdefaulttimeout(timeout)
    try:
        xmlrpc.client.ServerProxy(uri).getPid("/plot_errors")
        return True
    except (OSError, xmlrpc.client.Error):
        return False
    finally:
        socket.setdefaulttimeout(old)


def wait_for_master():
    """Block until a ROS master answers (saying so once); Ctrl-C raises NoMaster.

    Ctrl-C is taken by a SIGINT handler of its own while waiting, which only appends to a
    list (a handler that took a lock, as threading.Event.set does, could deadlock on one
    the interrupted main thread holds), and each check is bounded in time."""
    import signal
    import rosgraph
    uri = rosgraph.get_master_uri()
    interrupted = []
    old = signal.signal(signal.SIGINT, lambda *_: interrupted.append(True))
    try:
        up = master_answers(uri)
        if not up:
            print(f"plot_errors: no ROS master at {uri} yet; waiting for it (start roscore "
                  "or a launch file; Ctrl-C quits)", file=sys.stderr, flush=True)
        while not up and not interrupted:
            time.sleep(0.2)
            up = master_answers(uri)
    finally:
        signal.signal(signal.SIGINT, old)
    if interrupted:
        raise NoMaster()


def sample_time(now: float, use_sim_time: bool):
    """The time of a sample received at ROS time ``now``, or None to drop it: with
    use_sim_time, ROS time is 0 until the first /clock message, and such a sample would
    stretch the time axis from 0 to the simulator's clock."""
    if use_sim_time and now <= 0.0:
        return None
    return now


def live(topics, duration):
    import rospy
    import rostopic
    wait_for_master()
    try:
        rospy.init_node("plot_errors", anonymous=True, disable_signals=False)
    except rospy.exceptions.ROSInitException as exc:    # the master went away meanwhile
        raise Unusable(f"cannot start a ROS node: {exc}") from None
    use_sim_time = bool(rospy.get_param("/use_sim_time", False))
    recorders = {t: SeriesRecorder() for t in topics}
    dropped = {"before_clock": 0}
    lock = threading.Lock()
    subs = []
    for topic in topics:
        try:
            cls, real, _ = rostopic.get_topic_class(topic, blocking=False)
            if cls is None:
                rospy.loginfo("plot_errors: waiting for %s to be published", topic)
                cls, real, _ = rostopic.get_topic_class(topic, blocking=True)
        except rostopic.ROSTopicException as exc:
            raise Unusable(f"{topic}: {exc}. Build the workspace (make build) or source it "
                           "first: source catkin_ws/devel/setup.bash") from None
        if cls is None:
            break

        def callback(msg, topic=topic):
            t = sample_time(rospy.get_time(), use_sim_time)
            with lock:
                if t is None:
                    dropped["before_clock"] += 1
                    return
                recorders[topic].add(t, numeric_fields(msg))

        subs.append(rospy.Subscriber(real, cls, callback, queue_size=100))
    rospy.loginfo("plot_errors: recording %s%s", ", ".join(topics),
                  f" for {duration:.0f} s" if duration > 0 else " until Ctrl-C")
    if duration > 0:
        rospy.sleep(duration)
    else:
        rospy.spin()
    with lock:
        if dropped["before_clock"]:
            print(f"plot_errors: dropped {dropped['before_clock']} message(s) that came "
                  "before the first /clock (use_sim_time)", file=sys.stderr)
        return {t: r for t, r in recorders.items()}


def main(argv=None):
    argv = argv if argv is not None else sys.argv[1:]
    # started by roslaunch (parking.launch plot:=true): drop its __name:= / __log:= remaps
    args = parse_args([a for a in argv if not (a.startswith("__") and ":=" in a)])
    topics = [t.strip() for t in args.topics.split(",") if t.strip()]
    if args.bag and not os.path.isfile(args.bag):
        print(f"plot_errors: no such bag file: {args.bag}", file=sys.stderr)
        return 2
    try:
        recorders = from_bag(args.bag, topics) if args.bag else live(topics, args.duration)
    except (KeyboardInterrupt, NoMaster):
        print("plot_errors: stopped before anything was recorded", file=sys.stderr)
        return 1
    except Unusable as exc:
        print(f"plot_errors: {exc}", file=sys.stderr)
        return 2
    written = write(recorders, args.out, args.ylabel)
    for path in written:
        print(f"plot_errors: wrote {path}")
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
