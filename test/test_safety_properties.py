"""Property: every parameter combination the controller accepts keeps the car clear of
the cone under ordinary faults (issue #22), on the offline runner.

Hypothesis draws a few live-tunable keys (``control.params.live_bounds``), keeps only
combinations ``ControllerParams`` accepts (its field bounds and ``cross_param_problems``;
for a change made while driving also ``live_change``), sets them at the start or while
driving, and adds faults (evaluation/faults.py): homography_node or cone_detector killed
or stopped, the controller killed or stopped, slow compute, a spoofed cone (a jump or a
drift after a second of true measurements), TESSE's
keep-last-command car, with the deployed stack's drive watchdog in the loop. Asserted
from the ground truth: the footprint never comes within ``min_clearance`` of the cone
at any control tick, and after a fault that stops measurements (or the controller) for
good the car ends at rest. Examples are derandomized (the same runs every time), bounded
in number, with no deadline and no shrinking (each is a closed-loop run of a few seconds
of CPU); every example runs and prints its figures, and the test fails listing all that
failed (``python test/test_safety_properties.py`` runs it outside pytest).
"""
import dataclasses
import math

from hypothesis import HealthCheck, Phase, assume, given, settings
from hypothesis import strategies as st

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.params import live_bounds, load_controller_params
from visual_servoing_tesse.evaluation.faults import Faults, Outage, ParamChange, Spoof, When
from visual_servoing_tesse.evaluation.runner import (CLEARANCE_TOLERANCE, EvalConfig,
                                                     ParkingStart, run_parking)

BASE = load_controller_params()
FLAT = BASE.as_flat()
#: the keys drawn: numeric, live-tunable; line following's own do not act in parking, nor
#: does hidden_range offline (only with the course's perception, Controller.hold_hidden,
#: which the runner never sets: drawing it would only shift the derandomized examples)
KEYS = sorted(k for k in live_bounds() if k in FLAT and not k.startswith("line_")
              and k not in ("min_lookahead", "curvature_slowdown", "hidden_range"))
STARTS = (ParkingStart("ahead_12m", cone_in_base=(12.0, 0.0)),
          ParkingStart("cone_far", "cone_far"), ParkingStart("cone_left", "cone_left"),
          ParkingStart("big_cone_parking", "big_cone_parking"))
T_MAX = 16.0        # [s] one run at most
AT_REST = 0.05      # [m/s]
SPOOF_AFTER = 1.0   # [s] a spoof starts after this many seconds of true measurements
SETTLE = 3.0        # [s] allowed after lost_timeout + image_timeout to come to rest


def _value(key: str):
    lo, hi = live_bounds()[key]
    if isinstance(FLAT[key], int) and not isinstance(FLAT[key], bool):
        return st.integers(int(lo), int(hi))
    return st.one_of(st.sampled_from([lo, hi]), st.floats(lo, hi, allow_nan=False))


@st.composite
def combos(draw):
    """A few keys set to values inside their bounds, the rest parking.yaml's."""
    keys = draw(st.lists(st.sampled_from(KEYS), min_size=1, max_size=5, unique=True))
    return {k: draw(_value(k)) for k in keys}


whens = st.one_of(st.builds(When, t=st.floats(0.5, 6.0)),
                  st.builds(When, gap_below=st.floats(1.0, 8.0)),
                  st.builds(When, speed_above=st.floats(0.3, 1.9)))


@st.composite
def faults(draw):
    kind = draw(st.sampled_from(["perception_killed", "perception_stopped", "detector_killed",
                                 "detector_stopped", "controller_killed",
                                 "controller_stopped", "spoof_jump", "spoof_drift", "none"]))
    when = draw(whens)
    duration = math.inf if kind.endswith("killed") else draw(st.floats(0.3, 3.0))
    node = kind.split("_")[0]
    parts = {}
    if node in ("perception", "detector", "controller"):
        parts[node] = (Outage(when, duration),)
    elif kind.startswith("spoof"):
        # a jump or a drift away from what the car has seen: a spoof in place from the
        # first frame on is a cone 1-2 m farther as far as any sensor can tell (not this test)
        later = dataclasses.replace(when, t=max(when.t, SPOOF_AFTER))
        size = draw(st.floats(0.5, 2.0) if kind == "spoof_jump" else st.floats(0.2, 1.5))
        parts["spoof"] = (Spoof(later, jump=size) if kind == "spoof_jump"
                          else Spoof(later, drift=size),)
    slow = draw(st.one_of(st.just(1.0), st.floats(1.0, 3.0)))
    return Faults(slow_compute=slow, keep_last_command=draw(st.booleans()), watchdog=True,
                  **parts)


@st.composite
def scenarios(draw):
    combo = draw(combos())
    live = draw(st.booleans()) and "rate" not in combo
    try:
        params = BASE.replace(**combo)
        if live:
            BASE.live_change(BASE, **combo)
    except ConfigError:
        assume(False)
    f = draw(faults())
    if live:
        change = ParamChange.of(draw(whens), **combo)
        f = Faults(**{**f.__dict__, "params": (change,)})
        params = BASE
    return draw(st.sampled_from(STARTS)), params, f, combo, live


def check(scenario):
    """Run one scenario: (problems, its summary line); problems empty when it holds."""
    start, params, f, combo, live = scenario
    cfg = EvalConfig(controller=params, faults=f, t_max=T_MAX,
                     control_rate=params.node.rate)
    r = run_parking(start, cfg)
    final = BASE.replace(**combo)
    floor = min(params.safety.min_clearance, final.safety.min_clearance)
    summary = (f"{start.name} {'live' if live else 'start'} {combo} {_faults_text(f)}: min "
               f"clearance {r.min_clearance:.3f} m (floor {floor:g}), final speed "
               f"{r.final_speed:.3f} m/s, faults {r.trace.faults}, {r.reason}")
    problems = []
    if not r.min_clearance >= floor - CLEARANCE_TOLERANCE:
        problems.append("clearance")
    for node, t_start, t_end in r.trace.faults:
        if not math.isinf(t_end):
            continue
        settle = SETTLE if node == "controller" else \
            final.tracker.lost_timeout + final.node.image_timeout + SETTLE
        if t_start + settle <= r.time and not abs(r.final_speed) < AT_REST:
            problems.append("not at rest")
    return problems, summary


def _faults_text(f: Faults) -> str:
    """The faults that are not defaults, short."""
    default = Faults()
    return "Faults(" + ", ".join(f"{k}={v!r}" for k, v in f.__dict__.items()
                                 if v != getattr(default, k) and k != "params") + ")"


#: bounded, reproducible, no shrinking (a shrink replays many multi-second runs)
SETTINGS = settings(max_examples=14, deadline=None, derandomize=True, database=None,
                    phases=(Phase.explicit, Phase.generate),
                    suppress_health_check=[HealthCheck.too_slow,
                                           HealthCheck.filter_too_much])


@SETTINGS
@given(scenarios())
def explore(scenario):
    """Every example runs (no example raises), its figures printed; failures collected."""
    problems, summary = check(scenario)
    line = ("FAIL " + ",".join(problems) if problems else "ok  ") + " " + summary
    print(line, flush=True)
    if problems:
        FAILURES.append(line)


FAILURES: list = []


def test_accepted_params_with_faults_keep_clearance():
    FAILURES.clear()
    explore()
    assert not FAILURES, f"{len(FAILURES)} example(s) failed:\n" + "\n".join(FAILURES)


if __name__ == "__main__":
    test_accepted_params_with_faults_keep_clearance()
