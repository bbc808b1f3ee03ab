"""The dashboard's web server (aiohttp), ROS-free: it talks to a ``backend`` object.

Routes:
  GET  /                 the page (web/index.html); /static/* its JS, CSS and uPlot
  GET  /camera.mjpg      the camera with the overlay as an MJPEG stream (multipart JPEG),
                         at most ``fps`` frames/s; the backend subscribes the camera only
                         while at least one stream is open
  GET  /ws               websocket: the state (pose, detections, drive, phase, new plot
                         samples) pushed ``state_rate`` times a second
  GET  /api/topics       plottable topics and their numeric fields
  POST /api/series       {"topic", "field"}: start plotting one more field
  GET  /api/params       the controller's reconfigurable params (bounds, current values)
  POST /api/param        {"name", "value"}: set one (validated against its bounds)
  POST /api/teleop       {"key"}: a teleop key (visual_servoing_tesse.teleop.KEYS)
  POST /api/controller   {"action": "start" | "stop"}
  GET  /api/state        the same state as the websocket, once (for scripts and tests)

Refused: a request whose Host is not a loopback name while the server listens on loopback
(DNS rebinding), a cross-origin one (Origin is not this host: another web site in the
user's browser), a POST that is not application/json (which a foreign page could send
without a CORS preflight). Bad requests get a 4xx with a one-line JSON error (a body
nested deeper than ``MAX_JSON_DEPTH`` or with a number longer than ``MAX_NUMBER_CHARS`` is
refused before it is parsed: Python's json would recurse or build a 4000-digit int); an
unexpected exception is answered with a 500 whose body names no internals. Both are
logged as one line, at most one per kind (status, route) every ``LOG_PERIOD`` seconds,
and so are the malformed HTTP requests aiohttp itself answers (never a traceback).
"""
from __future__ import annotations

import asyncio
import json
import logging
import math
import os
import time
from typing import Any, Callable, Optional, Tuple

from aiohttp import WSMsgType, web
from aiohttp.http_exceptions import HttpProcessingError

from visual_servoing_tesse.dashboard.validate import RequestError
from visual_servoing_tesse.throttle import KeyedThrottle, more_like_it

WEB_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "web")
MAX_BODY = 4096          # [bytes] every POST body is a small JSON object
MAX_JSON_DEPTH = 8       # nesting of objects/arrays in a body (the API's are flat)
MAX_NUMBER_CHARS = 40    # characters of one number literal in a body
LOG_PERIOD = 10.0        # [s] one log line per kind of bad request at most this often
MAX_LOGGED_CHARS = 200   # of a request's error text in the log (it may echo the body)


