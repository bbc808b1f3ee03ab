"""readiness: the doctor's judgements on arrays and numbers (no ROS)."""
import numpy as np
import pytest

from visual_servoing_tesse import readiness as rd
from visual_servoing_tesse.labels import load_labels

LABELS = load_labels()
PALETTE = [LABELS.rgb(n) for n in LABELS.labels()]
CONE = LABELS.rgb("model")
K720 = [415.7, 0, 359.5, 0, 415.7, 239.5, 0, 0, 1]


def seg_image():
    """A seg-like RGB image: sky (white, swap-invariant), road, cone, hood."""
    img = np.zeros((480, 720, 3), np.uint8)
    img[:200] = 255
    img[200:390] = LABELS.rgb("NM_Asphalt_No_Lines")
    img[300:340, 350:380] = CONE
    img[390:] = LABELS.rgb("body")
    return img


def test_channel_order_declared_and_swapped():
    img = seg_image()
    right = rd.channel_order(img, PALETTE)
    assert right.verdict() == "declared"
    assert right.fraction_declared == pytest.approx(1.0)
    # sky is R == B: not counted either way
    assert right.sampled == (480 - 200) // 4 * (720 // 4)
    swapped = rd.channel_order(img[:, :, ::-1], PALETTE)
    assert swapped.verdict() == "swapped"
    assert rd.check_channel_order(swapped, "bgr8", "x.csv").status == rd.WARNING
    assert "labelled bgr8 but their data is rgb8" in rd.check_channel_order(
        swapped, "bgr8", "x.csv").message


def test_channel_order_unclear_on_non_palette_image():
    rng = np.random.default_rng(0)
    noise = rng.integers(0, 256, (480, 720, 3), dtype=np.uint8)
    order = rd.channel_order(noise, PALETTE)
    assert order.verdict() == "unclear"
    check = rd.check_channel_order(order, "rgb8", "x.csv")
    assert check.status == rd.WARNING and "--csv" in check.fix


def test_all_white_image_is_unclear():
    assert rd.channel_order(np.full((48, 72, 3), 255, np.uint8), PALETTE).verdict() == "unclear"


def test_label_pixels_and_check():
    img = seg_image()
    assert rd.label_pixels(img, CONE) == 40 * 30
    assert rd.check_label("cone", "model", CONE, 1200, 1, "fix").status == rd.OK
    miss = rd.check_label("cone", "model", CONE, 0, 3, "drive so the camera faces the cone")
    assert miss.status == rd.WARNING and "not in view" in miss.line()
    assert miss.line().endswith("-> drive so the camera faces the cone")


def test_camera_info_sane_and_mismatched():
    ok = rd.check_camera_info(K720, 720, 480, (720, 480), "left_cam", "left_cam")
    assert [c.status for c in ok] == [rd.OK, rd.OK]
    assert "vertical FOV 60.0 deg" in ok[0].message
    size = rd.check_camera_info(K720, 640, 360, (720, 480))
    assert any(c.status == rd.PROBLEM and "640x360" in c.message for c in size)
    bad = rd.check_camera_info([0.0] * 9, 720, 480, (720, 480))
    assert bad[0].status == rd.PROBLEM
    nan = rd.check_camera_info([float("nan")] * 9, 720, 480, (720, 480))
    assert nan[0].status == rd.PROBLEM
    outside = rd.check_camera_info([415.7, 0, 900, 0, 415.7, 239.5, 0, 0, 1], 720, 480, None)
    assert outside[0].status == rd.PROBLEM and "principal point" in outside[0].message
    frame = rd.check_camera_info(K720, 720, 480, (720, 480), "cam", "left_cam")
    assert any(c.status == rd.WARNING and c.name == "camera_info frame" for c in frame)


def test_skew():
    ok = rd.check_skew([("images", 0.02), ("odom", 0.01)], 0.3, True)
    assert ok.status == rd.OK
    behind = rd.check_skew([("images", 1.5), ("odom", 1.5)], 0.3, False)
    assert behind.status == rd.WARNING
    assert "images and odom are 1.5 s behind this node's clock" in behind.message
    # a tie is not broken by noise: both named either way round
    assert "images and odom are" in rd.check_skew([("images", 1.5), ("odom", 1.5001)], 0.3,
                                                  False).message
    one = rd.check_skew([("images", 1.5), ("odom", 0.01)], 0.3, False)
    assert "images are 1.5 s behind" in one.message
    assert "use_sim_time on one side only" in behind.fix
    ahead = rd.check_skew([("images", None), ("odom", -2.0)], 0.3, False)
    assert "odom are 2.0 s ahead of" in ahead.message
    assert rd.check_skew([("images", None)], 0.3, False).status == rd.WARNING


def test_median_offset_and_rate():
    assert rd.median_offset([10.0, 11.0, 12.0], [8.5, 9.5, 10.5]) == pytest.approx(1.5)
    assert rd.median_offset([], []) is None
    assert rd.rate_hz([0.0, 0.05, 0.1, 0.15]) == pytest.approx(20.0)
    assert rd.rate_hz([1.0]) == 0.0
    assert rd.rate_hz([0.0, 0.0, 4.0, 4.05, 4.1]) == pytest.approx(20.0)   # before /clock
    assert rd.check_rate("image rate", "/x", 5.0, 10.0, "20 Hz").status == rd.WARNING
    assert rd.check_rate("image rate", "/x", 0.0, 10.0, "20 Hz").status == rd.PROBLEM


def test_mount():
    assert rd.check_mount((1.5, 0.05, 1.03), (1.5, 0.05, 1.03)).status == rd.OK
    off = rd.check_mount((0.05, 0.0, 0.0), (1.5, 0.05, 1.03), frames="base -> cam")
    assert off.status == rd.WARNING and "robot.yaml" in off.fix


def test_exit_code_and_summary():
    checks = [rd.Check(rd.OK, "a", "x"), rd.Check(rd.WARNING, "b", "y", "z")]
    assert rd.exit_code(checks) == 0
    checks.append(rd.Check(rd.PROBLEM, "c", "w", "v"))
    assert rd.exit_code(checks) == 1
    assert "1 ok, 1 warning(s), 1 problem(s)" in rd.summary(checks)
    with pytest.raises(ValueError):
        rd.Check("bad", "n", "m")
