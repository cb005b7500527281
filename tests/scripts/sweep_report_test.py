#!/usr/bin/python3
"""scripts/sweep_report.py on real `rnsim sweep` results and on copies of them changed with h5py,
and on bad input.

usage: /usr/bin/python3 tests/scripts/sweep_report_test.py RNSIM_BINARY SOURCE_DIR

Runs `rnsim sweep` on tests/cli/sweep_report_small.yaml (32 cases on the paper model: rns
per-arm and combined, max_segments 1 and 20, random q0/qf; some reach their goal, some do not)
and on a sweep without varied keys, in a temporary folder. Checks, for the file and for copies
of it (a snapshot of some cases in shuffled order, complete = false; every case failed and some
values 0; two sim_* columns and a fixed-length bytes string column; a snapshot of no case): the
files written (every expected PNG a complete PNG, summary.md, nothing else, no temporary left,
one 'wrote' line each), the success rates of summary.md (overall, per value of rns and
max_segments, per combination) against counts taken from the file with h5py, the cases, cases
done, complete flag, stop reasons, medians and zero counts. Bad input (a missing file, a text
file, a plan file written by `rnsim plan`, HDF5 without the format attribute, a sweep file
without /cases): exit status 2, one stderr line naming the file, nothing written. Prints one
line per failed check; exit status 1 if any failed.
"""

import importlib.util
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET

import h5py
import numpy as np

DISTRIBUTIONS = ["goal_error.png", "max_attitude_deviation.png", "max_base_displacement.png",
                 "max_angular_momentum.png", "wall_seconds.png", "rhs_evaluations.png",
                 # every sweep's further columns of the plan summary (docs/sweeps.md), each a
                 # numeric column the report draws
                 "max_velocity_limit_ratio.png", "tf_used.png", "steps.png", "samples.png",
                 "null_space_fraction.png", "frozen_blocks.png", "damped_rhs_evaluations.png"]
ALWAYS = ["segments.png"] + DISTRIBUTIONS + ["summary.md"]
VARIED = ["success_rate_vs_max_segments.png", "success_rate_vs_rns.png",
          "success_rate_vs_q0.png", "success_rate_vs_qf.png",
          "success_rate_vs_goal_distance.png"]
CATEGORICAL = ["max_segments", "rns"]  # the list axes of the small sweep; q0, qf are random

from checks import check, failures, is_complete_png, listing, run  # tests/scripts/checks.py


def read_cases(h5):
    """The /cases table as {column: numpy array}, strings decoded (h5py gives bytes)."""
    with h5py.File(h5, "r") as f:
        out = {}
        for k, ds in f["cases"].items():
            v = ds[()]
            if h5py.check_string_dtype(ds.dtype) is not None:
                v = np.array([x.decode() if isinstance(x, bytes) else x for x in v], dtype=object)
            out[k] = v
        return out, dict(f.attrs)


def sections(md):
    """summary.md as {heading: [lines]} (the lines before the first heading under '')."""
    out, at = {"": []}, ""
    for ln in md.splitlines():
        if ln.startswith("## "):
            at = ln[3:]
            out[at] = []
        else:
            out[at].append(ln)
    return out


def table_rows(lines):
    """The body rows of the first markdown table in lines, as lists of cell texts."""
    rows = [ln for ln in lines if ln.startswith("|")]
    return [[c.strip().replace("\\|", "|") for c in r.strip("|").split(" | ")] for r in rows[2:]]


def rate(k, n):
    return f"{100.0 * k / n:.1f} %"


def value_text(v):
    return f"{v:g}" if isinstance(v, (float, np.floating)) else str(v)


