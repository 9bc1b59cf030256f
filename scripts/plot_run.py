#!/usr/bin/python3
"""PNG plots of a demfe run directory: plot_run.py RUN_DIR.

history.csv -> sigma_v against axial strain (sigma_v_eps_a.png).
stages.csv (oedometer equilibrium points, when present) -> e-log10(sigma_v) (e_log_sigma.png),
log e-log sigma (log_e_log_sigma.png), K0-sigma_v (K0_sigma.png); with analysis.json the fitted
post-yield lines are drawn over the points. Creep stages (creep_time_s) -> log e-log t
(creep_log_e_log_t.png) and e-log t (creep_e_log_t.png).
stages.csv with intact_bonds (bonds) -> intact bonds against sigma_v (intact_bonds.png).
packing_*MPa.csv and packing_final.csv (breakage) -> grading curves by mass (grading.png) and
the number-based N(L>d) against d on log-log axes (fractal.png).
history.csv of a triaxial run (q_Pa) -> q-eps_a (q_eps_a.png), eps_v-eps_a (eps_v_eps_a.png) and
stress ratio against dilatancy eta-D (eta_D.png, both over 1 % of axial strain) over the shear
(the rows after the consolidation stage of stages.csv), and the sigma3 check (sigma3_check.png):
the radial stress measured on the membrane contacts and by the measurement spheres over the
applied cell pressure, against the step, with the 1 % and 2 % bands. With crushable grains
(breakages) also breakages and particle count against eps_a (breakage_eps_a.png).
"""
import bisect
import glob
import json
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read(path):
    if not os.path.exists(path):
        return None
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows or None


def column(rows, name):
    return [float(r[name]) for r in rows]


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=120)
    os.replace(path + ".tmp.png", path)
    plt.close(fig)


def finite(rows, *names):
    return [r for r in rows if all(math.isfinite(float(r[n])) for n in names)]


def stress_dilatancy(shear, window):
    """Dilatancy D = -d eps_v / d eps_q and stress ratio eta = q/p' over spans of at least
    `window` of axial strain [-]: for each row, from the last row at or below eps_a - window/2
    to the first at or above eps_a + window/2 (rows without both are left out), D from the
    strains at the two ends and eta the mean of the rows between. Each history row's own D is
    the ratio of one row's increments: at the rows where a strain increment rests (eps_a fixed,
    the radial strain still moving) it is exactly 3 whatever the specimen does, so the ratio is
    taken over a span of strain instead."""
    eps = [float(x["eps_a"]) for x in shear]
    d, eta = [], []
    for i, e in enumerate(eps):
        j0 = bisect.bisect_right(eps, e - 0.5 * window) - 1
        j1 = bisect.bisect_left(eps, e + 0.5 * window)
        if j0 < 0 or j1 >= len(eps):
            continue
        dq = float(shear[j1]["eps_q"]) - float(shear[j0]["eps_q"])
        if dq <= 0.0:
            continue
        d.append(-(float(shear[j1]["eps_v"]) - float(shear[j0]["eps_v"])) / dq)
        rows = shear[j0:j1 + 1]
        eta.append(sum(float(x["eta"]) for x in rows) / len(rows))
    return d, eta


