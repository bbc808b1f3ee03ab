"""What the pytest files that talk to a real ROS master share: a free port, a command run
in a shell that sourced the workspace, and a rosmaster of their own on a free port."""
import contextlib
import os
import socket
import subprocess
import time
import xmlrpc.client

import pytest


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def sourced(setup: str, command: str) -> list:
    """``command`` run by bash after ``source setup`` (the workspace's devel/setup.bash)."""
    return ["bash", "-c", f"source {setup} && exec {command}"]


@contextlib.contextmanager
def own_rosmaster(setup: str, wait: float = 30.0):
    """A rosmaster on a free port: yields (proxy, uri, env), env pointing at it; skips the
    test when it does not come up within ``wait`` s; ends it afterwards."""
    port = free_port()
    uri = f"http://127.0.0.1:{port}/"
    env = dict(os.environ, ROS_MASTER_URI=uri, ROS_HOSTNAME="127.0.0.1")
    env.pop("ROS_IP", None)
    proc = subprocess.Popen(sourced(setup, f"rosmaster --core -p {port}"), env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    proxy = xmlrpc.client.ServerProxy(uri)
    deadline = time.time() + wait
    while True:
        try:
            proxy.getPid("/pytest")
            break
        except OSError:
            if time.time() > deadline or proc.poll() is not None:
                proc.kill()
                pytest.skip("rosmaster did not come up")
            time.sleep(0.1)
    try:
        yield proxy, uri, env
    finally:
        proc.terminate()
        try:
            proc.wait(10.0)
        except subprocess.TimeoutExpired:
            proc.kill()
