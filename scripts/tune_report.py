"""scripts/tune.py's reports from a study: the front's plot, importances, the chosen trial's
table and its gains overlay (best_<mode>.yaml), summary.json."""
import json
import os
import time
import warnings

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import optuna  # noqa: E402
from optuna.trial import TrialState  # noqa: E402

from visual_servoing_tesse.evaluation import tuning  # noqa: E402


def report_dir(args, name: str) -> str:
    """--out for the mode's default study; --out/<study> for any other."""
    return args.out if name == args.mode else os.path.join(args.out, name)


def pick(mode, complete, baseline):
    """The chosen trial: among those no worse than the baseline on every objective and on
    the secondary figures (tuning.SECONDARY: parking's mean |bearing|), else among those no
    worse on the objectives, else all complete ones, the smallest sum of objectives
    relative to the baseline's (the medians without one)."""
    if not complete:
        return None
    pool = []
    if baseline is not None:
        scale = baseline.values
        pool = [t for t in complete if all(v <= b for v, b in zip(t.values, scale))]
        extra = _secondary(mode, baseline)
        strict = [t for t in pool if all(v <= b for v, b in zip(_secondary(mode, t), extra))]
        pool = strict or pool
    if not pool:
        pool = complete
        scale = [sorted(t.values[i] for t in complete)[len(complete) // 2]
                 for i in range(len(complete[0].values))]
    return min(pool, key=lambda t: (sum(v / max(s, 1e-9) for v, s in zip(t.values, scale)),
                                    t.number))


def _secondary(mode, trial):
    rows = trial.user_attrs.get("scenarios") or []
    return tuning.secondary(mode, rows) if rows else (float("inf"),)


def pareto(complete):
    return [t for t in complete if not any(
        all(o <= v for o, v in zip(u.values, t.values)) and u.values != t.values
        for u in complete)]


def plot_front(path, mode, suite, complete, front, baseline, chosen, counts, title):
    (n0, u0), (n1, u1) = tuning.OBJECTIVES[mode]
    # parking: x time to park, y gap error in mm; line: x time per 100 m, y RMS in cm
    xi, yi, yscale, yunit = (0, 1, 1000.0, "mm") if mode == "parking" else (1, 0, 100.0, "cm")
    names = {0: f"{n0} [{u0}]", 1: f"{n1} [{u1}]"}
    fig, ax = plt.subplots(figsize=(8, 5.5))
    xs = [t.values[xi] for t in complete]
    ys = [t.values[yi] * yscale for t in complete]
    floor = suite[0].cfg.controller_params("parking").safety.min_clearance
    cs = [tuning.closest_approach(t.user_attrs.get("scenarios", []), floor) for t in complete]
    sc = ax.scatter(xs, ys, c=cs, cmap="viridis", s=36, edgecolors="none", zorder=2)
    if mode == "parking":
        fig.colorbar(sc, ax=ax, label=f"closest approach to the cone [m]\n(starts outside "
                                      f"min_clearance = {floor:g} m)")
    f = sorted(front, key=lambda t: t.values[xi])
    ax.step([t.values[xi] for t in f], [t.values[yi] * yscale for t in f], where="post",
            color="tab:red", lw=1.2, zorder=1, label=f"Pareto front ({len(f)} trials)")
    if baseline is not None:
        ax.scatter([baseline.values[xi]], [baseline.values[yi] * yscale], marker="*", s=260,
                   color="tab:orange", edgecolors="k", zorder=3,
                   label=f"today's defaults (#{baseline.number})")
    if chosen is not None:
        ax.scatter([chosen.values[xi]], [chosen.values[yi] * yscale], marker="o", s=200,
                   facecolors="none", edgecolors="tab:red", lw=2.2, zorder=4,
                   label=f"chosen (#{chosen.number})")
    ax.set_xlabel("mean " + names[xi].replace("_", " "))
    ax.set_ylabel("mean " + names[yi].split(" [")[0].replace("_", " ") + f" [{yunit}]")
    ax.set_title(f"{title}\n{counts[TrialState.COMPLETE]} complete trials (shown), "
                 f"{counts[TrialState.PRUNED]} pruned, {counts[TrialState.FAIL]} failed "
                 f"(unsafe or invalid)", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def importances(study, mode, complete):
    """{objective: {param: importance}}: PED-ANOVA (Optuna's, no scikit-learn needed), how
    much each gain decides whether a trial lands among the lowest values of an objective;
    {} with too few trials."""
    out = {}
    if len(complete) < 4:
        return out
    for i, (name, _) in enumerate(tuning.OBJECTIVES[mode]):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")     # "low target values": what is wanted
                out[name] = optuna.importance.get_param_importances(
                    study, evaluator=optuna.importance.PedAnovaImportanceEvaluator(),
                    target=lambda t, i=i: t.values[i], params=list(tuning.SPACES[mode]))
        except (RuntimeError, ValueError) as exc:
            out[name] = {"error": str(exc)}
    return out


def plot_importances(path, imps):
    ok = {k: v for k, v in imps.items() if "error" not in v}
    if not ok:
        return False
    fig, axes = plt.subplots(1, len(ok), figsize=(5 * len(ok), 4), squeeze=False)
    for ax, (name, vals) in zip(axes[0], ok.items()):
        keys = sorted(vals, key=vals.get)
        ax.barh(keys, [vals[k] for k in keys], color="tab:blue")
        ax.set_title(f"importance for {name.replace('_', ' ')}", fontsize=10)
        ax.set_xlim(0, 1)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return True


def scenario_table(mode, chosen, baseline):
    keys = (("ok", ""), ("gap", "m"), ("gap_error", "m"), ("bearing_deg", "deg"),
            ("time_to_park", "s"), ("min_clearance", "m")) if mode == "parking" else (
        ("ok", ""), ("rms_cross_track", "m"), ("max_cross_track", "m"), ("mean_speed", "m/s"),
        ("lap_time_per_100m", "s"), ("lookahead", "m"))
    base = {r["scenario"]: r for r in (baseline.user_attrs.get("scenarios", [])
                                       if baseline is not None else [])}
    head = "| scenario | " + " | ".join(f"{k} [{u}]" if u else k for k, u in keys) + " |"
    lines = [head, "|" + "---|" * (len(keys) + 1)]
    for r in chosen.user_attrs.get("scenarios", []):
        cells = []
        for k, _ in keys:
            v, b = r.get(k), base.get(r["scenario"], {}).get(k)
            cells.append(_cell(v) + (f" ({_cell(b)})" if b is not None else ""))
        lines.append(f"| {r['scenario']} | " + " | ".join(cells) + " |")
    return lines


def _cell(v) -> str:
    if isinstance(v, bool):
        return "yes" if v else "NO"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def report(args, study, suite, wall: float, url: str) -> int:
    name = study.study_name
    out = report_dir(args, name)
    os.makedirs(out, exist_ok=True)
    mode = args.mode
    trials = study.get_trials(deepcopy=False)
    counts = {s: sum(t.state == s for t in trials)
              for s in (TrialState.COMPLETE, TrialState.PRUNED, TrialState.FAIL)}
    complete = [t for t in trials if t.state == TrialState.COMPLETE]
    baseline = next((t for t in complete if t.user_attrs.get("baseline")), None)
    front = pareto(complete)
    chosen = pick(mode, complete, baseline)
    print(f"tune: study {name!r}: {counts[TrialState.COMPLETE]} complete, "
          f"{counts[TrialState.PRUNED]} pruned, {counts[TrialState.FAIL]} failed trials; "
          f"front {len(front)}")
    if chosen is None:
        print("tune: no complete trial yet: nothing to report")
        return 1
    robot = args.robot_file or "params/robot.yaml"
    plot_front(os.path.join(out, "pareto.png"), mode, suite, complete, front, baseline, chosen,
               counts, f"{name}: {len(suite)} scenarios, robot {os.path.basename(robot)}")
    imps = importances(study, mode, complete)
    plot_importances(os.path.join(out, "importances.png"), imps)
    imp_md = [f"# Parameter importances (PED-ANOVA, {len(complete)} complete trials of "
              f"{name!r})", ""]
    for obj, vals in imps.items():
        imp_md += [f"## {obj}", ""] + ([f"- {vals['error']}"] if "error" in vals else
                                       [f"- {k}: {v:.3f}" for k, v in vals.items()]) + [""]
    with open(os.path.join(out, "importances.md"), "w") as handle:
        handle.write("\n".join(imp_md) + "\n")
    vals = tuning.OBJECTIVES[mode]
    def fmt(t):
        both = list(zip(vals, t.values)) + list(zip(tuning.SECONDARY[mode],
                                                    _secondary(mode, t)))
        return ", ".join(f"{n} {v:.4g} {u}" for (n, u), v in both)
    overlay = os.path.join(out, f"best_{mode}.yaml")
    header = [f"gains chosen by scripts/tune.py (study {name!r}, trial #{chosen.number}, "
              f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())})",
              f"over {len(suite)} scenarios ({', '.join(s.name for s in suite)}), "
              f"robot {robot}:",
              f"  chosen:   {fmt(chosen)}"]
    if baseline is not None:
        header.append(f"  defaults: {fmt(baseline)}")
    launch = "parking" if mode == "parking" else "line_follower"
    header += ["loaded over params/parking.yaml (and line_follower.yaml) by",
               f"  roslaunch visual_servoing_tesse {launch}.launch gains_file:={overlay}",
               f"  scripts/evaluate.py --gains {overlay}", ""]
    gains = dict(chosen.params)
    tuning.write_overlay(overlay, gains, header)
    md = [f"# Chosen trial #{chosen.number} of {name!r}", "", f"- chosen: {fmt(chosen)}"]
    if baseline is not None:
        md.append(f"- today's defaults (#{baseline.number}): {fmt(baseline)}")
    md += [f"- overlay: {overlay}", "", "Per scenario (in brackets: the defaults'):", ""]
    md += scenario_table(mode, chosen, baseline)
    md += ["", "| gain | chosen | default |", "|---|---|---|"]
    base_params = baseline.params if baseline is not None else {}
    md += [f"| {k} | {v:.4g} | {base_params.get(k, float('nan')):.4g} |"
           for k, v in sorted(gains.items())]
    with open(os.path.join(out, "chosen.md"), "w") as handle:
        handle.write("\n".join(md) + "\n")
    summary = {"study": name, "storage": _safe_url(url), "wall_time_s": wall,
               "counts": {s.name: n for s, n in counts.items()},
               "objectives": [f"{n} [{u}]" for n, u in vals],
               "chosen": {"number": chosen.number, "values": chosen.values,
                          "params": gains, "scenarios": chosen.user_attrs.get("scenarios")},
               "baseline": None if baseline is None else {
                   "number": baseline.number, "values": baseline.values,
                   "params": baseline.params},
               "front": [{"number": t.number, "values": t.values, "params": t.params}
                         for t in front],
               "importances": imps}
    with open(os.path.join(out, "summary.json"), "w") as handle:
        json.dump(summary, handle, indent=2, default=str)
    print("\n".join(md))
    print(f"tune: wrote {out}/pareto.png, importances.md, importances.png, chosen.md, "
          f"summary.json and {overlay}")
    return 0


def _safe_url(url: str) -> str:
    """The storage URL without its password."""
    if "@" in url and "://" in url:
        scheme, rest = url.split("://", 1)
        cred, host = rest.rsplit("@", 1)
        return f"{scheme}://{cred.split(':')[0]}:***@{host}"
    return url
