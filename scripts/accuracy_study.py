#!/usr/bin/env python3
"""What accuracy costs in time, for an oedometer scene: runs a reference (the most accurate
setting of every knob studied) and then varies one knob at a time, all others at their
reference values; compares each run with the reference and writes a table and a plot of error
against wall time.

  scripts/accuracy_study.py --scene SCENE --out DIR
        --knob "Numerics/time step safety=0.1,0.3,0.5,0.8" [--knob ...]
        [--set "Section/name=value" ...]   (applied to every run, e.g. a shorter load program)
        [--demfe build/apps/demfe]

The first value of each knob is its reference value. Errors, from stages.csv:
  e_error      largest |e - e_ref| over the loading stages both runs reached [-]
  slope_error  |C - C_ref| / |C_ref|, C the slope of e against log10 sigma_v over the loading
               stages (the compression index) [-]
Writes DIR/accuracy.csv, DIR/accuracy.md and DIR/accuracy.png (matplotlib).
"""
import argparse
import csv
import math
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(demfe, scene, out, sets):
    cmd = [demfe, "run", scene, "--output", out, "--set", "Output/plots=false"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"run {out} failed: {r.stderr.strip()}")
    import json
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    with open(os.path.join(out, "stages.csv")) as f:
        stages = list(csv.DictReader(f))
    loading, last = {}, -1.0
    for s in stages:
        target = float(s["sigma_target_Pa"])
        if target > last:  # loading stages only (unloading and creep come after the maximum)
            loading[target] = (float(s["sigma_v_Pa"]), float(s["e"]))
            last = target
    return summary["wall_s"], loading


def slope(points):
    xs = [math.log10(sig) for sig, _ in points]
    ys = [e for _, e in points]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    return sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sxx if sxx > 0 else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--knob", action="append", required=True)
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--demfe", default=os.path.join(ROOT, "build", "apps", "demfe"))
    a = ap.parse_args()
    knobs = []
    for k in a.knob:
        name, values = k.split("=", 1)
        knobs.append((name, [v.strip() for v in values.split(",")]))
    reference = [f"{name}={values[0]}" for name, values in knobs]
    os.makedirs(a.out, exist_ok=True)
    ref_wall, ref = run(a.demfe, a.scene, os.path.join(a.out, "reference"), a.set + reference)
    ref_slope = slope([ref[t] for t in sorted(ref)])
    rows = [("reference", "", ref_wall, 0.0, 0.0)]
    for k, (name, values) in enumerate(knobs):
        for v in values[1:]:
            sets = [s for s in reference if not s.startswith(name + "=")] + [f"{name}={v}"]
            wall, res = run(a.demfe, a.scene, os.path.join(a.out, f"knob{k}_{v}"), a.set + sets)
            common = sorted(set(ref) & set(res))
            e_err = max(abs(res[t][1] - ref[t][1]) for t in common)
            s_err = abs(slope([res[t] for t in common]) - ref_slope) / abs(ref_slope)
            rows.append((name, v, wall, e_err, s_err))
            print(f"{name} = {v}: {wall:.1f} s, e error {e_err:.2e}, slope error {s_err:.2%}", flush=True)
    with open(os.path.join(a.out, "accuracy.csv"), "w") as f:
        w = csv.writer(f)
        w.writerow(["knob", "value", "wall_s", "speed_up", "e_error", "slope_error"])
        for name, v, wall, e_err, s_err in rows:
            w.writerow([name, v, f"{wall:.3f}", f"{ref_wall / wall:.3f}", f"{e_err:.6g}", f"{s_err:.6g}"])
    with open(os.path.join(a.out, "accuracy.md"), "w") as f:
        f.write(f"Reference: {', '.join(reference)} ({ref_wall:.1f} s, compression slope {ref_slope:.5g})\n\n")
        f.write("| knob | value | wall [s] | speed-up | e error | slope error |\n|---|---|---|---|---|---|\n")
        for name, v, wall, e_err, s_err in rows[1:]:
            f.write(f"| {name} | {v} | {wall:.1f} | {ref_wall / wall:.2f} | {e_err:.2e} | {100 * s_err:.2f} % |\n")
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib missing: no plot")
        return 0
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for name, _ in knobs:
        pts = [r for r in rows if r[0] == name]
        for col, axis, label in ((3, ax[0], "largest |e - e_ref|"), (4, ax[1], "compression slope error")):
            axis.plot([p[2] for p in pts], [max(p[col], 1e-12) for p in pts], "o-", label=name)
            for p in pts:
                axis.annotate(p[1], (p[2], max(p[col], 1e-12)), fontsize=7)
            axis.set_xlabel("wall time [s]")
            axis.set_ylabel(label)
            axis.set_yscale("log")
    for axis in ax:
        axis.axvline(ref_wall, color="grey", lw=0.8, ls="--")
    ax[0].legend(fontsize=7)
    fig.suptitle(f"error against wall time: {os.path.basename(a.scene)} (reference dashed)")
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "accuracy.png"), dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main())
