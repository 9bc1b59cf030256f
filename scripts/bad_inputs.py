#!/usr/bin/env python3
"""Runs demfe on a list of bad inputs and prints a Markdown table of what each one gets
(exit code and message): the table in docs/robustness.md "Bad input" is this script's output.

  scripts/bad_inputs.py [DEMFE]      (default: build/apps/demfe)
"""
import os
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.path.join(ROOT, "tests", "data")


def main():
    demfe = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "apps", "demfe")
    work = tempfile.mkdtemp(prefix="demfe_bad_inputs_")
    tiny = os.path.join(DATA, "tiny.prm")

    def write(name, text):
        path = os.path.join(work, name)
        with open(path, "w") as f:
            f.write(text)
        return path

    def prepare_truncated_checkpoint():
        run = os.path.join(work, "run_truncated")
        subprocess.run([demfe, "run", tiny, "--output", run, "--set", "Output/checkpoint interval=40"],
                       capture_output=True, check=True)
        cp = os.path.join(run, "checkpoint.bin")
        os.truncate(cp, os.path.getsize(cp) - 100)
        return run

    wrong_header = write("wrong_header.csv", "x,y,z,r\n0,0,0.001,0.001\n")
    negative_radius = write("negative_radius.csv", "x_m,y_m,z_m,r_m\n0,0,0.001,-0.001\n")
    packing_scene = lambda csv: write(os.path.basename(csv) + ".prm",
                                      "subsection Specimen\n  set generation = file\n  set packing file = " + csv +
                                      "\nend\nsubsection Container\n  set diameter = 0.01\nend\n")
    cases = [
        ("unknown parameter name", ["check", os.path.join(DATA, "unknown_parameter.prm")]),
        ("value of the wrong type", ["check", os.path.join(DATA, "wrong_type.prm")]),
        ("value out of its range", ["check", os.path.join(DATA, "out_of_range.prm")]),
        ("scene file missing", ["check", os.path.join(work, "missing.prm")]),
        ("unclosed subsection", ["check", write("unclosed.prm", "subsection Specimen\n  set particle count = 20\n")]),
        ("binary garbage as a scene", ["check", write("garbage.prm", "\x00\x01\xff\xfesubsection\n")]),
        ("--set of a subsection that does not exist", ["check", tiny, "--set", "Nowhere/x=1"]),
        ("--set of a value out of range", ["check", tiny, "--set", "Numerics/local damping=1.5"]),
        ("subnormal number (found by the fuzzer)", ["check", tiny, "--set", "Numerics/gravity=1e-320"]),
        ("fixed step and density scaling together",
         ["check", tiny, "--set", "Numerics/fixed time step=1e-7", "--set", "Numerics/density scaling step=1e-6"]),
        ("creep procedure without a creep model", ["check", tiny, "--set", "Scene/procedure=creep"]),
        ("boundary this build does not have", ["check", os.path.join(DATA, "unavailable_effect.prm")]),
        ("packing row with three numbers", ["check", os.path.join(DATA, "bad_packing.prm")]),
        ("packing with a wrong header", ["check", packing_scene(wrong_header)]),
        ("packing with a negative radius", ["check", packing_scene(negative_radius)]),
        ("size file missing", ["check", os.path.join(DATA, "sizes.prm"), "--set", "Specimen/sizes file=none.csv"]),
        ("membrane mesh file missing",
         ["check", os.path.join(ROOT, "tests", "app", "triaxial_mesh_file_short.prm"), "--set", "FE membrane/mesh file=none.msh"]),
        ("membrane mesh that does not fit the specimen",
         ["check", os.path.join(ROOT, "tests", "app", "triaxial_mesh_file_short.prm"), "--set", "Container/diameter=0.012"]),
        ("output directory cannot be created", ["run", tiny, "--output", "/proc/demfe/run"]),
        ("resume of a directory that is not a run", ["resume", work]),
        ("resume from a truncated checkpoint", ["resume", None]),
        ("resume changing an entry that shapes the saved state",
         ["resume", None, "--set", "Specimen/particle count=50"]),
        ("unknown command", ["simulate", tiny]),
    ]
    print("| bad input | exit | message |")
    print("|---|---|---|")
    for what, args in cases:
        if args[0] == "resume" and args[1] is None:
            args = ["resume", prepare_truncated_checkpoint()] + args[2:]
        r = subprocess.run([demfe] + args, capture_output=True, text=True, errors="replace")
        message = (r.stderr.strip().splitlines() or [""])[0]
        message = message.replace(work + "/", "").replace(work, "WORK_DIR").replace(DATA + "/", "").replace(ROOT + "/", "")
        # Control and non-ASCII bytes of the input shown as escapes, so the table stays text.
        message = "".join(c if c.isprintable() and ord(c) < 128 else f"\\x{ord(c):02x}" for c in message)
        print(f"| {what} | {r.returncode} | `{message.replace('|', '/')}` |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
