#!/usr/bin/env python3
"""Test of scripts/membrane_study.py (the driver, not the physics):

  check_membrane_study.py MEMBRANE_STUDY_PY DEMFE SCENE WORK_DIR

Runs the study on a short triaxial scene with one varied property and a value that folds the
sleeve at once (E = 10 Pa). The table must hold the base case and both variants; the completed
runs must have sheared (finite q, eps_a at the target) and the variant must have run with its
value (the run's resolved scene.prm); the folded run must be kept as a result, its status naming
the guard that stopped it.
"""
import csv
import os
import shutil
import subprocess
import sys


def main():
    script, demfe, scene, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    cmd = ["/usr/bin/python3", script, "--out", work, "--scene", scene, "--demfe", demfe,
           "--set", "Triaxial/target axial strain=0.004", "--vary", "Membrane contact/friction=0.3",
           "--vary", "FE membrane/Young modulus=10"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"membrane_study.py failed: {r.stderr}")
        return 1
    with open(os.path.join(work, "membrane_study.csv")) as f:
        rows = list(csv.DictReader(f))
    if [(x["property"], x["value"]) for x in rows] != [("base", ""), ("Membrane contact/friction", "0.3"),
                                                       ("FE membrane/Young modulus", "10")]:
        print(f"rows: {[(x['property'], x['value']) for x in rows]}")
        return 1
    for x in rows[:2]:
        if x["status"] != "completed" or not float(x["q_peak"]) > 0.0 or abs(float(x["eps_a_end"]) - 0.004) > 1e-4:
            print(f"{x['property']} {x['value']}: {x}")
            return 1
    with open(os.path.join(work, "vary0_0.3", "scene.prm")) as f:
        text = f.read()
    section = text[text.index("subsection Membrane contact"):]
    if "set friction" not in section or "= 0.3" not in section.split("set friction", 1)[1].splitlines()[0]:
        print("the variant did not run with friction 0.3")
        return 1
    if "inverted membrane" not in rows[2]["status"]:
        print(f"the folded run's status: {rows[2]['status']}")
        return 1
    with open(os.path.join(work, "membrane_study.md")) as f:
        table = f.read()
    if "stability guard: inverted membrane at step" not in table or not os.path.getsize(
            os.path.join(work, "membrane_study.png")) > 1000:
        print("table or plot incomplete")
        return 1
    print("base and variants run, the variant's value applied, the folded run kept with its reason")
    return 0


if __name__ == "__main__":
    sys.exit(main())
