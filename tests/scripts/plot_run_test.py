#!/usr/bin/python3
"""scripts/plot_run.py on real files: a plan and its simulation of the paper model, a plan of
tri_arm (revolute and prismatic joints), and bad input.

usage: /usr/bin/python3 tests/scripts/plot_run_test.py RNSIM_BINARY SOURCE_DIR

Every run of rnsim and plot_run.py goes to a temporary folder. Checks: the PNGs each file gets
(complete PNGs: signature, IHDR first, IEND last; no other file, no temporary left), torque and
tracking-error figures for the simulation only, the skip lines of the plan, the maxima the
script prints against the datasets and root attributes h5py reads, the units each per-joint
figure is labelled with against /model/joint_units, --help, and exit status 2 with one stderr
line and nothing written for a missing file, a text file, an HDF5 file of another format, a
dataset of the wrong shape. Prints one line per failed check; exit status 1 if any failed.
"""

import os
import shutil
import sys
import tempfile

import h5py
import numpy as np

COMMON = ["joint_position.png", "joint_velocity.png", "base_motion.png", "momentum.png",
          "end_effector_paths.png"]
SIMULATION_ONLY = ["joint_torque.png", "tracking_error.png"]
# the unit of each per-joint figure, by the joint's unit (docs/hdf5-layout.md, Units of joint
# values): the position unit, per second, and N m (rad) or N (m) for an effort
JOINT_FIGURE_UNITS = {
    "joint_position.png": {"rad": "rad", "m": "m"},
    "joint_velocity.png": {"rad": "rad/s", "m": "m/s"},
    "joint_torque.png": {"rad": "N m", "m": "N"},
    "tracking_error.png": {"rad": "rad", "m": "m"},
}

from checks import check, failures, is_complete_png, listing, run  # tests/scripts/checks.py


def plot(script, h5, out=None):
    cmd = ["/usr/bin/python3", script, h5] + (["--out", out] if out else [])
    r = run(cmd)
    check(r.returncode == 0 and r.stderr == "",
          f"{os.path.basename(h5)}: exit {r.returncode}, stderr {r.stderr!r}")
    return r.stdout.splitlines()


def printed_max(lines, what):
    """The number of the summary line 'what: VALUE UNIT (/trajectory/KEY)'."""
    found = [ln for ln in lines if ln.startswith(what + ": ")]
    if not check(len(found) == 1, f"one '{what}' line expected in {lines}"):
        return None
    return float(found[0].split()[len(what.split())])


def check_run(script, h5, out, expected, skipped):
    """plot_run.py on h5: the figures, the skip lines, the maxima, the units of joint figures."""
    name = os.path.basename(h5)
    lines = plot(script, h5, out)
    check(listing(out) == sorted(expected),
          f"{name}: files {listing(out)}, expected {sorted(expected)}")
    wrote = {}
    for ln in lines:
        if ln.startswith("wrote "):
            path, _, note = ln[len("wrote "):].partition(" (")
            wrote[os.path.basename(path)] = note.rstrip(")")
            check(os.path.dirname(path) == out, f"{name}: wrote {path}, not in {out}")
    check(sorted(wrote) == sorted(expected), f"{name}: 'wrote' lines for {sorted(wrote)}")
    for png in expected:
        check(is_complete_png(os.path.join(out, png)), f"{name}: {png} is not a complete PNG")
    for png in skipped:
        check(any(ln.startswith(f"skipped {png}: ") for ln in lines),
              f"{name}: no 'skipped {png}' line in {lines}")
    check(sum(ln.startswith("skipped ") for ln in lines) == len(skipped),
          f"{name}: skip lines {[ln for ln in lines if ln.startswith('skipped')]}")

    with h5py.File(h5, "r") as f:
        for what, key, attr in (("max base attitude deviation", "attitude_deviation",
                                 "max_attitude_deviation"),
                                ("max base displacement", "base_displacement",
                                 "max_base_displacement")):
            value = printed_max(lines, what)
            data = f["trajectory/" + key][()]
            check(value == float(np.max(data)),
                  f"{name}: printed {what} {value!r}, max of /trajectory/{key} {np.max(data)!r}")
            check(value == float(f.attrs[attr]),
                  f"{name}: printed {what} {value!r}, root {attr} {f.attrs[attr]!r}")
        kinds = [k.decode() if isinstance(k, bytes) else k for k in f["model/joint_units"][()]]
    for png, unit_of in JOINT_FIGURE_UNITS.items():
        if png not in expected:
            continue
        want = "; ".join(f"{unit_of[k]}: {kinds.count(k)} joint{'s' if kinds.count(k) != 1 else ''}"
                         for k in ("rad", "m") if k in kinds)
        check(wrote.get(png, "").split("; left out")[0] == want,
              f"{name}: {png} panels '{wrote.get(png)}', expected '{want}'")
    return lines


