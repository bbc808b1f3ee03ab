"""The dashboard's ROS-free parts: validation, series, overlay, and the aiohttp server's
answers to good and bad requests (a fake backend, aiohttp's test client, no ROS)."""
import asyncio
import json
import math

import numpy as np
import pytest
from aiohttp.test_utils import TestClient, TestServer

from visual_servoing_tesse.dashboard import overlay as ovl
from visual_servoing_tesse.dashboard.series import SeriesStore
from visual_servoing_tesse.dashboard.server import finite_json, make_app
from visual_servoing_tesse.dashboard.validate import (ParamSpec, RequestError, applied_value,
                                                      param_specs, validate_key,
                                                      validate_param, validate_series)
from visual_servoing_tesse.geometry.camera import PinholeCamera
from visual_servoing_tesse.geometry.homography import GroundHomography
from visual_servoing_tesse.robot import default_robot

SEG_MOUNT = default_robot().camera()      # params/robot.yaml's seg camera

SPECS = param_specs([
    {"name": "k_speed", "type": "double", "min": 0.05, "max": 5.0, "description": "gain"},
    {"name": "steps", "type": "int", "min": 1, "max": 10},
    {"name": "mode", "type": "str", "min": "", "max": ""},
])


def test_param_specs_keep_numbers_only():
    assert set(SPECS) == {"k_speed", "steps"}
    assert SPECS["k_speed"] == ParamSpec("k_speed", "double", 0.05, 5.0, "gain", "")


@pytest.mark.parametrize("body, message", [
    ({"name": "k_speed", "value": 9.0}, "outside"),
    ({"name": "k_speed", "value": -1}, "outside"),
    ({"name": "k_speed", "value": float("nan")}, "finite"),
    ({"name": "k_speed", "value": "1"}, "number"),
    ({"name": "k_speed", "value": True}, "number"),
    ({"name": "steps", "value": 2.5}, "integer"),
    ({"name": "mode", "value": 1}, "unknown"),
    ({"name": 3, "value": 1}, "string"),
    ([1, 2], "JSON object"),
])
def test_validate_param_rejects(body, message):
    with pytest.raises(RequestError, match=message):
        validate_param(SPECS, body)


def test_validate_param_accepts():
    assert validate_param(SPECS, {"name": "k_speed", "value": 1}) == ("k_speed", 1.0)
    assert validate_param(SPECS, {"name": "steps", "value": 4.0}) == ("steps", 4)


def test_validate_key_and_series():
    assert validate_key({"key": "space"}) == "space"
    for bad in ({"key": "x"}, {"key": None}, {}, "w"):
        with pytest.raises(RequestError):
            validate_key(bad)
    topics = {"/parking_error": ["x_error"]}
    assert validate_series({"topic": "/parking_error", "field": "x_error"}, topics) == \
        ("/parking_error", "x_error")
    with pytest.raises(RequestError, match="not published"):
        validate_series({"topic": "/nope", "field": "x"}, topics)
    with pytest.raises(RequestError, match="no numeric field"):
        validate_series({"topic": "/parking_error", "field": "header"}, topics)


def test_series_store_cursor_and_limit():
    store = SeriesStore(max_samples=3, max_series=2)
    assert store.ensure(("/a", "x")) and store.ensure(("/b", "y"))
    assert not store.ensure(("/c", "z"))
    for i in range(5):
        store.add(("/a", "x"), float(i), float(i * 10))
    cursor, data = store.since(0)
    assert data == {"/a/x": [[2.0, 20.0], [3.0, 30.0], [4.0, 40.0]]}
    store.add(("/b", "y"), 9.0, 1.0)
    cursor2, data = store.since(cursor)
    assert data == {"/b/y": [[9.0, 1.0]]} and cursor2 == cursor + 1


def test_overlay_draws_box_point_lane_target():
    rgb = np.zeros((120, 160, 3), np.uint8)
    out = ovl.draw_overlay(rgb, ovl.Overlay(box=(40, 50, 60, 90), ground_px=(50.0, 90.0),
                                            lane=(2.0, -100.0), target_px=(120.0, 100.0)), 60.0)
    assert rgb.max() == 0, "the input is not drawn on"
    assert tuple(out[50, 45]) == ovl.RED
    assert tuple(out[90, 50]) == ovl.CYAN
    assert tuple(out[100, 120]) == ovl.YELLOW
    assert (out == ovl.MAGENTA).all(axis=2).sum() > 20
    jpeg = ovl.encode_jpeg(out)
    assert jpeg[:2] == b"\xff\xd8"


