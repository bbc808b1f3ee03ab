#!/usr/bin/env python3
"""Headless rqt_plot: record numeric topics (live or from a rosbag) and write PNG + CSV.

  plot_errors.py                          # live /parking_error until Ctrl-C
  plot_errors.py --duration 30 --out results/plots/run1
  plot_errors.py --bag run.bag --topics /parking_error
Live recording keeps what it has on Ctrl-C: the CSV and plot are written on shutdown.
"""
import argparse
import os
import sys
import threading

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "src"))

from visual_servoing_tesse.evaluation.timeseries import (  # noqa: E402
    SeriesRecorder, numeric_fields, plot_series)


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--topics", default="/parking_error",
                   help="comma-separated topics of numeric messages (default /parking_error)")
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
    return written


def from_bag(path, topics):
    import rosbag
    recorders = {t: SeriesRecorder() for t in topics}
    with rosbag.Bag(path) as bag:
        for topic, msg, stamp in bag.read_messages(topics=topics):
            recorders[topic].add(stamp.to_sec(), numeric_fields(msg))
    return recorders


def live(topics, duration):
    import rospy
    import rostopic
    rospy.init_node("plot_errors", anonymous=True, disable_signals=False)
    recorders = {t: SeriesRecorder() for t in topics}
    lock = threading.Lock()
    subs = []
    for topic in topics:
        cls, real, _ = rostopic.get_topic_class(topic, blocking=False)
        if cls is None:
            rospy.loginfo("plot_errors: waiting for %s to be published", topic)
            cls, real, _ = rostopic.get_topic_class(topic, blocking=True)
        if cls is None:
            break

        def callback(msg, topic=topic):
            with lock:
                recorders[topic].add(rospy.get_time(), numeric_fields(msg))

        subs.append(rospy.Subscriber(real, cls, callback, queue_size=100))
    rospy.loginfo("plot_errors: recording %s%s", ", ".join(topics),
                  f" for {duration:.0f} s" if duration > 0 else " until Ctrl-C")
    if duration > 0:
        rospy.sleep(duration)
    else:
        rospy.spin()
    with lock:
        return {t: r for t, r in recorders.items()}


def main(argv=None):
    args = parse_args(argv if argv is not None else sys.argv[1:])
    topics = [t.strip() for t in args.topics.split(",") if t.strip()]
    if args.bag and not os.path.isfile(args.bag):
        print(f"plot_errors: no such bag file: {args.bag}", file=sys.stderr)
        return 2
    try:
        recorders = from_bag(args.bag, topics) if args.bag else live(topics, args.duration)
    except KeyboardInterrupt:
        return 1
    written = write(recorders, args.out, args.ylabel)
    for path in written:
        print(f"plot_errors: wrote {path}")
    return 0 if written else 1


if __name__ == "__main__":
    sys.exit(main())
