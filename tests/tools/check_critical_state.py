#!/usr/bin/env python3
"""Test of scripts/critical_state.py on synthetic triaxial histories with known critical states:

  check_critical_state.py CRITICAL_STATE_PY WORK_DIR

Three runs at sigma3 = 1, 2 and 4 MPa end (last 2 % of axial strain) on q = M p' with M = 1.2
and on v = Gamma - lambda ln p' with Gamma = 2.6, lambda = 0.06; before that their rows are off
the line, so a reading outside the strain window would be seen. The fit must return M, lambda
and Gamma to 1e-9 (the points lie exactly on the lines; only round-off of the CSV text, 10
significant digits, remains), the table must hold each run's end state, the three PNGs must
exist; a run that never sheared must be refused with exit code 2 naming its file.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

M, GAMMA, LAMBDA = 1.2, 2.6, 0.06


def write_history(path, sigma3, sheared=True):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    # Critical state at p': q = M p', p' = sigma3 + q/3 -> p' = sigma3 / (1 - M/3).
    p_cs = sigma3 / (1.0 - M / 3.0)
    q_cs, e_cs = M * p_cs, GAMMA - LAMBDA * math.log(p_cs) - 1.0
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["step", "sigma3_Pa", "q_Pa", "p_Pa", "e", "eps_a"])
        w.writerow([0, sigma3, 0.0, sigma3, e_cs + 0.05, 0.0])
        if not sheared:
            return
        for k in range(1, 201):
            eps = 0.001 * k
            if eps < 0.18 - 1e-12:  # off the line: peak and dilation
                q, e = 1.5 * q_cs, e_cs - 0.02
            else:
                q, e = q_cs, e_cs
            w.writerow([k, sigma3, f"{q:.10g}", f"{sigma3 + q / 3.0:.10g}", f"{e:.10g}", eps])


def main():
    script, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    runs = []
    for s3 in (1e6, 2e6, 4e6):
        d = os.path.join(work, f"run_{int(s3 / 1e6)}MPa")
        write_history(os.path.join(d, "history.csv"), s3)
        runs.append(d)
    out = os.path.join(work, "cs")
    r = subprocess.run(["/usr/bin/python3", script, out] + runs, capture_output=True, text=True)
    if r.returncode != 0:
        print(f"critical_state.py failed: {r.stderr}")
        return 1
    with open(os.path.join(out, "critical_state_lines.json")) as f:
        lines = json.load(f)
    checks = [("M", lines["M"], M), ("lambda", lines["v_ln_p"]["lambda"], LAMBDA),
              ("Gamma", lines["v_ln_p"]["Gamma"], GAMMA)]
    for name, got, want in checks:
        print(f"{name}: {got:.12g} (expected {want})")
        if abs(got - want) > 1e-9 * abs(want):
            print(f"{name} is off")
            return 1
    with open(os.path.join(out, "critical_states.csv")) as f:
        table = list(csv.DictReader(f))
    if len(table) != 3 or any(int(t["rows"]) != 21 for t in table):
        print(f"table: {table}")
        return 1
    for t in table:
        if abs(float(t["eta"]) - M) > 1e-9:
            print(f"{t['run']}: eta {t['eta']}, expected {M}")
            return 1
    for png in ("cs_q_p.png", "cs_v_p.png", "cs_log_e_log_p.png"):
        if not os.path.getsize(os.path.join(out, png)) > 1000:
            print(f"{png} missing or empty")
            return 1
    unsheared = os.path.join(work, "consolidation_only")
    write_history(os.path.join(unsheared, "history.csv"), 1e6, sheared=False)
    r = subprocess.run(["/usr/bin/python3", script, out, runs[0], unsheared], capture_output=True, text=True)
    if r.returncode != 2 or "consolidation_only/history.csv" not in r.stderr or "did not shear" not in r.stderr:
        print(f"an unsheared run was not refused: exit {r.returncode}, {r.stderr.strip()}")
        return 1
    print("critical states and lines recovered; an unsheared run is refused")
    return 0


if __name__ == "__main__":
    sys.exit(main())