def check_summary(name, md, h5, categorical, snapshot):
    """summary.md against the file's numbers."""
    t, attrs = read_cases(h5)
    n = len(t["case"])
    reached = t["goal_reached"] != 0
    k = int(np.sum(reached))
    sec = sections(md)
    head = {r[0]: r[1] for r in table_rows(sec[""]) if len(r) == 2}
    check(head.get("cases (of the sweep)") == str(int(attrs["cases"])),
          f"{name}: cases {head.get('cases (of the sweep)')!r}, file {attrs['cases']}")
    check(head.get("cases done (rows in this file)") == str(n),
          f"{name}: cases done {head.get('cases done (rows in this file)')!r}, rows {n}")
    check(head.get("complete", "").startswith("false" if snapshot else "true"),
          f"{name}: complete {head.get('complete')!r}, file {attrs['complete']}")
    check(("**Snapshot" in md) == snapshot,
          f"{name}: snapshot note {'missing' if snapshot else 'present'}")
    if n:
        check(head.get("goal reached") == f"{k} of {n} ({rate(k, n)})",
              f"{name}: goal reached {head.get('goal reached')!r}, file {k} of {n}")

    # success rates: overall and per value of each categorical varied key
    rows = table_rows(sec.get("Success rate (goal_reached)", []))
    got = {(r[0], r[1]): r[2:5] for r in rows}
    want = {("(all cases)", ""): [str(n), str(k), rate(k, n) if n else "n/a"]}
    for key in categorical:
        col = t[key]
        for v in dict.fromkeys(col.tolist()):
            mask = np.array([x == v for x in col.tolist()])
            want[(key, value_text(v))] = [str(int(mask.sum())), str(int(reached[mask].sum())),
                                          rate(int(reached[mask].sum()), int(mask.sum()))]
    check(got == want, f"{name}: success rate table {got}, expected {want}")

    # per combination of the categorical keys
    if categorical and n:
        rows = table_rows(sec.get("Per combination of " + ", ".join(categorical), []))
        got = {tuple(r[:len(categorical)]): r[len(categorical):len(categorical) + 4] for r in rows}
        combos = {}
        for i in range(n):
            combos.setdefault(tuple(value_text(t[c][i]) for c in categorical), []).append(i)
        want = {}
        for combo, idx in combos.items():
            kk = int(reached[idx].sum())
            want[combo] = [str(len(idx)), str(kk), rate(kk, len(idx)),
                           np.median(t["goal_error"][idx])]
        check(set(got) == set(want), f"{name}: combinations {sorted(got)}, expected {sorted(want)}")
        for combo in set(got) & set(want):
            g, w = got[combo], want[combo]
            check(g[:3] == w[:3] and abs(float(g[3]) - w[3]) <= 5e-4 * abs(w[3]),
                  f"{name}: combination {combo}: {g}, expected {w}")

    # stop reasons
    rows = table_rows(sec.get("Stop reasons", []))
    got = {r[0]: int(r[1]) for r in rows}
    want = {}
    for r in t["stop_reason"]:
        want[r] = want.get(r, 0) + 1
    check(got == want, f"{name}: stop reasons {got}, expected {want}")

    # medians, 95th percentiles and zero counts
    rows = {r[0]: r for r in table_rows(sec.get("Distributions", []))}
    for col in ("goal_error", "max_attitude_deviation", "max_base_displacement", "segments",
                "wall_seconds") + tuple(c for c in t if c.startswith("sim_")):
        r = rows.get(col)
        if not check(r is not None, f"{name}: no Distributions row for {col}"):
            continue
        v = t[col].astype(float)
        if n:
            for cell, q in ((r[2], np.median(v)), (r[3], np.percentile(v, 95))):
                check(abs(float(cell) - q) <= 5e-4 * abs(q), f"{name}: {col} {cell}, expected {q}")
        check(r[5] == str(int(np.sum(v == 0))), f"{name}: {col} zero values {r[5]}")
    return sec


