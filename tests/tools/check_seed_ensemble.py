#!/usr/bin/env python3
"""Test of scripts/seed_ensemble.py:

  check_seed_ensemble.py SEED_ENSEMBLE_PY DEMFE SCENE WORK_DIR

1. Hand-made completed runs of two presets over three seeds, each compressing as an exact power
   law e = e_1 (sigma / 1 MPa)^-k with its own k: the script must reuse them (its --demfe points
   nowhere, so running anything fails), recover every -k over a --slope-range to 1e-9 (a
   least-squares fit of exact power laws; the slack is round-off in the logs of 17-digit
   numbers), and give the means, standard deviations, standard errors and paired ratios that
   are computed here by hand, to 1e-9 relative.
2. Refusals (non-zero exit, naming the cause): a reused run made with another --set value, a
   reused run of another preset, a missing run with no demfe to make it, a reversed slope
   range, Scene/seed given by --set.
   A run that fails (demfe = /bin/false) does not stop the ensemble: the outputs are written
   with that run listed as failed and left out of its preset's mean and the paired ratios, and
   the exit status is non-zero.
3. The short crushing oedometer (SCENE) over seeds 1 and 2 with the production preset, two at a
   time: both runs complete, the two seeds draw different specimens (their voids ratios at the
   first stage differ), and running the same command again reuses both.
"""
import csv
import json
import math
import os
import shutil
import sys

from script_check import fail, run

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PRESETS = {"reference": os.path.join(ROOT, "apps", "presets", "reference.prm"),
           "production": os.path.join(ROOT, "apps", "presets", "production.prm")}
# Exponents k of each hand-made run, by preset and seed, and their costs (steps).
K = {("reference", 1): 0.40, ("reference", 2): 0.42, ("reference", 3): 0.47,
     ("production", 1): 0.44, ("production", 2): 0.43, ("production", 3): 0.50}
STEPS = {("reference", 1): 1000, ("reference", 2): 1200, ("reference", 3): 1400,
         ("production", 1): 500, ("production", 2): 700, ("production", 3): 600}
SEEDS = [1, 2, 3]
SET = "Numerics/density scaling step=5e-7"


def make_run(path, preset, seed, k, steps, density_step="5e-7"):
    os.makedirs(path)
    with open(os.path.join(path, "summary.json"), "w") as f:
        json.dump({"status": "completed", "steps": steps, "wall_s": steps / 10.0}, f)
    with open(os.path.join(path, "log.txt"), "w") as f:
        f.write(f"demfe run of scene.prm into {path} with the preset {PRESETS[preset]}\n")
    with open(os.path.join(path, "scene.prm"), "w") as f:
        f.write(f"subsection Scene\n  set seed = {seed}\n  set threads = 1\nend\n"
                f"subsection Numerics\n  set density scaling step = {density_step}\nend\n")
    with open(os.path.join(path, "stages.csv"), "w") as f:
        f.write("stage,step,sigma_target_Pa,sigma_v_Pa,e\n")
        for i in range(1, 31):
            sigma = i * 1e6 * (1 + 0.003 * (-1) ** i)  # within the servo's tolerance of the target
            f.write("%d,%d,%.17g,%.17g,%.17g\n" % (i, 10 * i, i * 1e6, sigma, 0.9 * (sigma / 1e6) ** -k))
    with open(os.path.join(path, "analysis.json"), "w") as f:
        json.dump({"particles": 1000 + seed, "fractal": {"dimension": 2.5},
                   "compression": {"yield_stress_Pa": 7e6, "fit_sigma_min_Pa": 8e6, "fit_sigma_max_Pa": 30e6,
                                   "log_e_log_sigma": {"slope": -k}}}, f)


def stats(values):
    n = len(values)
    mean = sum(values) / n
    sd = math.sqrt(sum((v - mean) ** 2 for v in values) / (n - 1))
    return mean, sd, sd / math.sqrt(n)


def close(a, b, what, rel=1e-9):
    if not abs(a - b) <= rel * max(abs(a), abs(b)):
        fail(f"{what}: {a!r}, expected {b!r}")


def ensemble(script, out, *extra, demfe="/nonexistent/demfe", scene="scene.prm", seeds="1,2,3",
             presets="reference,production"):
    return run(script, "--scene", scene, "--out", out, "--presets", presets, "--seeds", seeds,
               "--demfe", demfe, "--set", SET, *extra)


def expect_refusal(r, words, what):
    if r.returncode == 0:
        fail(what + ": accepted")
    msg = r.stderr + r.stdout
    for w in words:
        if w not in msg:
            fail(f"{what}: message does not name {w!r}: {msg.strip()}")


