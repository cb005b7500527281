#!/usr/bin/python3
"""The least-reaction finish (`--allow-reaction`) over a goal suite of experiments/suites/:
per goal, one `rnsim plan` with the option; the ratios of the finished plan's end rotation and
largest attitude deviation to the direct move's (both from the plan's JSON summary), and of the
finish's int |w0|^2 to the straight line's from the same point (the finish's quadrature, finish optimal),
and the finish's largest joint detour off that line (rad, from the plan file).

    scripts/allow_reaction_suites.py experiments/suites/paper_reachable.yaml [--goals N] [--simulate] [rnsim plan options]

--goals N: the first N goals only. --simulate: also `rnsim simulate` each finished plan with the
feedforward torques alone (no gains) and report the simulation's end error against the plan's end.

A suite whose goals are drawn (`qf: {uniform: ...}`) gets its own 100 draws, uniform within
half_width of q0 (numpy seed 13), not the sweep's. Run from the repository root after building.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

import h5py
import numpy as np
import yaml


def detour(path):
    """The finish's largest joint distance off the straight line (same profile) from where it started, rad."""
    with h5py.File(path, "r") as f:
        t, q = f["trajectory/time"][()], f["trajectory/joint_position"][()]
        # the finish's own length (tf auto times it on its own; files before it: the plan's tf)
        t0, tf = f["segments/start_time"][()][-1], f["reaction"].attrs.get("tf", f["config"].attrs["tf"])
    m = t >= t0
    s = (t[m] - t0) / tf
    p = s ** 3 * (10 - 15 * s + 6 * s ** 2)
    line = q[m][0] + np.outer(p, q[m][-1] - q[m][0])
    return float(np.abs(q[m] - line).max())


def main():
    path = sys.argv[1]
    args = sys.argv[2:]
    limit, simulate = None, False
    while args and args[0] in ("--goals", "--simulate"):
        if args[0] == "--goals":
            limit, args = int(args[1]), args[2:]
        else:
            simulate, args = True, args[1:]
    suite = yaml.safe_load(open(path))
    base = suite["base"]
    model = os.path.join(os.path.dirname(path), base["model"])
    goals = suite["vary"]["qf"]
    if isinstance(goals, dict):
        rng = np.random.default_rng(13)
        w = goals["uniform"]["half_width"]
        goals = [list(np.array(base["q0"]) + rng.uniform(-w, w, len(base["q0"]))) for _ in range(100)]
    goals = goals[:limit]
    text = lambda q: ",".join(repr(float(x)) for x in q)
    end, peak, cost, wall, off, sim, reasons = [], [], [], [], [], [], {}
    tmp = tempfile.mkdtemp(prefix="allow_reaction_")
    out, sim_out = os.path.join(tmp, "plan.h5"), os.path.join(tmp, "simulation.h5")
    for qf in goals:
        run = subprocess.run(["build/rnsim", "plan", "--model", model, "--q0=" + text(base["q0"]), "--qf=" + text(qf),
                              *([] if "--tf" in args else ["--tf", str(base["tf"])]),  # --tf auto, say
                              "--allow-reaction", "true", "--out", out,
                              "--force"] + args, capture_output=True, text=True)
        if run.returncode == 2:
            continue  # a drawn goal outside the joint limits
        j = json.loads(run.stdout)
        reasons[j["stop_reason"]] = reasons.get(j["stop_reason"], 0) + 1
        r = j["reaction"]
        if r["finish"]:
            end.append(r["reaction_rotation"] / r["direct_move_rotation"])
            peak.append(j["max_attitude_deviation"] / r["direct_move_max_attitude_deviation"])
            cost.append(r["finish_cost"] / r["finish_cost_line"])
            wall.append(j["wall_seconds"])
            off.append(detour(out))
            if simulate:
                s = subprocess.run(["build/rnsim", "simulate", "--plan", out, "--out", sim_out, "--force"],
                                   capture_output=True, text=True)
                if s.returncode not in (0, 3):
                    sys.exit(f"rnsim simulate failed: {s.stderr}")
                sim.append(json.loads(s.stdout)["goal_error"])
    pct = lambda v, p: sorted(v)[min(len(v) - 1, int(p * len(v)))]
    print(f"{path}: stop reasons {reasons}; finished {len(end)}")
    for name, v in (("end rotation, finish / direct move", end), ("max attitude deviation, finish / direct move", peak),
                    ("finish int |w0|^2, path / line", cost), ("wall seconds per plan", wall),
                    ("finish's largest joint detour off the line, rad", off),
                    ("feedforward-only simulation's end error, rad", sim)):
        if not v:
            continue
        print(f"  {name}: median {statistics.median(v):.3g}, "
              f"95th percentile {pct(v, 0.95):.3g}, max {max(v):.3g}")
    print(f"  finish / direct move end rotation above 1: {sum(x > 1 for x in end)} of {len(end)}")


if __name__ == "__main__":
    main()
