"""The dashboard's web server over rospy: ``dashboard.server.make_app`` on ``host:port``
until the node shuts down; the URL it got is set as ``~url`` (port 0 picks a free one)."""
from __future__ import annotations

import asyncio
import errno

import rospy
from aiohttp import web

from ..dashboard.server import make_app

SHUTDOWN_TIMEOUT = 1.0   # [s] open pages' requests at shutdown (Ctrl-C with a page open)
STATE_RATE = 5.0         # [1/s] state pushes to a page (its plots and top-down view redraw)
LOOPBACK = ("127.0.0.1", "localhost", "::1")


async def serve(backend, host: str, port: int, fps: float) -> None:
    loopback = host in LOOPBACK
    app = make_app(backend, fps=fps, state_rate=STATE_RATE, log_error=rospy.logerr,
                   log_warn=rospy.logwarn, loopback_only=loopback)
    runner = web.AppRunner(app, access_log=None, handle_signals=False)
    await runner.setup()
    # open streams and websockets never end by themselves: at shutdown they get this long
    # (aiohttp's default, 60 s, would outlast roslaunch's SIGINT -> SIGTERM escalation)
    site = web.TCPSite(runner, host, port, reuse_address=True, shutdown_timeout=SHUTDOWN_TIMEOUT)
    try:
        await site.start()
    except OSError as exc:
        hint = ""
        if exc.errno == errno.EADDRINUSE:
            hint = (" (another program has the port: dashboard_port:=0 on parking.launch / "
                    "line_follower.launch, or port:=0 on dashboard.launch, takes any free one)")
        rospy.logfatal("dashboard: cannot listen on %s:%d: %s%s", host, port, exc, hint)
        await runner.cleanup()
        raise SystemExit(2) from None
    port = site._server.sockets[0].getsockname()[1]
    shown = host if host not in ("0.0.0.0", "::", "") else "127.0.0.1"
    url = f"http://{shown}:{port}/"
    rospy.set_param("~url", url)
    rospy.loginfo("dashboard: open %s", url)
    if not loopback:
        rospy.logwarn("dashboard: listening on %s: anyone who reaches this address can drive "
                      "the car and change the controller (ROS 1 and this page have no "
                      "authentication). Prefer the default 127.0.0.1 and an SSH tunnel: "
                      "ssh -L %d:127.0.0.1:%d <this host>", host, port, port)
    while not rospy.is_shutdown():
        await asyncio.sleep(0.2)
    await runner.shutdown()
    await runner.cleanup()
