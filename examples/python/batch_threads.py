#!/usr/bin/python3
"""A batch of plans in a thread pool: rnsim.plan releases the GIL, so the threads use every core.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/batch_threads.py --out /tmp/rnsim-batch

Plans 16 random goals (+-0.5 rad around the start) on the paper's robot, once serially and once
with a ThreadPoolExecutor, checks both give the same summaries, prints the wall times, and
writes OUT/batch.csv (one row per goal).
"""
import argparse
import csv
import os
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

import rnsim

HERE = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--model", default=os.path.join(HERE, "..", "..", "models", "paper_dual6dof.urdf"))
parser.add_argument("--out", default="rnsim-batch", help="output directory (created)")
parser.add_argument("--goals", type=int, default=16)
parser.add_argument("--threads", type=int, default=os.cpu_count())
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

model = rnsim.Model.from_urdf(args.model)
rng = np.random.default_rng(1)
q0 = np.resize([0.1, -0.2, 0.3, 0.0, 0.2, -0.1], len(model.joint_names))  # away from the singular zero pose
goals = [q0 + rng.uniform(-0.5, 0.5, size=q0.size) for _ in range(args.goals)]


def run(qf):
    return rnsim.plan(model, q0, qf, tf=5, max_segments=3)


t0 = time.perf_counter()
serial = [run(qf) for qf in goals]
t1 = time.perf_counter()
with ThreadPoolExecutor(args.threads) as pool:
    threaded = list(pool.map(run, goals))
t2 = time.perf_counter()

strip = lambda p: {k: v for k, v in p.summary.items() if k != "wall_seconds"}
assert all(strip(a) == strip(b) for a, b in zip(serial, threaded)), "threaded plans differ from serial ones"
print(f"{args.goals} plans: serial {t1 - t0:.2f} s, {args.threads} threads {t2 - t1:.2f} s "
      f"(speed-up {(t1 - t0) / (t2 - t1):.2f}x); same summaries")

with open(os.path.join(args.out, "batch.csv"), "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["goal", "stop_reason", "segments", "goal_error", "max_attitude_deviation"])
    for i, p in enumerate(threaded):
        s = p.summary
        w.writerow([i, s["stop_reason"], s["segments"], s["goal_error"], s["max_attitude_deviation"]])
reasons = {}
for p in threaded:
    reasons[p.summary["stop_reason"]] = reasons.get(p.summary["stop_reason"], 0) + 1
print("stop reasons:", reasons, "->", os.path.join(args.out, "batch.csv"))
