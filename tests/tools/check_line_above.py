#!/usr/bin/python3
"""check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP: the compression line of UPPER (a
cemented run) lies above that of LOWER (the same specimen uncemented) by at least MIN_GAP in
voids ratio, at the same target stresses:
  - at every stage before the first grain of LOWER breaks (the bonded skeleton is stiffer);
  - at the last common stage (after crushing, the bonds hold the grains apart);
  - on average over all common stages.
In between, while the grains crush, a 100-grain specimen crushes in avalanches whose stage is
a matter of one realization (either run may crush a stage earlier), so single stages there are
reported, not required. Exits 1 naming the first requirement that fails."""
import csv
import sys


def stages(path):
    with open(path, newline="") as f:
        return {float(r["sigma_target_Pa"]): (float(r["e"]), int(float(r["breakages"]))) for r in csv.DictReader(f)}


def main(upper_path, lower_path, min_gap):
    upper, lower = stages(upper_path), stages(lower_path)
    common = sorted(set(upper) & set(lower))
    if not common:
        sys.exit("no common stages in %s and %s" % (upper_path, lower_path))
    gap = {s: upper[s][0] - lower[s][0] for s in common}

    def fail(what, s):
        print("%s: at %g Pa e = %.6f in %s is not %g above e = %.6f in %s"
              % (what, s, upper[s][0], upper_path, min_gap, lower[s][0], lower_path))
        sys.exit(1)

    intact = [s for s in common if lower[s][1] == 0]
    for s in intact:
        if gap[s] < min_gap:
            fail("before crushing", s)
    if gap[common[-1]] < min_gap:
        fail("last stage", common[-1])
    mean = sum(gap.values()) / len(gap)
    if mean < min_gap:
        print("mean gap %.6f over %d stages is below %g" % (mean, len(common), min_gap))
        sys.exit(1)
    print("%d stages (%d before crushing): cemented line above the uncemented one by %.4f on average, "
          "%.4f .. %.4f" % (len(common), len(intact), mean, min(gap.values()), max(gap.values())))
    for s in common:
        if gap[s] < min_gap:
            print("  while crushing, at %g Pa: gap %.4f" % (s, gap[s]))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP")
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
