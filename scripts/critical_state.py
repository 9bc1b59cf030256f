#!/usr/bin/python3
"""Critical states of a set of triaxial runs (issue: critical-state output; DESIGN §6):

  critical_state.py OUT_DIR RUN_DIR [RUN_DIR ...] [--strain-window 0.02]

For each run directory (a triaxial history.csv with q_Pa, p_Pa, e, eps_a, sigma3_Pa) the
end-of-test state is the mean of q, p' and e over the rows within `strain window` of the last
axial strain (the reference study reads its critical states at the end of each test, 20 %
strain; the mean over the last 2 % smooths the DEM's stick-slip noise). OUT_DIR receives

- critical_states.csv: run, sigma3_Pa, eps_a_end, rows, q_Pa, p_Pa, e, v (= 1 + e), eta (= q/p');
- critical_state_lines.json: the critical-state line fitted to the points,
    q = M p'                  (least squares through the origin),
    v = Gamma - lambda ln p'  (least squares; needs two runs at different p'),
    log10 e = c - s log10 p'  (the log e - log p' line of crushable sands; two runs or more),
  each with its points and the p' range it was fitted over;
- cs_q_p.png (q against p' with the line of slope M), cs_v_p.png (v against p' on a log axis
  with the v - ln p' line), cs_log_e_log_p.png (log e against log p').

A run without shear rows (consolidation only) is refused with its name. Exit 0 on success.
"""
import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from plot_run import save  # noqa: E402  (atomic PNG write)


class InputError(Exception):
    pass


