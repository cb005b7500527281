#!/usr/bin/python3
"""The table of experiments/sweeps/tf_rtol.yaml's results: does the end of an Extended RNS plan
depend on the segment length tf (it must not: the quartic profile only times the path), and what
does the relative tolerance rtol change (accuracy against RHS evaluations)?

    scripts/tf_rtol_table.py RESULTS.h5        # markdown on stdout

Per rtol: the largest spread over tf of the final goal error and of the segment count (over the
goals), the largest difference of the goal error from the run at the tightest rtol (same goal and
tf), and the median RHS evaluations per plan. Exit 2 with one line for a file that is not such a
sweep.
"""
import sys

import numpy as np

try:
    import h5py
except ImportError:
    sys.exit("tf_rtol_table.py: needs h5py: run it with /usr/bin/python3 (Debian's python3-h5py)")


def main(argv):
    if len(argv) != 2:
        print("usage: tf_rtol_table.py RESULTS.h5", file=sys.stderr)
        return 2
    path = argv[1]
    try:
        f = h5py.File(path, "r")
        if f.attrs.get("format") not in ("rnsim.sweep", b"rnsim.sweep"):
            raise ValueError("not an rnsim sweep results file (root attribute format)")
        c = f["cases"]
        for k in ("tf", "rtol", "qf", "goal_error", "segments", "rhs_evaluations"):
            if k not in c:
                raise ValueError(f"/cases/{k} is missing: not a sweep of tf, rtol and qf")
        tf, rtol = c["tf"][:], c["rtol"][:]
        qf, err = c["qf"][:], c["goal_error"][:]
        seg, rhs = c["segments"][:], c["rhs_evaluations"][:]
    except (OSError, ValueError) as e:
        print(f"{path}: {e}", file=sys.stderr)
        return 2
    goals = np.unique(qf, axis=0, return_inverse=True)[1].ravel()
    tight = rtol.min()
    print("| rtol | max spread over tf of the goal error (rad) | relative | max spread of segments "
          "| max difference from rtol %.0e (rad) | median RHS per plan |" % tight)
    print("|---|---|---|---|---|---|")
    for r in np.unique(rtol):
        spread, rel, dseg, dacc = 0.0, 0.0, 0, 0.0
        for g in np.unique(goals):
            m = (goals == g) & (rtol == r)
            e = err[m]
            spread = max(spread, e.max() - e.min())
            rel = max(rel, (e.max() - e.min()) / e.max())
            dseg = max(dseg, int(seg[m].max() - seg[m].min()))
            for t in np.unique(tf[m]):
                ref = err[(goals == g) & (rtol == tight) & (tf == t)]
                dacc = max(dacc, abs(err[m & (tf == t)][0] - ref[0]))
        print(f"| {r:.0e} | {spread:.2e} | {rel:.1e} | {dseg} | {dacc:.2e} | {np.median(rhs[rtol == r]):.0f} |")
    print(f"\n{len(err)} plans: {len(np.unique(goals))} goals x {len(np.unique(tf))} tf "
          f"({', '.join('%g' % t for t in np.unique(tf))} s) x {len(np.unique(rtol))} rtol")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
