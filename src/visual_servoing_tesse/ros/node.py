"""What the thin nodes share about rospy itself (rospy is imported lazily: the core stays
importable without ROS).

``quiet_at_shutdown``: when roslaunch stops a node (SIGINT), rospy closes its topics
while callbacks and timers may still be running; their next ``publish`` raises
``ROSException`` ("publish() to a closed topic") and rospy prints it as a "bad
callback" traceback. rospy itself only raises it when ``rospy.is_shutdown()`` is
still False, and it is: topics are closed while the shutdown is requested
(``rospy.core.is_shutdown_requested()``) but before the flag is set. Only then is
the exception expected; the decorator swallows it then and re-raises it otherwise.
"""
from __future__ import annotations

import functools
import time


def shutting_down() -> bool:
    """Has this node's shutdown begun (requested, or done)?"""
    import rospy
    return bool(rospy.is_shutdown() or rospy.core.is_shutdown_requested())


def quiet_at_shutdown(fn):
    """Decorate a callback (subscriber, timer) that publishes."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        import rospy
        try:
            return fn(*args, **kwargs)
        except rospy.ROSException:
            if shutting_down():
                return None
            raise
    return wrapper


class StartupWait:
    """A wait that is normal at start-up (no camera_info yet): INFO once, then a throttled
    WARN only while it lasts longer than ``grace`` seconds (wall clock)."""

    def __init__(self, grace: float = 5.0):
        self.grace = grace
        self.since = None

    def log(self, text: str, *args) -> None:
        import rospy
        now = time.monotonic()
        if self.since is None:
            self.since = now
            rospy.loginfo(text + " (normal at start-up)", *args)
        elif now - self.since > self.grace:
            rospy.logwarn_throttle(5.0, text + f" for {now - self.since:.0f} s", *args)


def run_node(name: str, factory, startup_errors=(ValueError,)) -> None:
    """init_node, build the node with ``factory()``, spin.

    A start-up problem (a bad param, mapping CSV or label: the ``startup_errors``, whose
    messages name the file or key) ends the process with one fatal log line and exit
    code 2, never a traceback. Stopped while it is still starting (Ctrl-C, or roslaunch
    ending, while ``factory()`` creates its topics: rospy then refuses them with
    ``ROSException``) it exits quietly, as after a normal shutdown.
    """
    import rospy
    rospy.init_node(name)
    try:
        node = factory()
    except startup_errors as exc:
        rospy.logfatal("%s: cannot start: %s", name, exc)
        raise SystemExit(2) from None
    except rospy.ROSException:
        if shutting_down():
            return None
        raise
    rospy.spin()
    return node


def camera_front(node, name: str, p, order, heartbeat_topic: str, debug_topic: str,
                 preview_topic: str) -> None:
    """A perception node's camera side, set on ``node``: ``camera_info`` (a CameraInfoUse of
    a gate on ``p``'s camera mount, handing adopted cameras to ``node.adopt``),
    ``pub_heartbeat`` (std_msgs/Header), ``pub_debug`` (rgb8 Image), ``preview``
    (PreviewPublisher) and ``front``, the ``frame_front.FrameFront`` over ``p.image_topic``
    (``order``: its channel-order check or None; warnings to rospy.logwarn). Then
    camera_info and the images (``node.on_image``, a buffer large enough for a full frame)
    are subscribed: make the node's own publishers first."""
    import rospy
    from sensor_msgs.msg import Image
    from std_msgs.msg import Header
    from ..frame_front import FrameFront
    from ..geometry.camera_info import CameraInfoGate
    node.camera_info = CameraInfoUse(
        name, CameraInfoGate(p.camera_mount, p.camera_info_adopt_after), node.adopt)
    node.pub_heartbeat = rospy.Publisher(heartbeat_topic, Header, queue_size=5)
    node.pub_debug = rospy.Publisher(debug_topic, Image, queue_size=1)
    node.preview = PreviewPublisher(preview_topic, p.preview)
    node.front = FrameFront(name, p.image_topic, p.camera_info_topic, order, rospy.logwarn,
                            node.pub_heartbeat.publish, node.camera_info.corroborate)
    node.camera_info.subscribe(p.camera_info_topic)
    rospy.Subscriber(p.image_topic, Image, node.on_image, queue_size=1, buff_size=2 ** 24)


