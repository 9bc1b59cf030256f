#!/usr/bin/env python3
"""Test of scripts/breakage_cascade.py:

  check_breakage_cascade.py BREAKAGE_CASCADE_PY RUN_DIR WORK_DIR

1. A hand-made log of five breakages (three original grains, two fragments per split) with its
   lineage known: the counts after one and after four checks and the q/strength groups must
   come out exactly.
2. Logs that break the id rule must be refused (exit code non-zero, naming the row): a parent
   id no breakage made, and a parent of another original grain.
3. The short crushing oedometer of the regression suite (RUN_DIR): every fragment that breaks
   again must find the breakage that made it (the script stops otherwise), and the groups must
   add up to the log's rows. This is what ties the script to the kernel's id allocation.
"""
import csv
import json
import os

from script_check import arguments, fail, run

PRM = """subsection Breakage
  set check interval = 0.003
  set check mode     = interval
  set fragments      = 2
end
"""
HEADER = "time_s,parent_id,origin_id,diameter_m,q_Pa,strength_Pa,generation\n"
# Three grains (ids 0-2); fragments get ids 3,4 (row 0), 5,6 (row 1), 7,8 (row 2), ...
GOOD = [
    "0.003,0,0,0.002,1.1e6,1e6,0",    # ids 3, 4
    "0.003,1,1,0.002,1.2e6,1e6,0",    # ids 5, 6
    "0.006,3,0,0.0016,5e6,1e6,1",     # ids 7, 8: one check after its parent (row 0)
    "0.009,8,0,0.0013,3e6,1e6,2",     # ids 9, 10: one check after row 2
    "0.015,6,1,0.0016,1.3e6,1e6,1",   # four checks after row 1
]


def make_run(path, lines):
    os.makedirs(path)
    with open(os.path.join(path, "scene.prm"), "w") as f:
        f.write(PRM)
    with open(os.path.join(path, "history.csv"), "w") as f:
        f.write("step,particles\n0,3\n")
    with open(os.path.join(path, "breakages.csv"), "w") as f:
        f.write(HEADER + "\n".join(lines) + "\n")


def main():
    script, real_run, work = arguments()

    good = os.path.join(work, "good")
    make_run(good, GOOD)
    r = run(script, good, "--json", os.path.join(work, "good.json"))
    if r.returncode != 0:
        fail("hand-made log refused: " + r.stderr)
    res = json.load(open(os.path.join(work, "good.json")))
    if res["breakages"] != 5 or res["rebreakages"] != 3 or res["rebreakages_at_next_check"] != 2:
        fail("counts %s, expected 5 breakages, 3 re-breakages, 2 at the next check" % res)
    if res["rebreakages_after_checks"] != {"1": 2, "4": 1}:
        fail("after checks %s, expected {1: 2, 4: 1}" % res["rebreakages_after_checks"])
    groups = res["q_over_strength"]
    if (groups["original"]["count"], groups["next check"]["count"], groups["later"]["count"]) != (2, 2, 1):
        fail("group sizes %s" % groups)
    if abs(groups["next check"]["max"] - 5.0) > 1e-12 or abs(groups["later"]["median"] - 1.3) > 1e-12:
        fail("q/strength of the groups %s" % groups)

    bad_parent = os.path.join(work, "bad_parent")
    make_run(bad_parent, GOOD[:2] + ["0.006,42,0,0.0016,5e6,1e6,1"])
    r = run(script, bad_parent)
    if r.returncode == 0 or "row 4" not in r.stderr:
        fail("a parent id that no breakage made was not refused: %s %s" % (r.returncode, r.stderr))
    bad_origin = os.path.join(work, "bad_origin")
    make_run(bad_origin, GOOD[:2] + ["0.006,5,0,0.0016,5e6,1e6,1"])  # id 5 is a fragment of grain 1
    r = run(script, bad_origin)
    if r.returncode == 0 or "origin" not in r.stderr:
        fail("a parent of another original grain was not refused: %s %s" % (r.returncode, r.stderr))

    r = run(script, real_run, "--json", os.path.join(work, "real.json"))
    if r.returncode != 0:
        fail("the short crushing run's log was refused: " + r.stderr)
    res = json.load(open(os.path.join(work, "real.json")))
    with open(os.path.join(real_run, "breakages.csv")) as f:
        rows = sum(1 for _ in f) - 1
    g = res["q_over_strength"]
    total = sum(s["count"] for s in g.values() if s)
    if rows == 0 or res["breakages"] != rows or total != rows or res["rebreakages"] == 0:
        fail("real run: %d rows, %s" % (rows, res))
    print("ok: hand-made lineage exact, bad logs refused, real log of %d breakages (%d re-breakages) consistent"
          % (rows, res["rebreakages"]))


if __name__ == "__main__":
    main()
