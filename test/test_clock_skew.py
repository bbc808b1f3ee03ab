"""ClockSkew: a constant offset from the start is skew; a later jump is staleness."""
import pytest

from visual_servoing_tesse.clock_skew import ClockSkew


def feed(skew, n, offset, t0=100.0, jitter=0.0):
    notes = []
    for i in range(n):
        now = t0 + 0.05 * i
        notes.append(skew.observe(now - offset - jitter * (i % 3), now))
    return [x for x in notes if x]


def test_no_skew_learns_zero_and_stale_frames_stay_stale():
    s = ClockSkew()
    assert feed(s, 20, 0.02) == [] and s.offset == 0.0
    assert s.age(98.0, 101.0) == pytest.approx(3.0)        # a 3 s old frame later: stale


def test_constant_skew_is_learned_once_with_a_diagnosis():
    s = ClockSkew()
    notes = feed(s, 40, 1.5, jitter=0.01)
    assert len(notes) == 1 and "1.50 s behind" in notes[0] and "two machines" in notes[0]
    assert s.offset == pytest.approx(1.5, abs=0.001)
    assert 0.0 <= s.age(200.0 - 1.5, 200.0) < 0.05           # fresh by arrival
    assert s.age(200.0 - 4.0, 200.0) > 2.0                   # a frame that is really old


def test_a_drifting_offset_is_reported_and_not_used():
    s = ClockSkew()
    notes = []
    for i in range(60):
        now = 100.0 + 0.05 * i
        notes.append(s.observe(now * 0.5, now))              # sim time at half speed
    notes = [x for x in notes if x]
    assert len(notes) == 1 and "drifts" in notes[0]
    assert s.learning and s.local(10.0) == 10.0


def test_reset_learns_again():
    s = ClockSkew()
    feed(s, 20, 1.5)
    s.reset()
    assert s.learning
    feed(s, 20, 0.0)
    assert s.offset == 0.0


def test_no_clock_yet_teaches_nothing():
    # use_sim_time before the node's first /clock: now is 0 while the heartbeats already
    # arrive (the simulator's first stamps, clamped near 0 under a negative skew). Learning
    # from them latched offset 0, and a 1.5 s skew then made every later frame stale (CI).
    s = ClockSkew()
    for _ in range(40):
        assert s.observe(0.001, 0.0) is None
    assert s.learning
    notes = feed(s, 20, 1.5, t0=3.0)
    assert len(notes) == 1 and s.offset == pytest.approx(1.5)


def test_stamps_clamped_at_the_simulators_start_are_not_taken_for_no_skew():
    # A skew of -1.5 s with sim time from 0: the first 1.5 s of stamps are clamped to 1 ms,
    # so the delay grows with the clock; that batch is not constant, the next one is.
    s = ClockSkew()
    notes = []
    for i in range(1, 80):
        now = 0.05 * i
        notes.append(s.observe(max(1e-3, now - 1.5), now))
    notes = [x for x in notes if x]
    assert s.offset == pytest.approx(1.5, abs=0.01)
    assert any("behind" in x for x in notes)


def learned(max_age=0.5, **kw):
    from visual_servoing_tesse.clock_skew import StampFreshness
    f = StampFreshness(max_age, limit="max_stamp_age", **kw)
    for i in range(20):                      # stamps on this clock: offset 0
        f.observe(100.0 + 0.1 * i, 100.02 + 0.1 * i)
    assert not f.learning
    return f


def test_stamp_freshness_window():
    f = learned()
    assert f.judge(99.6, 100.0).trusted                         # 0.4 s old
    assert f.judge(100.05, 100.0).trusted                       # 0.05 s ahead: allowed
    old = f.judge(99.0, 100.0)
    assert old.rejected and old.why == "1.00 s old (> max_stamp_age 0.5 s)"
    zero = f.judge(0.0, 100.0)
    assert zero.zero and not zero.trusted and not zero.rejected


def test_a_stamp_too_far_ahead_names_the_ahead_rule_not_max_age():
    """issue #26 item 6: a frame stamped 0.15 s ahead broke the 0.1 s-ahead window, not
    max_stamp_age; the reason says so, with a positive figure."""
    ahead = learned().judge(100.15, 100.0)
    assert ahead.rejected and ahead.age == pytest.approx(-0.15)
    assert ahead.why == ("stamped 0.15 s ahead of this node's clock (> the 0.1 s a stamp "
                         "may lead it)")
    assert "max_stamp_age" not in ahead.why


def test_stamp_freshness_while_learning_trusts_nothing_and_rejects_nothing():
    from visual_servoing_tesse.clock_skew import StampFreshness
    f = StampFreshness(0.5)
    v = f.judge(90.0, 100.0)
    assert v.learning and v.why is not None and not v.rejected and not v.trusted


def test_stamp_freshness_forgets_the_skew_when_the_clock_goes_back():
    f = learned()
    f.observe(200.0, 200.0, clock_back_resets=True)
    assert not f.learning
    f.observe(1.0, 1.0, clock_back_resets=True)                  # restarted simulator
    assert f.learning


def test_the_offline_window_is_the_nodes():
    from visual_servoing_tesse.clock_skew import within
    assert within(0.5, 0.5) and within(-0.1, 0.5)
    assert not within(0.51, 0.5) and not within(-0.11, 0.5)
