"""sensor_msgs/Image <-> numpy by encoding: every encoding, row padding and bad input."""
import types

import numpy as np
import pytest

from visual_servoing_tesse.ros.image import (ImageConversionError, convert_channels,
                                             image_problem, image_to_numpy, numpy_to_image,
                                             serialized_image_problem)


def fake_msg(**kw):
    """A stand-in with Image's fields (numpy_to_image fills it like a real message)."""
    base = dict(height=0, width=0, encoding="", is_bigendian=0, step=0, data=b"", header=None)
    base.update(kw)
    return types.SimpleNamespace(**base)


RNG = np.random.default_rng(0)
RGB = RNG.integers(0, 256, size=(5, 7, 3), dtype=np.uint8)


@pytest.mark.parametrize("enc,arr", [
    ("rgb8", RGB), ("bgr8", RGB[:, :, ::-1]),
    ("rgba8", np.dstack([RGB, np.full((5, 7), 9, np.uint8)])),
    ("bgra8", np.dstack([RGB[:, :, ::-1], np.full((5, 7), 9, np.uint8)])),
])
def test_every_color_encoding_to_rgb(enc, arr):
    msg = numpy_to_image(np.ascontiguousarray(arr), enc, msg=fake_msg())
    assert msg.step == 7 * arr.shape[2]
    np.testing.assert_array_equal(image_to_numpy(msg, "rgb8"), RGB)
    np.testing.assert_array_equal(image_to_numpy(msg, "bgr8"), RGB[:, :, ::-1])
    np.testing.assert_array_equal(image_to_numpy(msg), arr)


def test_mono8_round_trip_and_gray():
    gray = RNG.integers(0, 256, size=(4, 6), dtype=np.uint8)
    msg = numpy_to_image(gray, "mono8", msg=fake_msg())
    out = image_to_numpy(msg)
    assert out.shape == (4, 6)
    np.testing.assert_array_equal(out, gray)
    np.testing.assert_array_equal(image_to_numpy(msg, "rgb8"), np.dstack([gray] * 3))
    # rgb -> mono uses the usual luma weights
    white = numpy_to_image(np.full((2, 2, 3), 255, np.uint8), "rgb8", msg=fake_msg())
    np.testing.assert_array_equal(image_to_numpy(white, "mono8"), np.full((2, 2), 255))


@pytest.mark.parametrize("enc,ch", [("rgb8", 3), ("bgra8", 4), ("mono8", 1)])
def test_row_padding_is_skipped(enc, ch):
    h, w, pad = 3, 5, 11
    arr = RNG.integers(0, 256, size=(h, w, ch), dtype=np.uint8)
    rows = np.full((h, w * ch + pad), 77, np.uint8)
    rows[:, :w * ch] = arr.reshape(h, -1)
    msg = fake_msg(height=h, width=w, encoding=enc, step=w * ch + pad, data=rows.tobytes())
    out = image_to_numpy(msg)
    np.testing.assert_array_equal(out.reshape(h, w, ch), arr)


def test_result_does_not_alias_message_buffer():
    msg = numpy_to_image(RGB, "rgb8", msg=fake_msg())
    out = image_to_numpy(msg)
    out[:] = 0
    np.testing.assert_array_equal(image_to_numpy(msg), RGB)


def test_list_data_is_accepted():
    msg = numpy_to_image(RGB, "rgb8", msg=fake_msg())
    msg.data = list(msg.data)
    np.testing.assert_array_equal(image_to_numpy(msg), RGB)


@pytest.mark.parametrize("kw,needle", [
    (dict(encoding="16UC1"), "unsupported image encoding '16UC1'"),
    (dict(encoding="yuv422"), "unsupported"),
    (dict(height=0), "zero size"),
    (dict(width=0), "zero size"),
    (dict(step=20), "step 20 is smaller"),
    (dict(data=b"\x00" * 50), "50 bytes, expected"),
])
def test_bad_input_raises_clear_error(kw, needle):
    msg = numpy_to_image(RGB, "rgb8", msg=fake_msg())
    for k, v in kw.items():
        setattr(msg, k, v)
    with pytest.raises(ImageConversionError, match=needle.replace("(", r"\(")):
        image_to_numpy(msg)


def test_numpy_to_image_rejects_mismatched_arrays():
    with pytest.raises(ImageConversionError, match="does not fit"):
        numpy_to_image(RGB, "mono8", msg=fake_msg())
    with pytest.raises(ImageConversionError, match="uint8"):
        numpy_to_image(RGB.astype(np.float32), "rgb8", msg=fake_msg())
    with pytest.raises(ImageConversionError, match="unsupported"):
        numpy_to_image(RGB, "rgb16", msg=fake_msg())
    with pytest.raises(ImageConversionError, match="does not fit"):
        numpy_to_image(np.zeros((0, 4, 3), np.uint8), "rgb8", msg=fake_msg())


def test_convert_channels_adds_alpha():
    out = convert_channels(RGB, "rgb8", "bgra8")
    np.testing.assert_array_equal(out[:, :, :3], RGB[:, :, ::-1])
    assert (out[:, :, 3] == 255).all()


def test_real_sensor_msgs_image_when_available():
    pytest.importorskip("sensor_msgs.msg")
    msg = numpy_to_image(RGB, "rgb8")
    assert type(msg).__name__ == "Image" and msg.step == 21
    np.testing.assert_array_equal(image_to_numpy(msg, "bgr8"), RGB[:, :, ::-1])


@pytest.mark.parametrize("kw,needle", [
    (dict(encoding="16UC1"), "unsupported image encoding"),
    (dict(height=0), "zero size"),
    (dict(step=20), "step 20 is smaller"),
    (dict(data=b"\x00" * 50), "50 bytes, expected"),
    (dict(), None),
])
def test_serialized_image_problem_matches_the_message(kw, needle):
    """The wire-bytes check (for AnyMsg subscribers) says what image_to_numpy would."""
    pytest.importorskip("sensor_msgs.msg")
    import io

    msg = numpy_to_image(RGB, "rgb8")
    msg.header.frame_id = "left_cam"
    for k, v in kw.items():
        setattr(msg, k, v)
    buff = io.BytesIO()
    msg.serialize(buff)
    problem = serialized_image_problem(buff.getvalue())
    assert problem == image_problem(msg.height, msg.width, msg.step, msg.encoding, len(msg.data))
    assert (problem is None) if needle is None else (needle in problem)


def test_serialized_image_problem_on_truncated_bytes():
    assert "truncated" in serialized_image_problem(b"\x00" * 10)
    good = b"\x00" * 12 + b"\x00\x00\x00\x00" + bytes([2, 0, 0, 0, 1, 0, 0, 0]) \
        + b"\x04\x00\x00\x00rgb8" + b"\x00" + bytes([3, 0, 0, 0]) + bytes([6, 0, 0, 0])
    assert "carries 0" in serialized_image_problem(good)
    assert serialized_image_problem(good + bytes(6)) is None
