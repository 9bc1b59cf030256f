#!/usr/bin/python3
"""check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP: the compression line of UPPER (a
cemented run) lies above that of LOWER (the same specimen uncemented), at the same target
stresses:
  - by at least MIN_GAP in voids ratio at every stage before the first grain of LOWER breaks
    (the bonded skeleton is stiffer);
  - and UPPER's first grain breaks at a stage no lower than LOWER's (bonds in mode protect
    keep bonded grains whole, so crushing starts no earlier).
Once the grains crush, a 100-grain specimen crushes in avalanches whose stage is a matter of
one realization: either run may crush a stage earlier, and one avalanche moves e by 0.1, more
than the bonds' effect. So the stages after the first breakage, the last one and the mean gap
are reported, not required (in two realizations of the same pair the gap at the last stage
was +0.13 and -0.002). Exits 1 naming the first requirement that fails."""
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
    first_break = {}
    for name, line in (("upper", upper), ("lower", lower)):
        broken = [s for s in common if line[s][1] > 0]
        first_break[name] = broken[0] if broken else float("inf")
    if first_break["upper"] < first_break["lower"]:
        print("first breakage: at %g Pa in %s, before %g Pa in %s"
              % (first_break["upper"], upper_path, first_break["lower"], lower_path))
        sys.exit(1)
    mean = sum(gap.values()) / len(gap)
    print("%d stages (%d before crushing): cemented line above the uncemented one by %.4f .. %.4f "
          "before crushing; first breakage at %g Pa against %g Pa; mean gap over all stages %.4f"
          % (len(common), len(intact), min(gap[s] for s in intact) if intact else float("nan"),
             max(gap[s] for s in intact) if intact else float("nan"), first_break["upper"],
             first_break["lower"], mean))
    for s in common:
        if s not in intact:
            print("  while crushing, at %g Pa: gap %.4f" % (s, gap[s]))

if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP")
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