def plot_triaxial(run_dir, history, stages):
    consolidated_step = int(stages[0]["step"]) if stages else None
    shear = [r for r in history if consolidated_step is not None and int(r["step"]) > consolidated_step]
    if shear:
        for name, scale, label, png in (("q_Pa", 1e-3, "deviator stress q [kPa]", "q_eps_a.png"),
                                        ("eps_v", 1.0, "volumetric strain eps_v [-] (compression > 0)",
                                         "eps_v_eps_a.png")):
            fig, ax = plt.subplots()
            ax.plot(column(shear, "eps_a"), [v * scale for v in column(shear, name)], marker=".")
            ax.set_xlabel("axial strain eps_a [-]")
            ax.set_ylabel(label)
            ax.grid(True)
            save(fig, os.path.join(run_dir, png))
        # Over 1 % of axial strain, or a quarter of a shorter shear.
        window = min(0.01, 0.25 * (float(shear[-1]["eps_a"]) - float(shear[0]["eps_a"])))
        d, eta = stress_dilatancy(finite(shear, "eta", "eps_q", "eps_v"), window) if window > 0.0 else ([], [])
        if d:
            fig, ax = plt.subplots()
            ax.plot(d, eta, marker=".", lw=0.8)
            ax.set_xlabel(f"dilatancy D = -d eps_v / d eps_q over {100 * window:.2g} % of eps_a [-]")
            ax.set_ylabel("stress ratio eta = q / p' [-]")
            ax.grid(True)
            save(fig, os.path.join(run_dir, "eta_D.png"))
        if "breakages" in shear[0]:
            # Crushable grains: breakages and particle count against strain (one axis each).
            fig, ax = plt.subplots()
            ax.plot(column(shear, "eps_a"), column(shear, "breakages"), marker=".", label="breakages")
            ax.plot(column(shear, "eps_a"), column(shear, "particles"), marker=".", label="particles")
            ax.set_xlabel("axial strain eps_a [-]")
            ax.set_ylabel("count [-]")
            ax.legend()
            ax.grid(True)
            save(fig, os.path.join(run_dir, "breakage_eps_a.png"))
    loaded = [r for r in history if float(r["sigma3_Pa"]) > 0.0]
    if loaded:
        fig, ax = plt.subplots()
        steps = column(loaded, "step")
        for name, label in (("sigma3_boundary_Pa", "lateral boundary"),
                            ("sphere_sigma_rr_Pa", "measurement spheres, sigma_rr")):
            rows = finite(loaded, name)
            if rows:
                ax.plot(column(rows, "step"), [float(r[name]) / float(r["sigma3_Pa"]) for r in rows],
                        marker=".", label=label)
        for band, style in ((0.01, ":"), (0.02, "--")):
            for sign in (1, -1):
                ax.axhline(1 + sign * band, color="grey", linestyle=style, linewidth=0.8)
        if consolidated_step is not None:
            ax.axvline(consolidated_step, color="black", linewidth=0.8, label="end of consolidation")
        ax.set_xlim(min(steps), max(steps))
        ax.set_xlabel("step")
        ax.set_ylabel("measured radial stress / applied sigma3 [-]")
        ax.legend()
        ax.grid(True)
        save(fig, os.path.join(run_dir, "sigma3_check.png"))