def finite_json(obj: Any) -> Any:
    """NaN and infinities -> None, all the way down (JSON has no NaN)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: finite_json(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite_json(v) for v in obj]
    return obj


def dumps(obj: Any) -> str:
    return json.dumps(finite_json(obj), allow_nan=False, separators=(",", ":"))


def error(status: int, message: str) -> web.Response:
    return web.json_response({"error": message}, status=status, dumps=dumps)


def json_depth(text: str) -> int:
    """How deep objects and arrays nest in ``text`` (brackets inside strings not counted);
    a linear scan, so a hostile body is measured without recursing into it."""
    depth = deepest = 0
    in_string = escaped = False
    for ch in text:
        if in_string:
            if escaped:
                escaped = False
            elif ch == "\\":
                escaped = True
            elif ch == '"':
                in_string = False
        elif ch == '"':
            in_string = True
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest


def _number(convert):
    def parse(literal: str):
        if len(literal) > MAX_NUMBER_CHARS:
            raise RequestError(f"a number of {len(literal)} characters in the request body "
                               f"(at most {MAX_NUMBER_CHARS})")
        return convert(literal)
    return parse


def parse_body(raw: bytes) -> Any:
    """A POST body -> its JSON value, or a RequestError (4xx) for anything else: not UTF-8,
    not JSON, nested deeper than MAX_JSON_DEPTH, a number longer than MAX_NUMBER_CHARS."""
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise RequestError("the request body is not UTF-8 JSON") from None
    if json_depth(text) > MAX_JSON_DEPTH:
        raise RequestError(f"the request body nests deeper than {MAX_JSON_DEPTH} levels")
    try:
        return json.loads(text, parse_int=_number(int), parse_float=_number(float))
    except (ValueError, RecursionError):    # JSONDecodeError is a ValueError
        raise RequestError("the request body is not JSON") from None


async def read_json(request: web.Request) -> Any:
    if request.content_length is not None and request.content_length > MAX_BODY:
        raise RequestError("request body too large", 413)
    raw = await request.content.read(MAX_BODY + 1)
    if len(raw) > MAX_BODY:
        raise RequestError("request body too large", 413)
    return parse_body(raw)


class ThrottledLog:
    """One line per kind of bad request, at most every ``period`` seconds (monotonic), with
    how many of that kind went unlogged since; never a traceback."""

    def __init__(self, log: Callable[[str], None], period: float = LOG_PERIOD,
                 clock: Callable[[], float] = time.monotonic):
        self.log, self.clock = log, clock
        self.throttle = KeyedThrottle(period)

    def __call__(self, kind, text: str) -> None:
        held = self.throttle.report(kind, self.clock())
        if held is None:
            return
        text = " ".join(text.split())       # one line whatever the request held
        if len(text) > MAX_LOGGED_CHARS:
            text = text[:MAX_LOGGED_CHARS] + "..."
        self.log(text + more_like_it(held))


class _AiohttpOneLine(logging.Filter):
    """aiohttp logs a malformed HTTP request (a bad header, a bad Content-Length) with
    its traceback: here it becomes one throttled line instead (``malformed``; anything
    else it logs goes to ``failed``, one line too)."""

    def __init__(self, malformed: ThrottledLog, failed: ThrottledLog):
        super().__init__()
        self.malformed, self.failed = malformed, failed

    def filter(self, record: logging.LogRecord) -> bool:
        if record.levelno < logging.WARNING:
            return False
        exc = record.exc_info[1] if record.exc_info else None
        what = record.getMessage()
        if exc is not None:
            what += f": {type(exc).__name__}: {exc}"
        log = self.malformed if isinstance(exc, HttpProcessingError) else self.failed
        log(("http", type(exc).__name__ if exc else record.msg), f"dashboard: {what}")
        return False


def quiet_aiohttp_errors(malformed: ThrottledLog, failed: ThrottledLog) -> None:
    """Route aiohttp's own error logs (its HTTP parser's refusals) through these."""
    for name in ("aiohttp.server", "aiohttp.web"):
        logger = logging.getLogger(name)
        for old in [f for f in logger.filters if isinstance(f, _AiohttpOneLine)]:
            logger.removeFilter(old)
        logger.addFilter(_AiohttpOneLine(malformed, failed))


LOOPBACK_NAMES = {"127.0.0.1", "localhost", "::1", "[::1]"}


def request_problem(request: web.Request, loopback_only: bool) -> Optional[Tuple[int, str]]:
    """Requests another web site could make from the user's browser, or that come through a
    name that is not this machine's loopback (DNS rebinding), are refused."""
    host = request.host or ""
    hostname = host.rsplit(":", 1)[0] if not host.startswith("[") else host.split("]")[0] + "]"
    if loopback_only and hostname not in LOOPBACK_NAMES:
        return 403, f"host {hostname!r} refused: the dashboard serves 127.0.0.1 only"
    origin = request.headers.get("Origin")
    if origin is not None and origin not in (f"http://{host}", f"https://{host}"):
        return 403, "cross-origin request refused"
    if request.method == "POST" and request.content_type != "application/json":
        return 415, "POST bodies must be Content-Type: application/json"
    return None


