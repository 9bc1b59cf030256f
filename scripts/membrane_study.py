#!/usr/bin/env python3
"""Membrane-property study: how the FE membrane's properties change a triaxial test.

  scripts/membrane_study.py --out DIR [--scene apps/scenes/triaxial_membrane_study.prm]
        [--vary "FE membrane/Young modulus=0.7e6,5.6e6" ...] [--set "Section/name=value" ...]
        [--demfe build/apps/demfe]

Runs the scene as it is (the base case) and then once per value of each varied property, the
others at their base values. Without --vary the sweep is that of the study in
docs/validation/membrane_study.md: Young modulus, thickness, sphere-membrane friction and
element size. A run the membrane stops (a fold, a grain through the sleeve) is a result too:
its history up to there is read and the reason is kept.

Per run, from history.csv (shear: the rows after the consolidation point of stages.csv):
  q_5pct     q at 5 % axial strain (linear between rows; empty if not reached) [Pa]
  q_peak     largest q and the axial strain where it occurs [Pa], [-]
  q_end, eps_v_end, eps_a_end   the last row's q, volumetric and axial strain
  sigma3_err_mean, sigma3_err_max   mean and largest (sigma3 on the membrane - sigma3) / sigma3
             over the shear rows [-] (signed mean: the sleeve's own stiffness adds confinement)
  penetration_end   membrane penetration into the surface voids at the end [m]
  e_consolidated    voids ratio at the end of consolidation (membrane volume) [-]
  wall_s, status    wall time and "completed" or the reason the run stopped
Writes DIR/membrane_study.csv, DIR/membrane_study.md (table) and DIR/membrane_study.png
(q and eps_v against eps_a, one column per property, the base case in black).
"""
import argparse
import csv
import json
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from accuracy_study import RunFailed, demfe_run, value_at  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT_SWEEP = [
    ("FE membrane/Young modulus", ["0.7e6", "2.8e6", "5.6e6", "14e6"]),
    ("FE membrane/thickness", ["1.5e-4", "6e-4"]),
    ("Membrane contact/friction", ["0.2", "0.5"]),
    ("FE membrane/element size", ["0.001", "0.002"]),
]
COLUMNS = ["property", "value", "status", "wall_s", "e_consolidated", "q_5pct", "q_peak", "eps_a_peak", "q_end",
           "eps_v_end", "eps_a_end", "sigma3_err_mean", "sigma3_err_max", "penetration_end"]


def shear_rows(out):
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    stages_path = os.path.join(out, "stages.csv")
    stages = []
    if os.path.exists(stages_path):
        with open(stages_path) as f:
            stages = list(csv.DictReader(f))
    if not stages:
        return None, []
    consolidated = int(float(stages[0]["step"]))
    return float(stages[0]["e"]), [r for r in rows if int(float(r["step"])) > consolidated]


def result(out, status, wall):
    r = {"status": status, "wall_s": wall}
    if not os.path.exists(os.path.join(out, "history.csv")):
        return r, []
    e_c, rows = shear_rows(out)
    r["e_consolidated"] = e_c
    if not rows:
        return r, rows
    q = [float(x["q_Pa"]) for x in rows]
    k = max(range(len(q)), key=q.__getitem__)
    err = [(float(x["sigma3_boundary_Pa"]) - float(x["sigma3_Pa"])) / float(x["sigma3_Pa"]) for x in rows]
    r.update({"q_5pct": value_at(rows, "eps_a", "q_Pa", 0.05), "q_peak": q[k], "eps_a_peak": float(rows[k]["eps_a"]),
              "q_end": q[-1], "eps_v_end": float(rows[-1]["eps_v"]), "eps_a_end": float(rows[-1]["eps_a"]),
              "sigma3_err_mean": sum(err) / len(err), "sigma3_err_max": max(err, key=abs),
              "penetration_end": float(rows[-1]["membrane_penetration_m"])})
    return r, rows


def run_one(demfe, scene, out, sets):
    try:
        wall, _ = demfe_run(demfe, scene, out, sets)
        status = "completed"
    except RunFailed as e:
        status, wall = str(e), None
        summary = os.path.join(out, "summary.json")
        if os.path.exists(summary):
            with open(summary) as f:
                wall = json.load(f).get("wall_s")
    return result(out, status, wall)


def fmt(v, spec, scale=1.0, unit=""):
    return "" if v is None else format(scale * v, spec) + unit