def test_half_size_stream_draws_the_overlay_where_the_full_size_one_does():
    rgb = np.zeros((480, 720, 3), np.uint8)
    rgb[200:300, 300:340] = (255, 128, 0)          # a cone-coloured block
    ov = ovl.Overlay(box=(300, 200, 340, 300), ground_px=(320.0, 300.0), lane=(2.0, -400.0),
                     target_px=(600.0, 400.0))
    small = ovl.shrink(rgb, 0.5)
    assert small.shape == (240, 360, 3)
    assert tuple(small[125, 160]) == (255, 128, 0), "the block is still there, half size"
    half = ov.scaled(0.5)
    assert half.box == (150, 100, 170, 150)
    assert half.ground_px == (160.0, 150.0) and half.target_px == (300.0, 200.0)
    # the lane's pixels halve: a point of v = 2 u - 400 at full size lies on the scaled line
    u, v = 350.0, 2 * 350.0 - 400
    assert half.lane[0] * (u / 2) + half.lane[1] == pytest.approx(v / 2)
    out = ovl.draw_overlay(small, half, 120.0)
    assert tuple(out[100, 160]) == ovl.RED
    assert tuple(out[150, 160]) == ovl.CYAN
    assert tuple(out[200, 300]) == ovl.YELLOW
    assert (out == ovl.MAGENTA).all(axis=2).sum() > 20
    assert ovl.shrink(rgb, 1.0) is rgb


def test_ground_helpers_agree_with_the_camera():
    cam = PinholeCamera.from_fov(720, 480, math.radians(60), SEG_MOUNT)
    hom = GroundHomography(cam)
    uv = ovl.target_pixel(cam, (8.0, 1.0))
    np.testing.assert_allclose(hom.pixel_to_ground(uv), (8.0, 1.0), atol=1e-6)
    # a lane 1 m to the left, parallel to the car: the image line through two of its pixels
    p0, p1 = ovl.target_pixel(cam, (5.0, 1.0)), ovl.target_pixel(cam, (12.0, 1.0))
    m = (p1[1] - p0[1]) / (p1[0] - p0[0])
    seg = ovl.lane_on_ground(cam, hom, m, p0[1] - m * p0[0])
    np.testing.assert_allclose(np.array(seg)[:, 1], [1.0, 1.0], atol=1e-6)
    np.testing.assert_allclose(ovl.base_to_world((1.0, 2.0, math.pi / 2), (1.0, 0.0)),
                               (1.0, 3.0), atol=1e-12)


def test_finite_json():
    assert finite_json({"a": [1.0, float("nan")], "b": (float("inf"),)}) == \
        {"a": [1.0, None], "b": [None]}


class FakeBackend:
    def __init__(self):
        self.keys, self.pages, self.viewers = [], 0, 0

    def state(self, cursor, full=True):
        return {"pose": [0.0, 0.0, float("nan")], "samples": {}}, 0

    def latest_jpeg(self):
        return 1, ovl.encode_jpeg(np.zeros((8, 8, 3), np.uint8))

    def viewer_joined(self):
        self.viewers += 1

    def viewer_left(self):
        self.viewers -= 1

    def page_joined(self):
        self.pages += 1

    def page_left(self):
        self.pages -= 1

    def teleop_key(self, body):
        self.keys.append(validate_key(body))
        return {"ok": True}

    def params(self):
        return {"available": True, "params": []}

    def set_param(self, body):
        name, value = validate_param(SPECS, body)
        if name == "steps" and value > 5:       # what the controller's validator answers
            config = {"steps": 3, "refused": f"{{'steps': {value}}} refused: steps {value} "
                                              "exceeds what k_speed allows"}
        else:
            config = {name: value, "refused": ""}
        return {"name": name, "value": applied_value(name, value, config)}

    def controller(self, body):
        raise RuntimeError("boom: secret internals")

    def topics(self):
        return []

    def add_series(self, body):
        return "/".join(validate_series(body, {"/parking_error": ["x_error"]}))


JSON = {"Content-Type": "application/json"}


def run(coro):
    return asyncio.run(coro)


async def with_client(fn, warned=None):
    backend = FakeBackend()
    logged = []
    client = TestClient(TestServer(make_app(backend, log_error=logged.append,
                                            log_warn=(warned if warned is not None
                                                      else []).append)))
    await client.start_server()
    try:
        return await fn(client, backend, logged)
    finally:
        await client.close()


