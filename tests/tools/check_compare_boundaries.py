#!/usr/bin/env python3
"""Test of scripts/compare_boundaries.py on the three short shear runs of the regression suite
(the FE membrane, the servo cylinder and the bonded-ball membrane on the same specimen):

  check_compare_boundaries.py COMPARE_BOUNDARIES_PY MEMBRANE_RUN SERVO_RUN BONDED_BALL_RUN WORK_DIR

The table's sigma3 errors and peak q must equal those computed here from each history's shear
rows (to 1e-12: the same numbers, read twice); each run's lateral boundary must be the one its
scene names; the rotation measures must be read from the run's last particle file, the share of
the 10 % most rotated grains lying between 0.1 (all alike) and 1, and the bonded-ball run's
rotations must be those of its grains only (its particle file holds the membrane's balls too); the
three PNGs must exist; an
argument without LABEL= must be refused with exit code 2.
"""
import csv
import os
import shutil
import subprocess
import sys


def shear_rows(run):
    with open(os.path.join(run, "stages.csv")) as f:
        consolidated = int(float(next(csv.DictReader(f))["step"]))
    with open(os.path.join(run, "history.csv")) as f:
        return [r for r in csv.DictReader(f) if int(float(r["step"])) > consolidated]


def main():
    script, membrane, servo, bonded, work = sys.argv[1:6]
    shutil.rmtree(work, ignore_errors=True)
    r = subprocess.run(["/usr/bin/python3", script, work, f"membrane={membrane}", f"servo={servo}",
                        f"balls={bonded}"], capture_output=True, text=True)
    if r.returncode != 0:
        print(f"compare_boundaries.py failed: {r.stderr}")
        return 1
    with open(os.path.join(work, "boundaries.csv")) as f:
        table = {row["label"]: row for row in csv.DictReader(f)}
    for label, run, boundary in (("membrane", membrane, "fe membrane"), ("servo", servo, "servo cylinder"),
                                 ("balls", bonded, "bonded-ball membrane")):
        row, shear = table[label], shear_rows(run)
        err = [float(x["sigma3_boundary_Pa"]) / float(x["sigma3_Pa"]) - 1.0 for x in shear]
        q_peak = max(float(x["q_Pa"]) for x in shear)
        q, eps = [float(x["q_Pa"]) for x in shear], [float(x["eps_a"]) for x in shear]
        windows = [[qj for qj, ej in zip(q, eps) if abs(ej - ei) <= 0.005] for ei in eps]
        q_res = [qj for qj, ej in zip(q, eps) if ej >= eps[-1] - 0.01]
        expected = {"s3_mean": sum(err) / len(err), "s3_max": max(err, key=abs), "q_peak": q_peak,
                    "eps_v_end": float(shear[-1]["eps_v"]),
                    "brittleness": max(sum(w) / len(w) for w in windows) / (sum(q_res) / len(q_res)) - 1.0}
        for key, want in expected.items():
            if abs(float(row[key]) - want) > 1e-12 * max(1.0, abs(want)):
                print(f"{label} {key}: {row[key]} against {want}")
                return 1
        if row["boundary"] != boundary or row["status"] != "completed":
            print(f"{label}: boundary '{row['boundary']}', status '{row['status']}'")
            return 1
        if not 0.1 <= float(row["share"]) <= 1.0 or abs(float(row["eps_rot"]) - float(shear[-1]["eps_a"])) > 1e-3:
            print(f"{label}: rotation share {row['share']} at eps_a {row['eps_rot']}")
            return 1
        print(f"{label}: sigma3 error mean {100 * expected['s3_mean']:+.2f} %, rotation share {float(row['share']):.2f}")
    for png in ("boundaries_q_eps_a.png", "boundaries_eta_D.png", "boundaries_sigma3.png", "boundaries_rotation.png"):
        if not os.path.getsize(os.path.join(work, png)) > 1000:
            print(f"{png} missing")
            return 1
    r = subprocess.run(["/usr/bin/python3", script, work, membrane], capture_output=True, text=True)
    if r.returncode != 2 or "expected LABEL=RUN_DIR" not in r.stderr:
        print(f"a run without a label was not refused: exit {r.returncode}, {r.stderr.strip()}")
        return 1
    # Stress-dilatancy on a made-up shear of constant dilatancy D = -d eps_v/d eps_q = 0.4 at
    # eta = 0.9, sampled as strain increments are: a row moving eps_a by 1e-3, then a row at rest
    # where only the radial strain moves (that row's own ratio would be 3). Every window must give
    # D = 0.4 to round-off (1e-9: differences of strains of order 1e-2).
    sys.path.insert(0, os.path.dirname(os.path.abspath(script)))
    from plot_run import stress_dilatancy
    rows, eps_a, eps_r = [], 0.0, 0.0
    for k in range(60):
        if k % 2 == 0:
            eps_a += 1e-3
        else:
            eps_r -= 1e-4
        # eps_v = eps_a + 2 eps_r and eps_q = 2/3 (eps_a - eps_r); eps_v is set by D from eps_q
        eps_q = 2.0 / 3.0 * (eps_a - eps_r)
        rows.append({"eps_a": eps_a, "eps_q": eps_q, "eps_v": -0.4 * eps_q, "eta": 0.9})
    d, eta = stress_dilatancy(rows, 0.01)
    if not d or any(abs(x - 0.4) > 1e-9 for x in d) or any(abs(x - 0.9) > 1e-12 for x in eta):
        print(f"stress-dilatancy of a constant D = 0.4: {d[:5]} ...")
        return 1
    print(f"stress-dilatancy: {len(d)} windows, D = 0.4 each")
    print("table matches the histories; bad arguments refused")
    return 0


if __name__ == "__main__":
    sys.exit(main())
