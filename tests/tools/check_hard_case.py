#!/usr/bin/env python3
"""Checks a hard-case run directory (docs/robustness.md "Hard cases"):

  check_hard_case.py RUN_DIR [--stage-tolerance 0.02] [--energy-tolerance 0.02]
                     [--shear-sigma3-tolerance T]
                     [--demfe DEMFE --scene SCENE [--set "Section/name=value" ...]]

With --demfe and --scene the scene is run into RUN_DIR first (a failed run fails the check).

- summary.json says the run completed (no guard fired, nothing failed);
- every stage of stages.csv reached its target: |sigma_v - target| <= stage tolerance * target;
- with energy accounting, the balance closes: |balance_end - balance_start| <= energy tolerance
  * wall work (the energy the platens put in);
- the particle count did not change (rigid grains: nothing may get lost);
- with an FE membrane, its contacts carry the cell pressure at the end:
  |sigma3_boundary - sigma3| <= stage tolerance * sigma3 (without --shear-sigma3-tolerance);
- with --shear-sigma3-tolerance, a triaxial run holds sigma3 on the boundary through the whole
  shear: every history row after the consolidation stage, the last included, has
  |sigma3_boundary - sigma3| <= T sigma3.
Exit 0 when all hold, 1 with the first failure.
"""
import argparse
import csv
import json
import os
import subprocess
import sys


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--stage-tolerance", type=float, default=0.02)
    ap.add_argument("--energy-tolerance", type=float, default=0.02)
    ap.add_argument("--shear-sigma3-tolerance", type=float)
    ap.add_argument("--demfe")
    ap.add_argument("--scene")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    if a.demfe:
        cmd = [a.demfe, "run", a.scene, "--output", a.run] + [x for s in a.set for x in ("--set", s)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"run failed with exit code {r.returncode}: {r.stderr.strip()}")
            return 1
    with open(os.path.join(a.run, "summary.json")) as f:
        summary = json.load(f)
    if summary["status"] != "completed":
        print(f"run {summary['status']}: {summary.get('error', '')}")
        return 1
    stages = rows(os.path.join(a.run, "stages.csv"))
    if not stages:
        print("no stage was reached")
        return 1
    for s in stages:
        target, sigma = float(s["sigma_target_Pa"]), float(s["sigma_v_Pa"])
        if abs(sigma - target) > a.stage_tolerance * target:
            print(f"stage {s['stage']}: sigma_v {sigma:.6g} Pa against target {target:.6g} Pa")
            return 1
    history = rows(os.path.join(a.run, "history.csv"))
    counts = {h["particles"] for h in history}
    if len(counts) != 1:
        print(f"particle count changed: {sorted(counts)}")
        return 1
    if "sigma3_boundary_Pa" in history[-1] and a.shear_sigma3_tolerance is None:
        s3, s3m = float(history[-1]["sigma3_Pa"]), float(history[-1]["sigma3_boundary_Pa"])
        print(f"membrane contacts {s3m:.6g} Pa against the cell pressure {s3:.6g} Pa")
        if not abs(s3m - s3) <= a.stage_tolerance * s3:
            print("the membrane does not carry the cell pressure")
            return 1
    if a.shear_sigma3_tolerance is not None:
        consolidated = int(stages[0]["step"])
        shear = [h for h in history if int(h["step"]) > consolidated]
        if not shear:
            print("no history row after the consolidation")
            return 1
        worst = max(shear, key=lambda h: abs(float(h["sigma3_boundary_Pa"]) / float(h["sigma3_Pa"]) - 1.0))
        error = float(worst["sigma3_boundary_Pa"]) / float(worst["sigma3_Pa"]) - 1.0
        print(f"sigma3 on the boundary in shear: largest error {100 * error:+.2f} % at eps_a "
              f"{float(worst['eps_a']):.4f}, last eps_a {float(shear[-1]['eps_a']):.4f}")
        if abs(error) > a.shear_sigma3_tolerance:
            print("the boundary does not hold sigma3 in shear")
            return 1
    if "energy_balance_J" in history[0]:
        drift = float(history[-1]["energy_balance_J"]) - float(history[0]["energy_balance_J"])
        work = float(history[-1]["wall_work_J"])
        print(f"energy balance drift {drift:.4g} J against wall work {work:.4g} J")
        if abs(drift) > a.energy_tolerance * work:
            print("energy balance does not close")
            return 1
    print(f"{len(stages)} stages reached, last sigma_v {float(stages[-1]['sigma_v_Pa']):.6g} Pa")
    return 0


if __name__ == "__main__":
    sys.exit(main())
