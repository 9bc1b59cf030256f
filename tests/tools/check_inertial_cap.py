#!/usr/bin/env python3
"""Checks Triaxial/max shear inertial number on a short scene:

  check_inertial_cap.py DEMFE SCENE RUN_DIR CAP

Runs SCENE twice into RUN_DIR/free and RUN_DIR/capped, the second with the cap, and reads the
inertial_number column of history.csv, which the run measures on its own from the platens'
speeds, the current height and the measured mean stress p = (sigma_v + 2 sigma_h)/3:
- the free shear must run above twice the cap (median over the shear), so the cap binds;
- the capped shear must stay at or below 1.05 CAP at every row: the speed is set for I = CAP at
  sigma3 and the consolidated height; the height falls by the axial strain (at most a few %
  here, raising the rate by 1/(1 - eps_a)) and p rises above sigma3 with q (lowering I);
- its median must be at least 0.75 CAP: p = sigma3 + q/3 with q up to about 1.5 sigma3 in this
  loose specimen lowers I by sqrt(p/sigma3) <= 1.25, so a cap met by a much slower shear than
  it asks for fails.
Exit 0 when all hold, 1 with the first failure.
"""
import csv
import os
import statistics
import subprocess
import sys


def shear_inertial_numbers(demfe, scene, run, sets):
    cmd = [demfe, "run", scene, "--output", run] + [x for s in sets for x in ("--set", s)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"run {run} failed with exit code {r.returncode}: {r.stderr.strip()}")
    with open(os.path.join(run, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    # Rows at full speed: past the ramp, with the platen moving (eps_a above 0.1 %).
    return [float(x["inertial_number"]) for x in rows if float(x["eps_a"]) > 1e-3]


def main():
    demfe, scene, run, cap = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    free = shear_inertial_numbers(demfe, scene, os.path.join(run, "free"), [])
    capped = shear_inertial_numbers(demfe, scene, os.path.join(run, "capped"),
                                    [f"Triaxial/max shear inertial number={cap}"])
    if not free or not capped:
        print("no shear rows in history.csv")
        return 1
    print(f"median inertial number: free {statistics.median(free):.3g}, capped {statistics.median(capped):.3g}"
          f" (largest {max(capped):.3g}), cap {cap:.3g}")
    if statistics.median(free) <= 2.0 * cap:
        print("the free shear does not run above twice the cap: the test would not see the cap act")
        return 1
    if max(capped) > 1.05 * cap:
        print(f"capped shear reached I = {max(capped):.4g} > 1.05 x {cap}")
        return 1
    if statistics.median(capped) < 0.75 * cap:
        print(f"capped shear ran at a median I of {statistics.median(capped):.4g} < 0.75 x {cap}")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
