#!/usr/bin/python3
"""PNG plots of a demfe run directory: plot_run.py RUN_DIR.

history.csv -> sigma_v against axial strain (sigma_v_eps_a.png).
stages.csv (oedometer equilibrium points, when present) -> e-log10(sigma_v) (e_log_sigma.png),
log e-log sigma (log_e_log_sigma.png), K0-sigma_v (K0_sigma.png).
"""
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


def main(run_dir):
    history = read(os.path.join(run_dir, "history.csv"))
    if history and "sigma_v_Pa" in history[0]:
        fig, ax = plt.subplots()
        ax.plot(column(history, "eps_a"), [s / 1e6 for s in column(history, "sigma_v_Pa")])
        ax.set_xlabel("axial strain eps_a [-]")
        ax.set_ylabel("sigma_v [MPa]")
        ax.grid(True)
        save(fig, os.path.join(run_dir, "sigma_v_eps_a.png"))

    stages = read(os.path.join(run_dir, "stages.csv"))
    if stages:
        sigma = [s / 1e6 for s in column(stages, "sigma_v_Pa")]
        e = column(stages, "e")
        ev = column(stages, "e_voxel")
        fig, ax = plt.subplots()
        ax.semilogx(sigma, e, "o-", label="e (volumes)")
        if all(math.isfinite(x) for x in ev):
            ax.semilogx(sigma, ev, "s--", label="e (voxels)")
        ax.set_xlabel("sigma_v [MPa]")
        ax.set_ylabel("voids ratio e [-]")
        ax.legend()
        ax.grid(True, which="both")
        save(fig, os.path.join(run_dir, "e_log_sigma.png"))

        fig, ax = plt.subplots()
        ax.loglog(sigma, e, "o-")
        ax.set_xlabel("sigma_v [MPa]")
        ax.set_ylabel("voids ratio e [-]")
        ax.grid(True, which="both")
        save(fig, os.path.join(run_dir, "log_e_log_sigma.png"))

        fig, ax = plt.subplots()
        ax.plot(sigma, column(stages, "K0"), "o-")
        ax.set_xlabel("sigma_v [MPa]")
        ax.set_ylabel("K0 = sigma_h / sigma_v [-]")
        ax.grid(True)
        save(fig, os.path.join(run_dir, "K0_sigma.png"))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_run.py RUN_DIR")
    main(sys.argv[1])
