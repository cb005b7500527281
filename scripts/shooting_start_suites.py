#!/usr/bin/python3
"""Shooting variants over goal suites of experiments/suites/: per suite and variant, goals
reached, Levenberg-Marquardt iterations (all segments' solves), plan segments and wall time per
plan (median, 95th percentile), from one `rnsim sweep` per suite and variant on one core.

    scripts/shooting_start_suites.py [--goals N] [--rnsim build/rnsim] SUITE.yaml... --variants VARIANT...

A VARIANT is a comma-separated list of KEY=VALUE plan options added to the suite's base, e.g.
`shooting_start=direct` `shooting_start=rns` `shooting_segments=2`. Every variant runs with
method shooting (the suite's `vary.method` is dropped); --goals keeps the first N goals (a
drawn `qf`: count N). Run from the repository root after building; needs /usr/bin/python3.
"""
import argparse
import os
import subprocess
import tempfile

import h5py
import numpy as np
import yaml


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--goals", type=int, default=None)
    ap.add_argument("--rnsim", default="build/rnsim")
    ap.add_argument("suites", nargs="+")
    ap.add_argument("--variants", nargs="+", required=True)
    a = ap.parse_args()
    suites, variants = a.suites, a.variants
    tmp = tempfile.mkdtemp(prefix="shooting-start-")
    print("| suite | variant | reached | iterations median / p95 | segments median | wall ms median / p95 |")
    print("|---|---|---|---|---|---|")
    for path in suites:
        suite = yaml.safe_load(open(path))
        for variant in variants:
            s = yaml.safe_load(open(path))
            s["base"]["model"] = os.path.abspath(os.path.join(os.path.dirname(path), s["base"]["model"]))
            s["base"]["method"] = "shooting"
            for item in filter(None, variant.split(",")):
                key, value = item.split("=", 1)
                s["base"][key] = yaml.safe_load(value)
            s["vary"].pop("method", None)
            if a.goals is not None:
                if isinstance(s["vary"]["qf"], list):
                    s["vary"]["qf"] = s["vary"]["qf"][: a.goals]
                else:
                    s["count"] = a.goals
            name = os.path.join(tmp, os.path.basename(path)[:-5] + "_" + variant.replace(",", "_").replace("=", "-"))
            yaml.safe_dump(s, open(name + ".yaml", "w"))
            subprocess.run(["taskset", "-c", "1", a.rnsim, "sweep", name + ".yaml", "--out", name + ".h5", "--threads", "1",
                            "--force"], check=True, capture_output=True)
            with h5py.File(name + ".h5", "r") as f:
                c = f["cases"]
                reached = np.asarray(c["goal_reached"])
                it = np.asarray(c["shooting_iterations"])
                seg = np.asarray(c["segments"])
                wall = 1e3 * np.asarray(c["wall_seconds"])
                att = np.asarray(c["max_attitude_deviation"])
            p = lambda v, q: np.percentile(v, q)
            print(f"| {os.path.basename(path)[:-5]} | {variant} | {int(reached.sum())}/{len(reached)} | "
                  f"{p(it, 50):.0f} / {p(it, 95):.0f} | {p(seg, 50):.0f} | {p(wall, 50):.0f} / {p(wall, 95):.0f} |"
                  + ("" if att.max() < 1e-11 else f" attitude up to {att.max():.2g} rad"))


if __name__ == "__main__":
    main()