def short_status(status):
    """The status for the table: "completed", or what stopped the run and at which step."""
    m = re.search(r"(stability guard: [^:(]*? at step \d+|particle \d+ crossed[^(;]*|[^:]*did not reach[^;(]*)", status)
    return m.group(1).strip() if m else status[:100]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--scene", default=os.path.join(ROOT, "apps", "scenes", "triaxial_membrane_study.prm"))
    ap.add_argument("--vary", action="append", default=[])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--demfe", default=os.path.join(ROOT, "build", "apps", "demfe"))
    a = ap.parse_args()
    sweep = DEFAULT_SWEEP
    if a.vary:
        sweep = []
        for v in a.vary:
            if "=" not in v:
                raise SystemExit(f"--vary '{v}': expected \"Section/name=value,value,...\"")
            name, values = v.split("=", 1)
            sweep.append((name.strip(), [x.strip() for x in values.split(",") if x.strip()]))
    os.makedirs(a.out, exist_ok=True)
    results = []
    base, base_rows = run_one(a.demfe, a.scene, os.path.join(a.out, "base"), a.set)
    results.append(("base", "", base, base_rows))
    print(f"base: {base['status']}, {fmt(base.get('wall_s'), '.1f')} s", flush=True)
    for k, (name, values) in enumerate(sweep):
        for v in values:
            r, rows = run_one(a.demfe, a.scene, os.path.join(a.out, f"vary{k}_{v}"), a.set + [f"{name}={v}"])
            results.append((name, v, r, rows))
            print(f"{name} = {v}: {r['status']}, {fmt(r.get('wall_s'), '.1f')} s", flush=True)
    with open(os.path.join(a.out, "membrane_study.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for name, v, r, _ in results:
            w.writerow([name, v] + [("" if r.get(c) is None else r.get(c)) for c in COLUMNS[2:]])
    with open(os.path.join(a.out, "membrane_study.md"), "w") as f:
        f.write("| property | value | q at 5 % [kPa] | peak q [kPa] (at ε_a) | q end [kPa] | ε_v end | ε_a end "
                "| σ3 error mean / max | penetration [mm] | e consolidated | wall [s] | status |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|---|\n")
        for name, v, r, _ in results:
            peak = (f"{r['q_peak'] / 1e3:.1f} ({100 * r['eps_a_peak']:.1f} %)" if r.get("q_peak") is not None else "")
            s3 = (f"{100 * r['sigma3_err_mean']:+.1f} / {100 * r['sigma3_err_max']:+.1f} %"
                  if r.get("sigma3_err_mean") is not None else "")
            f.write(f"| {name} | {v} | {fmt(r.get('q_5pct'), '.1f', 1e-3)} | {peak} | "
                    f"{fmt(r.get('q_end'), '.1f', 1e-3)} | {fmt(r.get('eps_v_end'), '+.2f', 100, ' %')} | "
                    f"{fmt(r.get('eps_a_end'), '.1f', 100, ' %')} | {s3} | "
                    f"{fmt(r.get('penetration_end'), '.3f', 1e3)} | {fmt(r.get('e_consolidated'), '.4f')} | "
                    f"{fmt(r.get('wall_s'), '.0f')} | {short_status(r['status'])} |\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(2, len(sweep), figsize=(4 * len(sweep), 7), squeeze=False)
    for k, (name, _) in enumerate(sweep):
        for label, rows, style in [("base", base_rows, "k-")] + [
                (f"{v}", rows, "-") for n, v, _, rows in results if n == name]:
            if not rows:
                continue
            eps = [100 * float(x["eps_a"]) for x in rows]
            ax[0][k].plot(eps, [float(x["q_Pa"]) / 1e3 for x in rows], style, lw=1, label=label)
            ax[1][k].plot(eps, [100 * float(x["eps_v"]) for x in rows], style, lw=1, label=label)
        ax[0][k].set_title(name, fontsize=9)
        ax[0][k].set_ylabel("q [kPa]")
        ax[1][k].set_ylabel("eps_v [%] (compression > 0)")
        ax[1][k].set_xlabel("axial strain eps_a [%]")
        ax[0][k].legend(fontsize=7)
        for axis in ax[:, k]:
            axis.grid(True)
    fig.tight_layout()
    fig.savefig(os.path.join(a.out, "membrane_study.png"), dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main())
