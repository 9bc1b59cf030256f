#!/usr/bin/python3
"""Breakage, particle count and surface area across a series of crushable triaxial runs (the
reference study's figures of breakage against confining pressure and of particle counts and
surface area against strain, THESIS_REFERENCE §E).

  crushing_series.py OUT_DIR LABEL=RUN_DIR [LABEL=RUN_DIR ...] [--at-strain EPS ...]

Per run, from history.csv, stages.csv, breakages.csv, packing_initial.csv and scene.prm:
  sigma3, status, wall time, breakages in consolidation, e at its end, and at each strain of
  --at-strain (default 0.05, 0.1, 0.2; empty where the run stopped before): breakages, particle
  count and surface area over the specimen's initial area; at the last history row: axial
  strain, breakages, particles, surface area ratio, share of the original mass broken, q, eps_v.
The surface area follows each split in the breakage log: a grain of diameter d split into n
equal fragments (Breakage/fragments) gains n pi (d n^(-1/3))^2 - pi d^2, so A(t) = A_0 + the sum
of the gains up to t, A_0 from packing_initial.csv. Where the run wrote packing_final.csv (it
ran to its end) A at the end is checked against that packing's own area, and the particle count
N_0 + (n - 1) x breakages against the history's; a mismatch is an error (the log and the
packing disagree). A run still going may be read: the splits logged after its last history row
are left out. Axial strain of a breakage: the history's eps_a interpolated at its time.
Writes OUT_DIR/crushing_series.csv, crushing_series.md, crushing_series_eps_a.png (breakages,
particles and surface area ratio against eps_a, one line per run) and
crushing_series_pressure.png (breakages in consolidation and at each --at-strain against sigma3).
"""
import argparse
import bisect
import csv
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import save  # noqa: E402  (atomic PNG write)

# Relative agreement of the area from the breakage log with the final packing's: both sum the
# same radii, the log's from diameters printed to 10 significant digits.
AREA_TOLERANCE = 1e-8


class InputError(Exception):
    pass


def read_csv(path):
    if not os.path.exists(path):
        raise InputError(f"{path}: missing")
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def scene_entry(run_dir, name, default=None):
    path = os.path.join(run_dir, "scene.prm")
    if not os.path.exists(path):
        raise InputError(f"{path}: missing")
    with open(path) as f:
        m = re.search(r"^\s*set " + re.escape(name) + r"\s*=\s*([^#\n]+)", f.read(), re.M)
    if m:
        return m.group(1).strip()
    if default is None:
        raise InputError(f"{path}: no entry '{name}'")
    return default


def packing_area_and_count(path):
    rows = read_csv(path)
    return sum(4.0 * math.pi * float(r["r_m"]) ** 2 for r in rows), len(rows)


def eps_at_time(history, t):
    """Axial strain at time t, linear between the history rows (0 before the first)."""
    times = [float(r["time_s"]) for r in history]
    k = bisect.bisect_right(times, t)
    if k == 0:
        return 0.0
    if k == len(times):
        return float(history[-1]["eps_a"])
    t0, t1 = times[k - 1], times[k]
    e0, e1 = float(history[k - 1]["eps_a"]), float(history[k]["eps_a"])
    return e0 if t1 <= t0 else e0 + (e1 - e0) * (t - t0) / (t1 - t0)


