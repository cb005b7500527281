#!/usr/bin/python3
"""The strings of a plan file as h5py reads them (docs/hdf5-layout.md, Strings): a plan of a robot
whose joints, links and name are UTF-8 (2-, 3- and 4-byte characters, one name of 300 characters)
written by `rnsim plan`.

usage: /usr/bin/python3 tests/scripts/h5py_strings_test.py RNSIM_BINARY

Checks: string datasets are variable-length UTF-8 (h5py.check_string_dtype: utf-8, length None);
`f["model/joint_names"][:]` gives bytes that decode to the names, `.asstr()[:]` gives str; the
scalar `/model/urdf` is the URDF text; string attributes read as str (`f.attrs["format"]`,
`/model` name and source), string-list attributes (`joint_units`) as str; an empty list
(`/model/locked_joint_names`, nothing locked) reads as an empty array. Prints one line per failed
check; exit status 1 if any failed.
"""

import os
import subprocess
import sys
import tempfile

import h5py

from checks import check, failures  # tests/scripts/checks.py


LONG = "\u00e4\u6f22\U0001F9BE" * 100  # 300 characters, 900 bytes
INERTIA = "<inertia ixx='0.05' ixy='0' ixz='0' iyy='0.06' iyz='0' izz='0.07'/>"


def link(name, mass):
    return f"<link name='{name}'><inertial><mass value='{mass}'/>{INERTIA}</inertial></link>"


def joint(name, kind, parent, child, limit):
    return (f"<joint name='{name}' type='{kind}'><parent link='{parent}'/><child link='{child}'/>"
            f"<origin xyz='0.3 0 0'/><axis xyz='0 0 1'/>{limit}</joint>")


LIMIT = "<limit lower='-1.5' upper='1.5' effort='40' velocity='2'/>"
NAMES = ["\u00e9paule", "\u8098\u95a2\u7bc0", LONG, "\u03a9_2"]
KINDS = ["revolute", "prismatic", "continuous", "revolute"]
UNITS = ["rad", "m", "rad", "rad"]
ROBOT = "robot_\u00fcn\u00efcode_\U0001F9BE"
URDF = (f"<robot name='{ROBOT}'>" + link("b\u00e1sico", 50)
        + joint(NAMES[0], KINDS[0], "b\u00e1sico", "bras", LIMIT) + link("bras", 4)
        + joint(NAMES[1], KINDS[1], "bras", "avant", "<limit lower='-0.1' upper='0.25' effort='300' velocity='0.5'/>")
        + link("avant", 2)
        + joint(NAMES[2], KINDS[2], "avant", "\U0001F9BE_main", "<limit effort='5' velocity='3'/>")
        + link("\U0001F9BE_main", 1)
        + joint(NAMES[3], KINDS[3], "b\u00e1sico", "bout_\U0001F9BE", LIMIT) + link("bout_\U0001F9BE", 3)
        + "</robot>\n")


def check_strings(f, path, expected):
    ds = f[path]
    info = h5py.check_string_dtype(ds.dtype)
    check(info is not None and info.encoding == "utf-8" and info.length is None,
          f"{path}: dtype {ds.dtype} ({info}), expected variable-length utf-8 strings")
    raw = ds[:]
    check(all(isinstance(v, bytes) for v in raw), f"{path}: [:] gives {[type(v) for v in raw]}, expected bytes")
    check([v.decode("utf-8") for v in raw] == expected, f"{path}: decoded {list(raw)!r}, expected {expected!r}")
    check(ds.asstr()[:].tolist() == expected, f"{path}: asstr() gives {ds.asstr()[:].tolist()!r}")


def main():
    rnsim = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="rnsim-h5py-") as tmp:
        model = os.path.join(tmp, "mod\u00e8le.urdf")
        with open(model, "w", encoding="utf-8") as fh:
            fh.write(URDF)
        out = os.path.join(tmp, "plan.h5")
        r = subprocess.run([rnsim, "plan", "--model", model, "--q0", "0,0,0,0", "--qf", "0.3,0.1,0.5,-0.2",
                            "--tf", "2", "--max-segments", "1", "--rns", "none", "--out", out],
                           capture_output=True, text=True, timeout=300)
        if not check(r.returncode in (0, 3) and os.path.isfile(out),
                     f"rnsim plan: exit {r.returncode}, stderr {r.stderr!r}"):
            return
        with h5py.File(out, "r") as f:
            check(f.attrs["format"] == "rnsim.trajectory", f"/ format {f.attrs['format']!r}")
            check_strings(f, "model/joint_names", NAMES)
            check_strings(f, "model/joint_types", KINDS)
            check_strings(f, "model/joint_units", UNITS)
            check_strings(f, "model/mimic_leader", [""] * 4)
            check_strings(f, "model/end_effector_names", ["\U0001F9BE_main", "bout_\U0001F9BE"])
            check_strings(f, "model/locked_joint_names", [])
            check(f["model/locked_joint_names"].shape == (0,),
                  f"/model/locked_joint_names: shape {f['model/locked_joint_names'].shape}")
            urdf = f["model/urdf"][()]
            check(isinstance(urdf, bytes) and urdf.decode("utf-8") == URDF,
                  f"/model/urdf: {type(urdf)}, not the URDF text")
            check(f["model/urdf"].asstr()[()] == URDF, "/model/urdf: asstr() is not the URDF text")
            check(f["model"].attrs["name"] == ROBOT, f"/model name {f['model'].attrs['name']!r}")
            check(f["model"].attrs["source"] == model, f"/model source {f['model'].attrs['source']!r}")
            units = f["model/lower_limit"].attrs["joint_units"]
            check(list(units) == UNITS and all(isinstance(u, str) for u in units),
                  f"/model/lower_limit joint_units {units!r}")
            check(f["model/joint_names"].attrs["units"] == "none",
                  f"/model/joint_names units {f['model/joint_names'].attrs['units']!r}")


if __name__ == "__main__":
    main()
    if failures:
        print(f"{len(failures)} check(s) failed")
        sys.exit(1)
    print("all checks passed")
