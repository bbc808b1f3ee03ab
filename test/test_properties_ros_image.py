"""Property tests (hypothesis) for the image boundary: any size, encoding, padding, garbage."""
import io
import types

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from visual_servoing_tesse.ros.image import (ENCODINGS, ImageConversionError, image_problem,
                                             image_to_numpy, numpy_to_image,
                                             serialized_image_problem)


def msg_of(**kw):
    return types.SimpleNamespace(header=None, is_bigendian=0, **kw)


@settings(max_examples=150, deadline=None)
@given(h=st.integers(1, 40), w=st.integers(1, 40), pad=st.integers(0, 9),
       enc=st.sampled_from(sorted(ENCODINGS)), seed=st.integers(0, 2 ** 32 - 1))
def test_round_trip_any_size_encoding_and_padding(h, w, pad, enc, seed):
    ch = ENCODINGS[enc][0]
    arr = np.random.default_rng(seed).integers(0, 256, size=(h, w, ch), dtype=np.uint8)
    rows = np.zeros((h, w * ch + pad), np.uint8)
    rows[:, :w * ch] = arr.reshape(h, -1)
    msg = msg_of(height=h, width=w, encoding=enc, step=w * ch + pad, data=rows.tobytes())
    out = image_to_numpy(msg)
    np.testing.assert_array_equal(out.reshape(h, w, ch), arr)
    back = numpy_to_image(out, enc, msg=msg_of(height=0, width=0, encoding="", step=0, data=b""))
    np.testing.assert_array_equal(image_to_numpy(back).reshape(h, w, ch), arr)
    for target in ("rgb8", "bgr8", "mono8"):
        conv = image_to_numpy(msg, target)
        assert conv.shape[:2] == (h, w) and conv.dtype == np.uint8


@settings(max_examples=300, deadline=None)
@given(h=st.integers(-3, 30), w=st.integers(-3, 30), step=st.integers(-5, 120),
       n=st.integers(0, 4000), enc=st.text(min_size=0, max_size=8) | st.sampled_from(
           sorted(ENCODINGS)))
def test_garbage_either_converts_consistently_or_raises_the_named_error(h, w, step, n, enc):
    msg = msg_of(height=h, width=w, encoding=enc, step=step, data=bytes(n))
    try:
        out = image_to_numpy(msg, "rgb8")
    except ImageConversionError as exc:
        assert str(exc)
        return
    assert out.shape == (h, w, 3)


@settings(max_examples=200, deadline=None)
@given(h=st.integers(0, 40), w=st.integers(0, 40), step=st.integers(0, 200),
       n=st.integers(0, 3000), enc=st.text(max_size=12) | st.sampled_from(sorted(ENCODINGS)),
       frame=st.text(max_size=20))
def test_wire_bytes_check_agrees_with_the_message_check(h, w, step, n, enc, frame):
    """serialized_image_problem (the AnyMsg watchdog's check) == image_problem on the fields."""
    image_cls = pytest.importorskip("sensor_msgs.msg").Image
    msg = image_cls(height=h, width=w, encoding=enc, step=step, data=bytes(n))
    msg.header.frame_id = frame
    buff = io.BytesIO()
    msg.serialize(buff)
    assert serialized_image_problem(buff.getvalue()) == image_problem(h, w, step, enc, n)
    assert serialized_image_problem(buff.getvalue()[:-1]) is not None   # one byte short
