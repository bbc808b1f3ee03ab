"""Gain tuning (evaluation/tuning.py, scripts/tune.py): the overlay, the suite, the trial's
verdicts, and a small study end to end (SQLite in tmp_path, two workers, resumed)."""
import math
import os
import subprocess
import sys

import optuna
import pytest
import yaml

from visual_servoing_tesse.config import ConfigError
from visual_servoing_tesse.control.params import load_controller_params
from visual_servoing_tesse.evaluation import tuning
from visual_servoing_tesse.evaluation.scenarios import EvalConfig

from paths import REPO
TUNE = os.path.join(REPO, "scripts", "tune.py")


def test_overlay_round_trip_keeps_floats_and_units(tmp_path):
    gains = dict(tuning.defaults("parking"), k_speed=1.25, max_speed=3.0)
    path = tuning.write_overlay(str(tmp_path / "best.yaml"), gains, ["a header"])
    text = open(path).read()
    assert "max_speed: 3.0" in text and "# [m/s]" in text and text.startswith("# a header")
    loaded = tuning.load_gains(path)
    assert loaded == pytest.approx(gains)
    assert all(isinstance(v, float) for v in yaml.safe_load(text).values())


def test_line_overlay_writes_the_law_as_launch_args(tmp_path):
    gains = {"curvature_slowdown": 3.5, "lookahead_base": 5.0, "lookahead_per_speed": 0.25}
    path = tuning.write_overlay(str(tmp_path / "best_line.yaml"), gains)
    assert tuning.load_gains(path) == {"curvature_slowdown": 3.5}
    assert tuning.law_of(path) == {"lookahead_base": 5.0, "lookahead_per_speed": 0.25}
    assert "lookahead_base:=5.0 lookahead_per_speed:=0.25" in open(path).read()


@pytest.mark.parametrize("text, needle", [
    ("k_spede: 1.0\n", "k_spede"), ("wheelbase: 2.0\n", "robot.yaml"),
    ("mode: line_follow\n", "mode"), ("k_speed: 99.0\n", "k_speed")])
def test_a_bad_overlay_fails_loudly(tmp_path, text, needle):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match=needle):
        tuning.load_gains(str(path))


def test_eval_config_gains_apply_in_both_modes():
    cfg = EvalConfig(gains={"k_speed": 1.7, "curvature_slowdown": 2.0})
    assert cfg.controller_params("parking").parking.k_speed == 1.7
    line = cfg.controller_params("line_follow")
    assert line.line.curvature_slowdown == 2.0 and line.node.mode == "line_follow"
    assert EvalConfig().controller_params("parking").parking.k_speed == \
        load_controller_params().parking.k_speed


def test_defaults_lie_inside_the_search_space():
    for mode, space in tuning.SPACES.items():
        for key, value in tuning.defaults(mode).items():
            lo, hi, _ = space[key]
            assert lo <= value <= hi, (mode, key, value)


def test_suite_runs_the_cheap_near_starts_first():
    names = [s.name for s in tuning.parking_suite(2, seed=5)]
    assert names[:2] == list(tuning.FIRST_STARTS)
    assert names[-2:] == ["random_005", "random_006"] and len(names) == 9
    with pytest.raises(ConfigError, match="cone_nowhere"):
        tuning.parking_suite(0, named=["cone_nowhere"])


def test_unsafe_is_a_failure_and_named_first():
    row = {"scenario": "cone_near", "ok": False, "safe": False, "reason": "came within"}
    assert tuning.failure(row).startswith("unsafe on cone_near")
    assert tuning.failure(dict(row, safe=True)).startswith("failed cone_near")
    assert tuning.failure(dict(row, ok=True, safe=True)) is None


def test_dominated_needs_a_clear_margin():
    assert tuning.dominated((10.0, 0.01), [(8.0, 0.008)])
    assert not tuning.dominated((10.0, 0.01), [(8.0, 0.0095)])     # within 10 % on one
    assert not tuning.dominated((10.0, 0.01), [])


def test_invalid_gains_are_named_before_any_run():
    s = tuning.parking_suite(0, named=["cone_near"])[0]
    why = tuning.invalid_reason(s, dict(tuning.defaults("parking"), min_speed=0.3,
                                        gap_tolerance=0.005))
    assert "gap_tolerance" in why
    assert tuning.invalid_reason(s, tuning.defaults("parking")) is None