def report(script, h5, out, expected, what):
    """sweep_report.py h5 --out out: exit 0, the expected files only, complete PNGs."""
    r = run(["/usr/bin/python3", script, h5, "--out", out])
    if not check(r.returncode == 0 and r.stderr == "",
                 f"{what}: exit {r.returncode}, stderr {r.stderr!r}"):
        return None, []
    check(listing(out) == sorted(expected),
          f"{what}: files {listing(out)}, expected {sorted(expected)}")
    wrote = [ln[len("wrote "):].split(" (")[0] for ln in r.stdout.splitlines()
             if ln.startswith("wrote ")]
    check(sorted(os.path.basename(p) for p in wrote) == sorted(expected)
          and all(os.path.dirname(p) == out for p in wrote),
          f"{what}: 'wrote' lines {wrote}, expected {sorted(expected)} in {out}")
    for f in expected:
        if f.endswith(".png") and os.path.isfile(os.path.join(out, f)):
            check(is_complete_png(os.path.join(out, f)), f"{what}: {f} is not a complete PNG")
    path = os.path.join(out, "summary.md")
    md = open(path, encoding="utf-8").read() if os.path.isfile(path) else ""
    return md, r.stdout.splitlines()


def check_refused(script, path, what, folder):
    """Exit 2, one line on stderr naming the file, no traceback, nothing written."""
    before = listing(folder)
    out = os.path.join(folder, "report")
    r = run(["/usr/bin/python3", script, path, "--out", out])
    lines = r.stderr.splitlines()
    check(r.returncode == 2, f"{what}: exit {r.returncode}, expected 2")
    check(len(lines) == 1 and path in lines[0] and "Traceback" not in r.stderr,
          f"{what}: stderr {r.stderr!r}, expected one line naming {path}")
    check(r.stdout == "", f"{what}: stdout {r.stdout!r}")
    check(not os.path.exists(out) and listing(folder) == before,
          f"{what}: wrote {sorted(set(listing(folder)) - set(before))}")


# ----------------------------------------------------------------------------------------------
# changed copies of a results file


def rewrite(h5, rows=None, change=None, attrs=None):
    """Keeps the given rows of every /cases column (in that order), applies change(table) and
    sets the root attributes attrs; every column keeps its units."""
    with h5py.File(h5, "a") as f:
        g = f["cases"]
        for k in list(g):
            ds = g[k]
            units, v = ds.attrs["units"], ds[()]
            if rows is not None:
                v = v[rows]
            del g[k]
            if h5py.check_string_dtype(ds.dtype) is not None:
                g.create_dataset(k, data=v, dtype=h5py.string_dtype())
            else:
                g[k] = v
            g[k].attrs["units"] = units
        if change:
            change(g)
        for k, v in (attrs or {}).items():
            f.attrs[k] = v


