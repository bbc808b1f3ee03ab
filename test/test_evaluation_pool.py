"""evaluate.py on a process pool: the same figures as in one process, and the progress bar."""
import io
import json
import os
import subprocess
import sys

from visual_servoing_tesse.evaluation.pool import Progress, bar_text, run_jobs

from paths import REPO as ROOT

#: a small subset: two random parking starts, one speed run, a short line, one RGB start,
#: one start of the conventions section (under the other two edge conventions)
SUBSET = ["--parking", "2", "--no-named", "--seed", "7", "--parking-speeds", "2",
          "--speed-start", "cone_ahead", "--line-speeds", "3", "--line-distance", "20",
          "--rgb-line-seeds", "", "--stress", "0", "--rgb", "1", "--rgb-lighting", "4",
          "--conventions", "1", "--convention-blurs", "", "--camera", "640x360@60"]


def _evaluate(out, jobs):
    cmd = [sys.executable, os.path.join(ROOT, "scripts", "evaluate.py"), *SUBSET,
           "--jobs", str(jobs), "--out", str(out)]
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    return done


def _figures(out):
    summary = json.loads((out / "summary.json").read_text())
    for key in ("wall_time_s", "workers", "runs_wall_time_s"):
        summary.pop(key)
    traces = {p.name: p.read_text() for p in sorted((out / "runs").iterdir())}
    return summary, traces


def test_serial_and_parallel_runs_give_identical_figures(tmp_path):
    serial = _evaluate(tmp_path / "serial", 1)
    parallel = _evaluate(tmp_path / "parallel", 2)
    s_summary, s_traces = _figures(tmp_path / "serial")
    p_summary, p_traces = _figures(tmp_path / "parallel")
    assert len(s_traces) == 7 and s_traces.keys() == p_traces.keys()
    assert s_summary == p_summary         # exact: every float of every table and run
    for name in s_traces:
        assert s_traces[name] == p_traces[name], name
    assert "on 1 processes" in serial.stdout and "on 2 processes" in parallel.stdout
    assert "s wall on 2 processes; the runs took" in parallel.stdout
    # not a terminal: the bar is logged as lines on stderr, the last one complete
    assert "[########################] 7/7 100%" in parallel.stderr


def _square(x):
    return x * x


def test_run_jobs_returns_every_index_once():
    for n in (1, 2):
        got = dict(run_jobs(_square, [3, 1, 4, 1, 5], n))
        assert got == {0: 9, 1: 1, 2: 16, 3: 1, 4: 25}


def test_bar_text():
    assert bar_text(0, 4, 0.0, width=8) == "[........] 0/4   0%  0 s"
    assert bar_text(1, 4, 30.0, width=8) == "[##......] 1/4  25%  30 s, ~1 min 30 s left"
    assert bar_text(4, 4, 125.0, width=8) == "[########] 4/4 100%  2 min 05 s"


def test_progress_logs_the_first_and_every_tenth_off_a_terminal():
    err, out = io.StringIO(), io.StringIO()
    progress = Progress(20, stream=err, out=out)
    for i in range(20):
        progress.step(f"run {i}")
    progress.close()
    assert out.getvalue().splitlines() == [f"run {i}" for i in range(20)]
    bars = err.getvalue().splitlines()
    assert len(bars) == 11          # the first run, then each tenth
    assert bars[-1].startswith("[" + "#" * 24 + "] 20/20 100%")