def main(run_dir):
    history = read(os.path.join(run_dir, "history.csv"))
    if history and "sigma_v_Pa" in history[0]:
        fig, ax = plt.subplots()
        ax.plot(column(history, "eps_a"), [s / 1e6 for s in column(history, "sigma_v_Pa")])
        ax.set_xlabel("axial strain eps_a [-]")
        ax.set_ylabel("sigma_v [MPa]")
        ax.grid(True)
        save(fig, os.path.join(run_dir, "sigma_v_eps_a.png"))

    if history and "q_Pa" in history[0]:
        # A triaxial run's stages.csv holds its consolidation, not oedometer stages.
        plot_triaxial(run_dir, history, read(os.path.join(run_dir, "stages.csv")))
        return

    analysis = None
    if os.path.exists(os.path.join(run_dir, "analysis.json")):
        with open(os.path.join(run_dir, "analysis.json")) as f:
            analysis = json.load(f)

    all_stages = read(os.path.join(run_dir, "stages.csv"))
    stages = all_stages
    creep = None
    if all_stages and "creep_time_s" in all_stages[0]:
        def is_creep(r):
            return math.isfinite(float(r["creep_time_s"]))

        stages = [r for r in all_stages if not is_creep(r)] or None
        creep = [r for r in all_stages if is_creep(r)] or None
    compression = analysis.get("compression") if analysis else None
    if stages:
        sigma = [s / 1e6 for s in column(stages, "sigma_v_Pa")]
        e = column(stages, "e")
        ev = column(stages, "e_voxel")
        fig, ax = plt.subplots()
        ax.semilogx(sigma, e, "o-", label="e (volumes)")
        if all(math.isfinite(x) for x in ev):
            ax.semilogx(sigma, ev, "s--", label="e (voxels)")
        if compression:
            fit = compression["e_log10_sigma"]
            xs = [compression["fit_sigma_min_Pa"] / 1e6, compression["fit_sigma_max_Pa"] / 1e6]
            ax.semilogx(xs, [fit["intercept"] + fit["slope"] * math.log10(x * 1e6) for x in xs], "k-",
                        label="fit: C_c = %.3f" % -fit["slope"])
            ax.axvline(compression["yield_stress_Pa"] / 1e6, color="grey", ls=":", label="yield")
        ax.set_xlabel("sigma_v [MPa]")
        ax.set_ylabel("voids ratio e [-]")
        ax.legend()
        ax.grid(True, which="both")
        save(fig, os.path.join(run_dir, "e_log_sigma.png"))

        fig, ax = plt.subplots()
        ax.loglog(sigma, e, "o-", label="e")
        if compression:
            fit = compression["log_e_log_sigma"]
            xs = [compression["fit_sigma_min_Pa"] / 1e6, compression["fit_sigma_max_Pa"] / 1e6]
            ax.loglog(xs, [10 ** (fit["intercept"] + fit["slope"] * math.log10(x * 1e6)) for x in xs], "k-",
                      label="fit: slope %.3f" % fit["slope"])
            ax.legend()
        ax.set_xlabel("sigma_v [MPa]")
        ax.set_ylabel("voids ratio e [-]")
        ax.grid(True, which="both")
        save(fig, os.path.join(run_dir, "log_e_log_sigma.png"))

        against_sigma = [("K0", "K0 = sigma_h / sigma_v [-]", "K0_sigma.png")]
        if "intact_bonds" in stages[0]:
            against_sigma.append(("intact_bonds", "intact bonds [-]", "intact_bonds.png"))
        for name, label, png in against_sigma:
            fig, ax = plt.subplots()
            ax.plot(sigma, column(stages, name), "o-")
            ax.set_xlabel("sigma_v [MPa]")
            ax.set_ylabel(label)
            ax.grid(True)
            save(fig, os.path.join(run_dir, png))

    if creep:
        t = column(creep, "creep_time_s")
        e = column(creep, "e")
        for name, log_e in (("creep_log_e_log_t.png", True), ("creep_e_log_t.png", False)):
            fig, ax = plt.subplots()
            ax.semilogx(t, e, "o-")
            if log_e:
                ax.set_yscale("log")
            ax.set_xlabel("creep time t [s]")
            ax.set_ylabel("voids ratio e [-]")
            ax.grid(True, which="both")
            save(fig, os.path.join(run_dir, name))

    packings = sorted(glob.glob(os.path.join(run_dir, "packing_*MPa.csv")),
                      key=lambda p: float(os.path.basename(p)[8:-7]))
    labels = [os.path.basename(p)[8:-7] + " MPa" for p in packings]
    final = os.path.join(run_dir, "packing_final.csv")
    if packings and os.path.exists(final):
        packings.append(final)
        labels.append("end of run")
    if packings:
        fig_g, ax_g = plt.subplots()
        fig_f, ax_f = plt.subplots()
        for path, label in zip(packings, labels):
            d = sorted(2 * float(r["r_m"]) * 1e3 for r in read(path))
            mass = [x ** 3 for x in d]
            total = sum(mass)
            finer, acc = [], 0.0
            for m in mass:
                acc += m
                finer.append(100 * acc / total)
            ax_g.semilogx(d, finer, "-", label=label)
            sizes = sorted(set(round(x, 9) for x in d))
            counts = [sum(1 for x in d if x >= s * (1 - 1e-9)) for s in sizes]
            ax_f.loglog(sizes, counts, "o-", label=label)
        ax_g.set_xlabel("diameter d [mm]")
        ax_g.set_ylabel("percent finer by mass [%]")
        ax_g.grid(True, which="both")
        ax_g.legend()
        save(fig_g, os.path.join(run_dir, "grading.png"))
        ax_f.set_xlabel("diameter d [mm]")
        ax_f.set_ylabel("N(L >= d) [-]")
        ax_f.grid(True, which="both")
        if analysis and analysis.get("fractal"):
            fr = analysis["fractal"]
            ax_f.set_title("fractal dimension %.2f at the end (%.3g-%.3g mm)"
                           % (fr["dimension"], fr["d_lo_m"] * 1e3, fr["d_hi_m"] * 1e3))
        ax_f.legend()
        save(fig_f, os.path.join(run_dir, "fractal.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py RUN_DIR")
    main(sys.argv[1])
