"""sim/schedule.py: what the simulator node publishes when, and how it paces sim time."""
import pytest

from visual_servoing_tesse.sim.schedule import Pacer, RateMeter, Schedule, Ticker


def run(schedule, seconds, start):
    """Step like the node from sim time ``start`` (the schedule's): due before the step,
    /clock after it; counts per stream."""
    t, n = start, {"odom": 0, "image": 0, "clock": 0}
    first = None
    for _ in range(int(round(seconds / schedule.dt))):
        due = schedule.due(t)
        n["odom"] += due.odom
        n["image"] += due.image
        if first is None:
            first = due
        t += schedule.dt
        n["clock"] += schedule.clock_due(t)
    return n, first


def test_rates_are_exact_on_sim_time():
    n, first = run(Schedule(100.0, 20.0, 50.0, 100.0, start=1.0), 10.0, 1.0)
    assert n == {"odom": 500, "image": 200, "clock": 1000}
    assert first.odom and first.image, "both streams start at once"


def test_clock_rate_is_capped_by_the_physics_rate():
    n, _ = run(Schedule(100.0, 20.0, 50.0, 1000.0, start=0.0), 2.0, 0.0)
    assert n["clock"] == 200
    n, _ = run(Schedule(200.0, 20.0, 50.0, 50.0, start=0.0), 2.0, 0.0)
    assert n["clock"] == 100


def test_a_rate_that_does_not_divide_the_step_keeps_its_average():
    n, _ = run(Schedule(100.0, 30.0, 50.0, 100.0, start=0.0), 10.0, 0.0)
    assert n["image"] == pytest.approx(300, abs=1)


def test_ticker_is_due_once_per_tick():
    tk = Ticker(0.1, 0.0)
    assert tk.due(0.0) and not tk.due(0.0) and not tk.due(0.05)
    assert tk.due(0.1 - 1e-12), "a float sum a hair short of the tick counts"
    assert not tk.due(0.15)


def test_pacer_sleeps_to_the_rate_factor_and_never_bursts():
    assert Pacer(0.0, 0.0, 0.0).wait(0.0, 100.0) == (0.0, None), "0 = flat out"
    p = Pacer(2.0, wall=10.0, sim=1.0)
    sleep, behind = p.wait(10.0, 2.0)        # 1 sim s at 2x: due at wall 10.5
    assert sleep == pytest.approx(0.5) and behind is None
    assert p.wait(10.6, 2.0) == (0.0, None), "a little behind: no sleep, no restart"
    sleep, behind = p.wait(13.0, 2.0)        # 2.5 s late: restart from here
    assert sleep == 0.0 and behind == pytest.approx(2.5)
    sleep, _ = p.wait(13.0, 3.0)             # paced from the restart, no burst
    assert sleep == pytest.approx(0.5)


def test_rate_meter_reports_once_per_window():
    m = RateMeter(0.0, 0.0, window=2.0)
    assert m.update(1.0, 5.0) is None
    assert m.update(2.0, 6.0) == pytest.approx(3.0)
    assert m.update(3.0, 7.0) is None
    assert m.update(4.5, 9.0) == pytest.approx(1.2)
