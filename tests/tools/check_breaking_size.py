#!/usr/bin/env python3
"""Test of scripts/breaking_size.py:

  check_breaking_size.py BREAKING_SIZE_PY RUN_DIR WORK_DIR

1. A hand-made run whose stages follow sigma ∝ d^-0.9 and e ∝ d^0.5 exactly, d being the
   geometric mean diameter of each stage's breakages: both exponents must come back to 1e-9
   (a least-squares fit of exact power laws; the slack is round-off in log10 of six-digit
   numbers). The stages that must be left out are there too: one before the fit range, one
   with too few breakages, and an unloading stage after the largest stress whose breakages
   would spoil both fits. A breakage logged at a stage's very end belongs to that stage. The
   --png plot must be written.
2. Refusals (non-zero exit, naming the cause): too few stages to fit, a missing analysis.json.
3. The short crushing oedometer of the regression suite (RUN_DIR): every breakage up to the end
   of the loading branch is counted in exactly one stage, and the fits are finite.
"""
import csv
import json
import math
import os

from script_check import arguments, fail, run

D0 = 2e-3  # [m] breaking diameter at the first fitted stage


def make_run(path, with_analysis=True):
    os.makedirs(path)
    stages, events = [], []
    # (target [MPa], breakages, e): stage 1 before the fit range, stage 2 with too few breakages.
    for k in range(1, 7):
        sigma = 1e6 * k
        t_end = 0.01 * k
        if k == 1:
            n, d = 30, D0
        elif k == 2:
            n, d = 5, D0
        else:
            n, d = 24, D0 * (sigma / 3e6) ** (-1.0 / 0.9)  # sigma ∝ d^-0.9
        e = 0.9 * (d / D0) ** 0.5                           # e ∝ d^0.5 (stages 3-6)
        if k <= 2:
            e = 0.95
        # Half the breakages at 1.2 d, half at d/1.2: geometric mean d. The last at t_end itself.
        for j in range(n):
            events.append((t_end - 0.001 * j / n, d * (1.2 if j % 2 == 0 else 1 / 1.2)))
        stages.append((k, t_end, sigma, e))
    # Unloading to 3 MPa after the largest stress, with breakages far off both laws.
    stages.append((7, 0.07, 3e6, 0.5))
    events += [(0.065, 1e-5)] * 50
    with open(os.path.join(path, "stages.csv"), "w") as f:
        f.write("stage,step,time_s,sigma_target_Pa,sigma_v_Pa,e\n")
        for k, t, s, e in stages:
            f.write("%d,%d,%.17g,%.17g,%.17g,%.17g\n" % (k, 1000 * k, t, s, s, e))
    with open(os.path.join(path, "breakages.csv"), "w") as f:
        f.write("time_s,parent_id,origin_id,diameter_m,q_Pa,strength_Pa,generation\n")
        for i, (t, d) in enumerate(sorted(events)):
            f.write("%.17g,%d,%d,%.17g,1e7,1e7,0\n" % (t, i, i, d))
    if with_analysis:
        with open(os.path.join(path, "analysis.json"), "w") as f:
            json.dump({"hardening_exponent_b": 0.9, "compression": {
                "fit_sigma_min_Pa": 2e6, "fit_sigma_max_Pa": 6e6,
                "log_e_log_sigma": {"slope": -0.55}}}, f)


def main():
    script, real_run, work = arguments()

    # 1. Exact power laws.
    good = os.path.join(work, "good")
    make_run(good)
    out, png = os.path.join(work, "good.json"), os.path.join(work, "good.png")
    r = run(script, good, "--json", out, "--png", png)
    if r.returncode != 0:
        fail("the hand-made run was refused: " + r.stderr)
    res = json.load(open(out))
    fitted = [s["stage"] for s in res["stages"] if s["fitted"]]
    if fitted != [3, 4, 5, 6]:
        fail("fitted stages %s, expected [3, 4, 5, 6]" % fitted)
    counts = [s["breakages"] for s in res["stages"]]
    if counts != [30, 5, 24, 24, 24, 24]:
        fail("breakages per stage %s, expected [30, 5, 24, 24, 24, 24] (the loading branch only, "
             "a breakage at a stage's end in that stage)" % counts)
    for name, want in (("sigma_against_d", -0.9), ("e_against_d", 0.5)):
        got = res[name]["slope"]
        if abs(got - want) > 1e-9:
            fail("%s exponent %.12g, expected %g" % (name, got, want))
    if not os.path.isfile(png) or os.path.getsize(png) == 0 or os.path.exists(png + ".tmp.png"):
        fail("--png wrote no image (or left its temporary file)")
    if abs(res["slope_from_exponents"] - 0.5 / -0.9) > 1e-9:
        fail("ratio of the exponents %.12g, expected %.12g" % (res["slope_from_exponents"], -0.5 / 0.9))

    # 2. Refusals.
    r = run(script, good, "--min-breakages", "25")
    if r.returncode == 0 or "need 2" not in r.stderr:
        fail("with no stage of 25 breakages the script should stop, saying so; got rc %d, %r" %
             (r.returncode, r.stderr))
    bare = os.path.join(work, "no_analysis")
    make_run(bare, with_analysis=False)
    r = run(script, bare)
    if r.returncode == 0 or "analysis.json" not in r.stderr:
        fail("a run without analysis.json should be refused, naming it; got rc %d, %r" % (r.returncode, r.stderr))

    # 3. The real run: each breakage of the loading branch in exactly one stage.
    out = os.path.join(work, "real.json")
    r = run(script, real_run, "--min-breakages", "1", "--json", out)
    if r.returncode != 0:
        fail("the short crushing run was refused: " + r.stderr)
    res = json.load(open(out))
    with open(os.path.join(real_run, "stages.csv")) as f:
        last = max(float(s["time_s"]) for s in csv.DictReader(f))
    with open(os.path.join(real_run, "breakages.csv")) as f:
        logged = sum(1 for b in csv.DictReader(f) if float(b["time_s"]) <= last)
    counted = sum(s["breakages"] for s in res["stages"])
    if counted != logged or logged == 0:
        fail("%d breakages counted over the stages, %d logged up to the last loading stage" % (counted, logged))
    for name in ("sigma_against_d", "e_against_d"):
        if not math.isfinite(res[name]["slope"]):
            fail("%s is not finite on the short crushing run" % name)
    print("breaking_size: exact power laws recovered, refusals named, %d breakages of the short run "
          "counted once" % counted)


if __name__ == "__main__":
    main()
