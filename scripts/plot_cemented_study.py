#!/usr/bin/python3
"""Figures of a cemented-oedometer study (scripts/cemented_study.sh) side by side:
plot_cemented_study.py OUT FIGURE_PREFIX CASE [CASE ...]

OUT/CASE/stages.csv -> compression lines e-log10(sigma_v) of all cases (PREFIX_lines.png) and
the fraction of bonds intact against sigma_v (PREFIX_intact_bonds.png);
OUT/CASE/packing_20MPa.csv -> grading curves by mass at 20 MPa (PREFIX_gradings_20MPa.png).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def save(fig, path):
    fig.tight_layout()
    fig.savefig(path + ".tmp.png", dpi=120)
    os.replace(path + ".tmp.png", path)
    plt.close(fig)


def main(out, prefix, cases):
    lines, bonds, grades = plt.subplots(), plt.subplots(), plt.subplots()
    for case in cases:
        path = os.path.join(out, case, "stages.csv")
        if not os.path.exists(path):
            print("no stages for %s" % case)
            continue
        st = rows(path)
        sigma = [float(r["sigma_v_Pa"]) / 1e6 for r in st]
        lines[1].semilogx(sigma, [float(r["e"]) for r in st], "o-", ms=3, label=case)
        if "intact_bonds" in st[0]:
            first = float(st[0]["intact_bonds"]) or 1.0
            bonds[1].plot(sigma, [float(r["intact_bonds"]) / first for r in st], "o-", ms=3, label=case)
        packing = os.path.join(out, case, "packing_20MPa.csv")
        if os.path.exists(packing):
            d = sorted(2e3 * float(r["r_m"]) for r in rows(packing))
            total, acc, finer = sum(x ** 3 for x in d), 0.0, []
            for x in d:
                acc += x ** 3
                finer.append(100 * acc / total)
            grades[1].semilogx(d, finer, "-", label=case)
    for (fig, ax), name, xl, yl in ((lines, "lines", "sigma_v [MPa]", "voids ratio e [-]"),
                                    (bonds, "intact_bonds", "sigma_v [MPa]", "bonds intact / installed [-]"),
                                    (grades, "gradings_20MPa", "diameter d [mm]", "percent finer by mass [%]")):
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.grid(True, which="both")
        if ax.lines:
            ax.legend(fontsize=8)
            save(fig, "%s_%s.png" % (prefix, name))
        else:
            plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit("usage: plot_cemented_study.py OUT FIGURE_PREFIX CASE [CASE ...]")
    main(sys.argv[1], sys.argv[2], sys.argv[3:])