def end_state(run_dir, window):
    path = os.path.join(run_dir, "history.csv")
    if not os.path.exists(path):
        raise InputError(f"{run_dir}: no history.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for name in ("q_Pa", "p_Pa", "e", "eps_a", "sigma3_Pa"):
        if not rows or name not in rows[0]:
            raise InputError(f"{path}: no column {name} (not a triaxial run)")
    loaded = [r for r in rows if float(r["eps_a"]) > 0.0 and float(r["sigma3_Pa"]) > 0.0]
    if not loaded:
        raise InputError(f"{path}: no sheared rows (eps_a > 0): the run did not shear")
    end = max(float(r["eps_a"]) for r in loaded)
    # (1 + 1e-9): a row exactly `window` before the end counts despite the round-off of the CSV.
    last = [r for r in loaded if float(r["eps_a"]) >= end - window * (1.0 + 1e-9)]
    mean = lambda name: sum(float(r[name]) for r in last) / len(last)  # noqa: E731
    q, p, e = mean("q_Pa"), mean("p_Pa"), mean("e")
    return {"run": os.path.basename(os.path.normpath(run_dir)), "sigma3_Pa": float(last[-1]["sigma3_Pa"]),
            "eps_a_end": end, "rows": len(last), "q_Pa": q, "p_Pa": p, "e": e, "v": 1.0 + e, "eta": q / p}


def line_fit(x, y):
    """Least-squares y = a + b x: returns (a, b, r2)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    b = sxy / sxx
    a = my - b * mx
    syy = sum((c - my) ** 2 for c in y)
    r2 = 1.0 - sum((c - a - b * d) ** 2 for c, d in zip(y, x)) / syy if syy > 0 else 1.0
    return a, b, r2


def fit_lines(states):
    p = [s["p_Pa"] for s in states]
    q = [s["q_Pa"] for s in states]
    lines = {"points": len(states), "p_min_Pa": min(p), "p_max_Pa": max(p),
             "M": sum(a * b for a, b in zip(p, q)) / sum(a * a for a in p)}
    if len({round(math.log(x), 9) for x in p}) >= 2:
        gamma, minus_lambda, r2 = line_fit([math.log(x) for x in p], [s["v"] for s in states])
        lines["v_ln_p"] = {"Gamma": gamma, "lambda": -minus_lambda, "r2": r2}
        c, minus_s, r2 = line_fit([math.log10(x) for x in p], [math.log10(s["e"]) for s in states])
        lines["log_e_log_p"] = {"intercept": c, "slope": minus_s, "r2": r2}
    return lines


def plot(out, states, lines):
    p = [s["p_Pa"] * 1e-6 for s in states]
    q = [s["q_Pa"] * 1e-6 for s in states]
    v = [s["v"] for s in states]
    e = [s["e"] for s in states]
    span = [0.0, 1.1 * max(p)]
    fig, ax = plt.subplots()
    ax.plot(p, q, "o")
    ax.plot(span, [lines["M"] * x for x in span], "-", label=f"q = {lines['M']:.3f} p'")
    ax.set_xlabel("mean effective stress p' [MPa]")
    ax.set_ylabel("deviator stress q [MPa]")
    ax.legend()
    ax.grid(True)
    save(fig, os.path.join(out, "cs_q_p.png"))
    fig, ax = plt.subplots()
    ax.semilogx(p, v, "o")
    if "v_ln_p" in lines:
        f = lines["v_ln_p"]
        xs = [min(p), max(p)]
        ax.semilogx(xs, [f["Gamma"] - f["lambda"] * math.log(x * 1e6) for x in xs], "-",
                    label=f"v = {f['Gamma']:.4f} - {f['lambda']:.4f} ln(p'/Pa)")
        ax.legend()
    ax.set_xlabel("mean effective stress p' [MPa]")
    ax.set_ylabel("specific volume v = 1 + e [-]")
    ax.grid(True, which="both")
    save(fig, os.path.join(out, "cs_v_p.png"))
    fig, ax = plt.subplots()
    ax.loglog(p, e, "o")
    if "log_e_log_p" in lines:
        f = lines["log_e_log_p"]
        xs = [min(p), max(p)]
        ax.loglog(xs, [10 ** (f["intercept"] + f["slope"] * math.log10(x * 1e6)) for x in xs], "-",
                  label=f"log e = {f['intercept']:.3f} + {f['slope']:.4f} log(p'/Pa)")
        ax.legend()
    ax.set_xlabel("mean effective stress p' [MPa]")
    ax.set_ylabel("voids ratio e [-]")
    ax.grid(True, which="both")
    save(fig, os.path.join(out, "cs_log_e_log_p.png"))


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("out")
    ap.add_argument("runs", nargs="+")
    ap.add_argument("--strain-window", type=float, default=0.02,
                    help="axial strain over which the end state is averaged [-] (default 0.02)")
    a = ap.parse_args(argv)
    if not a.strain_window >= 0.0:
        raise InputError(f"--strain-window = {a.strain_window}: expected an axial strain >= 0")
    states = [end_state(r, a.strain_window) for r in a.runs]
    lines = fit_lines(states)
    os.makedirs(a.out, exist_ok=True)
    keys = ["run", "sigma3_Pa", "eps_a_end", "rows", "q_Pa", "p_Pa", "e", "v", "eta"]
    tmp = os.path.join(a.out, "critical_states.csv.tmp")
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for s in states:
            w.writerow({k: (f"{s[k]:.10g}" if isinstance(s[k], float) else s[k]) for k in keys})
    os.replace(tmp, os.path.join(a.out, "critical_states.csv"))
    with open(os.path.join(a.out, "critical_state_lines.json"), "w") as f:
        json.dump(lines, f, indent=2)
    plot(a.out, states, lines)
    for s in states:
        print(f"{s['run']}: sigma3 {s['sigma3_Pa']:.4g} Pa, eps_a {s['eps_a_end']:.4f}, q {s['q_Pa']:.5g} Pa, "
              f"p' {s['p_Pa']:.5g} Pa, e {s['e']:.4f}, eta {s['eta']:.4f}")
    print(f"M = {lines['M']:.4f}" + (f", lambda = {lines['v_ln_p']['lambda']:.4f}, Gamma = "
                                     f"{lines['v_ln_p']['Gamma']:.4f}" if "v_ln_p" in lines else ""))
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except InputError as err:
        print(f"critical_state.py: error: {err}", file=sys.stderr)
        sys.exit(2)
