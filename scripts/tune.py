#!/usr/bin/env python3
"""Tune the controller's gains: an Optuna study over the offline scenario suite (no ROS).

    scripts/tune.py --trials 60 --jobs 2                       # parking, results/tune/
    scripts/tune.py --trials 0                                  # only the reports, from the study
    scripts/tune.py --robot-file my_robot.yaml --study parking-my_robot --trials 60
    scripts/tune.py --mode line --line-speeds 2,4 --trials 30
    scripts/tune.py --storage postgresql://user:pw@host/db --trials 100 --jobs 2   # many machines

Each trial picks gains (evaluation/tuning.py SPACES) with a multi-objective sampler (TPE or
NSGA-II), runs the suite's scenarios in order on the runner scripts/evaluate.py uses and
scores them: parking minimises the mean time to park [s] and the mean |gap - target_gap| [m];
line following the mean RMS cross-track [m] and the mean time per 100 m [s]. A run that came
within min_clearance of the cone fails the trial (state FAIL, "unsafe"); a start not parked,
or a trial whose first --prune-after scenarios are already dominated by a finished trial,
ends early (PRUNED). The study lives in --storage (default sqlite results/tune/study.db),
so a second call resumes it; the first call enqueues the params' defaults as trial 0, the
baseline. Ctrl-C keeps every finished trial. Writes to --out:

  pareto.png              the front (time vs precision, colour: the closest approach to the cone)
  importances.md/.png     parameter importances per objective (PED-ANOVA)
  chosen.md               the chosen trial's per-scenario figures next to the baseline's
  best_<mode>.yaml        the chosen gains as an overlay: roslaunch ... gains_file:=FILE,
                          scripts/evaluate.py --gains FILE
  summary.json            the chosen trial, the baseline, the front
"""
import argparse
import math
import multiprocessing
import os
import signal
import socket
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "src"))

import optuna  # noqa: E402
from optuna.trial import TrialState  # noqa: E402

from evaluate import parse_speeds  # noqa: E402  (scripts/evaluate.py: "2,4" -> [2.0, 4.0])
from visual_servoing_tesse.evaluation import tuning  # noqa: E402
from visual_servoing_tesse.evaluation.scenarios import EvalConfig  # noqa: E402
from visual_servoing_tesse.sim.renderer import EDGE_MODES, CameraParams  # noqa: E402

DEFAULT_OUT = os.path.join("results", "tune")
#: a call stops after this many trials per complete one asked for (all pruned or failed)
MAX_ATTEMPTS = 4


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--mode", choices=tuning.MODES, default="parking")
    ap.add_argument("--trials", type=int, default=30,
                    help="complete trials to add in this call, over all --jobs (pruned and "
                         "failed ones do not count; at most 4x as many are tried; default 30; "
                         "0: only the reports)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (default 1)")
    ap.add_argument("--out", default=DEFAULT_OUT, help="output folder (default results/tune)")
    ap.add_argument("--storage", default=None,
                    help="Optuna storage URL (default sqlite:///OUT/study.db; "
                         "postgresql://user:password@host:5432/db for many machines)")
    ap.add_argument("--study", default=None,
                    help="study name (default: the mode, plus the robot file's name)")
    ap.add_argument("--sampler", choices=("tpe", "nsga2"), default="tpe",
                    help="multi-objective sampler (default tpe; nsga2 for long runs)")
    ap.add_argument("--seed", type=int, default=0, help="sampler seed (worker i: seed + i)")
    ap.add_argument("--parking", type=int, default=4,
                    help="random parking starts in the suite (default 4: seeds 0-3)")
    ap.add_argument("--start-seed", type=int, default=0, help="first random start's seed")
    ap.add_argument("--no-named", action="store_true", help="no named parking starts")
    ap.add_argument("--starts", default=None,
                    help="only these named parking starts, comma-separated (default: all)")
    ap.add_argument("--line-speeds", type=parse_speeds, default=[2.0, 4.0],
                    help="[m/s] line suite speeds (default 2,4)")
    ap.add_argument("--line-distance", type=float, default=100.0, help="[m] per line run")
    ap.add_argument("--line-track", default="line_follower_flat")
    ap.add_argument("--camera", choices=("seg", "rgb"), default="seg",
                    help="the camera perception sees (default seg)")
    ap.add_argument("--edges", choices=EDGE_MODES, default="centre",
                    help="the simulator's edge convention (default centre)")
    ap.add_argument("--robot-file", default=None,
                    help="robot description (default params/robot.yaml): the simulated car "
                         "and the controller's, like the launch files' robot_file:=")
    ap.add_argument("--prune-after", type=int, default=3,
                    help="scenarios after which a dominated trial is pruned (default 3)")
    ap.add_argument("--timeout", type=float, default=None,
                    help="[s] wall time after which no new trial starts")
    return ap