def test_server_good_and_bad_requests():
    async def body(client, backend, logged):
        r = await client.get("/")
        assert r.status == 200 and "dashboard" in await r.text()
        r = await client.get("/static/vendor/uPlot.iife.min.js")
        assert r.status == 200
        r = await client.get("/static/../server.py")
        assert r.status in (403, 404)
        r = await client.post("/api/teleop", data=json.dumps({"key": "w"}), headers=JSON)
        assert r.status == 200 and backend.keys == ["w"]
        r = await client.post("/api/teleop", data='{"key": "w"}')        # text/plain: a
        assert r.status == 415                                            # foreign page's form
        r = await client.post("/api/teleop", data='{"key": "w"}',
                              headers={**JSON, "Origin": "http://evil.example"})
        assert r.status == 403
        r = await client.get("/api/state", headers={"Host": "evil.example:8080"})
        assert r.status == 403                                            # DNS rebinding
        assert backend.keys == ["w"]
        for path, data in (("/api/teleop", "{bad"), ("/api/teleop", '{"key": "F5"}'),
                           ("/api/param", '{"name": "k_speed", "value": 1e9}'),
                           ("/api/series", '{"topic": "/x", "field": "y"}'),
                           ("/api/teleop", "x" * 10000)):
            r = await client.post(path, data=data, headers=JSON)
            assert 400 <= r.status < 500, (path, r.status)
            assert "error" in await r.json()
        r = await client.post("/api/param", data='{"name": "k_speed", "value": 2}',
                              headers=JSON)
        assert (await r.json()) == {"name": "k_speed", "value": 2.0}
        r = await client.post("/api/controller", data='{"action": "start"}', headers=JSON)
        assert r.status == 500
        text = await r.text()
        assert "boom" not in text and "Traceback" not in text
        assert logged and "boom" in logged[0]
        r = await client.get("/api/state")
        assert (await r.json())["pose"] == [0.0, 0.0, None]
        ws = await client.ws_connect("/ws")
        msg = await ws.receive_json(timeout=5)
        assert "pose" in msg and backend.pages == 1
        await ws.close()
        r = await client.get("/camera.mjpg")
        chunk = await r.content.read(200)
        assert chunk.startswith(b"--frame") and b"image/jpeg" in chunk
        assert backend.viewers == 1
        r.close()
    run(with_client(body))


def test_page_clock_is_sim_time_from_its_ticks_or_the_wall_clock():
    # no master needed: the ticks are handed over as its /clock subscriber would
    import time
    import rospy
    from rosgraph_msgs.msg import Clock
    from visual_servoing_tesse.ros.dashboard_clock import PageClock
    wall = PageClock(use_sim_time=False)
    wall.start()                                  # nothing to subscribe without sim time
    assert not wall.running and abs(wall.now_sec() - time.time()) < 1.0
    sim = PageClock(use_sim_time=True)
    assert sim.now() is None and sim.now_sec() is None   # no tick yet: no time to give
    sim._on_clock(Clock(clock=rospy.Time(12, 500000000)))
    assert sim.now_sec() == pytest.approx(12.5)
    sim.stop()                                    # not started: a no-op, the last tick stays
    assert sim.now_sec() == pytest.approx(12.5)


# --- hostile and malformed requests (issue 22)
def test_json_depth_counts_brackets_outside_strings_only():
    from visual_servoing_tesse.dashboard.server import json_depth
    assert json_depth('{"key": "[[[[{{{{"}') == 1
    assert json_depth('{"a": [1, {"b": "\\"[["}]}') == 3
    assert json_depth("[" * 500 + "]" * 500) == 500


def test_applied_value_is_the_value_taken_or_the_refusal_with_its_reason():
    assert applied_value("k_speed", 2.0, {"k_speed": 2.0, "refused": ""}) == 2.0
    # an earlier refusal's text stays in ``refused``: the value taken decides
    assert applied_value("k_speed", 2.0, {"k_speed": 2.0, "refused": "old"}) == 2.0
    with pytest.raises(RequestError, match="refused k_speed = 9 .kept 1.0.: max_stamp_age") \
            as err:
        applied_value("k_speed", 9.0, {"k_speed": 1.0, "refused": "max_stamp_age rule"})
    assert 400 <= err.value.status < 500
    with pytest.raises(RequestError, match="refused k_speed = 9"):
        applied_value("k_speed", 9.0, {"k_speed": 1.0})


