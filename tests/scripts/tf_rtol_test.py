#!/usr/bin/python3
"""The shipped tf/rtol sweep (experiments/sweeps/tf_rtol.yaml) run here, and
scripts/tf_rtol_table.py on it.

usage: /usr/bin/python3 tests/scripts/tf_rtol_test.py RNSIM_BINARY SOURCE_DIR

Checks the claim the sweep is shipped for: an Extended RNS plan's end does not depend on the
segment length tf (the quartic profile only times the path). For every goal and rtol, the final
goal errors over the five tf agree to max(100 rtol, 1e-9) relative and the segment counts are
equal; a looser rtol costs fewer RHS evaluations. The table script prints one row per rtol and
refuses a file that is not such a sweep (exit 2, one line). Exit status 1 if a check failed.
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

rnsim, source = sys.argv[1], sys.argv[2]
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what)


with tempfile.TemporaryDirectory(prefix="rnsim-tf-rtol-") as tmp:
    out = os.path.join(tmp, "tf_rtol.h5")
    r = subprocess.run([rnsim, "sweep", os.path.join(source, "experiments/sweeps/tf_rtol.yaml"), "--out", out,
                        "--threads", "2"], capture_output=True, text=True)
    check(r.returncode == 0, f"the sweep exits 0 (got {r.returncode}: {r.stderr[-300:]})")
    c = h5py.File(out, "r")["cases"]
    tf, rtol, qf = c["tf"][:], c["rtol"][:], c["qf"][:]
    err, seg, rhs = c["goal_error"][:], c["segments"][:], c["rhs_evaluations"][:]
    goals = np.unique(qf, axis=0, return_inverse=True)[1].ravel()
    check(len(np.unique(goals)) == 20 and len(np.unique(tf)) == 5 and len(err) == 400, "20 goals x 5 tf x 4 rtol")
    for g in np.unique(goals):
        for r_ in np.unique(rtol):
            m = (goals == g) & (rtol == r_)
            e = err[m]
            check(e.max() - e.min() <= max(100 * r_, 1e-9) * e.max(),
                  f"goal {g}, rtol {r_:g}: goal errors over tf {e} differ by more than max(100 rtol, 1e-9)")
            check(seg[m].min() == seg[m].max(), f"goal {g}, rtol {r_:g}: segments over tf {seg[m]} differ")
    med = [np.median(rhs[rtol == r_]) for r_ in np.unique(rtol)]
    check(all(a > b for a, b in zip(med, med[1:])), f"median RHS evaluations fall as rtol loosens: {med}")
    t = subprocess.run(["/usr/bin/python3", os.path.join(source, "scripts/tf_rtol_table.py"), out],
                       capture_output=True, text=True)
    check(t.returncode == 0, f"the table script exits 0 ({t.stderr})")
    check(sum(1 for line in t.stdout.splitlines() if line.startswith("| 1e-")) == 4, "one row per rtol")
    text = os.path.join(tmp, "x.txt")
    open(text, "w").write("hello\n")
    b = subprocess.run(["/usr/bin/python3", os.path.join(source, "scripts/tf_rtol_table.py"), text],
                       capture_output=True, text=True)
    check(b.returncode == 2 and len(b.stderr.strip().splitlines()) == 1 and b.stdout == "",
          f"a text file: exit 2, one line ({b.returncode}, {b.stderr!r})")

sys.exit(1 if failures else 0)
