#!/usr/bin/python3
"""check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP: every loading stage of UPPER (a
cemented run) has a voids ratio at least MIN_GAP above the LOWER run (the same specimen
uncemented) at the same target stress; exits 1 naming the first stage that is not."""
import csv
import sys


def stages(path):
    with open(path, newline="") as f:
        return {float(r["sigma_target_Pa"]): float(r["e"]) for r in csv.DictReader(f)}


def main(upper_path, lower_path, min_gap):
    upper, lower = stages(upper_path), stages(lower_path)
    common = sorted(set(upper) & set(lower))
    if not common:
        sys.exit("no common stages in %s and %s" % (upper_path, lower_path))
    for s in common:
        if upper[s] - lower[s] < min_gap:
            print("at %g Pa: e = %.6f in %s is not %g above e = %.6f in %s"
                  % (s, upper[s], upper_path, min_gap, lower[s], lower_path))
            sys.exit(1)
    print("%d stages: cemented line above the uncemented one by %.4f .. %.4f"
          % (len(common), min(upper[s] - lower[s] for s in common), max(upper[s] - lower[s] for s in common)))


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit("usage: check_line_above.py UPPER_STAGES LOWER_STAGES MIN_GAP")
    main(sys.argv[1], sys.argv[2], float(sys.argv[3]))
