"""The page's plots over ROS: which published topics have numeric fields, and a
subscription per plotted topic (while a page is open) feeding ``dashboard.series``,
timed by the page's clock (``dashboard_clock.PageClock``)."""
from __future__ import annotations

import math
import threading
from typing import Dict, Optional, Tuple

import rospy
from std_msgs.msg import Float32

from ..dashboard.series import SeriesStore
from ..dashboard.validate import RequestError, numeric_fields, read_field, validate_series
from ..msg import parking_error


#: the plots a page starts with: (topics.yaml key, field)
DEFAULT_SERIES = [("parking_error_topic", "x_error"), ("parking_error_topic", "y_error"),
                  ("parking_error_topic", "distance_error"), ("gt_cross_track_topic", "data")]
#: topics.yaml key -> its type, plottable before anything publishes it
KNOWN_TYPES = {"parking_error_topic": parking_error, "gt_cross_track_topic": Float32}


class Plots:
    """``topics`` (``topics.Topics``) name the default series and the known types."""

    def __init__(self, master, clock, topics):
        self.master, self.clock = master, clock
        #: (topic, field) every page starts with
        self.default_series = [(getattr(topics, key), f) for key, f in DEFAULT_SERIES]
        #: topic -> message class, plottable before anything publishes it
        self.known_types = {getattr(topics, key): cls for key, cls in KNOWN_TYPES.items()}
        self.series = SeriesStore()
        self.lock = threading.Lock()
        self.subs: Dict[str, Tuple[rospy.Subscriber, list]] = {}   # topic -> (sub, fields)
        self.open = False          # a page is open: plotted topics are subscribed

    def topics(self) -> list:
        """The published topics with numeric fields (not images)."""
        import roslib.message
        try:
            published = self.master.getPublishedTopics("")
        except Exception:
            published = []
        out = []
        for topic, kind in sorted(published):
            cls = roslib.message.get_message_class(kind)
            if cls is None or kind == "sensor_msgs/Image":
                continue
            fields = numeric_fields(cls)
            if fields:
                out.append({"topic": topic, "type": kind, "fields": fields})
        return out

    def add(self, body) -> str:
        """A page's request to plot ``topic/field``."""
        known = {t["topic"]: t["fields"] for t in self.topics()}
        for topic, cls in self.known_types.items():
            known.setdefault(topic, numeric_fields(cls))
        topic, field = validate_series(body, known)
        if not self.series.ensure((topic, field)):
            raise RequestError("too many plotted series (12); reload the page to reset", 409)
        self._plot(topic, field, self.known_types.get(topic))
        return f"{topic}/{field}"

    def start(self) -> None:
        """A page opened: subscribe the default series and those plotted before."""
        with self.lock:
            self.open = True
        for topic, field in self.default_series:
            self._plot(topic, field, self.known_types[topic])
        for topic, field in self.series.keys():
            if topic not in self.subs:
                self._plot(topic, field, None)

    def stop(self) -> None:
        with self.lock:
            self.open = False
            subs, self.subs = self.subs, {}
        for sub, _ in subs.values():
            sub.unregister()

    def _plot(self, topic: str, field: str, cls: Optional[type]) -> None:
        self.series.ensure((topic, field))
        with self.lock:
            entry = self.subs.get(topic)
            if entry is not None:
                if field not in entry[1]:
                    entry[1].append(field)
                return
            if not self.open:
                return          # no page: subscribed when one opens
        if cls is None:
            import roslib.message
            import rostopic
            kind = rostopic.get_topic_type(topic)[0]
            cls = roslib.message.get_message_class(kind) if kind else None
            if cls is None:
                raise RequestError(f"the type of {topic} is not known")
        fields = [field]
        sub = rospy.Subscriber(topic, cls, self._on_message, callback_args=(topic, fields),
                               queue_size=20)
        with self.lock:
            self.subs[topic] = (sub, fields)

    def _on_message(self, msg, args) -> None:
        topic, fields = args
        t = self.clock.now_sec()
        if t is None:
            return          # sim time, no /clock yet since the page opened
        for f in list(fields):
            try:
                v = read_field(msg, f)
            except (AttributeError, TypeError, ValueError):
                continue
            if math.isfinite(v):
                self.series.add((topic, f), t, v)
