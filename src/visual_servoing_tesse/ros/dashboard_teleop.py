"""The page's teleop: keys from the page (``teleop.apply_key``, as scripts/teleop.py
steps them) -> AckermannDriveStamped on the drive topic at ``TeleopParams.rate`` from the
first key until the page releases it (q) or closes. It publishes nothing while the
controller or its drive watchdog publishes the drive topic (``set_drivers``, from the
node's once-a-second look at the master), and drops its command when one starts."""
from __future__ import annotations

import threading
from typing import Optional

import rospy
from ackermann_msgs.msg import AckermannDriveStamped

from ..dashboard.state import TeleopStatus
from ..dashboard.validate import RequestError, validate_key
from ..teleop import Command, TeleopParams, apply_key
from .msgs import drive_msg


class PageTeleop:
    def __init__(self, topic: str, params: TeleopParams, clock, stop: threading.Event):
        self.p = params
        self.clock = clock            # dashboard_clock.PageClock: the commands' stamps
        self.stop = stop
        self.lock = threading.Lock()
        self.cmd = Command()
        self.active = False
        self.driver: Optional[str] = None     # the controller, while it drives
        self.holder: Optional[str] = None     # the drive watchdog, while it holds the topic
        self.pub = rospy.Publisher(topic, AckermannDriveStamped, queue_size=10)
        threading.Thread(target=self._loop, daemon=True, name="teleop").start()

    def set_drivers(self, driver: Optional[str], holder: Optional[str]) -> None:
        """Who publishes the drive topic now; a controller that starts takes over."""
        with self.lock:
            if driver is not None and self.driver is None:
                self.active, self.cmd = False, Command()
            self.driver, self.holder = driver, holder

    def reset(self) -> None:
        """Inactive, a zero command (the controller is started)."""
        with self.lock:
            self.active, self.cmd = False, Command()

    def key(self, body) -> dict:
        key = validate_key(body)
        with self.lock:
            if self.driver is not None:
                raise RequestError(f"{self.driver} drives: teleop paused (stop the controller)",
                                   409)
            if key != "q":
                self.cmd, _ = apply_key(self.cmd, key, self.p)
                self.active = True
                return {"speed": self.cmd.speed, "steer": self.cmd.steer, "active": True}
        self.release()
        return {"speed": 0.0, "steer": 0.0, "active": False}

    def release(self) -> None:
        """Inactive, and one zero command unless the controller drives."""
        with self.lock:
            self.active, self.cmd = False, Command()
            driver = self.driver
        if driver is None:
            self.publish(Command())

    def status(self) -> TeleopStatus:
        with self.lock:
            return TeleopStatus(self.active, self.cmd.speed, self.cmd.steer, self.driver)

    def publish(self, cmd: Command) -> None:
        msg = drive_msg(cmd.speed, cmd.steer, "base_link_gt",
                        self.clock.now() or rospy.Time())      # zero: no clock yet
        try:
            self.pub.publish(msg)
        except rospy.ROSException:
            pass      # shutting down

    def _loop(self) -> None:
        period = 1.0 / self.p.rate
        while not self.stop.wait(period):
            with self.lock:
                go = self.active and self.driver is None and self.holder is None
                cmd = self.cmd
            if go:
                self.publish(cmd)
