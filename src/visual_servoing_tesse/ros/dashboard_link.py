"""The dashboard's link to the controller, over ROS only (the controller's files are not
touched): its dynamic_reconfigure server (bounds, values, setting one), and starting and
stopping it. The one ROS-side module of ``dashboard/`` (rospy is imported here).

Start runs ``roslaunch visual_servoing_tesse parking_controller.launch mode:=<mode>`` as a
child process in its own session, forked from a launcher thread made at construction (the
nice value is per thread on Linux and inherited by a child: the dashboard lowers its own
priority after building this, the controller keeps the normal one). Output goes to
``<ROS log dir>/dashboard_controller.log``. Stop ends that child (SIGINT to its process
group, then SIGTERM, SIGKILL); a controller something else launched (parking.launch, which
respawns it) is paused instead, through its dynamic_reconfigure ``enabled`` (false: the car
stopped, the drive topic released), and Start resumes a paused one.
"""
from __future__ import annotations

import os
import queue
import signal
import subprocess
import threading
from typing import Optional

import rospy

from visual_servoing_tesse.dashboard.state import ControllerStatus
from visual_servoing_tesse.dashboard.validate import (RequestError, applied_value, param_specs,
                                                      validate_param)


class ControllerLink:
    def __init__(self, node: str, mode: str, speed: float, log_dir: str):
        self.node, self.mode, self.speed, self.log_dir = node, mode, speed, log_dir
        self.lock = threading.Lock()
        self.client = None               # dynamic_reconfigure client while the node runs
        self.specs = {}
        self.child: Optional[subprocess.Popen] = None
        self.requests: queue.Queue = queue.Queue()
        self.stopping = threading.Event()
        threading.Thread(target=self._launcher, daemon=True, name="launcher").start()

    # --- dynamic_reconfigure
    def update(self, present: Optional[str]) -> None:
        """Called once a second with the controller node when it is up (driving or paused):
        connect to or drop its reconfigure server."""
        if present is not None and self.client is None:
            self._connect()
        elif present is None and self.client is not None:
            self._drop()

    def has_params(self) -> bool:
        return self.client is not None

    def status(self, driver: Optional[str], present: Optional[str]) -> ControllerStatus:
        """For the page: ``driver`` drives, ``present`` (the node) is up."""
        return ControllerStatus(running=driver is not None, node=self.node,
                                paused=driver is None and present is not None,
                                started_here=self.child_running(), mode=self.mode,
                                params=self.has_params())

    def _connect(self) -> None:
        try:
            from dynamic_reconfigure.client import Client
            client = Client(self.node, timeout=2.0)
            specs = param_specs(client.get_parameter_descriptions())
            groups = {}

            def walk(group):
                for p in group.get("parameters", []):
                    groups[p["name"]] = group.get("name", "")
                for sub in group.get("groups", {}).values():
                    walk(sub)
            walk(client.get_group_descriptions())
        except Exception as exc:     # not (yet) up: try again next second
            rospy.logdebug("dashboard: no dynamic_reconfigure on %s yet: %r", self.node, exc)
            return
        specs = {n: s.__class__(s.name, s.type, s.lo, s.hi, s.doc, groups.get(n, ""))
                 for n, s in specs.items()}
        with self.lock:
            self.client, self.specs = client, specs

    def _drop(self) -> None:
        with self.lock:
            client, self.client, self.specs = self.client, None, {}
        try:
            client.close()
        except Exception:
            pass

    def params(self) -> dict:
        with self.lock:
            client, specs = self.client, dict(self.specs)
        if client is None:
            return {"available": False, "params": []}
        try:
            values = client.get_configuration(timeout=2.0) or {}
        except Exception:
            values = {}
        return {"available": True, "params": [
            {"name": s.name, "type": s.type, "min": s.lo, "max": s.hi, "doc": s.doc,
             "group": s.group, "value": values.get(s.name)} for s in specs.values()]}

    def set_param(self, body) -> dict:
        with self.lock:
            client, specs = self.client, dict(self.specs)
        if client is None:
            raise RequestError("the controller is not running", 409)
        name, value = validate_param(specs, body)
        try:
            new = client.update_configuration({name: value})
        except Exception as exc:
            raise RequestError(f"the controller did not take {name}: {exc}", 502) from None
        taken = applied_value(name, value, new or {})     # refused: 422 with the reason
        rospy.loginfo("dashboard: set %s %s = %s", self.node, name, taken)
        return {"name": name, "value": taken}

    # --- start / stop
    def child_running(self) -> bool:
        child = self.child
        return child is not None and child.poll() is None

    def start(self, driver: Optional[str], present: Optional[str] = None) -> dict:
        if driver is not None:
            raise RequestError("the controller is already running", 409)
        if present is not None:
            self._set_enabled(True)
            rospy.loginfo("dashboard: resumed the controller %s", self.node)
            return {"action": "resume"}
        if self.child_running():
            raise RequestError("the controller is already running", 409)
        args = ["roslaunch", "visual_servoing_tesse", "parking_controller.launch",
                f"mode:={self.mode}"]
        if self.mode == "line_follow":
            args.append(f"speed:={self.speed}")
        os.makedirs(self.log_dir, exist_ok=True)
        log = open(os.path.join(self.log_dir, "dashboard_controller.log"), "ab")
        reply: queue.Queue = queue.Queue()
        self.requests.put((args, log, reply))
        try:
            child = reply.get(timeout=30.0)
        finally:
            log.close()
        if isinstance(child, Exception):
            raise RequestError(f"cannot start roslaunch: {child}", 500)
        self.child = child
        rospy.loginfo("dashboard: started the controller (%s, pid %d)", " ".join(args), child.pid)
        return {"action": "start", "pid": child.pid}

    def stop(self, driver: Optional[str], present: Optional[str] = None) -> dict:
        if self.child_running():
            self.end_child()
        elif driver is not None:
            # Started by someone else (parking.launch respawns it): pause, don't kill.
            self._set_enabled(False)
            rospy.loginfo("dashboard: paused the controller %s", self.node)
            return {"action": "pause"}
        else:
            raise RequestError("the controller is not running", 409)
        rospy.loginfo("dashboard: stopped the controller")
        return {"action": "stop"}

    def _set_enabled(self, enabled: bool) -> None:
        with self.lock:
            client = self.client
        if client is None:
            raise RequestError("the controller's dynamic_reconfigure is not up yet: retry", 503)
        try:
            client.update_configuration({"enabled": enabled})
        except Exception as exc:
            raise RequestError(f"the controller did not take enabled={enabled}: {exc}",
                               502) from None

    def _launcher(self) -> None:
        while not self.stopping.is_set():
            try:
                args, log, reply = self.requests.get(timeout=0.5)
            except queue.Empty:
                continue
            try:
                reply.put(subprocess.Popen(args, stdout=log, stderr=subprocess.STDOUT,
                                           stdin=subprocess.DEVNULL, start_new_session=True))
            except OSError as exc:
                reply.put(exc)

    def end_child(self) -> None:
        child = self.child
        if child is None or child.poll() is not None:
            return
        for sig, wait in ((signal.SIGINT, 15.0), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
            try:
                os.killpg(child.pid, sig)
            except ProcessLookupError:
                break
            try:
                child.wait(wait)
                break
            except subprocess.TimeoutExpired:
                continue

    def shutdown(self) -> None:
        self.stopping.set()
        self.end_child()
