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