def main():
    if len(sys.argv) != 5:
        fail("usage: check_seed_ensemble.py SEED_ENSEMBLE_PY DEMFE SCENE WORK_DIR")
    script, demfe, scene, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)

    # 1. Hand-made runs, reused.
    good = os.path.join(work, "good")
    for (p, s), k in K.items():
        make_run(os.path.join(good, f"{p}_s{s}"), p, s, k, STEPS[(p, s)])
    r = ensemble(script, good, "--slope-range", "8e6:21e6")
    if r.returncode != 0:
        fail("the hand-made runs were refused: " + r.stderr)
    with open(os.path.join(good, "ensemble_runs.csv")) as f:
        rows = {(row["preset"], int(row["seed"])): row for row in csv.DictReader(f)}
    if set(rows) != set(K):
        fail(f"ensemble_runs.csv has the runs {sorted(rows)}, expected {sorted(K)}")
    for key, k in K.items():
        close(float(rows[key]["slope_8_21MPa"]), -k, f"slope over 8-21 MPa of {key}")
        close(float(rows[key]["e_10MPa"]), 0.9 * (10 * (1 + 0.003)) ** -k, f"e at 10 MPa of {key}")
    for name in ("ensemble.md", "ensemble.png"):
        if not os.path.exists(os.path.join(good, name)):
            fail(name + " not written")
    md = open(os.path.join(good, "ensemble.md")).read()
    ref = stats([-K[("reference", s)] for s in SEEDS])
    prod = stats([-K[("production", s)] for s in SEEDS])
    ratio = prod[0] / ref[0] - 1
    ratio_se = math.hypot(ref[2], prod[2]) / abs(ref[0])
    paired = stats([K[("production", s)] / K[("reference", s)] - 1 for s in SEEDS])
    steps_ratio = stats([STEPS[("production", s)] for s in SEEDS])[0] / stats([STEPS[("reference", s)] for s in SEEDS])[0] - 1
    want_rows = [
        "| slope_8_21MPa | %.4g ± %.2g (%.2g) | %.4g ± %.2g (%.2g) |" % (ref + prod),
        "| slope_8_21MPa | %+.1f %% (%.1f %%) | %+.1f %% (%.1f %%) |" % (100 * ratio, 100 * ratio_se, 100 * paired[0], 100 * paired[2]),
        "| steps | %+.1f %% (" % (100 * steps_ratio),
    ]
    for w in want_rows:
        if w not in md:
            fail(f"ensemble.md lacks the row {w!r}:\n{md}")
    if ratio <= 0:
        fail("the hand-made production is steeper, so its ratio must be positive")

    # 2. Refusals.
    other = os.path.join(work, "other_set")
    shutil.copytree(good, other)
    shutil.rmtree(os.path.join(other, "production_s2"))
    make_run(os.path.join(other, "production_s2"), "production", 2, 0.43, 700, density_step="1e-6")
    expect_refusal(ensemble(script, other), ["production_s2", "density scaling step", "1e-6"], "a run with another --set value")
    wrong = os.path.join(work, "wrong_preset")
    shutil.copytree(good, wrong)
    shutil.rmtree(os.path.join(wrong, "reference_s3"))
    make_run(os.path.join(wrong, "reference_s3"), "production", 3, 0.47, 1400)
    expect_refusal(ensemble(script, wrong), ["reference_s3", "reference.prm"], "a run of another preset")
    expect_refusal(ensemble(script, good, seeds="1,2,3,4"), ["--demfe", "/nonexistent/demfe"], "a missing run without demfe")
    expect_refusal(ensemble(script, good, "--slope-range", "21e6:8e6"), ["--slope-range", "21e6:8e6"], "a reversed range")
    expect_refusal(ensemble(script, good, "--set", "Scene/seed=4"), ["Scene/seed", "--seeds"], "a seed by --set")

    one_failed = os.path.join(work, "one_failed")
    shutil.copytree(good, one_failed)
    shutil.rmtree(os.path.join(one_failed, "production_s3"))
    for name in ("ensemble.md", "ensemble_runs.csv"):
        os.remove(os.path.join(one_failed, name))
    r = ensemble(script, one_failed, "--slope-range", "8e6:21e6", demfe="/bin/false")
    expect_refusal(r, ["1 of 6 runs failed"], "an ensemble with a failed run")
    md = open(os.path.join(one_failed, "ensemble.md")).read()
    if "- production, seed 3: exit code 1" not in md:
        fail("ensemble.md does not list the failed run:\n" + md)
    prod2 = stats([-K[("production", s)] for s in (1, 2)])
    paired2 = stats([K[("production", s)] / K[("reference", s)] - 1 for s in (1, 2)])
    for w in ["| slope_8_21MPa | %.4g ± %.2g (%.2g) | %.4g ± %.2g (%.2g) |" % (ref + prod2),
              "%+.1f %% (%.1f %%) |" % (100 * paired2[0], 100 * paired2[2])]:
        if w not in md:
            fail(f"with seed 3 of production failed, ensemble.md lacks {w!r}:\n{md}")

    # 3. Real runs of the short crushing oedometer, two at a time.
    real = os.path.join(work, "real")
    r = ensemble(script, real, "--e-at", "1e6", demfe=demfe, scene=scene, seeds="1,2", presets="production")
    if r.returncode != 0:
        fail("the short crushing oedometer over two seeds failed: " + r.stderr)
    with open(os.path.join(real, "ensemble_runs.csv")) as f:
        e1 = {int(row["seed"]): float(row["e_1MPa"]) for row in csv.DictReader(f)}
    if not (math.isfinite(e1[1]) and math.isfinite(e1[2])) or e1[1] == e1[2]:
        fail(f"seeds 1 and 2 give e at 1 MPa {e1}: not two different specimens")
    r = ensemble(script, real, "--e-at", "1e6", demfe="/nonexistent/demfe", scene=scene, seeds="1,2", presets="production")
    if r.returncode != 0 or r.stdout.count("reused") != 2:
        fail("the second call did not reuse both runs: " + r.stdout + r.stderr)
    print("seed_ensemble: all checks passed")


if __name__ == "__main__":
    main()
