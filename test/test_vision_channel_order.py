"""Channel order checked against the label palette (vision/channel_order.py)."""
import numpy as np
import pytest

from visual_servoing_tesse.labels import load_labels
from visual_servoing_tesse.sim.simulator import Simulator
from visual_servoing_tesse.vision.channel_order import ChannelOrderCheck, ChannelOrderWatch

LABELS = load_labels()
PALETTE = [LABELS.rgb(n) for n in LABELS.labels()]


@pytest.fixture(scope="module")
def seg():
    return Simulator("big_cone_parking").render()       # rgb8, exact palette colors


def test_verdict_on_a_seg_image(seg):
    check = ChannelOrderCheck(PALETTE)
    as_is, swapped = check.fractions(seg)
    assert as_is > 0.5 and swapped < 0.1     # (the sky is not in the project's CSV)
    assert check.verdict(seg) is False
    assert check.verdict(np.ascontiguousarray(seg[..., ::-1])) is True


def test_no_verdict_on_a_photo_like_image():
    noise = np.random.default_rng(0).integers(0, 256, (120, 160, 3), dtype=np.uint8)
    assert ChannelOrderCheck(PALETTE).verdict(noise) is None
    assert ChannelOrderCheck(PALETTE).fractions(noise[:0]) == (0.0, 0.0)


def test_watch_swaps_once_and_rechecks_after_misses(seg):
    watch = ChannelOrderWatch(ChannelOrderCheck(PALETTE), first=3, recheck_after=5)
    bgr = np.ascontiguousarray(seg[..., ::-1])            # rgb data read as bgr
    out, note = watch.apply(bgr, None, "bgr8", "/cam")
    assert watch.swap and "swapped" in note and "/cam" in note and "bgr8" in note
    np.testing.assert_array_equal(out, seg)
    for _ in range(10):                                   # stays swapped, no more notes
        out, note = watch.apply(bgr, True, "bgr8", "/cam")
        assert note is None
    # the bridge is fixed: the target stops matching, a recheck turns the swap off
    notes = [watch.apply(seg, False, "rgb8", "/cam")[1] for _ in range(6)]
    assert not watch.swap and sum(n is not None for n in notes) == 1
