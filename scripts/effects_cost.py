#!/usr/bin/env python3
"""What each effect costs (docs/performance.md "Cost of effects"): runs one scene with effects
switched on one at a time and prints a Markdown table of wall time per step and the time of each
step phase, from the runs' summary.json.

  scripts/effects_cost.py [--demfe build/apps/demfe] [--scene tests/app/oedometer_short.prm]
                          [--out /tmp/effects_cost] [--repeat 2]

The variants keep the mechanics of the base run where they can: breakage with grains too strong
to break (the checks run, nothing splits), energy accounting, the guards at every step or
practically never. Bonds that never fail stiffen the packing, so that run takes its own path:
compare its time per step, not its total. Each variant runs `--repeat` times; the table gives
the fastest (the machine's noise only ever adds time).
"""
import argparse
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

VARIANTS = [
    ("bare scene (defaults)", []),
    ("guards every step", ["Numerics/guard interval=1"]),
    ("guards practically off", ["Numerics/guard interval=1000000000"]),
    ("energy accounting", ["Output/energy accounting=true"]),
    ("breakage checks, nothing breaks",
     ["Breakage/model=octahedral shear stress", "Breakage/characteristic strength=1e30"]),
    ("parallel bonds at the contacts, never failing",
     ["Bonds/model=parallel", "Bonds/installation=contacts", "Bonds/normal strength=1e30",
      "Bonds/shear strength=1e30"]),
]
PHASES = ["contact_forces", "bond_forces", "breakage", "guards", "output"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--demfe", default=os.path.join(ROOT, "build", "apps", "demfe"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "tests", "app", "oedometer_short.prm"))
    ap.add_argument("--out", default="/tmp/effects_cost")
    ap.add_argument("--repeat", type=int, default=2)
    a = ap.parse_args()
    print(f"scene {os.path.relpath(a.scene, ROOT)}, fastest of {a.repeat} runs per variant\n")
    print("| variant | steps | particles | wall [s] | µs per step | " + " | ".join(PHASES) + " [s] |")
    print("|---|---|---|---|---|" + "---|" * len(PHASES))
    for k, (name, sets) in enumerate(VARIANTS):
        best = None
        for r in range(a.repeat):
            run = os.path.join(a.out, f"variant_{k}_{r}")
            cmd = [a.demfe, "run", a.scene, "--output", run, "--set", "Output/plots=false"]
            for s in sets:
                cmd += ["--set", s]
            subprocess.run(cmd, capture_output=True, check=True)
            with open(os.path.join(run, "summary.json")) as f:
                s = json.load(f)
            if best is None or s["wall_s"] < best["wall_s"]:
                best = s
        per_step = 1e6 * best["wall_s"] / best["steps"]
        phases = " | ".join(f"{best['phases_s'].get(p, 0.0):.3f}" for p in PHASES)
        print(f"| {name} | {best['steps']} | {int(best['final']['particles'])} | {best['wall_s']:.2f} | "
              f"{per_step:.2f} | {phases} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