# ----------------------------------------------------------------------- the study's setup
def study_name(args) -> str:
    if args.study:
        return args.study
    if args.robot_file:
        return f"{args.mode}-{os.path.splitext(os.path.basename(args.robot_file))[0]}"
    return args.mode


def storage_url(args) -> str:
    if args.storage:
        return args.storage
    os.makedirs(args.out, exist_ok=True)
    return "sqlite:///" + os.path.abspath(os.path.join(args.out, "study.db"))


def make_storage(url: str):
    """An RDB storage; SQLite waits for a lock (several local workers) instead of failing.
    A plain postgresql:// URL goes through psycopg2 (requirements.txt's driver; SQLAlchemy
    2.1 would otherwise look for psycopg 3)."""
    if url.startswith("sqlite"):
        return optuna.storages.RDBStorage(url, engine_kwargs={"connect_args": {"timeout": 60}})
    if url.startswith(("postgresql://", "postgres://")):
        url = "postgresql+psycopg2://" + url.split("://", 1)[1]
    return optuna.storages.RDBStorage(url, heartbeat_interval=60, grace_period=180)


def suite_of(args):
    cam = CameraParams(edges=args.edges)
    _, robot_kw = tuning.robot_config(args.robot_file)
    base = EvalConfig(camera=cam, camera_mode=args.camera, **robot_kw)
    if args.mode == "parking":
        named = [] if args.no_named else (
            [n for n in args.starts.split(",") if n.strip()] if args.starts else None)
        return tuning.parking_suite(args.parking, args.start_seed, named, base)
    return tuning.line_suite(args.line_speeds, args.line_distance, args.line_track, base)


def suite_key(args, suite) -> dict:
    """What a study's trials are comparable on: a resumed study must run the same suite."""
    return {"mode": args.mode, "scenarios": [s.name for s in suite], "camera": args.camera,
            "edges": args.edges, "robot_file": os.path.abspath(args.robot_file)
            if args.robot_file else "params/robot.yaml",
            "line_distance": args.line_distance if args.mode == "line" else None}


def sampler_of(args, worker: int):
    seed = args.seed + worker
    if args.sampler == "nsga2":
        return optuna.samplers.NSGAIISampler(population_size=16, seed=seed)
    return optuna.samplers.TPESampler(multivariate=True, constant_liar=True,
                                      n_startup_trials=10, seed=seed)


def open_study(args, worker: int = 0):
    directions = ["minimize"] * len(tuning.OBJECTIVES[args.mode])
    return optuna.create_study(study_name=study_name(args), storage=make_storage(storage_url(args)),
                               sampler=sampler_of(args, worker), directions=directions,
                               load_if_exists=True)


def prepare(args, suite) -> None:
    """Create the study (or check a resumed one runs the same suite); a new one gets
    the params' defaults as its first trial (the baseline)."""
    study = open_study(args)
    key = suite_key(args, suite)
    old = study.user_attrs.get("suite")
    if old is None:
        study.set_user_attr("suite", key)
        study.set_user_attr("objectives", [f"{n} [{u}]" for n, u in
                                           tuning.OBJECTIVES[args.mode]])
        study.enqueue_trial(tuning.defaults(args.mode, suite[0].cfg),
                            user_attrs={"baseline": True})
    elif old != key:
        raise SystemExit(f"tune: study {study_name(args)!r} in {storage_url(args)} was run on "
                         f"another suite ({old}); this call's is {key}: give another --study")