def test_hostile_bodies_get_a_4xx_and_one_throttled_line_each():
    nested = "[" * 2000 + "]" * 2000                      # RecursionError in json: was a 500
    bodies = [
        ("/api/param", nested),
        ("/api/param", '{"name": "k_speed", "value": ' + '{"a": ' * 20 + "1" + "}" * 20 + "}"),
        ("/api/param", '{"name": "k_speed", "value": ' + "9" * 4000 + "}"),   # was a 500
        ("/api/param", '{"name": "k_speed", "value": 1.' + "0" * 4000 + "}"),
        ("/api/teleop", '{"key": ' + "-" + "1" * 4000 + "}"),
    ]
    warned = []

    async def body(client, backend, logged):
        for _ in range(5):                       # the same ones again: throttled
            for path, data in bodies:
                r = await client.post(path, data=data, headers=JSON)
                assert 400 <= r.status < 500, (path, data[:40], r.status)
                assert "error" in await r.json()
        assert logged == [], "a hostile body reached the 500 path"
        r = await client.post("/api/param", data='{"name": "k_speed", "value": 2}',
                              headers=JSON)
        assert r.status == 200, "the server still answers"
    run(with_client(body, warned))
    assert 1 <= len(warned) <= 2, warned         # one per (status, route), 25 requests
    assert all("\n" not in w and "Traceback" not in w and len(w) < 400 for w in warned)
    assert warned[0].startswith("dashboard: POST /api/param refused (400): ")


def test_a_refused_param_is_a_4xx_with_the_reason():
    async def body(client, backend, logged):
        r = await client.post("/api/param", data='{"name": "steps", "value": 7}', headers=JSON)
        assert r.status == 422
        err = (await r.json())["error"]
        assert "refused steps = 7 (kept 3)" in err and "exceeds what k_speed allows" in err
        r = await client.post("/api/param", data='{"name": "steps", "value": 4}', headers=JSON)
        assert r.status == 200 and (await r.json()) == {"name": "steps", "value": 4}
    run(with_client(body))


def test_malformed_http_is_one_throttled_line_without_a_traceback(caplog):
    warned = []

    async def body(client, backend, logged):
        for _ in range(5):
            reader, writer = await asyncio.open_connection(client.host, client.port)
            writer.write(b"POST /api/teleop HTTP/1.1\r\nHost: 127.0.0.1\r\n"
                         b"Content-Type: application/json\r\nContent-Length: abc\r\n\r\n")
            await writer.drain()
            reply = await asyncio.wait_for(reader.read(1000), 5.0)
            assert reply.split(b"\r\n")[0].endswith(b" 400 Bad Request"), reply[:80]
            writer.close()
        r = await client.get("/api/state")
        assert r.status == 200
    with caplog.at_level("DEBUG"):
        run(with_client(body, warned))
    assert len(warned) == 1, warned
    assert warned[0].startswith("dashboard: Error handling request") and "Content-Length" in \
        warned[0] and "\n" not in warned[0]
    leaked = [r for r in caplog.records if r.name.startswith("aiohttp") and r.exc_info]
    assert leaked == [], "aiohttp logged a traceback"


def test_controller_link_answers_a_refusal_with_the_controllers_reason(monkeypatch):
    """ControllerLink.set_param against a dynamic_reconfigure client that refuses as the
    controller does (the old value back, the reason in ``refused``)."""
    import threading
    pytest.importorskip("rospy")
    from visual_servoing_tesse.ros import dashboard_link

    class Client:
        def update_configuration(self, changes):
            if changes.get("k_speed", 0) > 4:
                return {"k_speed": 1.0, "steps": 2,
                        "refused": f"{changes} refused: k_speed above the envelope's rule"}
            return {"k_speed": 1.0, "steps": 2, "refused": "", **changes}

    monkeypatch.setattr(dashboard_link.rospy, "loginfo", lambda *a: None)
    link = dashboard_link.ControllerLink.__new__(dashboard_link.ControllerLink)
    link.node, link.lock, link.client, link.specs = "/parking_controller", threading.Lock(), \
        Client(), SPECS
    assert link.set_param({"name": "k_speed", "value": 2.5}) == {"name": "k_speed",
                                                                 "value": 2.5}
    with pytest.raises(RequestError, match="k_speed above the envelope's rule") as err:
        link.set_param({"name": "k_speed", "value": 4.5})
    assert err.value.status == 422
