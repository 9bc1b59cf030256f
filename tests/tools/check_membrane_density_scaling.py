#!/usr/bin/env python3
"""Checks Numerics/membrane density scaling on a short FE-membrane scene:

  check_membrane_density_scaling.py DEMFE SCENE RUN_DIR TARGET [--set "Section/name=value" ...]

Runs SCENE with Numerics/density scaling step = TARGET [s], first with the grains' masses
scaled only (RUN_DIR/grains), then with the membrane's too (RUN_DIR/membrane):
- with the grains only, the membrane's own and its contact's stable step must bound the step
  below TARGET at every history row (else TARGET is too small for the test to see anything);
- with the membrane scaled, every row's step must be TARGET to round-off (1e-12 relative),
  the log must give the factor on the nodal masses, and the run must complete (no guard fired:
  the raised masses keep the central difference and the penalty contact stable).
Exit 0 when all hold, 1 with the first failure.
"""
import csv
import json
import os
import re
import subprocess
import sys


def run(demfe, scene, out, sets):
    cmd = [demfe, "run", scene, "--output", out] + [x for s in sets for x in ("--set", s)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"run {out} failed with exit code {r.returncode}: {r.stderr.strip()}")
    with open(os.path.join(out, "summary.json")) as f:
        status = json.load(f)["status"]
    with open(os.path.join(out, "history.csv")) as f:
        steps = [float(x["dt_s"]) for x in csv.DictReader(f)]
    with open(os.path.join(out, "log.txt")) as f:
        log = f.read()
    return status, steps, log


def main():
    demfe, scene, out, target = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    extra = [s for flag, s in zip(sys.argv[5::2], sys.argv[6::2]) if flag == "--set"]
    sets = extra + [f"Numerics/density scaling step={target}"]
    _, grains, _ = run(demfe, scene, os.path.join(out, "grains"), sets)
    status, scaled, log = run(demfe, scene, os.path.join(out, "membrane"),
                              sets + ["Numerics/membrane density scaling=true"])
    print(f"step with the grains scaled: {min(grains):.4g}..{max(grains):.4g} s; with the membrane too: "
          f"{min(scaled):.4g}..{max(scaled):.4g} s; target {target:.4g} s")
    if max(grains) >= target:
        print("with the grains scaled only, the step reached the target: the membrane does not bound it here")
        return 1
    if status != "completed":
        print(f"the run with the membrane scaled ended {status}")
        return 1
    off = [dt for dt in scaled if abs(dt - target) > 1e-12 * target]
    if off:
        print(f"{len(off)} rows with the membrane scaled are off the target, e.g. {off[0]:.15g} s")
        return 1
    m = re.search(r"nodal masses scaled by ([0-9.e+-]+)", log)
    if not m:
        print("the log does not give the factor on the membrane's nodal masses")
        return 1
    print(f"nodal masses scaled by {m.group(1)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
