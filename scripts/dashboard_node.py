#!/usr/bin/env python3
"""dashboard: the lab in a browser, http://127.0.0.1:8080 (dashboard.launch, or
dashboard:=true on parking.launch / line_follower.launch). The ROS side of the page:
params read once (``dashboard.params``); with no page open only the controller's latched
phase subscribed (not even /clock: ros/dashboard_clock.py), from the first page until
``LINGER`` after the last the small topics, into the state model (``dashboard.state``).
The parts: ros/dashboard_camera, _scene, _plots, _teleop, _link, _web. docs/dashboard.md.
"""
from __future__ import annotations
import unsourced_hint  # noqa: F401  (a one-line hint, not a traceback, when run unsourced)

import asyncio
import os
import threading
import time

import cv2
import rosgraph
import rospkg
import rospy
from std_msgs.msg import String

from visual_servoing_tesse.config import load_yaml
from visual_servoing_tesse.dashboard.params import DashboardConfig, read_dashboard
from visual_servoing_tesse.dashboard.state import PageStatus, Scene, state_json
from visual_servoing_tesse.dashboard.validate import validate_action
from visual_servoing_tesse.ros.dashboard_camera import CameraStream, lower_priority
from visual_servoing_tesse.ros.dashboard_clock import PageClock
from visual_servoing_tesse.ros.dashboard_link import ControllerLink
from visual_servoing_tesse.ros.dashboard_plots import Plots
from visual_servoing_tesse.ros.dashboard_scene import subscribe_scene
from visual_servoing_tesse.ros.dashboard_teleop import PageTeleop
from visual_servoing_tesse.ros.dashboard_web import serve
from visual_servoing_tesse.teleop import DRIVE_WATCHDOG, Command, yielding_to
from visual_servoing_tesse.topics import SHARED_KEYS, load_topics

LINGER = 5.0       # [s] topics stay subscribed after the last page closes (a reload keeps them)


def read_params() -> DashboardConfig:
    """The private namespace, typed; what a run without dashboard.launch lacks (the topic
    names, robot.yaml) from the package's params/ (rospkg)."""
    private = dict(rospy.get_param("~", {}))
    private.pop("url", None)          # this node's output (a respawned node finds it)
    params_dir = os.path.join(rospkg.RosPack().get_path("visual_servoing_tesse"), "params")
    topics = load_topics(params_dir, **{k: str(v) for k, v in private.items()
                                        if k in SHARED_KEYS})
    if "robot" not in private:
        private["robot"] = load_yaml(os.path.join(params_dir, "robot.yaml"))
    return read_dashboard(private, topics, where=rospy.get_name() + "/")


