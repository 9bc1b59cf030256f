#!/usr/bin/env python3
"""Kill-and-resume test (docs/robustness.md): a run killed with SIGKILL several times at random
moments and resumed each time with `demfe resume` must end with exactly the outputs of an
uninterrupted run of the same scene.

  kill_resume.py DEMFE SCENE WORK_DIR [--kills N] [--seed S] [--signal KILL|TERM]
                 [--set "Section/name=value" ...]

1. The uninterrupted reference run goes to WORK_DIR/reference; its wall time T is measured.
2. The same scene runs into WORK_DIR/killed and is killed (SIGKILL) after a random delay drawn
   from [0.12 T, 0.28 T], but not before it has written a checkpoint of its own (on a loaded
   machine the run is slower than the reference was, and a kill before its first checkpoint
   would leave nothing to resume); `demfe resume WORK_DIR/killed` is then started and killed
   the same way, N times in all; a last resume runs to the end. Every process must really be
   killed (it must not have finished on its own) and all N resumes must start from a
   checkpoint, so the test cannot pass without resuming.
   With --signal TERM the processes are interrupted instead (as by `kill` or a batch system):
   each must write a checkpoint, end with exit code 130, and every resume must start from it.
3. Every output file of the reference must exist in the killed run with the same content:
   CSV files byte for byte except the wall-clock column wall_s of history.csv, VTU files byte
   for byte, PVD files except their generator comment; summary.json and analysis.json values
   except wall times and the run name. Exit code 0 when identical, 1 with the first difference otherwise.
"""
import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import time


def run(cmd, log):
    with open(log, "ab") as out:
        return subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT)


def csv_without(path, drop):
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines:
        return lines
    header = lines[0].split(",")
    keep = [k for k, name in enumerate(header) if name not in drop]
    return [",".join(row.split(",")[k] for k in keep) for row in lines]


def json_without_walls(path):
    with open(path) as f:
        data = json.load(f)

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("wall_s", "phases_s", "name")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x

    return strip(data)


def compare(reference, killed):
    names = sorted(os.listdir(reference))
    checked = 0
    for name in names:
        a, b = os.path.join(reference, name), os.path.join(killed, name)
        if name.endswith((".tmp", ".bin", ".png")) or name in ("log.txt", "plots.log", "scene.prm"):
            continue
        if not os.path.exists(b):
            return f"{name}: missing in the resumed run"
        if name.endswith(".csv"):
            same = csv_without(a, {"wall_s"}) == csv_without(b, {"wall_s"})
        elif name.endswith(".pvd"):
            with open(a) as fa, open(b) as fb:
                same = [l for l in fa if not l.startswith("#")] == [l for l in fb if not l.startswith("#")]
        elif name.endswith(".json"):
            same = json_without_walls(a) == json_without_walls(b)
        else:
            with open(a, "rb") as fa, open(b, "rb") as fb:
                same = fa.read() == fb.read()
        if not same:
            return f"{name}: differs between the uninterrupted and the resumed run"
        checked += 1
    if checked == 0:
        return "no output files to compare"
    print(f"{checked} output files identical")
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("demfe")
    ap.add_argument("scene")
    ap.add_argument("work")
    ap.add_argument("--kills", type=int, default=3)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--signal", choices=["KILL", "TERM"], default="KILL")
    ap.add_argument("--set", action="append", default=[])
    args = ap.parse_args()
    sig = signal.SIGKILL if args.signal == "KILL" else signal.SIGTERM
    rng = random.Random(args.seed)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    reference = os.path.join(args.work, "reference")
    killed = os.path.join(args.work, "killed")
    sets = [x for s in args.set for x in ("--set", s)]
    log = os.path.join(args.work, "driver.log")

    t0 = time.monotonic()
    rc = run([args.demfe, "run", args.scene, "--output", reference] + sets, log).wait()
    wall = time.monotonic() - t0
    if rc != 0:
        print(f"reference run failed with exit code {rc}, see {log}")
        return 1
    print(f"reference run: {wall:.1f} s")

    cmd = [args.demfe, "run", args.scene, "--output", killed] + sets
    checkpoint = os.path.join(killed, "checkpoint.bin")
    for k in range(args.kills):
        started = time.time()
        p = run(cmd, log)
        delay = rng.uniform(0.12, 0.28) * wall
        deadline = time.monotonic() + delay
        while p.poll() is None:
            written = sig == signal.SIGTERM or (
                os.path.exists(checkpoint) and os.path.getmtime(checkpoint) >= started)
            if written and time.monotonic() >= deadline:
                break
            time.sleep(0.02)
        if p.poll() is not None:
            print(f"process {k + 1} finished before it was killed (after {delay:.1f} s): choose a longer scene")
            return 1
        p.send_signal(sig)
        rc = p.wait()
        if sig == signal.SIGTERM and rc != 130:
            print(f"interrupted process {k + 1} ended with exit code {rc}, not 130, see {log}")
            return 1
        print(f"signal {args.signal} to process {k + 1} after {time.time() - started:.1f} s")
        cmd = [args.demfe, "resume", killed]
    rc = run(cmd, log).wait()
    if rc != 0:
        print(f"final resume failed with exit code {rc}, see {log}")
        return 1
    with open(os.path.join(killed, "log.txt")) as f:
        resumes = sum(1 for line in f if line.startswith("resumed at step"))
    print(f"{resumes} resumes from a checkpoint")
    if resumes < args.kills:
        print(f"only {resumes} of {args.kills} resumes started from a checkpoint")
        return 1
    problem = compare(reference, killed)
    if problem:
        print(problem)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
