"""parking_controller's part of the envelope (issue #22) with the real Controller: a target
with a stale stamp is dropped (not re-dated as fresh), a fresh one's stamp reaches the
controller (the measured latency); dynamic_reconfigure's changes go through
control.params.reconfigured."""
import threading

import pytest
from control_helpers import RecordingLog

from visual_servoing_tesse.control.controller import Controller
from visual_servoing_tesse.control.inputs import ControllerInputs
from visual_servoing_tesse.config import PARAMS_DIR
from visual_servoing_tesse.control.params import controller_params, reconfigured
from visual_servoing_tesse.namespace import launch_namespace

#: the node's params, its topic names included (as parking_controller.launch loads them)
PARAMS = controller_params(launch_namespace("parking.yaml", params_dir=PARAMS_DIR))


def inputs():
    ins = ControllerInputs(Controller(PARAMS), PARAMS, RecordingLog(), "/parking_controller",
                           threading.Lock())
    ins.fresh.skew.offset = 0.0              # learned: the stamps are on this clock
    return ins


def test_a_stale_target_is_dropped_and_a_fresh_one_carries_its_arrival():
    ins = inputs()
    ins.target(8.0, 0.0, 10.0 - 2.0, 10.0)                  # 2 s old: stale
    assert ins.controller._raw is None
    assert any("2.00 s old" in t and "dropped" in t for t in ins.log.texts())
    ins.target(8.0, 0.0, 10.0 - 0.1, 10.0)                  # fresh
    assert ins.controller._raw == pytest.approx((9.9, 8.0, 0.0))
    assert ins.controller.latencies.value() == pytest.approx(0.1)


def test_a_live_max_stamp_age_reaches_the_freshness_rule():
    ins = inputs()
    new, changes, why = reconfigured(PARAMS, PARAMS, {"max_stamp_age": 1.0})
    assert why is None and changes == {"max_stamp_age": 1.0}
    ins.set_params(new)
    ins.target(8.0, 0.0, 10.0 - 0.8, 10.0)                  # 0.8 s old: fresh at 1.0 s
    assert ins.controller._raw == pytest.approx((9.2, 8.0, 0.0))


def test_a_refused_change_writes_the_live_value_back():
    config = {"max_stamp_age": 0.0, "refused": ""}
    new, changes, why = reconfigured(PARAMS, PARAMS, config)
    assert new is None and "max_stamp_age" in why
    assert config["max_stamp_age"] == PARAMS.node.max_stamp_age and config["refused"] == why
    assert reconfigured(PARAMS, PARAMS, {}) == (None, {}, None)


def test_start_line_names_the_mode_and_the_target():
    line = Controller(PARAMS).mode.start_line(PARAMS)
    assert line.startswith(f"mode parking, {PARAMS.node.rate:.0f} Hz, target: cone ")
