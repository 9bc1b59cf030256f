#!/usr/bin/env python3
"""Presets compared over several seeds of a crushing oedometer: the mean of each measure, its
scatter between seeds, and each preset's difference to the first with its standard error.

  scripts/seed_ensemble.py --scene SCENE --out DIR --presets reference,production --seeds 2,3,4,5,6
        [--slope-range 8e6:21e6 ...] [--e-at 10e6,20e6] [--set "Section/name=value" ...]
        [--jobs 2] [--demfe build/apps/demfe]

Why: a crushing oedometer compresses in avalanches, and one run's post-yield slope is one path
of a chaotic staircase (docs/accuracy_cost.md: about 7 % between paths of the 620-grain
specimen). A preset's effect on the slope below that is told only by the mean over seeds.
Each seed (Scene/seed) draws another specimen and other grain strengths.

Runs DIR/PRESET_sSEED for every preset and seed (a preset given as a file is named after it),
--jobs at a time, each on one thread unless --set gives Scene/threads. A run directory that
already holds a completed run is reused, after checking that its resolved scene.prm has the
seed and every --set value and that its log names the same preset; so the summary can be
regenerated, and an interrupted ensemble completed, with the same command.

Per run, from summary.json, stages.csv and analysis.json:
  steps, wall_s        the run's cost (the steps do not drift with the machine's speed)
  particles, yield_MPa, D   particle count at the end, yield stress and fractal dimension
  slope                the post-yield log e-log sigma slope of analysis.json (its own range)
  slope_LO_HI          log e against log sigma_v over the loading stages whose targets lie in
                       each --slope-range [Pa] (the same stages for every run)
  e_SIGMA              e at the loading stage of each --e-at target [Pa]
Per preset: mean, standard deviation between seeds and standard error of the mean. Against
the first preset (a): the ratio of the means minus one, mean_b / mean_a - 1, with its standard
error sqrt(se_a^2 + se_b^2) / |mean_a| (first order), and the mean of the per-seed ratios minus
one with its standard error (the seeds paired; a pair shares a specimen and strengths, not a
path). Both are positive where b's measure is larger in magnitude: a steeper slope is positive.
Writes DIR/ensemble_runs.csv, DIR/ensemble.md and DIR/ensemble.png (each run's slopes
against its steps, one colour per preset, the means with their standard errors).

A run that fails (a stability guard, say) does not stop the others: the ensemble goes on, the
failed run's measures are left empty, the means and the paired ratios are taken over the runs
that completed, ensemble.md lists each failed run with demfe's message, and the script exits
with status 1 once the outputs are written.
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from accuracy_study import (ROOT, RunFailed, check_completed_run, compression_slope,  # noqa: E402
                            demfe_run, oedometer_result)

# A loading stage belongs to a target within the servo's stage tolerance (1 % at most in the
# presets); 2 % is below the gap between successive targets of 1 MPa up to 30 MPa (3 %), and is
# the margin compression_slope uses for its range.
TARGET_MARGIN = 0.02


class InputError(Exception):
    pass


def parse_range(text):
    try:
        lo, hi = (float(x) for x in text.split(":"))
    except ValueError:
        raise InputError(f"--slope-range {text}: expected LO:HI in Pa, e.g. 8e6:21e6")
    if not 0 < lo < hi:
        raise InputError(f"--slope-range {text}: expected 0 < LO < HI [Pa]")
    return lo, hi


def parse_list(text, what, cast):
    try:
        values = [cast(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise InputError(f"{what} {text}: expected a comma-separated list")
    if not values:
        raise InputError(f"{what} {text}: empty")
    if len(set(values)) != len(values):
        raise InputError(f"{what} {text}: a value is given twice")
    return values


def preset_label(preset):
    return os.path.splitext(os.path.basename(preset))[0]


def preset_path(preset):
    """The file demfe reads for a preset: a shipped name (apps/presets/NAME.prm) or a file."""
    if "/" in preset or preset.endswith(".prm"):
        return os.path.abspath(preset)
    return os.path.join(ROOT, "apps", "presets", preset + ".prm")


def run_sets(user_sets, seed):
    sets = list(user_sets)
    if not any(s.split("=", 1)[0] == "Scene/threads" for s in sets):
        sets.append("Scene/threads=1")
    return sets + [f"Scene/seed={seed}"]


def reusable(out, preset, sets):
    """True if `out` holds a completed run of this preset and these settings; False if it holds
    no run; stops if it holds another run (never overwrite or mix a result silently)."""
    if not os.path.exists(os.path.join(out, "summary.json")):
        return False
    check_completed_run(out, sets, "reused run")
    with open(os.path.join(out, "log.txt")) as f:
        first = f.readline()
    want = preset_path(preset)
    named = first.rstrip().rsplit(" with the preset ", 1)
    if len(named) != 2 or os.path.realpath(named[1]) != os.path.realpath(want):
        raise SystemExit(f"reused run {out}: its log's first line ({first.strip()}) does not name the preset {want}")
    return True


def stage_e(result, target):
    for t, (_, e) in result["stages"].items():
        if abs(t - target) <= TARGET_MARGIN * target:
            return e
    return float("nan")


def measures(out, ranges, e_targets):
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    analysis_path = os.path.join(out, "analysis.json")
    if not os.path.exists(analysis_path):
        raise SystemExit(f"{out}: no analysis.json (the run has no crushing to analyse)")
    with open(analysis_path) as f:
        analysis = json.load(f)
    result = oedometer_result(out)
    line = analysis.get("compression") or {}
    m = {"steps": float(summary["steps"]), "wall_s": float(summary["wall_s"]),
         "particles": float(analysis.get("particles", float("nan"))),
         "yield_MPa": line.get("yield_stress_Pa", float("nan")) / 1e6,
         "D": analysis.get("fractal", {}).get("dimension", float("nan")),
         "slope": line.get("log_e_log_sigma", {}).get("slope", float("nan"))}
    for lo, hi in ranges:
        # log e against log sigma_v over the loading stages with targets in [lo, hi].
        m[range_name(lo, hi)] = compression_slope(result, sorted(result["stages"]), (lo, hi))
    for t in e_targets:
        m[e_name(t)] = stage_e(result, t)
    return m


def range_name(lo, hi):
    return f"slope_{lo / 1e6:g}_{hi / 1e6:g}MPa"


def e_name(target):
    return f"e_{target / 1e6:g}MPa"


def mean_sd_se(values):
    v = [x for x in values if math.isfinite(x)]
    n = len(v)
    if n == 0:
        return float("nan"), float("nan"), float("nan"), 0
    mean = sum(v) / n
    if n == 1:
        return mean, float("nan"), float("nan"), 1
    sd = math.sqrt(sum((x - mean) ** 2 for x in v) / (n - 1))
    return mean, sd, sd / math.sqrt(n), n


def summarise(runs, presets, seeds, names):
    """{preset: {name: (mean, sd, se, n)}} and, for each later preset, {name: (difference of
    means, its se, paired mean ratio - 1, its se)} relative to the first preset."""
    stats = {p: {k: mean_sd_se([runs[(p, s)][k] for s in seeds]) for k in names} for p in presets}
    base = presets[0]
    diffs = {}
    for p in presets[1:]:
        diffs[p] = {}
        for k in names:
            ma, _, sea, _ = stats[base][k]
            mb, _, seb, _ = stats[p][k]
            rel = mb / ma - 1 if ma else float("nan")
            rel_se = math.hypot(sea, seb) / abs(ma) if ma else float("nan")
            ratios = [runs[(p, s)][k] / runs[(base, s)][k] - 1 for s in seeds if runs[(base, s)][k]]
            pm, _, pse, _ = mean_sd_se(ratios)
            diffs[p][k] = (rel, rel_se, pm, pse)
    return stats, diffs


def fmt(x, digits=4):
    return "" if not math.isfinite(x) else f"{x:.{digits}g}"


def write_outputs(out, runs, presets, seeds, names, stats, diffs, ranges, failed):
    with open(os.path.join(out, "ensemble_runs.csv.tmp"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["preset", "seed"] + names)
        for p in presets:
            for s in seeds:
                w.writerow([preset_label(p), s] + [repr(runs[(p, s)][k]) for k in names])
    os.replace(os.path.join(out, "ensemble_runs.csv.tmp"), os.path.join(out, "ensemble_runs.csv"))

    lines = ["| preset | seed | " + " | ".join(names) + " |", "|---|---|" + "---|" * len(names)]
    for p in presets:
        for s in seeds:
            lines.append(f"| {preset_label(p)} | {s} | " + " | ".join(fmt(runs[(p, s)][k]) for k in names) + " |")
    if failed:
        lines += ["", "Failed runs (their measures left empty, out of the means and the paired ratios):", ""]
        lines += [f"- {preset_label(p)}, seed {s}: {msg}" for (p, s), msg in sorted(failed.items())]
    lines += ["", f"Over the seeds {', '.join(map(str, seeds))}: mean ± standard deviation (standard error of the mean)", "",
              "| measure | " + " | ".join(preset_label(p) for p in presets) + " |", "|---|" + "---|" * len(presets)]
    for k in names:
        lines.append(f"| {k} | " + " | ".join(f"{fmt(m)} ± {fmt(sd, 2)} ({fmt(se, 2)})" for m, sd, se, _ in
                                               (stats[p][k] for p in presets)) + " |")
    for p in presets[1:]:
        lines += ["", f"{preset_label(p)} against {preset_label(presets[0])}: ratio of the means − 1 "
                  "(standard error); mean of the per-seed ratios − 1 (standard error)", "",
                  "| measure | ratio of the means − 1 | paired |", "|---|---|---|"]
        for k in names:
            rel, rel_se, pm, pse = diffs[p][k]
            lines.append(f"| {k} | {100 * rel:+.1f} % ({100 * rel_se:.1f} %) | {100 * pm:+.1f} % ({100 * pse:.1f} %) |")
    with open(os.path.join(out, "ensemble.md.tmp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(os.path.join(out, "ensemble.md.tmp"), os.path.join(out, "ensemble.md"))

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from plot_run import save
    slopes = ["slope"] + [range_name(lo, hi) for lo, hi in ranges]
    fig, axes = plt.subplots(1, len(slopes), figsize=(4.5 * len(slopes), 4), squeeze=False)
    for ax, k in zip(axes[0], slopes):
        for i, p in enumerate(presets):
            xs = [runs[(p, s)]["steps"] for s in seeds]
            ys = [runs[(p, s)][k] for s in seeds]
            ax.plot(xs, ys, "o", color=f"C{i}", label=preset_label(p))
            m, _, se, _ = stats[p][k]
            ms, _, ses, _ = stats[p]["steps"]
            ax.errorbar([ms], [m], xerr=[ses], yerr=[se], fmt="s", color=f"C{i}", ms=9, capsize=4)
        ax.set_xlabel("steps")
        ax.set_ylabel(k.replace("_", " ") + " [-]")
        ax.legend()
    fig.suptitle("runs (circles) and means with standard errors (squares)")
    fig.tight_layout()
    save(fig, os.path.join(out, "ensemble.png"))
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--presets", required=True, help="comma-separated accuracy presets; the first is compared with")
    ap.add_argument("--seeds", required=True, help="comma-separated values of Scene/seed")
    ap.add_argument("--slope-range", action="append", default=[], help="LO:HI [Pa], repeatable")
    ap.add_argument("--e-at", default="10e6,20e6", help="comma-separated stage targets [Pa]")
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--jobs", type=int, default=2, help="runs at once [-]")
    ap.add_argument("--demfe", default=os.path.join(ROOT, "build", "apps", "demfe"))
    a = ap.parse_args()
    try:
        presets = parse_list(a.presets, "--presets", str)
        seeds = parse_list(a.seeds, "--seeds", int)
        ranges = [parse_range(r) for r in a.slope_range]
        e_targets = parse_list(a.e_at, "--e-at", float)
        if a.jobs < 1:
            raise InputError(f"--jobs {a.jobs}: expected at least 1")
        for p in presets:
            if not os.path.isfile(preset_path(p)):
                raise InputError(f"--presets: {p}: no such preset ({preset_path(p)})")
        for s in a.set:
            if "=" not in s or "/" not in s.split("=", 1)[0]:
                raise InputError(f"--set {s}: expected Section/name=value")
            if s.split("=", 1)[0] == "Scene/seed":
                raise InputError(f"--set {s}: the seeds are given by --seeds")
    except InputError as e:
        raise SystemExit(str(e))
    os.makedirs(a.out, exist_ok=True)

    jobs = []
    for p in presets:
        for s in seeds:
            out = os.path.join(a.out, f"{preset_label(p)}_s{s}")
            sets = run_sets(a.set, s)
            if reusable(out, p, sets):
                print(f"{out}: reused")
            else:
                if not os.access(a.demfe, os.X_OK):
                    raise SystemExit(f"--demfe {a.demfe}: not an executable (build first, or give its path)")
                jobs.append((p, s, out, sets))

    failed = {}  # (preset, seed): demfe's message

    def one(job):
        p, s, out, sets = job
        try:
            wall, steps = demfe_run(a.demfe, a.scene, out, sets, preset_path(p))
        except RunFailed as e:
            failed[(p, s)] = str(e)
            print(f"{out}: the run failed: {e}", flush=True)
            return
        print(f"{out}: {steps} steps in {wall:.0f} s", flush=True)

    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as pool:
        for f in [pool.submit(one, j) for j in jobs]:
            f.result()

    done = {(p, s): measures(os.path.join(a.out, f"{preset_label(p)}_s{s}"), ranges, e_targets)
            for p in presets for s in seeds if (p, s) not in failed}
    if not done:
        raise SystemExit(f"all {len(failed)} runs failed; nothing to summarise")
    names = list(next(iter(done.values())))
    runs = {(p, s): done.get((p, s), dict.fromkeys(names, float("nan"))) for p in presets for s in seeds}
    stats, diffs = summarise(runs, presets, seeds, names)
    write_outputs(a.out, runs, presets, seeds, names, stats, diffs, ranges, failed)
    with open(os.path.join(a.out, "ensemble.md")) as f:
        print(f.read())
    if failed:
        raise SystemExit(f"{len(failed)} of {len(runs)} runs failed (listed in {os.path.join(a.out, 'ensemble.md')}); "
                         "the summary is over the runs that completed")


if __name__ == "__main__":
    main()
