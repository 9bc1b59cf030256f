#!/usr/bin/python3
"""check_triaxial_plots.py PLOT_SCRIPT FIXTURE_DIR WORK_DIR

Copies a triaxial run's history.csv and stages.csv (FIXTURE_DIR: every twelfth row of the main
job's history) to WORK_DIR, runs the plotting script on it and checks that it wrote the four
triaxial plots as PNG files and none of the oedometer plots.
"""
import os
import shutil
import subprocess
import sys

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
TRIAXIAL = ("q_eps_a.png", "eps_v_eps_a.png", "eta_D.png", "sigma3_check.png")
OEDOMETER = ("e_log_sigma.png", "log_e_log_sigma.png", "K0_sigma.png")


def main(plot_script, fixture, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    for name in ("history.csv", "stages.csv"):
        shutil.copy(os.path.join(fixture, name), work)
    subprocess.run([sys.executable, plot_script, work], check=True)
    failures = []
    for name in TRIAXIAL:
        path = os.path.join(work, name)
        if not os.path.exists(path):
            failures.append(name + " missing")
            continue
        with open(path, "rb") as f:
            if f.read(8) != PNG_SIGNATURE:
                failures.append(name + " is not a PNG file")
    failures += [name + " written for a triaxial run" for name in OEDOMETER
                 if os.path.exists(os.path.join(work, name))]
    for f in failures:
        print("check_triaxial_plots: " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    sys.exit(main(*sys.argv[1:]))