class Dashboard:
    """The backend of ``server.make_app``: ROS in, plain data out."""

    def __init__(self, cfg: DashboardConfig):
        self.cfg, t, p = cfg, cfg.topics, cfg.p
        self.lock = threading.Lock()
        self.pages = 0
        self.subs = []                   # the page's topics, while a page is open
        self.active_until = None         # linger deadline after the last page
        self.driver = None               # the controller, while it drives
        self.present = None              # the controller node, driving or paused
        self.stop = threading.Event()
        self.scene = Scene(cfg.box_window)
        self.master = rosgraph.Master(rospy.get_name())
        self.clock = PageClock(rospy.get_param("/use_sim_time", False))
        self.drive_topic = rospy.resolve_name(t.drive_topic)
        # the controller drives through the drive watchdog (launch/parking_controller.launch)
        self.command_topic = rospy.resolve_name(t.controller_drive_topic)
        self.phase_topic = rospy.resolve_name(t.phase_topic)
        self.plots = Plots(self.master, self.clock, t)
        self.camera = CameraStream(cfg, self.scene, self.master, self.stop)
        self.teleop = PageTeleop(t.drive_topic, cfg.teleop, self.clock, self.stop)
        # made here, before main lowers this thread's priority: the link's launcher thread
        # (which forks the controller's roslaunch) keeps the normal one
        self.link = ControllerLink(p.controller_node, p.controller_mode, p.controller_speed,
                                   rospkg.get_log_dir())
        # server.make_app's calls that one part answers alone
        self.viewer_joined, self.viewer_left = self.camera.viewer_joined, self.camera.viewer_left
        self.latest_jpeg = self.camera.latest_jpeg
        self.topics, self.add_series = self.plots.topics, self.plots.add
        self.params, self.set_param = self.link.params, self.link.set_param
        self.teleop_key = self.teleop.key
        rospy.Subscriber(t.phase_topic, String, lambda m: self.scene.set_phase(m.data),
                         queue_size=5)
        threading.Thread(target=self.watch, daemon=True, name="watch").start()

    # ------------------------------------------------------------------ pages
    def page_joined(self):
        with self.lock:
            self.pages += 1
            self.active_until = None
            start = not self.subs
        if start:
            self.subscribe()

    def page_left(self):
        with self.lock:
            self.pages = max(0, self.pages - 1)
            last = self.pages == 0
            if last:
                self.active_until = time.time() + LINGER
        if last and self.teleop.status().active:
            self.teleop.release()

    def subscribe(self):
        self.clock.start()
        subs = subscribe_scene(self.cfg.topics, self.scene, self.camera)
        with self.lock:
            self.subs = subs
        self.plots.start()

    def unsubscribe(self):
        with self.lock:
            subs, self.subs = self.subs, []
        for s in subs:
            s.unregister()
        self.plots.stop()
        self.clock.stop()

    # ------------------------------------------------------------------ state
    def state(self, cursor, full=True):
        now = time.time()
        with self.lock:
            pages, driver, present = self.pages, self.driver, self.present
        status = PageStatus(now, self.clock.now_sec(), pages, self.camera.viewers,
                            self.link.status(driver, present), self.teleop.status())
        cur, samples = self.plots.series.since(cursor or 0)
        out = state_json(self.scene.snapshot(now), status, now, full, car=self.cfg.car,
                         default_series=[f"{a}/{b}" for a, b in self.plots.default_series],
                         samples=samples if cursor is not None else {})
        return out, cur

    # ------------------------------------------------------------------ controller
    def watch(self):
        """Once a second: who drives, the camera's source, the reconfigure client, the
        linger deadline."""
        node = [self.cfg.p.controller_node]
        while not self.stop.wait(1.0):
            try:
                pubs = self.master.getSystemState()[0]
                self.camera.check_preview(pubs)
                driver = yielding_to(pubs, self.command_topic, node) or \
                    yielding_to(pubs, self.drive_topic, node)
                holder = yielding_to(pubs, self.drive_topic, [DRIVE_WATCHDOG])
                # up, driving or paused: it publishes its latched phase either way
                present = yielding_to(pubs, self.phase_topic, node)
            except Exception:
                continue
            self.camera.update_source()
            self.teleop.set_drivers(driver, holder)
            with self.lock:
                self.driver, self.present = driver, present
                expired = self.active_until is not None and time.time() > self.active_until
                if expired:
                    self.active_until = None
                idle = expired and self.pages == 0
            if idle:
                self.unsubscribe()
            self.link.update(present)

    def controller(self, body):
        action = validate_action(body, ("start", "stop"))
        with self.lock:
            driver, present = self.driver, self.present
        if action == "start":
            self.teleop.reset()
            return self.link.start(driver, present)
        out = self.link.stop(driver, present)
        self.teleop.publish(Command())      # TESSE keeps the last command: end with a zero
        return out

    def shutdown(self):
        self.stop.set()
        self.link.shutdown()


def main():
    # no /clock until a page opens (PageClock says why); rospy's time is then the wall clock
    rospy.init_node("dashboard", disable_rostime=True)
    # one thread for OpenCV's resize/convert/encode: a parallel one would take both cores of
    # a small machine at once, each frame, from perception
    cv2.setNumThreads(1)
    try:
        dash = Dashboard(read_params())
    except (ValueError, TypeError, KeyError) as exc:
        rospy.logfatal("dashboard: cannot start: %s", exc)
        raise SystemExit(2) from None
    rospy.on_shutdown(dash.shutdown)
    p = dash.cfg.p
    lower_priority(p.nice)      # the web server and the threads it starts
    try:
        asyncio.run(serve(dash, p.host, p.port, p.fps))
    finally:
        dash.shutdown()


if __name__ == "__main__":
    main()