def analyse(label, run_dir, strains):
    history = read_csv(os.path.join(run_dir, "history.csv"))
    if not history or "breakages" not in history[0]:
        raise InputError(f"{run_dir}/history.csv: no breakages column (not a crushing run)")
    stages = read_csv(os.path.join(run_dir, "stages.csv"))
    # A run still going writes its breakage log ahead of its history: the splits after the last
    # history row are left for the next call.
    t_last = float(history[-1]["time_s"])
    log = [b for b in read_csv(os.path.join(run_dir, "breakages.csv")) if float(b["time_s"]) <= t_last]
    n_frag = int(scene_entry(run_dir, "fragments", "2"))
    area0, count0 = packing_area_and_count(os.path.join(run_dir, "packing_initial.csv"))
    t_consolidated = float(stages[0]["time_s"]) if stages else None
    # Cumulative (eps_a, breakages, area) after each split, in the log's order (time order).
    gain = n_frag * n_frag ** (-2.0 / 3.0) - 1.0  # per pi d^2
    curve, area = [(0.0, 0, area0)], area0
    in_consolidation = 0
    for k, b in enumerate(log, start=1):
        t, d = float(b["time_s"]), float(b["diameter_m"])
        area += gain * math.pi * d * d
        if t_consolidated is None or t <= t_consolidated:
            in_consolidation += 1
            curve.append((0.0, k, area))
        else:
            curve.append((eps_at_time(history, t), k, area))
    last = history[-1]
    if int(float(last["breakages"])) != len(log):
        raise InputError(f"{run_dir}: history's last row counts {last['breakages']} breakages, "
                         f"breakages.csv holds {len(log)}")
    if int(float(last["particles"])) != count0 + (n_frag - 1) * len(log):
        raise InputError(f"{run_dir}: {last['particles']} particles at the end, expected "
                         f"{count0} + ({n_frag} - 1) x {len(log)} from the breakage log")
    final = os.path.join(run_dir, "packing_final.csv")
    area_check = None
    if os.path.exists(final):
        area_final, _ = packing_area_and_count(final)
        area_check = area / area_final - 1.0
        if abs(area_check) > AREA_TOLERANCE:
            raise InputError(f"{run_dir}: surface area from the breakage log {area:.10g} m^2 differs from "
                             f"packing_final.csv's {area_final:.10g} m^2 by {area_check:.2e}")
    status = "?"
    summary = os.path.join(run_dir, "summary.json")
    if os.path.exists(summary):
        with open(summary) as f:
            status = json.load(f).get("status", "?")
    eps_end = float(last["eps_a"])

    def at(eps):
        if eps > eps_end + 1e-12:
            return None
        k = max(i for i, c in enumerate(curve) if c[0] <= eps + 1e-12)
        return curve[k][1], count0 + (n_frag - 1) * curve[k][1], curve[k][2] / area0

    return {"label": label, "dir": run_dir, "status": status, "sigma3": float(last["sigma3_Pa"]),
            "wall_s": float(last["wall_s"]), "consolidation_breakages": in_consolidation,
            "e_consolidated": float(stages[0]["e"]) if stages else None,
            "at": {eps: at(eps) for eps in strains}, "eps_end": eps_end, "breakages_end": len(log),
            "particles_end": int(float(last["particles"])), "area_end": area / area0,
            "mass_broken_pct": float(last.get("original_mass_broken_pct") or "nan"),
            "q_end": float(last["q_Pa"]), "eps_v_end": float(last["eps_v"]), "area_check": area_check,
            "curve": curve, "count0": count0, "n_frag": n_frag, "area0": area0}


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+", help="LABEL=RUN_DIR")
    ap.add_argument("--at-strain", type=float, action="append", help="axial strain of the table's columns [-]")
    a = ap.parse_args(argv)
    strains = a.at_strain or [0.05, 0.1, 0.2]
    runs = []
    for spec in a.runs:
        if "=" not in spec:
            raise InputError(f"'{spec}': expected LABEL=RUN_DIR")
        label, d = spec.split("=", 1)
        runs.append(analyse(label, d, strains))
    os.makedirs(a.out, exist_ok=True)
    keys = ["label", "sigma3", "status", "wall_s", "consolidation_breakages", "e_consolidated"]
    at_keys = [f"{name}_at_{100 * eps:g}pct" for eps in strains for name in ("breakages", "particles", "area_ratio")]
    end_keys = ["eps_end", "breakages_end", "particles_end", "area_end", "mass_broken_pct", "q_end", "eps_v_end",
                "area_check"]
    with open(os.path.join(a.out, "crushing_series.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys + at_keys + end_keys)
        for r in runs:
            at_values = []
            for eps in strains:
                at_values += list(r["at"][eps]) if r["at"][eps] else ["", "", ""]
            w.writerow([r[k] if r[k] is not None else "" for k in keys] + at_values +
                       [r[k] if r[k] is not None else "" for k in end_keys])
    with open(os.path.join(a.out, "crushing_series.md"), "w") as f:
        f.write("| | " + " | ".join(r["label"] for r in runs) + " |\n|---|" + "---|" * len(runs) + "\n")
        lines = [("σ3 [MPa]", lambda r: f"{r['sigma3'] * 1e-6:g}"), ("status", lambda r: r["status"]),
                 ("wall time [s]", lambda r: f"{r['wall_s']:.0f}"),
                 ("breakages in consolidation", lambda r: str(r["consolidation_breakages"])),
                 ("e at the end of consolidation",
                  lambda r: "" if r["e_consolidated"] is None else f"{r['e_consolidated']:.3f}")]
        for eps in strains:
            lines.append((f"at {100 * eps:g} %: breakages, particles, area / A_0",
                          lambda r, eps=eps: "" if r["at"][eps] is None else
                          f"{r['at'][eps][0]}, {r['at'][eps][1]}, {r['at'][eps][2]:.4f}"))
        lines += [("last row: ε_a", lambda r: f"{100 * r['eps_end']:.1f} %"),
                  ("breakages, particles, area / A_0",
                   lambda r: f"{r['breakages_end']}, {r['particles_end']}, {r['area_end']:.4f}"),
                  ("original mass broken", lambda r: f"{r['mass_broken_pct']:.2f} %"),
                  ("q [MPa], ε_v", lambda r: f"{r['q_end'] * 1e-6:.3f}, {100 * r['eps_v_end']:+.2f} %")]
        for name, get in lines:
            f.write(f"| {name} | " + " | ".join(get(r) for r in runs) + " |\n")
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for r in runs:
        eps = [100 * c[0] for c in r["curve"]] + [100 * r["eps_end"]]
        ax[0].step(eps, [c[1] for c in r["curve"]] + [r["breakages_end"]], where="post", label=r["label"])
        ax[1].step(eps, [r["count0"] + (r["n_frag"] - 1) * c[1] for c in r["curve"]] + [r["particles_end"]],
                   where="post", label=r["label"])
        ax[2].step(eps, [c[2] / r["area0"] for c in r["curve"]] + [r["area_end"]], where="post", label=r["label"])
    for axis, name in zip(ax, ("breakages", "particles", "surface area / initial")):
        axis.set_xlabel("axial strain eps_a [%] (consolidation at 0)")
        axis.set_ylabel(name)
        axis.grid(True)
        axis.legend(fontsize=8)
    save(fig, os.path.join(a.out, "crushing_series_eps_a.png"))
    fig, ax = plt.subplots()
    s3 = [r["sigma3"] * 1e-6 for r in runs]
    ax.plot(s3, [r["consolidation_breakages"] for r in runs], "o-", label="in consolidation")
    for eps in strains:
        pts = [(x, r["at"][eps][0]) for x, r in zip(s3, runs) if r["at"][eps] is not None]
        if pts:
            ax.plot([p[0] for p in pts], [p[1] for p in pts], "s-", label=f"to {100 * eps:g} % axial strain")
    ax.set_xlabel("confining pressure sigma3 [MPa]")
    ax.set_ylabel("breakages")
    ax.grid(True)
    ax.legend(fontsize=8)
    save(fig, os.path.join(a.out, "crushing_series_pressure.png"))
    for r in runs:
        check = "" if r["area_check"] is None else f", area checked against packing_final.csv ({r['area_check']:+.1e})"
        print(f"{r['label']}: {r['status']}, eps_a {100 * r['eps_end']:.1f} %, {r['breakages_end']} breakages{check}")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as err:
        print(f"crushing_series.py: error: {err}", file=sys.stderr)
        sys.exit(2)