# --------------------------------------------------------------------------- one trial
def suggest(trial, mode: str) -> dict:
    return {k: trial.suggest_float(k, lo, hi, log=log)
            for k, (lo, hi, log) in tuning.SPACES[mode].items()}


def partial_values(mode: str, trials, k: int):
    """Objectives over the first ``k`` scenarios of each finished trial."""
    out = []
    for t in trials:
        rows = t.user_attrs.get("scenarios", [])[:k]
        if len(rows) == k:
            out.append(tuning.objectives(mode, rows))
    return out


def run_trial(study, trial, args, suite):
    """Play the suite with the trial's gains -> (state, values, note)."""
    gains = suggest(trial, args.mode)
    bad = tuning.invalid_reason(suite[0], gains)
    if bad:
        trial.set_user_attr("failure", f"invalid: {bad}")
        return TrialState.FAIL, None, "invalid gains"
    rows = []
    for i, scenario in enumerate(suite, 1):
        row = tuning.run_scenario(scenario, gains)
        rows.append(row)
        trial.set_user_attr("scenarios", rows)
        why = tuning.failure(row)
        if why:
            trial.set_user_attr("failure", why)
            unsafe = not row["safe"]
            return (TrialState.FAIL if unsafe else TrialState.PRUNED), None, why
        if i == args.prune_after and i < len(suite):
            done = study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))
            if tuning.dominated(tuning.objectives(args.mode, rows),
                                partial_values(args.mode, done, i)):
                trial.set_user_attr("failure", f"dominated after {i} scenarios")
                return TrialState.PRUNED, None, f"dominated after {i} scenarios"
    values = tuning.objectives(args.mode, rows)
    trial.set_user_attr("min_clearance", min(r.get("min_clearance", math.inf) for r in rows))
    return TrialState.COMPLETE, values, "ok"


def _fmt_values(mode, values) -> str:
    return ", ".join(f"{n} {v:.4g} {u}" for (n, u), v in zip(tuning.OBJECTIVES[mode], values))


def progress(study, args, done: int, budget: int, t0: float) -> str:
    trials = study.get_trials(deepcopy=False)
    states = {s: sum(t.state == s for t in trials) for s in (TrialState.COMPLETE,
                                                            TrialState.PRUNED, TrialState.FAIL)}
    best = []
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    for i, (name, unit) in enumerate(tuning.OBJECTIVES[args.mode]):
        if complete:
            b = min(complete, key=lambda t: t.values[i])
            best.append(f"{name} {b.values[i]:.4g} {unit} (#{b.number})")
    elapsed = time.time() - t0
    eta = elapsed / done * max(0, budget - done) if done else math.nan
    return (f"this call {done}/{budget} complete, study {states[TrialState.COMPLETE]} complete "
            f"{states[TrialState.PRUNED]} pruned {states[TrialState.FAIL]} failed | best "
            + ("; ".join(best) or "-") + f" | ETA {_hms(eta)}")


def _hms(s: float) -> str:
    if not math.isfinite(s):
        return "?"
    return f"{int(s // 60)}m{int(s % 60):02d}s"