def check_refused(script, path, what, tmp):
    """Exit 2, one line on stderr naming the file, no traceback, nothing written."""
    before = listing(tmp)
    r = run(["/usr/bin/python3", script, path])
    lines = r.stderr.splitlines()
    check(r.returncode == 2, f"{what}: exit {r.returncode}, expected 2")
    check(len(lines) == 1 and path in lines[0] and "Traceback" not in r.stderr,
          f"{what}: stderr {r.stderr!r}, expected one line naming {path}")
    check(r.stdout == "", f"{what}: stdout {r.stdout!r}")
    check(listing(tmp) == before, f"{what}: wrote {sorted(set(listing(tmp)) - set(before))}")
    return lines[0] if lines else ""


def main(argv):
    if len(argv) != 3:
        print("usage: plot_run_test.py RNSIM_BINARY SOURCE_DIR", file=sys.stderr)
        return 2
    rnsim, src = argv[1], argv[2]
    script = os.path.join(src, "scripts", "plot_run.py")
    with tempfile.TemporaryDirectory(prefix="plot_run_test.") as tmp:
        plan, sim, tri = (os.path.join(tmp, n) for n in ("p.h5", "s.h5", "tri.h5"))
        steps = [
            [rnsim, "plan", "--config", os.path.join(src, "models/examples/paper_plan.yaml"),
             "--out", plan, "--max-segments", "1"],
            [rnsim, "simulate", "--plan", plan, "--out", sim],
            # tri_arm: 16 revolute and continuous joints and a prismatic one (arm_a_joint3)
            [rnsim, "plan", "--model", os.path.join(src, "models/tri_arm.urdf"),
             "--q0", ",".join(["0"] * 17), "--qf", "0.3,0.2,0.1" + ",0.2" * 14,
             "--rns", "combined", "--tf", "2", "--max-segments", "1", "--out", tri],
        ]
        for cmd in steps:  # exit 3: finished without reaching the goal, the file is written
            r = run(cmd)
            if not check(r.returncode in (0, 3) and os.path.isfile(cmd[cmd.index("--out") + 1]),
                         f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}"):
                return 1

        check_run(script, plan, os.path.join(tmp, "plan_figures"), COMMON, SIMULATION_ONLY)
        check_run(script, sim, os.path.join(tmp, "s_plots"), COMMON + SIMULATION_ONLY, [])
        check_run(script, tri, os.path.join(tmp, "tri_plots"), COMMON, SIMULATION_ONLY)

        # a plan without end-effector paths: that figure is skipped, the others are drawn
        no_ee = os.path.join(tmp, "no_ee.h5")
        shutil.copy(plan, no_ee)
        with h5py.File(no_ee, "a") as f:
            del f["trajectory/end_effector_position"]
        check_run(script, no_ee, os.path.join(tmp, "no_ee_plots"),
                  [p for p in COMMON if p != "end_effector_paths.png"],
                  SIMULATION_ONLY + ["end_effector_paths.png"])

        r = run(["/usr/bin/python3", script, "--help"])
        check(r.returncode == 0 and r.stderr == "", f"--help: exit {r.returncode} {r.stderr!r}")
        for png in COMMON + SIMULATION_ONLY:
            check(png in r.stdout, f"--help does not describe {png}")

        # bad input, each in a folder of its own: nothing may appear in it
        for what, make in [
                ("missing file", None),
                ("text file", text_file),
                ("HDF5, another format", other_format),
                ("wrong shape", lambda p: wrong_shape(plan, p))]:
            folder = os.path.join(tmp, "bad-" + what.replace(" ", "_").replace(",", ""))
            os.mkdir(folder)
            path = os.path.join(folder, "f.h5")
            if make:
                make(path)
            line = check_refused(script, path, what, folder)
            if what == "wrong shape":
                check("/trajectory/joint_velocity" in line, f"{what}: '{line}' names no dataset")
    print(f"plot_run_test: {len(failures)} failed check(s)" if failures else "plot_run_test: pass")
    return 1 if failures else 0


def text_file(path):
    with open(path, "w") as fh:
        fh.write("not HDF5\n")


def other_format(path):
    with h5py.File(path, "w") as f:
        f.attrs["format"] = "rnsim.accuracy"
        f["trajectory/time"] = np.arange(3.0)


def wrong_shape(plan, path):
    """A copy of the plan whose joint_velocity has a column too few."""
    shutil.copy(plan, path)
    with h5py.File(path, "a") as f:
        short = f["trajectory/joint_velocity"][:, :-1]
        del f["trajectory/joint_velocity"]
        f["trajectory/joint_velocity"] = short


if __name__ == "__main__":
    sys.exit(main(sys.argv))
