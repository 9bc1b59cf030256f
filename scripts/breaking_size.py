#!/usr/bin/python3
"""The size of the grains that break, stage by stage, against the stage's stress and voids
ratio, from a crushing oedometer run.

  breaking_size.py RUN_DIR [--min-breakages N] [--json FILE] [--png FILE]

Reads RUN_DIR/stages.csv (the loading stages), RUN_DIR/breakages.csv (every breakage, with its
time and the diameter of the grain that broke) and RUN_DIR/analysis.json (the post-yield range
of the compression fit and the hardening exponent b).

Why: the reference study's law log e = log e_y - (1/(2b)) log(sigma/sigma_y) is the ratio of
two power laws in the size d of the grains that break (THESIS_REFERENCE §B, DESIGN §3):
  - sigma ∝ d^(-b): the stress that breaks grains of size d is set by their strength,
    q_0 (d/d_0)^(-b);
  - e ∝ d^(1/2): the voids ratio falls with the size of the breaking grains as for a fractal
    grading of dimension 2.5 (3 - D = 1/2).
Fitting each against d separately shows which of the two a run follows and which it does not:
the line's slope is about x_e / x_sigma, with x_sigma the exponent of sigma and x_e that of e.

For each loading stage (rows of stages.csv up to the first that reaches the largest target
stress) the breakages logged after the previous stage ended and up to this stage's end are
taken; d is their geometric mean diameter [m]. Stages inside the post-yield fit range of
analysis.json with at least N breakages (default 20: the geometric mean of fewer is mostly
one avalanche's accident) are fitted, log10 sigma_v and log10 e against log10 d, by least
squares. At least 2 such stages with distinct d are needed.

--png draws both against d on log-log axes: every stage with breakages (filled if fitted), the
fitted lines (solid) and the theory's exponents through the fitted points' centre (dashed). The
image is written to a temporary file and renamed, so a failed plot leaves none half-written.
"""
import argparse
import csv
import json
import math
import os
import sys


def fit_line(x, y):
    """Least squares y = slope x + intercept, with r2 (1 for a constant y)."""
    n = len(x)
    mx, my = sum(x) / n, sum(y) / n
    sxx = sum((a - mx) ** 2 for a in x)
    if sxx == 0.0:
        raise ValueError("all fitted stages have the same breaking size")
    sxy = sum((a - mx) * (b - my) for a, b in zip(x, y))
    slope = sxy / sxx
    intercept = my - slope * mx
    ss_tot = sum((b - my) ** 2 for b in y)
    ss_res = sum((b - slope * a - intercept) ** 2 for a, b in zip(x, y))
    return {"slope": slope, "intercept": intercept, "r2": 1.0 if ss_tot == 0.0 else 1.0 - ss_res / ss_tot,
            "points": n}


def loading_stages(rows):
    """The rows up to the first that reaches the largest target stress (the loading branch)."""
    top = max(float(r["sigma_target_Pa"]) for r in rows)
    out = []
    for r in rows:
        out.append(r)
        if float(r["sigma_target_Pa"]) >= top:
            break
    return out


def analyse(run_dir, min_breakages=20):
    with open(os.path.join(run_dir, "stages.csv")) as f:
        stages = list(csv.DictReader(f))
    with open(os.path.join(run_dir, "breakages.csv")) as f:
        events = [(float(r["time_s"]), float(r["diameter_m"])) for r in csv.DictReader(f)]
    with open(os.path.join(run_dir, "analysis.json")) as f:
        analysis = json.load(f)
    if not stages:
        raise ValueError("stages.csv has no stages")
    compression = analysis.get("compression")
    if not compression:
        raise ValueError("analysis.json has no compression fit (no post-yield range to take)")
    lo, hi = compression["fit_sigma_min_Pa"], compression["fit_sigma_max_Pa"]
    table, previous_end = [], -math.inf
    for s in loading_stages(stages):
        end = float(s["time_s"])
        d = [dia for t, dia in events if previous_end < t <= end]
        previous_end = end
        sigma = float(s["sigma_v_Pa"])
        row = {"stage": int(s["stage"]), "sigma_v_Pa": sigma, "e": float(s["e"]), "breakages": len(d),
               "breaking_diameter_m": math.exp(sum(math.log(v) for v in d) / len(d)) if d else None}
        # The fit range comes from the targets (relative 1e-6 slack, as in analyse_compression).
        target = float(s["sigma_target_Pa"])
        row["fitted"] = bool(d) and len(d) >= min_breakages and lo * (1 - 1e-6) <= target <= hi * (1 + 1e-6)
        table.append(row)
    fitted = [r for r in table if r["fitted"]]
    if len(fitted) < 2:
        raise ValueError("%d stage(s) in the post-yield range %.4g-%.4g Pa with at least %d breakages; "
                         "need 2" % (len(fitted), lo, hi, min_breakages))
    x = [math.log10(r["breaking_diameter_m"]) for r in fitted]
    fit_sigma = fit_line(x, [math.log10(r["sigma_v_Pa"]) for r in fitted])
    fit_e = fit_line(x, [math.log10(r["e"]) for r in fitted])
    b = analysis.get("hardening_exponent_b")
    return {
        "min_breakages": min_breakages,
        "fit_sigma_min_Pa": lo, "fit_sigma_max_Pa": hi,
        "stages": table,
        "sigma_against_d": fit_sigma,
        "e_against_d": fit_e,
        "theory_sigma_exponent": -b if b is not None else None,
        "theory_e_exponent": 0.5,
        "slope_from_exponents": fit_e["slope"] / fit_sigma["slope"] if fit_sigma["slope"] != 0.0 else None,
        "line_slope": compression["log_e_log_sigma"]["slope"],
    }