def make_app(backend, fps: float = 15.0, state_rate: float = 10.0,
             log_error: Optional[Callable[[str], None]] = None,
             loopback_only: bool = True,
             log_warn: Optional[Callable[[str], None]] = None,
             log_period: float = LOG_PERIOD) -> web.Application:
    """The aiohttp application around ``backend`` (see scripts/dashboard_node.py).
    ``log_error`` gets unexpected failures (500), ``log_warn`` refused requests (4xx) and
    malformed HTTP: each one line, throttled per kind."""
    failed = ThrottledLog(log_error or (lambda _msg: None), log_period)
    refused = ThrottledLog(log_warn or (lambda _msg: None), log_period)
    quiet_aiohttp_errors(refused, failed)

    @web.middleware
    async def errors(request, handler):
        problem = request_problem(request, loopback_only)
        if problem is not None:
            refused((problem[0], request.path),
                    f"dashboard: {request.method} {request.path} refused ({problem[0]}): "
                    f"{problem[1]}")
            return error(*problem)
        try:
            return await handler(request)
        except RequestError as exc:
            refused((exc.status, request.path),
                    f"dashboard: {request.method} {request.path} refused ({exc.status}): {exc}")
            return error(exc.status, str(exc))
        except web.HTTPException:
            raise
        except (asyncio.CancelledError, ConnectionResetError):
            raise
        except Exception as exc:   # never a traceback to the page
            failed((500, request.path, type(exc).__name__),
                   f"dashboard: {request.method} {request.path} failed: {exc!r}")
            return error(500, "internal error (see the dashboard node's log)")

    app = web.Application(middlewares=[errors], client_max_size=MAX_BODY)
    loop_run = asyncio.get_running_loop

    async def blocking(fn, *args):
        return await loop_run().run_in_executor(None, fn, *args)

    async def index(_request):
        return web.FileResponse(os.path.join(WEB_DIR, "index.html"),
                                headers={"Cache-Control": "no-store"})

    async def camera(request):
        resp = web.StreamResponse(headers={
            "Content-Type": "multipart/x-mixed-replace; boundary=frame",
            "Cache-Control": "no-store", "Pragma": "no-cache"})
        await resp.prepare(request)
        await blocking(backend.viewer_joined)
        period = 0.5 / fps      # look twice a frame: a new frame waits half a period at most
        last_seq = -1
        try:
            while True:
                seq, jpeg = backend.latest_jpeg()
                if jpeg is not None and seq != last_seq:
                    last_seq = seq
                    await resp.write(b"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: "
                                     + str(len(jpeg)).encode() + b"\r\n\r\n" + jpeg + b"\r\n")
                await asyncio.sleep(period)
        except (ConnectionResetError, asyncio.CancelledError):
            pass
        finally:
            await blocking(backend.viewer_left)
        return resp

    async def websocket(request):
        ws = web.WebSocketResponse(heartbeat=10.0, max_msg_size=MAX_BODY)
        await ws.prepare(request)
        await blocking(backend.page_joined)
        cursor = 0

        async def pusher():
            nonlocal cursor
            pushes = 0
            while not ws.closed:
                state, cursor = backend.state(cursor, pushes % 50 == 0)
                pushes += 1
                await ws.send_str(dumps(state))
                await asyncio.sleep(1.0 / state_rate)

        task = asyncio.ensure_future(pusher())
        try:
            async for msg in ws:      # the page sends nothing it needs answered here
                if msg.type in (WSMsgType.ERROR, WSMsgType.CLOSE):
                    break
        finally:
            task.cancel()
            await blocking(backend.page_left)
        return ws

    async def topics(_request):
        return web.json_response({"topics": await blocking(backend.topics)}, dumps=dumps)

    async def series(request):
        body = await read_json(request)
        key = await blocking(backend.add_series, body)
        return web.json_response({"series": key}, dumps=dumps)

    async def params(_request):
        return web.json_response(await blocking(backend.params), dumps=dumps)

    async def set_param(request):
        body = await read_json(request)
        return web.json_response(await blocking(backend.set_param, body), dumps=dumps)

    async def teleop(request):
        body = await read_json(request)
        return web.json_response(backend.teleop_key(body), dumps=dumps)

    async def controller(request):
        body = await read_json(request)
        return web.json_response(await blocking(backend.controller, body), dumps=dumps)

    async def state(_request):
        return web.json_response(backend.state(None, True)[0], dumps=dumps)

    app.router.add_get("/", index)
    app.router.add_static("/static/", WEB_DIR, show_index=False, follow_symlinks=False)
    app.router.add_get("/camera.mjpg", camera)
    app.router.add_get("/ws", websocket)
    app.router.add_get("/api/topics", topics)
    app.router.add_post("/api/series", series)
    app.router.add_get("/api/params", params)
    app.router.add_post("/api/param", set_param)
    app.router.add_post("/api/teleop", teleop)
    app.router.add_post("/api/controller", controller)
    app.router.add_get("/api/state", state)
    return app