def main(argv):
    if len(argv) != 3:
        print("usage: sweep_report_test.py RNSIM_BINARY SOURCE_DIR", file=sys.stderr)
        return 2
    rnsim, src = argv[1], argv[2]
    script = os.path.join(src, "scripts", "sweep_report.py")
    with tempfile.TemporaryDirectory(prefix="sweep_report_test.") as tmp:
        small = os.path.join(tmp, "small.h5")
        r = run([rnsim, "sweep", os.path.join(src, "tests/cli/sweep_report_small.yaml"),
                 "--out", small, "--threads", "2"])
        if not check(r.returncode == 0 and os.path.isfile(small),
                     f"rnsim sweep: exit {r.returncode}: {r.stderr.strip()}"):
            return 1
        t, _ = read_cases(small)
        check(len(t["case"]) == 32 and 0 < t["goal_reached"].sum() < 32
              and isinstance(h5py.File(small, "r")["cases/rns"][0], bytes),
              "the small sweep should have 32 cases, some reaching the goal, rns as bytes")

        # the file as rnsim wrote it
        md, lines = report(script, small, os.path.join(tmp, "r_small"), VARIED + ALWAYS, "small")
        if md:
            sec = check_summary("small", md, small, CATEGORICAL, snapshot=False)
            check(any("q0" in ln and "qf" in ln for ln in sec["Success rate (goal_reached)"]),
                  "small: the random keys q0, qf are not named under the success rate table")
        check(any(ln.startswith("goal reached: ") for ln in lines), f"small: stdout {lines}")

        # per-joint axes: the joint's name and unit from /model (the URDF's moving joints, all
        # revolute here); without /model (older files) the column's index and units
        sys.path.insert(0, os.path.dirname(script))  # its rnsim_h5script
        spec = importlib.util.spec_from_file_location("sweep_report", script)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        urdf = ET.parse(os.path.join(src, "models/paper_dual6dof.urdf")).getroot()
        moving = {j.get("name") for j in urdf.iter("joint") if j.get("type") != "fixed"}
        s = mod.load(small)
        with h5py.File(small, "r") as f:
            names = [v.decode() for v in f["model/joint_names"][()]]
        check(set(names) == moving and len(names) == 12, f"/model/joint_names {names}")
        got = [mod.component_label(s, s["columns"]["q0"], j) for j in range(12)]
        check(got == [f"q0: {n} (rad)" for n in names], f"q0 axis labels {got}")
        bare = os.path.join(tmp, "no_model.h5")
        shutil.copy(small, bare)
        with h5py.File(bare, "a") as f:
            del f["model"]
        s = mod.load(bare)
        check(mod.component_label(s, s["columns"]["qf"], 3) == "qf[3] (rad|m)",
              f"no /model: {mod.component_label(s, s['columns']['qf'], 3)!r}")

        # a snapshot: 20 of the 32 cases, shuffled (a snapshot holds the cases finished so far)
        snap = os.path.join(tmp, "snap.h5")
        shutil.copy(small, snap)
        rows = np.random.default_rng(7).permutation(32)[:20]
        rewrite(snap, rows=rows, attrs={"complete": False, "cases_done": 20})
        md, _ = report(script, snap, os.path.join(tmp, "r_snap"), VARIED + ALWAYS, "snapshot")
        if md:
            check_summary("snapshot", md, snap, CATEGORICAL, snapshot=True)

        # every case failed, and zero values (a log axis must not break)
        failed = os.path.join(tmp, "failed.h5")
        shutil.copy(small, failed)

        def fail_all(g):
            g["goal_reached"][...] = 0
            a = g["max_attitude_deviation"][()]
            a[:5] = 0.0
            g["max_attitude_deviation"][...] = a
            e = g["goal_error"][()]
            e[3:6] = 0.0
            g["goal_error"][...] = e
            g["max_base_displacement"][...] = 0.0
        rewrite(failed, change=fail_all)
        md, lines = report(script, failed, os.path.join(tmp, "r_failed"), VARIED + ALWAYS,
                           "all failed")
        if md:
            check_summary("all failed", md, failed, CATEGORICAL, snapshot=False)

        # simulation columns (sim_*) and a fixed-length bytes string column
        sim = os.path.join(tmp, "sim.h5")
        shutil.copy(small, sim)

        def add_sim(g):
            g["sim_max_tracking_error"] = np.geomspace(1e-9, 1e-3, 32)
            g["sim_max_tracking_error"].attrs["units"] = "rad|m"
            g["sim_energy_drift"] = np.linspace(-1.0, 1.0, 32)
            g["sim_energy_drift"].attrs["units"] = "J"
            rns = np.array([s.encode() for s in t["rns"]], dtype="S16")
            del g["rns"]
            g["rns"] = rns
            g["rns"].attrs["units"] = "none"
        rewrite(sim, change=add_sim)
        md, _ = report(script, sim, os.path.join(tmp, "r_sim"),
                       VARIED + ALWAYS + ["sim_max_tracking_error.png", "sim_energy_drift.png"],
                       "sim columns")
        if md:
            check_summary("sim columns", md, sim, CATEGORICAL, snapshot=False)

        # a snapshot of no case yet: summary.md only
        empty = os.path.join(tmp, "empty.h5")
        shutil.copy(small, empty)
        rewrite(empty, rows=np.arange(0), attrs={"complete": False, "cases_done": 0})
        md, _ = report(script, empty, os.path.join(tmp, "r_empty"), ["summary.md"], "no case")
        if md:
            check_summary("no case", md, empty, CATEGORICAL, snapshot=True)

        # a sweep without varied keys: no success_rate_vs_*.png
        novary_yaml = os.path.join(tmp, "novary.yaml")
        with open(novary_yaml, "w") as fh:
            fh.write(f"base:\n  model: {os.path.join(src, 'models/paper_dual6dof.urdf')}\n"
                     "  q0: [0, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]\n"
                     "  qf: [0.1, 0.3, 0.5, 0.2, -0.3, 0.4, 0, 0.3, 0.5, 0.2, -0.3, 0.4]\n")
        novary = os.path.join(tmp, "novary.h5")
        r = run([rnsim, "sweep", novary_yaml, "--out", novary, "--threads", "1"])
        if check(r.returncode == 0, f"rnsim sweep (no vary): exit {r.returncode} {r.stderr}"):
            md, lines = report(script, novary, os.path.join(tmp, "r_novary"), ALWAYS,
                               "no varied keys")
            if md:
                sec = check_summary("no varied keys", md, novary, [], snapshot=False)
                check("| varied keys | none |" in sec[""], "no varied keys: not said so")
            check(any(ln.startswith("skipped success_rate_vs_") for ln in lines),
                  f"no varied keys: no skip line in {lines}")

        r = run(["/usr/bin/python3", script, "--help"])
        check(r.returncode == 0 and "summary.md" in r.stdout, f"--help: exit {r.returncode}")

        # bad input, each in a folder of its own: nothing may appear in it
        plan = os.path.join(tmp, "plan.h5")
        r = run([rnsim, "plan", "--config", os.path.join(src, "models/examples/paper_plan.yaml"),
                 "--out", plan, "--max-segments", "1"])
        check(r.returncode in (0, 3) and os.path.isfile(plan), f"rnsim plan: exit {r.returncode}")
        for what, make in [
                ("missing file", None),
                ("text file", lambda p: open(p, "w").write("not HDF5\n")),
                ("a plan file", lambda p: shutil.copy(plan, p)),
                ("HDF5 without format", no_format),
                ("sweep without /cases", lambda p: no_cases(small, p))]:
            folder = os.path.join(tmp, "bad-" + what.replace(" ", "_").replace("/", ""))
            os.mkdir(folder)
            path = os.path.join(folder, "f.h5")
            if make:
                make(path)
            check_refused(script, path, what, folder)
        # an output folder that cannot be created (below a regular file, so root cannot either):
        # exit 2, one line naming it, nothing written
        blocker = os.path.join(tmp, "blocker")
        open(blocker, "w").close()
        for out in (os.path.join(blocker, "report"), os.path.join(blocker, "a", "b")):
            r = run(["/usr/bin/python3", script, small, "--out", out])
            check(r.returncode == 2 and r.stdout == "" and len(r.stderr.splitlines()) == 1
                  and f"cannot create the output folder {out}" in r.stderr
                  and "Traceback" not in r.stderr,
                  f"--out {out}: exit {r.returncode}, stderr {r.stderr!r}")
            check(os.path.isfile(blocker) and os.path.getsize(blocker) == 0,
                  f"--out {out}: the blocking file changed")
    print(f"sweep_report_test: {len(failures)} failed check(s)" if failures
          else "sweep_report_test: pass")
    return 1 if failures else 0


def no_format(path):
    with h5py.File(path, "w") as f:
        f["cases/case"] = np.arange(3)


def no_cases(small, path):
    shutil.copy(small, path)
    with h5py.File(path, "a") as f:
        del f["cases"]


if __name__ == "__main__":
    sys.exit(main(sys.argv))
