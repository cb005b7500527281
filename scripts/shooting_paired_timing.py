#!/usr/bin/python3
"""Shooting builds or options compared case by case on one goal suite of experiments/suites/:
per run, goals reached, median iterations and wall time per plan, and the median over the cases of
each case's wall time and RHS calls against the first run's (paired ratios: the same goal in
both, so the load of a shared VM cancels better than in two medians).

    scripts/shooting_paired_timing.py [--rounds 3] [--goals N] SUITE.yaml NAME=RNSIM[,KEY=VALUE...]...

Each round runs every RUN once, one after the other (interleaved), as `taskset -c 1 RNSIM sweep`
with one thread and method shooting (the suite's `vary.method` dropped); a case's wall time is
its median over the rounds. KEY=VALUE pairs are plan options added to the suite's base;
--goals keeps the first N goals. Run from the repository root; needs /usr/bin/python3.
"""
import argparse
import os
import subprocess
import tempfile

import h5py
import numpy as np
import yaml


def sweep_file(path, options, goals, out):
    s = yaml.safe_load(open(path))
    s["base"]["model"] = os.path.abspath(os.path.join(os.path.dirname(path), s["base"]["model"]))
    s["base"]["method"] = "shooting"
    s["vary"].pop("method", None)
    for item in options:
        key, value = item.split("=", 1)
        s["base"][key] = yaml.safe_load(value)
    if goals is not None:
        key = "qf" if "qf" in s["vary"] else "ee_goal"
        if isinstance(s["vary"][key], list):
            s["vary"][key] = s["vary"][key][:goals]
        else:
            s["count"] = goals
    yaml.safe_dump(s, open(out, "w"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--goals", type=int, default=None)
    ap.add_argument("suite")
    ap.add_argument("runs", nargs="+", help="NAME=RNSIM[,KEY=VALUE...]")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="shooting-paired-")
    runs = []
    for i, spec in enumerate(a.runs):
        name, rest = spec.split("=", 1)
        binary, *options = rest.split(",")
        y = os.path.join(tmp, f"run{i}.yaml")
        sweep_file(a.suite, options, a.goals, y)
        runs.append((name, os.path.abspath(binary), y))
    wall = {name: [] for name, _, _ in runs}
    cols = {}
    for _ in range(a.rounds):
        for name, binary, y in runs:
            out = y[:-5] + ".h5"
            subprocess.run(["taskset", "-c", "1", binary, "sweep", y, "--out", out, "--threads", "1", "--force"],
                           check=True, capture_output=True)
            with h5py.File(out, "r") as f:
                c = f["cases"]
                wall[name].append(1e3 * np.asarray(c["wall_seconds"]))
                cols[name] = {k: np.asarray(c[k]) for k in ("goal_reached", "shooting_iterations", "rhs_evaluations")}
    first = runs[0][0]
    w0 = np.median(np.array(wall[first]), axis=0)
    print(f"| {os.path.basename(a.suite)[:-5]} | run | reached | iterations median | wall ms median | "
          f"wall / {first}, median per case | RHS / {first}, median per case |")
    print("|---|---|---|---|---|---|---|")
    for name, _, _ in runs:
        w = np.median(np.array(wall[name]), axis=0)
        c = cols[name]
        print(f"| | {name} | {int(c['goal_reached'].sum())}/{len(w)} | {np.median(c['shooting_iterations']):.0f} | "
              f"{np.median(w):.1f} | {np.median(w / w0):.3f} | "
              f"{np.median(c['rhs_evaluations'] / cols[first]['rhs_evaluations']):.3f} |")


if __name__ == "__main__":
    main()
