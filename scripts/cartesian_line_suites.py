#!/usr/bin/python3
"""The Cartesian suites with --cartesian-path line against free, one plan at a time.

Usage: scripts/cartesian_line_suites.py RNSIM [SUITE.yaml ...] [--goals N]

For every goal of each suite (default experiments/suites/*_cartesian.yaml) it runs
`taskset -c 1 RNSIM plan ... --cartesian-path line` and then the same with `free` (interleaved,
so both see the same load), and prints one markdown row per suite and path: goals reached, median
and 95th-percentile wall time of the plan (the summary's wall_seconds), how the line plans went
(by the line's goal event, line then shooting, the shooting alone with the line's reason), and the
largest distance of the end effectors from the straight line start -> goal over the whole plan,
relative to the goal distance (median and max over the reached plans), by forward kinematics'
world positions in the file taken back to the base frame (R0^T (p_w - r0)).
"""
import argparse
import collections
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import yaml

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def rotation(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def off_line(path, goal):
    """largest distance from the straight base-frame line start -> goal, over the goal distance"""
    with h5py.File(path, "r") as f:
        pe = f["/trajectory/end_effector_position"][()]
        r0 = f["/trajectory/base_position"][()]
        q0 = f["/trajectory/base_orientation"][()]
        names = [n.decode() if isinstance(n, bytes) else str(n) for n in f["/model/end_effector_names"][()]]
    worst = 0.0
    for name, v in goal.items():
        e = names.index(name)
        pb = np.array([rotation(q0[t]).T @ (pe[t, e] - r0[t]) for t in range(len(r0))])
        a, b = pb[0], np.array(v[:3], dtype=float)
        u = (b - a) / np.linalg.norm(b - a)
        d = pb - a
        worst = max(worst, np.linalg.norm(d - np.outer(d @ u, u), axis=1).max() / np.linalg.norm(b - a))
    return worst


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("rnsim")
    ap.add_argument("suites", nargs="*")
    ap.add_argument("--goals", type=int, default=0, help="only the first N goals of each suite")
    a = ap.parse_args()
    suites = a.suites or sorted(glob.glob(os.path.join(ROOT, "experiments", "suites", "*_cartesian.yaml")))
    pin = ["taskset", "-c", "1"] if shutil.which("taskset") else []
    tmp = tempfile.mkdtemp()
    print("| suite | path | reached | median / p95 ms | how (line) | off the line / goal distance, median / max |")
    print("|---|---|---|---|---|---|")
    for suite in suites:
        with open(suite) as f:
            y = yaml.safe_load(f)
        base, goals = y["base"], y["vary"]["ee_goal"]
        if a.goals:
            goals = goals[:a.goals]
        model = os.path.normpath(os.path.join(os.path.dirname(suite), base["model"]))
        common = ["--model", model, "--q0=" + ",".join(repr(v) for v in base["q0"]), "--tf", str(base["tf"]),
                  "--method", "shooting"]
        runs = {"line": [], "free": []}
        for goal in goals:
            args = list(common)
            for k, v in goal.items():
                args += ["--ee-goal", k + "=" + ",".join(repr(x) for x in v)]
            for path in ("line", "free"):
                out = os.path.join(tmp, "plan.h5")
                p = subprocess.run(pin + [a.rnsim, "plan"] + args + ["--cartesian-path", path, "--out", out, "--force"],
                                   capture_output=True, text=True)
                if p.returncode not in (0, 3):
                    sys.exit(f"{suite}: {p.stderr.strip()}")
                j = json.loads(p.stdout)
                runs[path].append((j, off_line(out, goal) if j["goal_reached"] else None))
        name = os.path.splitext(os.path.basename(suite))[0]
        for path in ("line", "free"):
            js = [j for j, _ in runs[path]]
            wall = 1e3 * np.array([j["wall_seconds"] for j in js])
            offs = np.array([o for j, o in runs[path] if j["goal_reached"]])
            how = ""
            if path == "line":
                kinds = collections.Counter()
                for j in js:
                    sh = j["shooting"]
                    if sh["line_segments"] == 1:
                        kinds["by the line's event" if sh["line"]["reason"] == "goal_reached" else "line + shooting"] += 1
                    else:
                        kinds[f"shooting alone ({sh['line']['reason']})"] += 1
                how = ", ".join(f"{n} {k}" for k, n in sorted(kinds.items(), key=lambda kv: -kv[1]))
            print(f"| {name} | {path} | {sum(j['goal_reached'] for j in js)}/{len(js)} | "
                  f"{np.median(wall):.1f} / {np.percentile(wall, 95):.0f} | {how} | "
                  f"{np.median(offs):.1e} / {offs.max():.2g} |")
    shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
