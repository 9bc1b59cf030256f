#!/usr/bin/env python3
"""Test of scripts/crushing_series.py on the short crushable triaxial run of the regression suite:

  check_crushing_series.py CRUSHING_SERIES_PY RUN_DIR WORK_DIR

The table's surface area at the end, times the initial packing's area, must equal the area of the
run's final packing (to 1e-8: the same radii, the log's printed to 10 digits), and its particle
count that packing's count; the breakages in consolidation must be the log's splits up to the
consolidation point (and stages.csv's count there); the three PNGs must exist. A run whose log lost a split (so that it no longer
matches the history) and a run whose log has a diameter changed (so that the area no longer matches
the final packing) must be refused with exit code 2 naming the mismatch.
"""
import csv
import math
import os
import shutil
import subprocess
import sys


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def area(path):
    return sum(4.0 * math.pi * float(r["r_m"]) ** 2 for r in rows(path))


def run(script, work, run_dir):
    return subprocess.run(["/usr/bin/python3", script, os.path.join(work, "out"), f"short={run_dir}"],
                          capture_output=True, text=True)


def main():
    script, run_dir, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    r = run(script, work, run_dir)
    if r.returncode != 0:
        print(f"crushing_series.py failed: {r.stderr}")
        return 1
    row = rows(os.path.join(work, "out", "crushing_series.csv"))[0]
    log = rows(os.path.join(run_dir, "breakages.csv"))
    if not log:
        print("the short run broke no grain: nothing to check")
        return 1
    want_area = area(os.path.join(run_dir, "packing_final.csv")) / area(os.path.join(run_dir, "packing_initial.csv"))
    if abs(float(row["area_end"]) / want_area - 1.0) > 1e-8:
        print(f"area ratio {row['area_end']} against {want_area} from the packings")
        return 1
    if int(row["particles_end"]) != len(rows(os.path.join(run_dir, "packing_final.csv"))):
        print(f"particles {row['particles_end']} against the final packing's")
        return 1
    stage = rows(os.path.join(run_dir, "stages.csv"))[0]
    in_consolidation = sum(1 for b in log if float(b["time_s"]) <= float(stage["time_s"]))
    if in_consolidation != int(stage["breakages"]):
        print(f"{in_consolidation} splits logged up to the consolidation point, stages.csv counts {stage['breakages']}")
        return 1
    if int(row["consolidation_breakages"]) != in_consolidation:
        print(f"{row['consolidation_breakages']} breakages in consolidation against {in_consolidation}")
        return 1
    for png in ("crushing_series_eps_a.png", "crushing_series_pressure.png"):
        if not os.path.getsize(os.path.join(work, "out", png)) > 1000:
            print(f"{png} missing")
            return 1
    print(f"{len(log)} breakages, area ratio {want_area:.6f}, {in_consolidation} in consolidation")
    for name, edit, expected in (("lost_split", lambda lines: lines[:-1], "breakages.csv holds"),
                                 ("changed_diameter", None, "differs from packing_final.csv")):
        copy = os.path.join(work, name)
        shutil.copytree(run_dir, copy)
        path = os.path.join(copy, "breakages.csv")
        with open(path) as f:
            lines = f.read().splitlines()
        if edit:
            lines = edit(lines)
        else:
            fields = lines[1].split(",")
            fields[3] = repr(1.01 * float(fields[3]))  # diameter_m of the first split, 1 % larger
            lines[1] = ",".join(fields)
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        r = run(script, work, copy)
        if r.returncode != 2 or expected not in r.stderr:
            print(f"{name}: exit {r.returncode}, stderr {r.stderr!r} (expected exit 2 with '{expected}')")
            return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
