#!/usr/bin/env python3
"""Test of scripts/accuracy_study.py (the driver, not the physics):

  check_accuracy_study.py ACCURACY_STUDY_PY DEMFE SCENE WORK_DIR

Runs the study on the short rigid oedometer, loaded in stages of 5 MPa to 10 MPa, with the
noise floor and one knob at three values: the reference (0.4), one that runs (0.8) and one
outside the parameter's range (2), which must be kept in the table as failed with demfe's
reason. Checks:
- the table holds the reference, the noise floor and the knob's run, in that order;
- the reference compared with itself has every error exactly zero;
- the detail column e_error_10MPa equals |e - e_ref| at the 10 MPa stage read from the two
  runs' stages.csv (to the 6 digits the table prints), and e_error_20MPa and e_error_30MPa
  are empty (no such stage);
- the knob's run ran with its value (its resolved scene.prm) and the plot was written;
- each row's steps are its run's steps in summary.json, and its step ratio is the reference's
  steps over them (the reference's own ratio exactly 1);
- run again with --reference-run on the first study's reference, the driver runs no reference
  and gives the knob's run the same errors (the runs are deterministic); with a --set value
  the reference run did not have, it stops and names the entry.
"""
import csv
import json
import os
import shutil
import subprocess
import sys


def stage_e(run_dir, target):
    with open(os.path.join(run_dir, "stages.csv")) as f:
        for row in csv.DictReader(f):
            if abs(float(row["sigma_target_Pa"]) - target) <= 1e-6 * target:
                return float(row["e"])
    raise SystemExit(f"{run_dir}: no stage at {target} Pa")


def main():
    script, demfe, scene, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    cmd = ["/usr/bin/python3", script, "--scene", scene, "--out", work, "--demfe", demfe, "--noise-floor",
           "--knob", "Numerics/time step safety=0.4,0.8,2",
           "--set", "Oedometer/stress increment=5e6", "--set", "Oedometer/maximum stress=10e6"]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"accuracy_study.py failed: {r.stderr}")
        return 1
    with open(os.path.join(work, "accuracy.csv")) as f:
        rows = list(csv.DictReader(f))
    labels = [(x["knob"], x["value"]) for x in rows]
    if (len(rows) != 3 or labels[0] != ("reference", "") or not labels[1][0].startswith("noise floor")
            or labels[2] != ("Numerics/time step safety", "0.8")):
        print(f"rows: {labels}")
        return 1
    for column in ("e_error", "slope_error", "e_error_10MPa"):
        if float(rows[0][column]) != 0.0:
            print(f"the reference against itself: {column} = {rows[0][column]}")
            return 1
    for row, run in ((rows[1], "reference_perturbed"), (rows[2], "knob0_0.8")):
        expected = abs(stage_e(os.path.join(work, run), 10e6) - stage_e(os.path.join(work, "reference"), 10e6))
        # The table prints 6 significant digits: half a unit of the 6th digit, plus round-off.
        if abs(float(row["e_error_10MPa"]) - expected) > 5e-6 * expected + 1e-15:
            print(f"{run}: e_error_10MPa {row['e_error_10MPa']}, expected {expected}")
            return 1
        if row["e_error_20MPa"] != "" or row["e_error_30MPa"] != "":
            print(f"{run}: errors at stages the runs do not have: {row}")
            return 1
    for row, run in ((rows[0], "reference"), (rows[1], "reference_perturbed"), (rows[2], "knob0_0.8")):
        with open(os.path.join(work, run, "summary.json")) as f:
            steps = json.load(f)["steps"]
        ratio = float(rows[0]["steps"]) / steps
        # step_ratio prints 3 decimals: half a unit of the last one, plus round-off.
        if int(row["steps"]) != steps or abs(float(row["step_ratio"]) - ratio) > 5e-4 + 1e-12:
            print(f"{run}: steps {row['steps']}, step ratio {row['step_ratio']}; summary.json: {steps} steps, "
                  f"ratio {ratio}")
            return 1
    if rows[0]["step_ratio"] != "1.000":
        print(f"the reference's own step ratio is {rows[0]['step_ratio']}")
        return 1
    with open(os.path.join(work, "knob0_0.8", "scene.prm")) as f:
        text = f.read()
    section = text[text.index("subsection Numerics"):]
    if "= 0.8" not in section.split("set time step safety", 1)[1].splitlines()[0]:
        print("the knob's run did not run with a time step safety of 0.8")
        return 1
    with open(os.path.join(work, "accuracy.md")) as f:
        table = f.read()
    if "| Numerics/time step safety | 2 | failed |" not in table or "time step safety" not in table.split(
            "| 2 | failed |", 1)[1].splitlines()[0]:
        print(f"the failed value is not in the table with its reason:\n{table}")
        return 1
    if not os.path.getsize(os.path.join(work, "accuracy.png")) > 1000:
        print("no plot")
        return 1
    again = work + "_reused"
    shutil.rmtree(again, ignore_errors=True)
    sets = ["--set", "Oedometer/stress increment=5e6", "--set", "Oedometer/maximum stress=10e6"]
    reuse = ["/usr/bin/python3", script, "--scene", scene, "--out", again, "--demfe", demfe,
             "--reference-run", os.path.join(work, "reference"), "--knob", "Numerics/time step safety=0.4,0.8"]
    r = subprocess.run(reuse + sets, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"accuracy_study.py --reference-run failed: {r.stderr}")
        return 1
    with open(os.path.join(again, "accuracy.csv")) as f:
        reused = list(csv.DictReader(f))
    if os.path.exists(os.path.join(again, "reference")) or len(reused) != 2 or any(
            reused[1][c] != rows[2][c] for c in ("e_error", "slope_error", "e_error_10MPa")):
        print(f"with --reference-run: {reused} against {rows[2]}")
        return 1
    r = subprocess.run(reuse + ["--set", "Oedometer/stress increment=5e6", "--set", "Oedometer/maximum stress=15e6"],
                       capture_output=True, text=True)
    if r.returncode == 0 or "Oedometer/maximum stress" not in r.stderr:
        print(f"a reference run with other settings was taken: exit {r.returncode}, {r.stderr}")
        return 1
    print("reference, noise floor and knob compared; detail errors match the stages; failed value kept; "
          "a reference run reused, and refused with other settings")
    return 0


if __name__ == "__main__":
    sys.exit(main())
