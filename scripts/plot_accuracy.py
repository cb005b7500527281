#!/usr/bin/python3
"""Work-precision figure of the integrator accuracy sweep (bench/bench_accuracy).

Reads OUT_DIR/accuracy.h5 (format "rnsim.accuracy", version 1) and writes
OUT_DIR/work_precision.png: base attitude deviation against RHS evaluations, log-log, one
panel per model and problem, one colour per integrator.

  (a) planner ODE:         solid = independent replay of the joint path, dashed = the state's
                           own quaternion (rounding level by construction)
  (b) torque-level sim.:   the simulated base attitude (IDA, the DAE form, here only)

The grey dotted line is the rounding floor, about 1e-16 per step, drawn as 1e-16 x RHS
evaluations (an upper bound: every method takes at most one step per RHS evaluation).

usage: /usr/bin/python3 scripts/plot_accuracy.py OUT_DIR
Exit status 2 if the file is missing or is not an rnsim.accuracy version-1 file.
"""

import os
import sys

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
import numpy as np  # noqa: E402

FORMAT = "rnsim.accuracy"
FORMAT_VERSION = 1
DPI = 120
ROUNDING = 1e-16  # rad per step, the floor line
METHODS = [  # group name, legend text, colour
    ("bdf", "CVODE BDF (Newton, projection)", "tab:blue"),
    ("adams", "CVODE Adams (fixed-point, coefficient 1)", "tab:orange"),
    ("adams_coef01", "CVODE Adams (fixed-point, coefficient 0.1)", "tab:purple"),
    ("rk4", "RK4", "tab:green"),
    ("euler", "explicit Euler", "tab:red"),
    ("ida", "IDA, DAE form (momentum constraint)", "tab:brown"),  # (b) only
]
PROBLEMS = [("planner", "(a) planner ODE"), ("simulation", "(b) torque-level simulation")]


def positive(values):
    """Values for a log axis: zeros and NaN become NaN (not drawn)."""
    v = np.asarray(values, dtype=float)
    return np.where(v > 0, v, np.nan)


def main():
    if len(sys.argv) != 2:
        sys.stderr.write("usage: plot_accuracy.py OUT_DIR\n")
        return 2
    out_dir = sys.argv[1]
    path = os.path.join(out_dir, "accuracy.h5")
    if not os.path.isfile(path):
        sys.stderr.write(f"plot_accuracy.py: {path}: no such file\n")
        return 2
    with h5py.File(path, "r") as f:
        if f.attrs.get("format") != FORMAT or f.attrs.get("format_version") != FORMAT_VERSION:
            sys.stderr.write(f"plot_accuracy.py: {path}: not an {FORMAT} version-{FORMAT_VERSION} file\n")
            return 2
        models = sorted(f.keys(), key=lambda m: (m != "paper_dual6dof", m))
        fig, axes = plt.subplots(len(models), len(PROBLEMS), figsize=(12, 4.8 * len(models)),
                                 squeeze=False)
        for row, model in enumerate(models):
            for col, (problem, title) in enumerate(PROBLEMS):
                ax = axes[row][col]
                group = f[model][problem]
                xs = []
                for key, label, colour in METHODS:
                    if key not in group:  # a method not run on this problem (IDA on the planner)
                        continue
                    g = group[key]
                    rhs = positive(g["rhs_evaluations"][:])
                    xs.extend(rhs[np.isfinite(rhs)])
                    if problem == "planner":
                        # solid: independent replay; dashed: the state's own quaternion
                        ax.loglog(rhs, positive(g["attitude_replay"][:]), "o-", color=colour, ms=4)
                        ax.loglog(rhs, positive(g["attitude_state"][:]), "x--", color=colour,
                                  ms=4, lw=1, alpha=0.6)
                    else:
                        ax.loglog(rhs, positive(g["attitude_state"][:]), "o-", color=colour, ms=4)
                # rounding floor ~1e-16 per step, as 1e-16 x RHS evaluations
                x = np.geomspace(min(xs), max(xs), 50)
                ax.loglog(x, ROUNDING * x, ":", color="grey", lw=1.5)
                ax.set_title(f"{model}: {title}", fontsize=10)
                ax.set_xlabel("RHS evaluations")
                ax.set_ylabel("max base attitude deviation (rad)"
                              + (", replay / state" if problem == "planner" else ", simulated"))
                ax.grid(True, which="major", alpha=0.4)
                ax.grid(True, which="minor", alpha=0.1)
        # one legend for all panels, below them
        handles = [Line2D([], [], color=c, marker="o", ms=4, label=label) for _, label, c in METHODS]
        handles += [
            Line2D([], [], color="k", marker="o", ms=4, label="(a) independent replay of the joint path"),
            Line2D([], [], color="k", marker="x", ls="--", lw=1, alpha=0.6, ms=4,
                   label="(a) state quaternion (rounding level by construction)"),
            Line2D([], [], color="grey", ls=":", lw=1.5,
                   label="rounding floor ~1e-16 x steps (drawn as 1e-16 x RHS evaluations)"),
        ]
        fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=8, frameon=False)
        fig.suptitle(f"Work-precision, one RNS segment (tf = 10 s); rnsim {f.attrs['git_revision']}",
                     fontsize=11)
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        png = os.path.join(out_dir, "work_precision.png")
        fig.savefig(png, dpi=DPI)
        print(f"wrote {png}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
