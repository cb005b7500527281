#!/usr/bin/python3
"""Plan a reactionless maneuver of the paper's dual-arm robot and plot it (matplotlib, Agg).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/plan_and_plot.py --out /tmp/rnsim-example

Writes OUT/plan.h5 (the file `rnsim plan` writes) and OUT/plan.png (joint angles, base attitude
deviation, base displacement), and prints the summary.
"""
import argparse
import os

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import rnsim

HERE = os.path.dirname(os.path.abspath(__file__))
parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--model", default=os.path.join(HERE, "..", "..", "models", "paper_dual6dof.urdf"))
parser.add_argument("--out", default="rnsim-example", help="output directory (created)")
args = parser.parse_args()
os.makedirs(args.out, exist_ok=True)

# %% the model: joint order, arms, the coupling at the start
model = rnsim.Model.from_urdf(args.model)
print(model)
n = len(model.joint_names)
q0 = np.resize([0.1, -0.2, 0.3, 0.0, 0.2, -0.1], n)  # away from the singular zero pose
qf = q0 + np.resize([0.3, 0.2, -0.2, 0.1, -0.1, 0.2], n)
m = model.inspect(q0)
for arm in m["arms"]:
    print(f"arm {arm['name']}: Ht_bm singular values {np.round(arm['Ht_bm_singular_values'], 4)}")

# %% the plan: Extended RNS, the options of `rnsim plan` as keywords
plan = rnsim.plan(model, q0, qf, tf=5, max_segments=4, sample_dt=0.05)
s = plan.summary
print(f"stop {s['stop_reason']}, {s['segments']} segments, goal error {s['goal_error']:.3g} rad, "
      f"max attitude deviation {s['max_attitude_deviation']:.3g} rad")
plan.save(os.path.join(args.out, "plan.h5"), force=True)

# %% the figure, from the file's datasets
t = plan.trajectory
fig, ax = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
ax[0].plot(t["time"], t["joint_position"])
ax[0].set_ylabel("joint angle (rad)")
ax[1].semilogy(t["time"], np.maximum(t["attitude_deviation"], 1e-20))
ax[1].set_ylabel("base attitude deviation (rad)")
ax[2].plot(t["time"], t["base_displacement"])
ax[2].set_ylabel("base displacement (m)")
ax[2].set_xlabel("time (s)")
fig.tight_layout()
fig.savefig(os.path.join(args.out, "plan.png"), dpi=80)
print("wrote", os.path.join(args.out, "plan.png"))
