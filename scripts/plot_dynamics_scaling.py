#!/usr/bin/python3
"""Log-log figure of cost against joints from bench_dynamics_scaling's output.

  ./bench/bench_dynamics_scaling 64 9 > scaling.txt
  /usr/bin/python3 scripts/plot_dynamics_scaling.py scaling.txt scaling.png

Reads the table rows (K, joints, then microseconds per call of CRBA+Cholesky, ABA, mj_forward,
the two ratios, mass matrix H, mj_crb, planner RHS) and draws each cost against the joints, with
the slope fitted from K = 4 up in the legend. Bad input: one line on stderr, exit 2, nothing written.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLUMNS = {"CRBA + Cholesky": 2, "ABA (torque-level RHS)": 3, "MuJoCo mj_forward": 4,
           "mass matrix H": 7, "MuJoCo mj_crb": 8, "planner RHS": 9}


def main(argv):
    if len(argv) != 3:
        print("usage: plot_dynamics_scaling.py BENCH_OUTPUT.txt OUT.png", file=sys.stderr)
        return 2
    rows = []
    try:
        with open(argv[1]) as f:
            for line in f:
                parts = line.split()
                if len(parts) >= 10 and parts[0].isdigit() and parts[1].isdigit():
                    rows.append([float(p) for p in parts[:10]])
    except (OSError, ValueError) as e:
        print(f"{argv[1]}: {e}", file=sys.stderr)
        return 2
    if len(rows) < 2:
        print(f"{argv[1]}: fewer than two table rows of bench_dynamics_scaling (K joints ... planner)", file=sys.stderr)
        return 2
    data = np.array(rows)
    joints = data[:, 1]
    fit = data[:, 0] >= 4
    fig, ax = plt.subplots(figsize=(7, 5))
    for label, col in COLUMNS.items():
        cost = data[:, col]
        slope = np.polyfit(np.log(joints[fit]), np.log(cost[fit]), 1)[0] if fit.sum() >= 2 else float("nan")
        ax.loglog(joints, cost, "o-", label=f"{label} (slope {slope:.2f})")
    ax.set_xlabel("joints (K seven-joint arms)")
    ax.set_ylabel("cost per call [us]")
    ax.set_title("free-floating dynamics against the number of arms")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
