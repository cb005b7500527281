#!/usr/bin/python3
"""Figures of any rnsim plan or simulation file (rnsim.trajectory, format version 1).

Reads FILE.h5 by its layout (docs/hdf5-layout.md): a plan written by `rnsim plan` (no root
attribute `content`) or a simulation written by `rnsim simulate` (`content` = "simulation").
Time series are drawn against /trajectory/time, each axis labelled with the `units` attribute
of its dataset; a per-joint dataset gets one panel per joint unit (its `joint_units`: rad, m),
labelled with that unit. Dotted vertical lines: the ends of the segments but the last
(/segments/end_time). Prints what the file is, the max base attitude deviation and the max
base displacement (the maxima of /trajectory/attitude_deviation and base_displacement, in full
precision), then one line per figure written or skipped.
"""

import argparse
import os
import sys
import textwrap

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rnsim_h5script import BadFile, load_hdf5, one_line, parser_class, run_main, text  # noqa: E402

np.seterr(all="ignore")  # huge values in a file are drawn as they are, without warnings

PROG = "plot_run.py"
FORMAT = "rnsim.trajectory"
DPI = 110
KINDS = ("rad", "m")  # joint units, in panel order
AXES = ("x", "y", "z")

# (file name, the /trajectory datasets it draws, text for --help)
FIGURES = [
    ("joint_position.png", ["joint_position"],
     "joint positions against time, one line per joint: angles of revolute and continuous "
     "joints (rad), positions of prismatic ones (m), one panel each"),
    ("joint_velocity.png", ["joint_velocity"],
     "joint rates (rad/s, m/s): the projected rates of a plan, the simulated ones of a "
     "simulation"),
    ("base_motion.png", ["attitude_deviation", "base_displacement"],
     "base attitude deviation (rotation angle from the attitude at the first sample, rad) "
     "and base displacement |r0(t) - r0(0)| (m)"),
    ("momentum.png", ["linear_momentum", "angular_momentum"],
     "linear momentum P and angular momentum L about the system CoM: world x, y, z and the "
     "norm"),
    ("end_effector_paths.png", ["end_effector_position"],
     "end-effector paths and the base origin's path (base_position), projected on the world "
     "x-y, x-z and y-z planes; o: start, square: end"),
    ("joint_torque.png", ["joint_torque"],
     "simulation files: the torques (N m, revolute joints) and forces (N, prismatic joints) "
     "the simulation applied"),
    ("tracking_error.png", ["tracking_error"],
     "simulation files: plan minus simulated joint positions (rad, m)"),
]

TITLES = {  # dataset: (panel title, y-axis quantity)
    "joint_position": ("joint position", "joint position"),
    "joint_velocity": ("joint rate", "joint rate"),
    "joint_torque": ("joint torque / force", "joint torque / force"),
    "tracking_error": ("tracking error, plan - simulated", "tracking error"),
    "attitude_deviation": ("base attitude deviation from the first sample", "rotation angle"),
    "base_displacement": ("base displacement |r0(t) - r0(0)|", "displacement"),
    "linear_momentum": ("linear momentum P, world axes", "P"),
    "angular_momentum": ("angular momentum L about the system CoM, world axes", "L"),
}
PER_JOINT = ("joint_position", "joint_velocity", "joint_torque", "tracking_error")
VECTORS = ("linear_momentum", "angular_momentum")  # (T, 3)
SCALARS = ("attitude_deviation", "base_displacement")  # (T)


Parser = parser_class(PROG)


# ----------------------------------------------------------------------------------------------
# reading


class Reader:
    """Reads datasets of one open file, each checked for kind and shape."""

    def __init__(self, f):
        self.f = f

    def dataset(self, path):
        """The dataset at path, None if absent; BadFile if path is something else."""
        try:
            obj = self.f.get(path)
        except (KeyError, OSError, ValueError, RuntimeError) as err:
            raise BadFile(f"{path}: cannot be read ({one_line(err)})") from None
        if obj is not None and not isinstance(obj, h5py.Dataset):
            raise BadFile(f"{path}: is a group, not a dataset")
        return obj

    def numbers(self, path, shape):
        """A numeric dataset as float array, None if absent; shape: ints and None (any size)."""
        ds = self.dataset(path)
        if ds is None:
            return None
        if ds.dtype.kind not in "fiu":
            raise BadFile(f"{path}: holds {ds.dtype}, not numbers")
        if len(ds.shape) != len(shape) or any(
                want is not None and got != want for got, want in zip(ds.shape, shape)):
            want = "(" + ", ".join("any" if s is None else str(s) for s in shape) + ")"
            raise BadFile(f"{path}: shape {ds.shape}, expected {want}")
        try:
            return np.asarray(ds[()], dtype=float)
        except (OSError, ValueError, RuntimeError) as err:
            raise BadFile(f"{path}: cannot be read ({one_line(err)})") from None

    def strings(self, path, count=None):
        """A 1-D string dataset as a list of str, None if absent."""
        ds = self.dataset(path)
        if ds is None:
            return None
        if h5py.check_string_dtype(ds.dtype) is None or len(ds.shape) != 1:
            raise BadFile(f"{path}: expected a 1-D dataset of strings, found {ds.dtype} {ds.shape}")
        if count is not None and ds.shape[0] != count:
            raise BadFile(f"{path}: {ds.shape[0]} names, expected {count}")
        try:
            return [text(v) for v in ds[()]]
        except (OSError, ValueError, RuntimeError, UnicodeDecodeError) as err:
            raise BadFile(f"{path}: cannot be read ({one_line(err)})") from None

    def units(self, path):
        ds = self.dataset(path)
        return text(ds.attrs["units"]) if "units" in ds.attrs else "no units given"