def worker(args, worker_index: int, claimed, finished, attempts, budget: int,
           t0: float, ask_lock) -> None:
    """Ask, run, tell until this call's budget of complete trials is reached (shared
    counters: claimed = complete + running, attempts = every trial asked). ``ask_lock``
    lets one worker of this call ask at a time: on SQLite, Optuna's pop of an enqueued
    trial (the baseline) is a read then a write, not atomic: two workers asking at once can
    both get trial 0 (the second one's next write raises UpdateFinishedTrialError, and the
    call ends a complete trial short). PostgreSQL locks the row itself."""
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    suite = suite_of(args)
    study = open_study(args, worker_index)
    while args.timeout is None or time.time() - t0 < args.timeout:
        with claimed.get_lock():
            if claimed.value >= budget or attempts.value >= MAX_ATTEMPTS * budget:
                return
            claimed.value += 1
            attempts.value += 1
        # Ctrl-C reaches this worker only while a trial runs (blocked while the study asks and
        # is told): an interrupt inside ask() or tell() would leave the trial RUNNING forever
        signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        with ask_lock:
            trial = study.ask()
        # host:pid of the tune.py call/worker index: which machine and call ran it
        trial.set_user_attr("worker", f"{socket.gethostname()}:{os.getppid()}/{worker_index}")
        tw = time.time()
        try:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)
            state, values, note = run_trial(study, trial, args, suite)
            signal.pthread_sigmask(signal.SIG_BLOCK, STOP_SIGNALS)
        except KeyboardInterrupt:
            for sig in (signal.SIGINT, signal.SIGTERM):     # a second one must not lose it
                signal.signal(sig, signal.SIG_IGN)
            trial.set_user_attr("failure", "interrupted (Ctrl-C)")
            study.tell(trial, state=TrialState.FAIL)
            return
        if values:
            study.tell(trial, values)
            with finished.get_lock():
                finished.value += 1
        else:
            study.tell(trial, state=state)
            with claimed.get_lock():
                claimed.value -= 1           # a pruned or failed trial does not count
        head = (f"[tune] #{trial.number} {state.name} "
                + (_fmt_values(args.mode, values) if values else note)
                + f" ({time.time() - tw:.0f} s)")
        print(head + " | " + progress(study, args, finished.value, budget, t0), flush=True)
        signal.pthread_sigmask(signal.SIG_UNBLOCK, STOP_SIGNALS)   # a pending Ctrl-C lands here


#: what stops a call: Ctrl-C and kill's default
STOP_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def stop_on_signals() -> None:
    """Ctrl-C (SIGINT) and SIGTERM raise KeyboardInterrupt, also in a call started in the
    background (where the shell leaves SIGINT ignored): the running trial is told FAIL."""
    def interrupt(signum, frame):
        raise KeyboardInterrupt
    for sig in STOP_SIGNALS:
        signal.signal(sig, interrupt)


def _worker_main(args, i, claimed, finished, attempts, budget, t0, ask_lock) -> None:
    stop_on_signals()
    try:
        worker(args, i, claimed, finished, attempts, budget, t0, ask_lock)
    except KeyboardInterrupt:
        pass


# ----------------------------------------------------------------------------- reports
def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    stop_on_signals()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    os.makedirs(args.out, exist_ok=True)
    suite = suite_of(args)
    prepare(args, suite)
    t0 = time.time()
    budget = max(0, args.trials)
    if budget:
        names = ", ".join(s.name for s in suite)
        print(f"tune: {budget} complete trials of {len(suite)} scenarios ({names}) on "
              f"{args.jobs} worker(s), study {study_name(args)!r} in {storage_url(args)}",
              flush=True)
        ctx = multiprocessing.get_context("spawn")
        claimed, finished, attempts = (ctx.Value("i", 0) for _ in range(3))
        ask_lock = ctx.Lock()
        procs = [ctx.Process(target=_worker_main,
                             args=(args, i, claimed, finished, attempts, budget, t0, ask_lock))
                 for i in range(max(1, args.jobs))]
        for p in procs:
            p.start()
        try:
            for p in procs:
                p.join()
        except KeyboardInterrupt:
            print("tune: interrupted: the workers tell their running trial FAIL and stop; "
                  "every finished trial stays in the study", flush=True)
            for p in procs:
                if p.is_alive():
                    os.kill(p.pid, signal.SIGINT)   # a SIGTERM reached this process only
            for p in procs:
                p.join()
        broken = [p.exitcode for p in procs if p.exitcode not in (0, None)]
        if broken:
            print(f"tune: {len(broken)} worker(s) stopped with an error (above; exit codes "
                  f"{broken})", file=sys.stderr, flush=True)
    else:
        broken = []
    from tune_report import report       # matplotlib only once the trials are done
    rc = report(args, open_study(args), suite, time.time() - t0, storage_url(args))
    return 1 if broken else rc


if __name__ == "__main__":
    sys.exit(main())
