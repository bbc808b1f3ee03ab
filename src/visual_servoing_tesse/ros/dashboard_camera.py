"""The page's camera stream: while a stream is open, the preview of the mode's perception
node (a CompressedImage, already shrunk: preview.py) while somebody publishes it, else the
raw camera topic (shrunk here to ``scale``); the latest frame drawn on
(``dashboard.overlay.draw_frame``) and JPEG-encoded at most ``fps`` a second, only when a
new one arrived. camera_info goes through the perception nodes' gate (``CameraInfoGate``
via ``node.CameraInfoUse``): the overlay's target, horizon and the lane line on the ground
use the camera it adopts.

Priority: ``lower_priority`` puts a thread (and those it starts) at a nice value; the
camera path (the receive thread of the image connection, and the encoder) runs in Linux's
SCHED_IDLE class when ``idle``, so a waking perception node preempts it at once."""
from __future__ import annotations

import os
import threading
import time
from typing import Optional

import rospy
from sensor_msgs.msg import CompressedImage, Image

from ..dashboard import overlay as ovl
from ..geometry.camera_info import CameraInfoGate
from ..geometry.homography import GroundHomography
from .image import ImageConversionError, compressed_to_numpy, image_to_numpy
from .node import CameraInfoUse


def lower_priority(nice: int) -> None:
    """This thread, and the threads it starts from now on, at ``nice`` (Linux: the nice
    value is per thread): the page's work yields the CPU to perception and control."""
    if nice <= 0:
        return
    try:
        os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), nice)
    except (AttributeError, OSError) as exc:
        rospy.logwarn("dashboard: cannot lower the priority of the page's work: %s", exc)


def idle_priority() -> bool:
    """This thread in SCHED_IDLE: it runs only on CPU time nothing else wants (a nice
    value only weighs the share). False where that is not available."""
    try:
        os.sched_setscheduler(threading.get_native_id(), os.SCHED_IDLE, os.sched_param(0))
        return True
    except (AttributeError, OSError):
        return False


class CameraStream:
    """``cfg``: ``dashboard.params.DashboardConfig``; ``scene``: ``dashboard.state.Scene``
    (its snapshot is drawn; the adopted camera goes to it)."""

    def __init__(self, cfg, scene, master, stop: threading.Event):
        p = cfg.p
        self.scene, self.master, self.stop = scene, master, stop
        self.fps, self.quality, self.scale, self.nice = p.fps, p.jpeg_quality, p.scale, p.nice
        self.idle = p.camera_idle and p.nice > 0
        self.raw_topic = cfg.image_topic
        self.preview_topic = rospy.resolve_name(cfg.preview_topic)
        self.info_topic = cfg.camera_info_topic
        self.info = CameraInfoUse(
            "dashboard", CameraInfoGate(cfg.mount, p.camera_info_adopt_after), self.adopt,
            first="overlay for the camera ", again="overlay for the camera ")
        self.lock = threading.Lock()
        self.viewers = 0
        self.preview_up: Optional[bool] = None   # is it published (the master, once a second)
        self.source: Optional[str] = None        # the topic self.sub takes
        self.sub = None
        self.msg = None                          # the latest frame, and its number
        self.seq = 0
        self.jpeg = (0, None)
        self.receiver = threading.local()        # .idle: this receive thread is SCHED_IDLE
        threading.Thread(target=self._encode_loop, daemon=True, name="jpeg").start()

    def adopt(self, cam) -> Optional[str]:
        """A camera the gate adopted: its ground map for the overlay; its description."""
        try:
            self.scene.set_homography(GroundHomography(cam))
        except ValueError as exc:
            rospy.logwarn_throttle(10.0, "dashboard: unusable camera_info: %s", exc)
            return None
        return f"{cam.width}x{cam.height}"

    def subscribe_info(self):
        """camera_info's subscriber (the page's topics hold it)."""
        return self.info.subscribe(self.info_topic)

    # --- who watches, and what to subscribe
    def viewer_joined(self) -> None:
        with self.lock:
            self.viewers += 1
            known = self.preview_up is not None
        if not known:
            self.check_preview()
        self.update_source()

    def viewer_left(self) -> None:
        with self.lock:
            self.viewers = max(0, self.viewers - 1)
        self.update_source()

    def check_preview(self, pubs=None) -> None:
        """Is the preview published (``pubs``: the master's publishers)?"""
        try:
            pubs = self.master.getSystemState()[0] if pubs is None else pubs
        except Exception:
            return
        up = any(topic == self.preview_topic and nodes for topic, nodes in pubs)
        with self.lock:
            self.preview_up = up

    def update_source(self) -> None:
        """Subscribe what a stream needs (nothing without one): the preview while it is
        published, else the raw camera; switch when that changes."""
        with self.lock:
            want = None if self.viewers == 0 else (
                self.preview_topic if self.preview_up else self.raw_topic)
            if want == self.source:
                return
            old, self.sub, self.source = self.sub, None, want
            self.msg = None
            if want is not None:
                cls, buff = ((CompressedImage, 2 ** 20) if want == self.preview_topic
                             else (Image, 2 ** 24))
                self.sub = rospy.Subscriber(want, cls, self._on_image, queue_size=1,
                                            buff_size=buff)
        if old is not None:
            old.unregister()
        if want is not None:
            rospy.loginfo("dashboard: camera stream from %s", want)

    def _on_image(self, msg) -> None:
        if self.idle and not getattr(self.receiver, "idle", False):
            # rospy's receive thread of this connection: idle class from its first frame
            self.receiver.idle = idle_priority()
        with self.lock:
            self.msg = msg
            self.seq += 1

    # --- frames
    def latest_jpeg(self):
        return self.jpeg

    def _encode_loop(self) -> None:
        lower_priority(self.nice)
        if self.idle and not idle_priority():
            rospy.logwarn("dashboard: no SCHED_IDLE here: the camera stream runs at nice %d",
                          self.nice)
        period = 1.0 / self.fps
        done = 0
        while not self.stop.is_set():
            t0 = time.time()
            with self.lock:
                msg, seq, viewers = self.msg, self.seq, self.viewers
            if viewers and msg is not None and seq != done:
                done = seq
                try:
                    self.jpeg = (seq, self.render(msg))
                    self.scene.frame_sent(time.time())
                except ImageConversionError as exc:
                    rospy.logwarn_throttle(5.0, "dashboard: cannot show the camera image: %s",
                                           exc)
                except Exception as exc:     # a bad frame never stops the stream
                    rospy.logwarn_throttle(5.0, "dashboard: frame failed: %r", exc)
            self.stop.wait(max(0.005, period - (time.time() - t0)))

    def render(self, msg) -> bytes:
        """One frame as JPEG, the overlay drawn on it."""
        now = time.time()
        snap = self.scene.snapshot(now)
        camera = None if snap.homography is None else snap.homography.camera
        if isinstance(msg, CompressedImage):     # a perception node's preview: shrunk there
            rgb = compressed_to_numpy(msg)
            size = ((camera.width, camera.height) if camera is not None
                    else (rgb.shape[1], rgb.shape[0]))
        else:
            full = image_to_numpy(msg, desired="rgb8")
            size = (full.shape[1], full.shape[0])
            self.info.corroborate(*size)
            rgb = ovl.shrink(full, self.scale)
        drawn = ovl.draw_frame(rgb, size, msg.header.stamp.to_sec(), now, snap)
        return ovl.encode_jpeg(drawn, self.quality)
