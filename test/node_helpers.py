"""What the rostest nodes and harnesses share: one poll-until, one message collector."""
import threading
import time


def wait_until(pred, timeout, what=None, step=0.05, sim=False):
    """Poll ``pred`` every ``step`` s until it returns something true, and return that.
    ``timeout`` is wall seconds, or with ``sim`` this node's ROS clock (sim time: a busy
    machine slows the wait but does not change its verdict). On a timeout: with ``what``
    an AssertionError naming it, else ``pred()``'s last value. Stops early at shutdown."""
    import rospy
    now = rospy.get_time if sim else time.time
    sleep = rospy.sleep if sim else time.sleep
    deadline = now() + timeout
    while not rospy.is_shutdown() and now() < deadline:
        value = pred()
        if value:
            return value
        sleep(step)
    if what is not None:
        raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
    return pred()


class Collector:
    """Messages kept by name: ``callback(name)`` is a subscriber callback that appends to
    ``name``'s list; ``last``, ``count`` and ``all`` read it (thread-safe)."""

    def __init__(self):
        self.lock = threading.Lock()
        self.msgs = {}

    def callback(self, name):
        def cb(msg):
            with self.lock:
                self.msgs.setdefault(name, []).append(msg)
        return cb

    def last(self, name):
        with self.lock:
            got = self.msgs.get(name, [])
            return got[-1] if got else None

    def count(self, name) -> int:
        with self.lock:
            return len(self.msgs.get(name, []))

    def all(self, name) -> list:
        with self.lock:
            return list(self.msgs.get(name, []))