def camera_frame(node, msg, draw) -> None:
    """One camera image through ``node.front`` (``camera_front``'s; ``node`` is its stage);
    for a frame that went through, after its results: the preview and, only while
    ``node.pub_debug`` has subscribers, the rgb8 debug image ``draw(frame)``."""
    import rospy
    frame = node.front.frame(msg, rospy.get_time(), node)
    if frame is None:
        return
    node.preview.offer(frame.image, msg.header)
    if node.pub_debug.get_num_connections() > 0:
        from .image import numpy_to_image
        node.pub_debug.publish(numpy_to_image(draw(frame), "rgb8", header=msg.header))


class PreviewPublisher:
    """A perception node's ``preview_topic`` (preview.py): a shrunk JPEG of the frames that
    are due, published only while somebody subscribes; call ``offer`` after the frame's
    results are out."""

    def __init__(self, topic: str, params):
        import rospy
        from sensor_msgs.msg import CompressedImage
        from ..preview import PreviewThrottle
        self.p = params
        self.throttle = PreviewThrottle(params.rate)
        self.pub = rospy.Publisher(topic, CompressedImage, queue_size=1)

    def offer(self, rgb, header) -> None:
        if self.pub.get_num_connections() == 0 or not self.throttle.due(header.stamp.to_sec()):
            return
        import rospy
        from ..preview import shrink
        from .image import ImageConversionError, numpy_to_compressed
        try:
            msg = numpy_to_compressed(shrink(rgb, self.p.scale), header, self.p.quality)
        except ImageConversionError as exc:     # the view only: never the node's business
            rospy.logwarn_throttle(10.0, "%s: no preview of this frame: %s",
                                   rospy.get_name(), exc)
            return
        self.pub.publish(msg)


class RosLog:
    """The ``log`` the ROS-free node halves (control.inputs, control.status_log) write to:
    ``info(text)``, ``warn(text)``, and ``warn(text, every=period, key=kind)`` at most once
    per ``period`` seconds of this node's clock for each ``kind``."""

    def __init__(self):
        from ..throttle import KeyedThrottle
        self._throttle = KeyedThrottle
        self._throttles = {}

    def info(self, text: str) -> None:
        import rospy
        rospy.loginfo("%s", text)

    def warn(self, text: str, every=None, key=None) -> None:
        import rospy
        if every is not None:
            throttle = self._throttles.setdefault(every, self._throttle(every))
            if not throttle.due(key if key is not None else text, rospy.get_time()):
                return
        rospy.logwarn("%s", text)


def guard_timer(work, fatal) -> None:
    """Run one timer callback's ``work()``; any exception calls ``fatal()`` (which logs,
    stops and exits: a dead rospy.Timer thread would leave a live, silent node), except a
    ROSException while the node shuts down (publish to a closed topic)."""
    import rospy
    try:
        work()
    except rospy.ROSException:
        if not shutting_down():
            fatal()
    except Exception:   # noqa: BLE001 - see above
        fatal()