def joint_columns(reader, path, model_kinds):
    """Per-joint dataset -> {kind: (column indices, unit text)} from joint_units and units."""
    ds = reader.dataset(path)
    n = ds.shape[-1]
    kinds = model_kinds
    if "joint_units" in ds.attrs:
        kinds = [text(k) for k in np.atleast_1d(ds.attrs["joint_units"])]
        if len(kinds) != n or any(k not in KINDS for k in kinds):
            raise BadFile(f"{path}: attribute joint_units must be {n} values rad or m")
    units = reader.units(path)
    if kinds is None:  # no unit per joint anywhere: one panel, the dataset's own unit
        if "per joint_units" in units:
            raise BadFile(f"{path}: units '{units}' refer to joint_units, which the file lacks")
        return {"": (list(range(n)), units)}
    present = [k for k in KINDS if k in kinds]
    if "per joint_units" in units:
        # "A or B, per joint_units ...": A is the unit of rad joints, B of m joints
        parts = [p.strip() for p in units.split(",")[0].split(" or ")]
        if len(parts) != 2:
            raise BadFile(f"{path}: units '{units}' do not give a unit for rad and for m")
        unit_of = dict(zip(KINDS, parts))
    elif len(present) > 1:
        raise BadFile(f"{path}: units '{units}' is one unit, but joint_units has rad and m")
    else:
        unit_of = {k: units for k in present}
    return {k: ([j for j, c in enumerate(kinds) if c == k], unit_of[k]) for k in present}


def load(path):
    """Everything the figures draw, checked; BadFile (one line) when the file is not usable."""
    return load_hdf5(path, load_open, "not an HDF5 file", "an rnsim file")


def load_open(f):
    fmt = text(f.attrs["format"]) if "format" in f.attrs else None
    if fmt != FORMAT:
        raise BadFile("not an rnsim plan or simulation: root attribute format is "
                      + ("missing" if fmt is None else f"'{fmt}'") + f", expected '{FORMAT}'")
    version = f.attrs.get("format_version")
    if version is None or np.ndim(version) != 0 or np.asarray(version).dtype.kind not in "iu" \
            or int(version) != 1:
        raise BadFile(f"root attribute format_version is {version!r}, expected the integer 1")
    content = text(f.attrs["content"]) if "content" in f.attrs else "plan"
    if content not in ("plan", "simulation"):
        raise BadFile(f"root attribute content is '{content}': not an rnsim plan or simulation")
    r = Reader(f)
    run = {"content": content, "stop_reason": text(f.attrs.get("stop_reason", "not recorded"))}
    run["time"] = r.numbers("/trajectory/time", (None,))
    if run["time"] is None:
        raise BadFile("/trajectory/time: missing")
    t = len(run["time"])
    if t == 0:
        raise BadFile("/trajectory/time: no samples, nothing to plot")
    run["time_units"] = r.units("/trajectory/time")
    ends = r.numbers("/segments/end_time", (None,))
    run["segment_ends"] = [] if ends is None else list(ends[:-1])

    names = r.strings("/model/joint_names")
    model_kinds = r.strings("/model/joint_units", None if names is None else len(names))
    if model_kinds is not None and any(k not in KINDS for k in model_kinds):
        raise BadFile("/model/joint_units: values must be rad or m")
    run["joint_names"] = names
    data = {}
    for key in PER_JOINT:
        path = "/trajectory/" + key
        if r.dataset(path) is None:
            continue
        if names is None:
            raise BadFile(f"{path}: present, but /model/joint_names (its columns) is missing")
        data[key] = (r.numbers(path, (t, len(names))), joint_columns(r, path, model_kinds))
    for key, shape in [(k, (t, 3)) for k in VECTORS] + [(k, (t,)) for k in SCALARS]:
        values = r.numbers("/trajectory/" + key, shape)
        if values is not None:
            data[key] = (values, r.units("/trajectory/" + key))
    ee_names = r.strings("/model/end_effector_names")
    ee = r.numbers("/trajectory/end_effector_position",
                   (t, None if ee_names is None else len(ee_names), 3))
    if ee is not None and ee.shape[1] > 0:
        if ee_names is None:
            ee_names = [f"end effector {e}" for e in range(ee.shape[1])]
        base = r.numbers("/trajectory/base_position", (t, 3))
        data["end_effector_position"] = (ee, r.units("/trajectory/end_effector_position"),
                                         ee_names, base)
    run["data"] = data
    run["absent"] = {k: "/trajectory/" + k for k in [*TITLES, "end_effector_position"]
                     if k not in data}
    if ee is not None and ee.shape[1] == 0:
        run["absent"]["end_effector_position"] = "end effectors (/model/end_effector_names: none)"
    return run


