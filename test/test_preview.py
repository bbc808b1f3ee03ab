"""The perception nodes' preview (preview.py, ros.node.PreviewPublisher) and the
CompressedImage conversions of ros/image.py."""
import types

import numpy as np
import pytest

from visual_servoing_tesse.ros import node as ros_node
from visual_servoing_tesse.config import ConfigError, from_mapping
from visual_servoing_tesse.preview import PreviewParams, PreviewThrottle, shrink
from visual_servoing_tesse.ros.image import (JPEG_FORMAT, ImageConversionError,
                                             compressed_to_numpy, numpy_to_compressed)


def blocks():
    rgb = np.zeros((480, 720, 3), np.uint8)
    rgb[:, :] = (120, 60, 160)                 # the seg camera's road purple
    rgb[200:320, 300:380] = (194, 253, 94)     # the cone's label color
    rgb[400:, :] = (222, 210, 168)             # the hood
    return rgb


def fake_msg(**kw):
    return types.SimpleNamespace(**{"header": None, "format": "", "data": b"", **kw})


def test_jpeg_round_trip_keeps_colors_and_channel_order():
    rgb = blocks()
    msg = numpy_to_compressed(rgb, header="h", quality=90, msg=fake_msg())
    assert msg.format == JPEG_FORMAT and msg.header == "h"
    assert msg.data[:2] == b"\xff\xd8" and len(msg.data) < rgb.nbytes / 20
    back = compressed_to_numpy(msg)
    assert back.shape == rgb.shape and back.dtype == np.uint8
    # inside the blocks, away from the JPEG's 8x8 edges: the colors, in RGB order
    assert np.abs(back[250, 340].astype(int) - (194, 253, 94)).max() <= 8
    assert np.abs(back[100, 100].astype(int) - (120, 60, 160)).max() <= 8
    assert np.abs(back[450, 600].astype(int) - (222, 210, 168)).max() <= 8


def test_a_bgr_coded_jpeg_from_image_transport_decodes_to_rgb():
    import cv2
    rgb = blocks()
    ok, buf = cv2.imencode(".jpg", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
    assert ok
    back = compressed_to_numpy(fake_msg(format="bgr8; jpeg compressed bgr8", data=buf.tobytes()))
    assert np.abs(back[250, 340].astype(int) - (194, 253, 94)).max() <= 8
    plain = compressed_to_numpy(fake_msg(format="jpeg", data=buf.tobytes()))
    assert np.array_equal(plain, back)


@pytest.mark.parametrize("fmt,data,needle", [
    ("rgb8; jpeg compressed bgr8", b"", "does not decode"),
    ("rgb8; jpeg compressed bgr8", b"\xff\xd8 not really a jpeg", "does not decode"),
    ("theora", b"\x00" * 10, "unsupported CompressedImage format"),
])
def test_bad_compressed_images_raise_a_clear_error(fmt, data, needle):
    with pytest.raises(ImageConversionError, match=needle):
        compressed_to_numpy(fake_msg(format=fmt, data=data))


def test_only_rgb_uint8_arrays_are_encoded():
    for bad in (np.zeros((4, 4), np.uint8), np.zeros((4, 4, 3), np.float32),
                np.zeros((0, 4, 3), np.uint8), np.zeros((4, 4, 4), np.uint8)):
        with pytest.raises(ImageConversionError):
            numpy_to_compressed(bad, msg=fake_msg())


def test_shrink_halves_with_area_averaging():
    rgb = np.zeros((480, 720, 3), np.uint8)
    rgb[:, ::2] = 200                          # 1 px stripes average to grey, not vanish
    small = shrink(rgb, 0.5)
    assert small.shape == (240, 360, 3)
    assert np.all(small == 100)
    assert shrink(rgb, 1.0) is rgb


def test_throttle_keeps_the_rate_by_stamp_and_restarts_after_a_jump_back():
    th = PreviewThrottle(10.0)
    stamps = [i * 0.05 for i in range(40)]    # a 20 Hz camera, 2 s
    due = [t for t in stamps if th.due(t)]
    assert len(due) == 20                      # every other frame: 10 a second
    assert all(abs(b - a - 0.1) < 1e-6 for a, b in zip(due, due[1:]))
    assert th.due(0.0), "a restarted simulator's first frame is due"
    assert not th.due(0.05)
    assert th.due(0.1)
    th = PreviewThrottle(15.0)                 # 15 a second on average from a 20 Hz camera
    due = [t for t in stamps if th.due(t)]
    assert 29 <= len(due) <= 31
    th = PreviewThrottle(30.0)                 # faster than the camera: every frame, once
    assert all(th.due(t) for t in stamps) and not th.due(stamps[-1])
    th = PreviewThrottle(10.0)
    assert th.due(5.0) and th.due(9.0), "after a gap the next frame is due at once"
    assert not th.due(9.05)


def test_preview_params_are_bounded():
    assert from_mapping(PreviewParams, {}) == PreviewParams()
    for bad in ({"rate": 0.0}, {"scale": 1.5}, {"quality": 5}, {"fps": 10}):
        with pytest.raises(ConfigError):
            from_mapping(PreviewParams, bad)


class FakePub:
    def __init__(self, connections):
        self.connections, self.sent = connections, []

    def get_num_connections(self):
        return self.connections

    def publish(self, msg):
        self.sent.append(msg)


def publisher(connections):
    pp = ros_node.PreviewPublisher.__new__(ros_node.PreviewPublisher)
    pp.p = PreviewParams()
    pp.throttle = PreviewThrottle(pp.p.rate)
    pp.pub = FakePub(connections)
    return pp


def header(t):
    return types.SimpleNamespace(stamp=types.SimpleNamespace(to_sec=lambda: t))


def test_no_subscriber_no_preview_work():
    pp = publisher(0)
    called = []
    pp.throttle = types.SimpleNamespace(due=lambda t: called.append(t) or True)
    for i in range(10):
        pp.offer(blocks(), header(i * 0.05))
    assert pp.pub.sent == [] and called == [], "not even the throttle is asked"


def test_a_subscriber_gets_half_size_jpegs_at_the_preview_rate():
    pytest.importorskip("sensor_msgs.msg")
    pp = publisher(1)
    for i in range(20):                        # 1 s of a 20 Hz camera
        pp.offer(blocks(), header(i * 0.05))
    assert len(pp.pub.sent) == 10
    img = compressed_to_numpy(pp.pub.sent[0])
    assert img.shape == (240, 360, 3)
    assert np.abs(img[125, 170].astype(int) - (194, 253, 94)).max() <= 10


def test_a_frame_that_cannot_be_encoded_is_skipped_with_a_warning(monkeypatch):
    rospy = pytest.importorskip("rospy")
    warned = []
    monkeypatch.setattr(rospy, "logwarn_throttle", lambda *a: warned.append(a))
    pp = publisher(1)
    pp.offer(np.zeros((8, 8, 4), np.uint8), header(0.0))      # not RGB: no JPEG
    assert pp.pub.sent == [] and len(warned) == 1
    pp.offer(blocks(), header(0.2))
    assert len(pp.pub.sent) == 1, "the next good frame goes out"

