#!/usr/bin/env python3
"""Test of scripts/plot_compression_lines.py on the short crushing oedometer of the suite:

  check_plot_compression_lines.py PLOT_PY RUN_DIR WORK_DIR

- The run as given: the PNG is written and the printed slope and theory are analysis.json's.
- A copy without analysis.json (a run stopped before its end): drawn, its line marked "-".
- A directory without stages.csv: refused (non-zero exit naming stages.csv), no PNG left.
"""
import json
import os
import shutil

from script_check import arguments, fail, run


def main():
    script, run_dir, work = arguments()
    stopped = os.path.join(work, "stopped")
    os.makedirs(stopped)
    shutil.copy(os.path.join(run_dir, "stages.csv"), stopped)

    png = os.path.join(work, "lines.png")
    r = run(script, png, "full=" + run_dir, "stopped=" + stopped)
    if r.returncode != 0 or not os.path.getsize(png):
        fail("plot failed: %s" % r.stderr)
    a = json.load(open(os.path.join(run_dir, "analysis.json")))
    lines = {l.split()[0]: l.split() for l in r.stdout.splitlines()[1:]}
    slope, theory = float(lines["full"][3]), float(lines["full"][4])
    if abs(slope - a["compression"]["log_e_log_sigma"]["slope"]) > 5e-4 or \
            abs(theory + 0.5 / a["hardening_exponent_b"]) > 5e-4:
        fail("printed slope %g, theory %g against analysis.json" % (slope, theory))
    if lines["stopped"][1] != "-":
        fail("a run without analysis.json printed a fit: %s" % lines["stopped"])

    bad = os.path.join(work, "bad.png")
    r = run(script, bad, "empty=" + work)
    if r.returncode == 0 or "stages.csv" not in r.stderr or os.path.exists(bad):
        fail("a directory without stages.csv was not refused: %d %s" % (r.returncode, r.stderr))
    print("ok: slope %.3f (theory %.3f) as analysis.json, stopped run drawn without a fit, bad input refused"
          % (slope, theory))


if __name__ == "__main__":
    main()
