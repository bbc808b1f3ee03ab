"""KeyedThrottle: one message per key per period; a clock that jumps back starts afresh."""
from visual_servoing_tesse.throttle import KeyedThrottle


def test_one_per_key_per_period():
    th = KeyedThrottle(2.0)
    assert th.due("data", 10.0) and th.due("encoding", 10.0)
    assert not th.due("data", 11.9) and not th.due("encoding", 10.5)
    assert th.due("data", 12.0) and not th.due("data", 13.0)


def test_clock_jumping_back_starts_afresh():
    th = KeyedThrottle(2.0)
    assert th.due("size", 100.0)
    assert th.due("size", 1.0) and not th.due("size", 2.0)


def test_report_counts_what_was_held_back():
    th = KeyedThrottle(5.0)
    assert th.report("jumped", 0.0) == 0
    assert [th.report("jumped", 0.05 * i) for i in range(1, 100)] == [None] * 99
    assert th.report("other", 1.0) == 0, "a different kind is not held back by the first"
    assert th.report("jumped", 5.0) == 99
    assert th.report("jumped", 10.0) == 0