def plot(r, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FormatStrFormatter
    stages = [s for s in r["stages"] if s["breaking_diameter_m"]]
    fitted = [s for s in stages if s["fitted"]]
    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    panels = (("sigma_v_Pa", 1e-6, "σ_v [MPa]", r["sigma_against_d"], r["theory_sigma_exponent"]),
              ("e", 1.0, "voids ratio e", r["e_against_d"], r["theory_e_exponent"]))
    for ax, (key, scale, label, fit, theory) in zip(axes, panels):
        for group, style in ((stages, dict(mfc="none")), (fitted, dict())):
            ax.plot([1e3 * s["breaking_diameter_m"] for s in group], [scale * s[key] for s in group], "o",
                    color="C0", ms=4, **style)
        x = [math.log10(s["breaking_diameter_m"]) for s in fitted]
        lo, hi, mid = min(x), max(x), sum(x) / len(x)
        y_mid = fit["intercept"] + fit["slope"] * mid
        for slope, style, name in ((fit["slope"], "-", "fit: d^%.2f" % fit["slope"]),
                                   (theory, "--", "theory: d^%.2f" % theory if theory is not None else None)):
            if slope is None:
                continue
            ax.plot([1e3 * 10 ** lo, 1e3 * 10 ** hi],
                    [scale * 10 ** (y_mid + slope * (lo - mid)), scale * 10 ** (y_mid + slope * (hi - mid))],
                    style, color="C1" if style == "-" else "k", lw=1, label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(FormatStrFormatter("%g"))
            axis.set_minor_formatter(FormatStrFormatter("%g"))
        ax.tick_params(which="minor", labelsize=7)
        ax.set_xlabel("breaking size d [mm] (geometric mean per stage)")
        ax.set_ylabel(label)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("Stages of the loading branch (filled: fitted, post-yield with >= %d breakages)" %
                 r["min_breakages"], fontsize=9)
    fig.tight_layout()
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    os.replace(tmp, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--min-breakages", type=int, default=20,
                    help="fewest breakages for a stage to be fitted (default 20)")
    ap.add_argument("--json", help="also write the result to this file")
    ap.add_argument("--png", help="also draw sigma and e against the breaking size into this PNG file")
    args = ap.parse_args()
    if args.min_breakages < 1:
        sys.exit("--min-breakages = %d: expected at least 1" % args.min_breakages)
    for name in ("stages.csv", "breakages.csv", "analysis.json"):
        if not os.path.isfile(os.path.join(args.run_dir, name)):
            sys.exit("%s: no %s (expected the directory of a crushing oedometer run)" % (args.run_dir, name))
    try:
        r = analyse(args.run_dir, args.min_breakages)
    except (ValueError, KeyError) as err:
        sys.exit("%s: %s" % (args.run_dir, err))
    print("stage  sigma_v [MPa]      e  breakages  breaking d [mm]  fitted")
    for s in r["stages"]:
        d = "%.3f" % (1e3 * s["breaking_diameter_m"]) if s["breaking_diameter_m"] else "-"
        print("%5d  %13.2f  %.4f  %9d  %15s  %s" % (s["stage"], s["sigma_v_Pa"] / 1e6, s["e"], s["breakages"], d,
                                                   "yes" if s["fitted"] else ""))
    fs, fe = r["sigma_against_d"], r["e_against_d"]
    theory_s = r["theory_sigma_exponent"]
    print("sigma ∝ d^%.3f (r2 %.3f, %d stages; theory %s)" %
          (fs["slope"], fs["r2"], fs["points"], "%.3f" % theory_s if theory_s is not None else "-b"))
    print("e     ∝ d^%.3f (r2 %.3f; theory 0.5)" % (fe["slope"], fe["r2"]))
    if r["slope_from_exponents"] is not None:
        print("their ratio %.3f against the line's log e-log sigma slope %.3f" %
              (r["slope_from_exponents"], r["line_slope"]))
    if args.json:
        with open(args.json, "w") as f:
            json.dump(r, f, indent=1)
    if args.png:
        plot(r, args.png)


if __name__ == "__main__":
    main()