def test_a_scenario_scores_like_the_runner():
    s = tuning.parking_suite(0, named=["cone_too_close"])[0]
    row = tuning.run_scenario(s, tuning.defaults("parking"))
    assert row["ok"] and row["safe"]
    assert row["gap_error"] < 0.03 and math.isfinite(row["time_to_park"])
    # it starts nearer than min_clearance (0.22 m) and may only back away from there
    assert 0.2 < row["min_clearance"] < load_controller_params().safety.min_clearance


def test_a_line_scenario_scores_cross_track_and_pace():
    s = tuning.line_suite([4.0], distance=20.0)[0]
    row = tuning.run_scenario(s, tuning.defaults("line"))
    assert row["ok"] and row["lookahead"] == pytest.approx(6.0)
    assert 0.0 < row["rms_cross_track"] < 0.3
    assert row["lap_time_per_100m"] == pytest.approx(100.0 / row["mean_speed"])
    wide = tuning.run_scenario(s, dict(tuning.defaults("line"), lookahead_base=6.0))
    assert wide["lookahead"] == pytest.approx(8.0)


def tune(*args, cwd=REPO, timeout=600):
    out = subprocess.run([sys.executable, TUNE, "--starts", "cone_too_close", "--parking", "0",
                          *args], capture_output=True, text=True, cwd=cwd, timeout=timeout)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    return out.stdout


def test_a_small_study_writes_its_reports_and_resumes(tmp_path):
    out_dir = tmp_path / "tune"
    text = tune("--trials", "3", "--jobs", "2", "--out", str(out_dir))
    assert "this call" in text and "ETA" in text and "best" in text
    study = optuna.load_study(study_name="parking",
                              storage=f"sqlite:///{out_dir / 'study.db'}")
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    assert len(complete) == 3, [(t.number, t.state.name, t.user_attrs.get("failure"))
                                for t in study.trials]
    assert complete[0].user_attrs.get("baseline") and \
        complete[0].params == pytest.approx(tuning.defaults("parking"))
    assert len({t.user_attrs["worker"] for t in complete}) >= 1
    for name in ("pareto.png", "importances.md", "chosen.md", "summary.json",
                 "best_parking.yaml"):
        assert (out_dir / name).stat().st_size > 0, name
    gains = tuning.load_gains(str(out_dir / "best_parking.yaml"))
    assert set(gains) == set(tuning.PARKING_SPACE)
    tune("--trials", "2", "--out", str(out_dir))
    study = optuna.load_study(study_name="parking",
                              storage=f"sqlite:///{out_dir / 'study.db'}")
    assert sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials) == 5
    assert sum(bool(t.user_attrs.get("baseline")) for t in study.trials) == 1


def test_a_resumed_study_must_run_the_same_suite(tmp_path):
    tune("--trials", "1", "--out", str(tmp_path))
    out = subprocess.run([sys.executable, TUNE, "--starts", "cone_near", "--parking", "0",
                          "--trials", "1", "--out", str(tmp_path)],
                         capture_output=True, text=True, cwd=REPO, timeout=300)
    assert out.returncode != 0 and "another suite" in out.stderr


def test_ctrl_c_keeps_every_finished_trial(tmp_path):
    """SIGINT to the call's process group (what Ctrl-C sends): the running trials end FAIL
    ("interrupted"), the finished ones stay, the reports are written from them."""
    import signal
    import time
    storage = f"sqlite:///{tmp_path / 'study.db'}"
    proc = subprocess.Popen([sys.executable, TUNE, "--starts", "cone_too_close", "--parking", "0",
                             "--trials", "50", "--jobs", "2", "--out", str(tmp_path)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            cwd=REPO, start_new_session=True)
    deadline = time.time() + 300
    done = 0
    while time.time() < deadline and done < 2:
        time.sleep(1.0)
        try:
            study = optuna.load_study(study_name="parking", storage=storage)
            done = sum(t.state == optuna.trial.TrialState.COMPLETE for t in study.trials)
        except Exception:       # not created yet
            pass
    os.killpg(proc.pid, signal.SIGINT)
    text = proc.communicate(timeout=300)[0]
    assert done >= 2, text[-2000:]
    study = optuna.load_study(study_name="parking", storage=storage)
    states = [t.state for t in study.trials]
    assert optuna.trial.TrialState.RUNNING not in states, text[-2000:]
    assert states.count(optuna.trial.TrialState.COMPLETE) >= done
    assert len(states) < 50
    assert "interrupted" in text and (tmp_path / "best_parking.yaml").is_file()
