#!/usr/bin/env python3
"""Checks the breakage checks of Breakage/check mode = relaxation on a short crushing scene:

  check_relaxation_checks.py DEMFE SCENE RUN_DIR

Runs SCENE in relaxation mode and reads breakages.csv, whose rows carry the time of the check
that broke them. After a check that broke grains, the next check may come only once the
fragments' overlap is released (Breakage/fragment release steps at the scene's fixed step, the
density scaling step: the history's dt_s must be that one value) and at the latest after the
check interval:
- every gap between two checks that broke grains must be at least min(release time, check
  interval), less a tenth of a step for the round-off of the summed time;
- some gap must be shorter than 0.9 of the check interval, or the run was checked on the
  interval alone and the test would not see the relaxation rule.
Exit 0 when both hold, 1 with the first failure.
"""
import csv
import os
import subprocess
import sys

from script_check import fail


def main():
    if len(sys.argv) != 4:
        fail("usage: check_relaxation_checks.py DEMFE SCENE RUN_DIR")
    demfe, scene, run = sys.argv[1:4]
    release_steps, interval = 2000, 0.003  # the values set below
    cmd = [demfe, "run", scene, "--output", run, "--set", "Breakage/check mode=relaxation",
           "--set", f"Breakage/fragment release steps={release_steps}",
           "--set", f"Breakage/check interval={interval}"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail(f"run failed with exit code {r.returncode}: {r.stderr.strip()}")
    with open(os.path.join(run, "history.csv")) as f:
        steps = {float(row["dt_s"]) for row in csv.DictReader(f)}
    if len(steps) != 1:
        fail(f"the time step varied ({sorted(steps)}); the check needs the scene's fixed density-scaled step")
    dt = steps.pop()
    with open(os.path.join(run, "breakages.csv")) as f:
        times = sorted({float(row["time_s"]) for row in csv.DictReader(f)})
    if len(times) < 5:
        fail(f"only {len(times)} checks broke grains; the scene no longer exercises the rule")
    least = min(release_steps * dt, interval) - 0.1 * dt
    gaps = [b - a for a, b in zip(times, times[1:])]
    for a, g in zip(times, gaps):
        if g < least:
            fail(f"a check {g:.6g} s after the breaking check at t = {a:.6g} s, before the release "
                 f"of its fragments ended ({release_steps} steps of {dt:g} s)")
    if min(gaps) >= 0.9 * interval:
        fail(f"no check came before the check interval (shortest gap {min(gaps):.6g} s): relaxation mode not seen")
    print(f"ok: {len(times)} breaking checks, gaps {min(gaps):.6g} to {max(gaps):.6g} s, release {release_steps * dt:.6g} s")


if __name__ == "__main__":
    main()