class ReleasablePublisher:
    """A rospy.Publisher that can let its topic go and take it back (``release``, ``take``):
    its registration at the master is dropped and restored, its connections stay open.

    Let go by ``Publisher.unregister()`` and taken back by a new Publisher, every
    subscriber's connection closes and must be made anew: rospy 1.15.9 (Debian 11) does
    not give such a connection up but retries it at 1, 2, 4 ... 32 s intervals and, holding
    it, takes no new one from the same node, so what is published after a re-take reaches
    a rospy subscriber up to 32 s late (ros_comm 1.15.15 ends the connection instead).
    Here the master's list of publishers (what a teleop or the dashboard looks at) says
    who holds the topic; a rospy subscriber keeps its connection and hears a re-take at
    once, a roscpp one drops the publisher the master stops listing and connects again
    when it is listed. Callers serialise ``release``/``take``/``publish``."""

    def __init__(self, topic: str, msg_class, queue_size: int):
        import rosgraph
        import rospy
        self.pub = rospy.Publisher(topic, msg_class, queue_size=queue_size)
        self.master = rosgraph.Master(rospy.get_name())
        self.held = True

    def publish(self, msg) -> None:
        self.pub.publish(msg)

    def release(self) -> None:
        if self.held:
            self.held = False
            self._at_master("unregister", lambda m, uri: m.unregisterPublisher(
                self.pub.resolved_name, uri))

    def take(self) -> None:
        if not self.held:
            self.held = True
            self._at_master("register", lambda m, uri: m.registerPublisher(
                self.pub.resolved_name, self.pub.type, uri))

    def _at_master(self, what: str, call) -> None:
        import rosgraph
        import rospy
        try:
            call(self.master, rospy.get_node_uri())
        except (OSError, rosgraph.MasterException) as exc:
            # as rospy's own (un)registration: warn and go on (the connections stay)
            rospy.logwarn_throttle(5.0, "%s: could not %s %s at the master: %s",
                                   rospy.get_name(), what, self.pub.resolved_name, exc)


def parking_reconfigure_server(name: str, callback):
    """dynamic_reconfigure's server of cfg/Parking.cfg calling ``callback(config, level)``,
    or None (with a warning: the params stay fixed) where dynamic_reconfigure is missing."""
    import rospy
    try:
        from dynamic_reconfigure.server import Server

        from ..cfg import ParkingConfig
    except ImportError as exc:
        rospy.logwarn("%s: dynamic_reconfigure unavailable (%s); params fixed", name, exc)
        return None
    return Server(ParkingConfig, callback)


class CameraInfoUse:
    """A perception node's camera_info: offered to its ``gate`` (CameraInfoGate), and each
    camera the gate adopts handed to ``adopt(camera)``, which returns its description for
    the log (None: unusable, the node warned). The first camera is logged at INFO
    (``first`` + description), a later one as a WARN (``again`` + description), throttled
    with the gate's problems (GateLog: one warning per kind)."""

    def __init__(self, name: str, gate, adopt, first: str = "", again: str = ""):
        from ..geometry.camera_info import GateLog
        self.name = name
        self.gate = gate
        self.adopt = adopt
        self.first, self.again = first, again
        self.log = GateLog()
        self.adopted = False

    def subscribe(self, topic: str):
        """Subscribe sensor_msgs/CameraInfo on ``topic``."""
        import rospy
        from sensor_msgs.msg import CameraInfo
        return rospy.Subscriber(topic, CameraInfo, self.on_camera_info, queue_size=1)

    def on_camera_info(self, msg) -> None:
        import rospy
        self.use(self.gate.offer(msg.K, msg.width, msg.height, rospy.get_time()))

    def corroborate(self, width: int, height: int) -> None:
        """An input of this size arrived (an image, a box): the gate may adopt by it."""
        self.use(self.gate.corroborate(width, height))

    def use(self, verdict) -> None:
        import rospy
        now = rospy.get_time()
        warning = self.log.problem(verdict, now)
        if warning:
            rospy.logwarn("%s: %s", self.name, warning)
        if not verdict.adopted:
            return
        what = self.adopt(verdict.camera)
        if what is None:
            return
        if not self.adopted:
            self.adopted = True
            rospy.loginfo("%s: %s", self.name, self.first + what)
            return
        warning = self.log.changed(self.again + what, now)
        if warning:
            rospy.logwarn("%s: %s", self.name, warning)
