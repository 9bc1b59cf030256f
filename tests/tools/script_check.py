"""Shared pieces of the checks of scripts/: tests/tools/check_SCRIPT.py, run by
demfe_script_on_run_test (tests/app/tests.cmake) as check_SCRIPT.py SCRIPT_PY RUN_DIR WORK_DIR."""
import os
import shutil
import subprocess
import sys


def run(script, *args):
    """Runs a script of scripts/ with the system Python; returns its exit code and output."""
    return subprocess.run(["/usr/bin/python3", script] + [str(a) for a in args], capture_output=True, text=True)


def fail(msg):
    print("FAIL:", msg)
    sys.exit(1)


def arguments():
    """SCRIPT_PY, RUN_DIR and WORK_DIR from the command line, WORK_DIR emptied."""
    if len(sys.argv) != 4:
        fail("usage: %s SCRIPT_PY RUN_DIR WORK_DIR" % os.path.basename(sys.argv[0]))
    script, run_dir, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    return script, run_dir, work