# ----------------------------------------------------------------------------------------------
# figures


def time_axis(ax, run):
    for end in run["segment_ends"]:
        ax.axvline(end, color="0.5", lw=0.7, ls=":")
    ax.set_xlabel(f"time ({run['time_units']})")
    ax.grid(True, alpha=0.3)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 4))


def per_joint_panels(run, key):
    """One panel per joint unit; returns (draw function, panel count, note for stdout)."""
    values, columns = run["data"][key]
    names = run["joint_names"]

    def draw(axes):
        for ax, (kind, (cols, unit)) in zip(axes, columns.items()):
            for i, j in enumerate(cols):  # 10 colours, then the next line style
                ax.plot(run["time"], values[:, j], lw=1.1, label=names[j],
                        ls=("-", "--", ":", "-.")[i // 10 % 4])
            what = {"rad": "revolute and continuous joints", "m": "prismatic joints"}.get(kind,
                                                                                      "joints")
            title, quantity = TITLES[key]
            if key == "joint_torque":  # torques of revolute joints, forces of prismatic ones
                title = quantity = {"rad": "joint torque", "m": "joint force"}.get(kind, title)
            ax.set_title(f"{title}, {what}", fontsize=10)
            ax.set_ylabel(f"{quantity} ({unit})")
            ax.legend(fontsize=7, ncol=1 + len(cols) // 10, loc="center left",
                      bbox_to_anchor=(1.01, 0.5), frameon=False)
            time_axis(ax, run)

    note = "; ".join(f"{unit}: {len(cols)} joint{'s' if len(cols) != 1 else ''}"
                     for cols, unit in columns.values())
    return draw, len(columns), note


def series_panel(run, key):
    values, unit = run["data"][key]

    def draw(axes):
        ax = axes[0]
        if values.ndim == 1:
            ax.plot(run["time"], values, color="tab:blue", lw=1.2)
        else:
            for c, axis in enumerate(AXES):
                ax.plot(run["time"], values[:, c], lw=1.1, label=axis)
            ax.plot(run["time"], np.linalg.norm(values, axis=1), "k--", lw=1, label="norm")
            ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)
        ax.set_title(TITLES[key][0], fontsize=10)
        ax.set_ylabel(f"{TITLES[key][1]} ({unit})")
        time_axis(ax, run)

    return draw, 1, unit


def path_panels(run, key):
    ee, unit, names, base = run["data"][key]
    planes = [(0, 1), (0, 2), (1, 2)]

    def draw(axes):
        for ax, (a, b) in zip(axes, planes):
            if base is not None:
                ax.plot(base[:, a], base[:, b], color="0.4", lw=2, label="base origin")
            for e, name in enumerate(names):
                line, = ax.plot(ee[:, e, a], ee[:, e, b], lw=1.4, label=name)
                ax.plot(ee[0, e, a], ee[0, e, b], "o", color=line.get_color(), ms=5)
                ax.plot(ee[-1, e, a], ee[-1, e, b], "s", color=line.get_color(), ms=7, mfc="none")
            ax.set_xlabel(f"world {AXES[a]} ({unit})")
            ax.set_ylabel(f"world {AXES[b]} ({unit})")
            ax.set_aspect("equal", adjustable="datalim")
            ax.grid(True, alpha=0.3)
        axes[-1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)

    return draw, len(planes), f"{len(names)} end effector{'s' if len(names) != 1 else ''}"


PANELS = {key: per_joint_panels for key in PER_JOINT}
PANELS.update({key: series_panel for key in VECTORS + SCALARS})
PANELS["end_effector_position"] = path_panels


def render(run, name, keys, source):
    """The figure of the datasets of keys that the run holds (at least one), and its note."""
    parts = [PANELS[k](run, k) for k in keys if k in run["data"]]
    count = sum(n for _, n, _ in parts)
    side_by_side = name == "end_effector_paths.png"
    rows, cols = (1, count) if side_by_side else (count, 1)
    size = (5.2 * cols, 3.4 * rows + 0.6) if side_by_side else (10, 3.2 * rows + 0.6)
    fig, axes = plt.subplots(rows, cols, figsize=size, squeeze=False)
    axes, at = list(axes.flat), 0
    for draw, n, _ in parts:
        draw(axes[at:at + n])
        at += n
    fig.suptitle(f"{os.path.basename(source)}: {run['content']}, stop_reason "
                 f"{run['stop_reason']}", fontsize=10)
    fig.tight_layout()
    return fig, "; ".join(note for _, _, note in parts)


class DrawError(Exception):
    """A figure could not be drawn or written: one line, exit status 2, no figure left."""


def write_figures(run, source, out):
    """Draws every figure the run has data for, each under a temporary name in out, and renames
    them all once all are complete (os.replace); returns the lines for stdout. On DrawError no
    figure and no temporary file is left (and out is removed if this call made it)."""
    made = not os.path.isdir(out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as err:
        raise DrawError(f"cannot create the output folder {out}: {err.strerror}") from None
    done, lines = [], []
    try:
        for name, keys, _ in FIGURES:
            missing = ", ".join(run["absent"][k] for k in keys if k not in run["data"])
            if not any(k in run["data"] for k in keys):
                lines.append(f"skipped {name}: the {run['content']} file holds no {missing}")
                continue
            path = os.path.join(out, name)
            tmp = os.path.join(out, f".{name}.part-{os.getpid()}")
            done.append((tmp, path))
            try:
                fig, note = render(run, name, keys, source)
                try:
                    fig.savefig(tmp, dpi=DPI, format="png")
                finally:
                    plt.close(fig)
            except OSError as err:
                raise DrawError(f"cannot write {tmp}: {one_line(err)}") from None
            except Exception as err:  # noqa: BLE001 (values matplotlib cannot draw): one line
                raise DrawError(f"cannot draw {name}: {type(err).__name__}: {one_line(err)}") \
                    from None
            left_out = f"; left out, not in the file: {missing}" if missing else ""
            lines.append(f"wrote {path} ({note}{left_out})")
        for tmp, path in done:
            os.replace(tmp, path)
        done = []
    finally:
        for tmp, _ in done:
            if os.path.exists(tmp):
                os.unlink(tmp)
        if done and made and not os.listdir(out):
            os.rmdir(out)
    return lines


# ----------------------------------------------------------------------------------------------


def summary(path, run):
    lines = []
    names = run["joint_names"] or []
    lines.append(f"{path}: {run['content']} file, stop_reason {run['stop_reason']}, "
                 f"{len(run['time'])} samples, {len(names)} joints")
    for key, what in (("attitude_deviation", "max base attitude deviation"),
                      ("base_displacement", "max base displacement")):
        if key in run["data"]:
            values, unit = run["data"][key]
            lines.append(f"{what}: {float(np.max(values))!r} {unit} (/trajectory/{key})")
    return lines


def parse_args(argv):
    figures = "\n".join(
        textwrap.fill(f"{name:<24}{desc} [/trajectory/{', '.join(keys)}]", 96,
                      initial_indent="  ", subsequent_indent=" " * 26)
        for name, keys, desc in FIGURES)
    parser = Parser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.strip(),
        epilog=f"figures (PNG, in the output folder):\n{figures}\n\n"
               "A figure whose datasets the file does not hold is skipped, with one line on "
               "stdout (a plan has\nno joint_torque or tracking_error). Each PNG is written "
               "under a temporary name and renamed\nonce all are drawn. Exit status 2, one "
               "line on stderr and nothing written, when FILE is\nmissing, not HDF5, not an "
               "rnsim plan or simulation, or holds a dataset of the wrong shape or\nkind.")
    parser.add_argument("file", metavar="FILE.h5", help="a file written by rnsim plan or simulate")
    parser.add_argument("--out", metavar="DIR",
                        help="output folder (created if needed); default: next to FILE, named "
                             "after it (plan.h5 -> plan_plots/)")
    return parser.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    source = args.file
    try:
        run = load(source)
    except BadFile as err:
        sys.stderr.write(f"{PROG}: {source}: {err}\n")
        return 2
    out = args.out or os.path.splitext(source)[0] + "_plots"
    if os.path.exists(out) and not os.path.isdir(out):
        sys.stderr.write(f"{PROG}: {source}: output {out} exists and is not a folder\n")
        return 2
    try:
        lines = write_figures(run, source, out)
    except DrawError as err:
        sys.stderr.write(f"{PROG}: {source}: {err}\n")
        return 2
    print("\n".join(summary(source, run) + lines))
    return 0


if __name__ == "__main__":
    run_main(main)  # SIGTERM / SIGHUP end the run through the cleanup of write_figures
