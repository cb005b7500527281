#!/usr/bin/python3
"""Figures and a summary of an `rnsim sweep` results file (format rnsim.sweep).

Reads RESULTS.h5 by its layout (docs/sweeps.md, The results file): the root attributes and the
/cases table, one dataset per column, each with a `units` attribute. The columns that are not
the fixed result columns (case, exit_code, goal_reached, stop_reason, error, goal_error,
segments, max_*, rhs_evaluations, wall_seconds, worker) are the varied keys, as far as the
`vary` block of the sweep file's text (/sweep) names them; the others (simulation columns
`sim_*`, any further result column) are drawn as distributions. Writes PNG figures and
summary.md (the headline numbers) to --out DIR, each under a temporary name, renamed once all
are complete, then prints one line per file written or figure skipped.
"""

import argparse
import math
import os
import re
import sys
import textwrap

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from rnsim_h5script import BadFile, load_hdf5, one_line, parser_class, run_main  # noqa: E402
from rnsim_h5script import text as hdf5_text  # noqa: E402

np.seterr(all="ignore")

PROG = "sweep_report.py"
FORMAT = "rnsim.sweep"
DPI = 130
MAX_CATEGORIES = 12     # a non-random varied key with at most this many values: a bar per value
MAX_BARS = 30           # a string column with more values: the most frequent ones
MAX_GROUPS_TABLE = 48   # combinations of categorical keys shown in the per-group table
MAX_GROUPS_PLOT = 6     # ... and drawn as separate lines in the distributions

# the columns every rnsim.sweep file has (docs/sweeps.md); all must be present
FIXED = ("case", "exit_code", "goal_reached", "stop_reason", "error", "goal_error", "segments",
         "max_attitude_deviation", "max_base_displacement", "max_angular_momentum",
         "rhs_evaluations", "wall_seconds", "worker")
TEXT_COLUMNS = ("stop_reason", "error")
# result columns drawn as distributions on a log x axis: (column, title)
DISTRIBUTIONS = [
    ("goal_error", "goal error at the end of the plan"),
    ("max_attitude_deviation", "max base attitude deviation"),
    ("max_base_displacement", "max base displacement"),
    ("max_angular_momentum", "max angular momentum about the system CoM"),
    ("wall_seconds", "cost per case: wall time"),
    ("rhs_evaluations", "cost per case: right-hand-side evaluations"),
]
# the medians and 95th percentiles of summary.md, in this order (then the extra columns)
HEADLINE = ["goal_error", "max_attitude_deviation", "max_base_displacement",
            "max_angular_momentum", "segments", "wall_seconds", "rhs_evaluations"]

FIGURE_HELP = [
    ("success_rate_vs_KEY.png", "per varied key: the share of cases that reached the goal, a bar "
     "per value (strings, lists, few values) or per bin (random samples and many values; a list "
     "of random samples: one panel per component), with 95 % Wilson intervals and the count of "
     "cases under each bar"),
    ("success_rate_vs_goal_distance.png", "when q0 and qf are both columns: success against "
     "the initial goal distance max|qf - q0|"),
    ("segments.png", "histogram of the segments each case needed, goal reached or not"),
    ("goal_error.png, max_attitude_deviation.png, max_base_displacement.png, "
     "max_angular_momentum.png", "distributions on a log x axis (log-spaced bins; zero values "
     "counted and noted), one line per combination of the categorical varied keys when there "
     "are at most 6, with the median and the 95th percentile"),
    ("wall_seconds.png, rhs_evaluations.png", "the cost per case, the same way"),
    ("COLUMN.png", "every further numeric column (sim_* simulation columns): its distribution, "
     "on a log x axis when it has no negative values"),
    ("summary.md", "cases, cases done, complete flag, success rate overall, per value of each "
     "categorical varied key and per combination, stop reasons, medians and 95th percentiles, "
     "cost and cases per second"),
]


class WriteError(Exception):
    """A figure or summary.md could not be drawn or written: one line, exit status 1."""


class FolderError(Exception):
    """--out cannot be created (a bad argument): one line, exit status 2."""


Parser = parser_class(PROG)


def text(value):
    """An HDF5 string as str (invalid UTF-8 replaced: a label, not a key)."""
    return hdf5_text(value, errors="replace")


# ----------------------------------------------------------------------------------------------
# reading


class Column:
    """One column of /cases: name, values (numpy, sorted by case), units, kind, role."""

    def __init__(self, name, values, units):
        self.name, self.values, self.units = name, values, units
        if values.dtype.kind in "OUS":
            self.kind = "text"
        elif values.ndim == 2:
            self.kind = "list"
        else:
            self.kind = "number"
        self.role = "fixed" if name in FIXED else "extra"
        self.random = False
        self.spec = ""

    def distinct(self):
        """The distinct values in order of first appearance (by case): strings, floats or tuples."""
        seen, order = set(), []
        for v in self.values:
            key = tuple(v.tolist()) if self.kind == "list" else (
                v if self.kind == "text" else v.item())
            if key not in seen:
                seen.add(key)
                order.append(key)
        if self.kind != "text":
            order.sort()
        return order

    def keys(self):
        """The value of each row as the hashable key distinct() uses."""
        if self.kind == "list":
            return [tuple(r.tolist()) for r in self.values]
        if self.kind == "text":
            return list(self.values)
        return [v.item() for v in self.values]


def vary_block(sweep_text):
    """The axes of the sweep file's block-style `vary` mapping as {key: its value text};
    {} when the file has no vary block; None when it has one this reader cannot follow (flow
    style): then every column that is not a result column counts as varied."""
    axes, inside, indent, current = {}, False, None, None
    for raw in sweep_text.splitlines():
        line = re.sub(r"(^|\s)#.*$", "", raw).rstrip()
        if not line.strip():
            continue
        ind = len(line) - len(line.lstrip())
        if ind == 0:
            if inside:
                break
            m = re.match(r"vary\s*:\s*(.*)$", line)
            if m:
                if m.group(1):
                    return None
                inside = True
            continue
        if not inside:
            continue
        if indent is None:
            indent = ind
        m = re.match(r"\s*([^\s:'\"][^:]*?|'[^']*'|\"[^\"]*\")\s*:(\s.*|)$", line)
        if ind == indent and m:
            current = m.group(1).strip("'\"").replace("-", "_")
            axes[current] = m.group(2).strip()
        elif current is not None:
            axes[current] += " " + line.strip()
    return axes if inside else {}


def load(path):
    """The sweep's attributes and columns, checked; BadFile (one line) when not usable."""
    return load_hdf5(path, load_open, "not an HDF5 file, so not an rnsim sweep results file",
                     "an rnsim sweep file")


def attribute_int(f, name):
    v = f.attrs.get(name)
    if v is None or np.ndim(v) != 0 or np.asarray(v).dtype.kind not in "iub":
        raise BadFile(f"root attribute {name} is {'missing' if v is None else repr(v)}, "
                      "expected an integer")
    return int(v)


def load_open(f):
    fmt = text(f.attrs["format"]) if "format" in f.attrs else None
    if fmt != FORMAT:
        raise BadFile("not an rnsim sweep results file: root attribute format is "
                      + ("missing" if fmt is None else f"'{fmt}'") + f", expected '{FORMAT}'")
    s = {"format_version": attribute_int(f, "format_version"),
         "cases": attribute_int(f, "cases"), "cases_done": attribute_int(f, "cases_done"),
         "complete": bool(attribute_int(f, "complete"))}
    if s["format_version"] < 1:
        raise BadFile(f"root attribute format_version is {s['format_version']}, expected >= 1")
    for name in ("software", "git_revision", "sweep_file"):
        s[name] = text(f.attrs[name]) if name in f.attrs else "not recorded"
    for name in ("wall_seconds", "cases_per_second"):  # not written today; used when present
        v = f.attrs.get(name)
        s[name] = float(v) if v is not None and np.ndim(v) == 0 else None
    sweep = f.get("sweep")
    s["sweep_text"] = text(sweep[()]) if isinstance(sweep, h5py.Dataset) else ""
    # the joints' names and position units (rad, m) for the per-joint columns; [] when the file
    # has no /model (files written before it was added) or they disagree in length
    s["joints"] = []
    model = f.get("model")
    if isinstance(model, h5py.Group):
        names, units = model.get("joint_names"), model.get("joint_units")
        if isinstance(names, h5py.Dataset) and isinstance(units, h5py.Dataset) \
                and names.ndim == 1 and names.shape == units.shape:
            s["joints"] = list(zip((text(v) for v in names[()]), (text(v) for v in units[()])))
    g = f.get("cases")
    if not isinstance(g, h5py.Group):
        raise BadFile("/cases: missing or not a group")
    n = s["cases_done"]
    columns = {}
    for name in g:
        ds = g[name]
        where = f"/cases/{name}"
        if not isinstance(ds, h5py.Dataset):
            raise BadFile(f"{where}: is a group, not a dataset")
        if ds.ndim not in (1, 2) or ds.shape[0] != n:
            raise BadFile(f"{where}: shape {ds.shape}, expected ({n},) or ({n}, N) "
                          f"(cases_done = {n})")
        units = text(ds.attrs["units"]) if "units" in ds.attrs else "no units given"
        if h5py.check_string_dtype(ds.dtype) is not None:
            if ds.ndim != 1:
                raise BadFile(f"{where}: a string column of shape {ds.shape}, expected ({n},)")
            values = np.array([text(v) for v in ds[()]], dtype=object)
        elif ds.dtype.kind in "fiub":
            values = np.asarray(ds[()])
            if values.dtype.kind == "b":
                values = values.astype(np.int64)
        else:
            raise BadFile(f"{where}: holds {ds.dtype}, neither numbers nor strings")
        columns[name] = Column(name, values, units)
    for name in FIXED:
        if name not in columns:
            raise BadFile(f"/cases/{name}: missing")
        want = "text" if name in TEXT_COLUMNS else "number"
        if columns[name].kind != want:
            raise BadFile(f"/cases/{name}: expected {'strings' if want == 'text' else 'numbers'}"
                          f", found {columns[name].values.dtype} {columns[name].values.shape}")
    order = np.argsort(columns["case"].values, kind="stable")
    for c in columns.values():
        c.values = c.values[order]

    axes = vary_block(s["sweep_text"])
    s["vary_parsed"] = axes is not None
    for c in columns.values():
        if c.role == "fixed" or c.name.startswith("sim_"):
            continue
        if axes is None or c.name.replace("-", "_") in axes:
            c.role = "varied"
            c.spec = "" if axes is None else axes[c.name.replace("-", "_")]
            c.random = "uniform" in c.spec if axes is not None else \
                (c.kind != "text" and len(c.distinct()) > MAX_CATEGORIES)
    s["columns"] = columns
    return s


# ----------------------------------------------------------------------------------------------
# numbers


def wilson(k, n, z=1.959963984540054):
    """The 95 % Wilson score interval of k successes in n trials, as fractions."""
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    d = 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))


def rate_text(k, n):
    return f"{100.0 * k / n:.1f} %" if n else "n/a"


def num(x):
    """A number for a table: 4 significant digits, integers as integers."""
    if x is None:
        return "n/a"
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == int(x) and abs(x) < 1e9:
        return str(int(x))
    return f"{x:.4g}"


def value_text(v, limit=None):
    """A value of a varied key as text: strings as they are, numbers %g, lists [a, b, ...]."""
    if isinstance(v, tuple):
        s = "[" + ", ".join(f"{x:g}" for x in v) + "]"
    elif isinstance(v, float):
        s = f"{v:g}"
    else:
        s = str(v)
    if limit and len(s) > limit:
        s = s[:limit - 3] + "..."
    return s


def unit_text(c):
    """The unit for an axis label, or "" for dimensionless columns and strings."""
    return "" if c.units in ("1", "none", "", "no units given") else c.units


def label(c, what=None):
    u = unit_text(c)
    what = what or c.name
    return f"{what} ({u})" if u else what


def component_label(s, c, j):
    """Component j of a list column: for a per-joint column (one value per joint, units rad|m)
    the joint's name and unit, "q0: a_j1 (rad)", else "NAME[j] (units)"."""
    joints = s.get("joints") or []
    if c.units == "rad|m" and c.values.shape[1] == len(joints):
        name, unit = joints[j]
        return f"{c.name}: {name} ({unit})"
    return label(c, f"{c.name}[{j}]")


def categorical(c):
    """Whether a varied key gets a bar (and a summary row) per value."""
    if c.kind == "text":
        return True
    return not c.random and len(c.distinct()) <= MAX_CATEGORIES


def groups(s):
    """The categorical varied keys and the rows of each combination of their values:
    (keys, [(values tuple, row mask)]), combinations in the order of their values."""
    cats = [c for c in s["columns"].values() if c.role == "varied" and categorical(c)]
    if not cats:
        return [], []
    keys = list(zip(*[c.keys() for c in cats]))
    rank = [{v: i for i, v in enumerate(c.distinct())} for c in cats]
    combos = sorted(set(keys), key=lambda t: [r[v] for r, v in zip(rank, t)])
    index = {t: i for i, t in enumerate(combos)}
    which = np.array([index[t] for t in keys])
    return cats, [(t, which == i) for i, t in enumerate(combos)]


def stats(values):
    """median, 95th percentile, max, zero count, non-finite count of a numeric column."""
    v = np.asarray(values, dtype=float)
    finite = v[np.isfinite(v)]
    if finite.size == 0:
        return None, None, None, int(np.sum(v == 0)), int(v.size)
    return (float(np.median(finite)), float(np.percentile(finite, 95)), float(np.max(finite)),
            int(np.sum(finite == 0)), int(v.size - finite.size))


# ----------------------------------------------------------------------------------------------
# figures


def title(fig, s, what):
    state = "" if s["complete"] else \
        f", snapshot: {s['cases_done']} of {s['cases']} cases done"
    fig.suptitle(f"{what}\n{os.path.basename(s['path'])}: {s['cases_done']} cases{state}",
                 fontsize=10)


def rate_bars(ax, labels, ks, ns, xs=None, widths=None):
    """Bars of success rates (%), 95 % Wilson intervals, the count of cases under each bar."""
    xs = np.arange(len(labels)) if xs is None else np.asarray(xs)
    rates = np.array([100.0 * k / n if n else 0.0 for k, n in zip(ks, ns)])
    lo = np.array([100 * wilson(k, n)[0] for k, n in zip(ks, ns)])
    hi = np.array([100 * wilson(k, n)[1] for k, n in zip(ks, ns)])
    empty = np.array([n == 0 for n in ns])
    ax.bar(xs[~empty], rates[~empty], width=0.7 if widths is None else np.asarray(widths)[~empty],
           color="tab:blue", alpha=0.8, edgecolor="k", lw=0.5)
    below, above = np.clip(rates - lo, 0, None), np.clip(hi - rates, 0, None)  # rounding
    ax.errorbar(xs[~empty], rates[~empty], yerr=[below[~empty], above[~empty]],
                fmt="none", ecolor="k", elinewidth=0.8, capsize=3)
    for x, k, n in zip(xs, ks, ns):
        if n:
            ax.annotate(f"{k}/{n}", (x, 0), xytext=(0, 3), textcoords="offset points",
                        ha="center", va="bottom", fontsize=7, rotation=90 if len(xs) > 12 else 0)
    if sum(ks) == 0 and sum(ns):
        ax.text(0.5, 0.6, "no case reached the goal", transform=ax.transAxes, ha="center",
                fontsize=9, color="0.3")
    ax.set_ylim(0, 105)
    ax.set_ylabel("success rate, goal reached (%)")
    ax.grid(True, axis="y", alpha=0.3)
    if widths is None:
        ax.set_xticks(xs)
        ax.set_xticklabels(labels, rotation=30 if max(map(len, labels), default=0) > 8 else 0,
                           ha="right" if max(map(len, labels), default=0) > 8 else "center",
                           fontsize=8)


def bins_for(x):
    """Bin edges for a numeric parameter: log-spaced when positive over more than 2 decades."""
    x = x[np.isfinite(x)]
    count = int(np.clip(round(math.sqrt(x.size) / 1.5), 3, 12))
    lo, hi = float(np.min(x)), float(np.max(x))
    if lo == hi:
        return np.array([lo - 0.5, hi + 0.5]) if lo == 0 else np.array([lo * 0.9, hi * 1.1]), False
    if lo > 0 and hi / lo > 100:
        return np.geomspace(lo, hi, count + 1), True
    return np.linspace(lo, hi, count + 1), False


def binned_rates(ax, x, reached, xlabel):
    edges, logx = bins_for(x)
    which = np.clip(np.searchsorted(edges, x, side="right") - 1, 0, len(edges) - 2)
    ks = [int(np.sum(reached[which == b])) for b in range(len(edges) - 1)]
    ns = [int(np.sum(which == b)) for b in range(len(edges) - 1)]
    if logx:
        ax.set_xscale("log")
        centres = np.sqrt(edges[:-1] * edges[1:])
    else:
        centres = 0.5 * (edges[:-1] + edges[1:])
    rate_bars(ax, None, ks, ns, xs=centres, widths=np.diff(edges) * 0.9)
    ax.set_xlabel(xlabel)


def success_figure(s, c):
    reached = s["columns"]["goal_reached"].values != 0
    if categorical(c):
        values = c.distinct()
        keys = c.keys()
        counts = {v: [0, 0] for v in values}
        for key, r in zip(keys, reached):
            counts[key][0] += int(r)
            counts[key][1] += 1
        note = ""
        if len(values) > MAX_BARS:
            values = sorted(values, key=lambda v: -counts[v][1])[:MAX_BARS]
            note = f" (the {MAX_BARS} most frequent of {len(counts)} values)"
        fig, ax = plt.subplots(figsize=(max(5.0, 0.55 * len(values) + 2.5), 4.2))
        rate_bars(ax, [value_text(v, 28) for v in values], [counts[v][0] for v in values],
                  [counts[v][1] for v in values])
        ax.set_xlabel(label(c) + note)
        title(fig, s, f"success rate against {c.name}")
        return fig, f"{len(values)} values{note}"
    if c.kind == "number":
        fig, ax = plt.subplots(figsize=(7, 4.2))
        binned_rates(ax, c.values.astype(float), reached, label(c))
        title(fig, s, f"success rate against {c.name}" + (", random samples" if c.random else ""))
        return fig, "binned"
    width = c.values.shape[1]
    cols = min(4, width)
    rows = math.ceil(width / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.3 * cols, 2.6 * rows + 0.8), squeeze=False,
                             sharey=True)
    for j, ax in enumerate(axes.flat):
        if j >= width:
            ax.set_visible(False)
            continue
        binned_rates(ax, c.values[:, j].astype(float), reached, component_label(s, c, j))
        if j % cols:
            ax.set_ylabel("")
        ax.tick_params(labelsize=7)
        ax.xaxis.label.set_size(8)
        ax.yaxis.label.set_size(8)
    title(fig, s, f"success rate against each component of {c.name}"
          + (", random samples" if c.random else ""))
    return fig, f"{width} components, binned"


def goal_distance_figure(s):
    cols = s["columns"]
    q0, qf = cols["q0"], cols["qf"]
    reached = cols["goal_reached"].values != 0
    d = np.max(np.abs(qf.values.astype(float) - q0.values.astype(float)), axis=1)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    u = unit_text(q0)
    binned_rates(ax, d, reached, "initial goal distance max|qf - q0|" + (f" ({u})" if u else ""))
    title(fig, s, "success rate against the initial goal distance")
    return fig, "binned"


def segments_figure(s):
    cols = s["columns"]
    seg = cols["segments"].values.astype(np.int64)
    reached = cols["goal_reached"].values != 0
    xs = np.arange(int(seg.min()), int(seg.max()) + 1)
    yes = np.array([np.sum((seg == x) & reached) for x in xs])
    no = np.array([np.sum((seg == x) & ~reached) for x in xs])
    fig, ax = plt.subplots(figsize=(max(5.0, 0.3 * len(xs) + 3), 4.2))
    ax.bar(xs, yes, color="tab:green", edgecolor="k", lw=0.5, label="goal reached")
    ax.bar(xs, no, bottom=yes, color="tab:red", alpha=0.75, edgecolor="k", lw=0.5,
           label="not reached")
    ax.set_xlabel(label(cols["segments"], "segments needed per case"))
    ax.set_ylabel("cases")
    if len(xs) <= 30:
        ax.set_xticks(xs)
    ax.legend(fontsize=8, frameon=False)
    ax.grid(True, axis="y", alpha=0.3)
    title(fig, s, "segments per case")
    return fig, f"{xs[0]} to {xs[-1]} segments"


def distribution_figure(s, c, what, grouping):
    """A histogram of c: log x and log-spaced bins over the positive values when none is
    negative (zero values counted in a note), else linear; one step line per group."""
    v = c.values.astype(float)
    finite = np.isfinite(v)
    notes = []
    if np.any(~finite):
        notes.append(f"{int(np.sum(~finite))} not finite (not drawn)")
    logx = not np.any(v[finite] < 0)
    shown = finite & (v > 0) if logx else finite
    zeros = int(np.sum(finite & (v == 0)))
    if logx and zeros:
        notes.append(f"{zeros} of {v.size} values are 0 (not on the log axis)")
    fig, ax = plt.subplots(figsize=(9.5 if grouping else 8, 4.2))
    x = v[shown]
    if x.size:
        lo, hi = float(np.min(x)), float(np.max(x))
        count = int(np.clip(round(2 * math.sqrt(x.size)), 8, 50))
        if logx:
            lo, hi = (lo / 1.5, hi * 1.5) if lo == hi else (lo, hi)
            edges = np.geomspace(lo, hi, count + 1)
            ax.set_xscale("log")
        else:
            lo, hi = (lo - 0.5, hi + 0.5) if lo == hi else (lo, hi)
            edges = np.linspace(lo, hi, count + 1)
        ax.hist(x, bins=edges, color="0.75", edgecolor="0.45", lw=0.5, label=f"all ({x.size})")
        if grouping:
            cats, combos = grouping
            for t, mask in combos:
                name = ", ".join(f"{k.name}={value_text(val, 16)}" for k, val in zip(cats, t))
                ax.hist(v[shown & mask], bins=edges, histtype="step", lw=1.4,
                        label=f"{name} ({int(np.sum(shown & mask))})")
        med, p95 = np.median(v[finite]), np.percentile(v[finite], 95)
        for q, ls, name in ((med, "--", "median"), (p95, ":", "95th percentile")):
            if not logx or q > 0:
                ax.axvline(q, color="k", ls=ls, lw=1, label=f"{name} {num(q)}")
        ax.legend(fontsize=7, frameon=False, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    else:
        notes.append("no value to draw")
    if notes:
        ax.text(0.02, 0.97, "\n".join(notes), transform=ax.transAxes, va="top", fontsize=8,
                bbox=dict(boxstyle="round", fc="w", ec="0.6"))
    ax.set_xlabel(label(c) + (", log scale" if logx and x.size else ""))
    ax.set_ylabel("cases")
    ax.grid(True, alpha=0.3)
    title(fig, s, what)
    return fig, "; ".join(["log x" if logx else "linear x"] + notes)


def figures(s):
    """(file name, function returning (figure, note)) for every figure the file has data for,
    and the lines for the figures skipped."""
    cols = s["columns"]
    plan, skipped = [], []
    if s["cases_done"] == 0:
        return [], ["skipped every figure: the file holds no case yet"]
    varied = [c for c in cols.values() if c.role == "varied"]
    if not varied:
        skipped.append("skipped success_rate_vs_*.png: the sweep has no varied keys")
    for c in varied:
        plan.append((f"success_rate_vs_{safe(c.name)}.png", lambda c=c: success_figure(s, c)))
    if "q0" in cols and "qf" in cols and cols["q0"].kind == cols["qf"].kind == "list" and \
            cols["q0"].values.shape == cols["qf"].values.shape and \
            "varied" in (cols["q0"].role, cols["qf"].role):
        plan.append(("success_rate_vs_goal_distance.png", lambda: goal_distance_figure(s)))
    plan.append(("segments.png", lambda: segments_figure(s)))
    cats, combos = groups(s)
    grouping = (cats, combos) if cats and 1 < len(combos) <= MAX_GROUPS_PLOT else None
    for name, what in DISTRIBUTIONS:
        plan.append((f"{name}.png",
                     lambda c=cols[name], w=what: distribution_figure(s, c, w, grouping)))
    for c in extra_numbers(s):
        plan.append((f"{safe(c.name)}.png",
                     lambda c=c: distribution_figure(s, c, f"distribution of {c.name}",
                                                     grouping)))
    for c in cols.values():
        if c.role == "extra" and c not in extra_numbers(s):
            skipped.append(f"skipped a figure of /cases/{c.name}: "
                           + ("strings (counted in summary.md)" if c.kind == "text"
                              else "a column of lists"))
    return plan, skipped


def extra_numbers(s):
    return [c for c in s["columns"].values() if c.role == "extra" and c.kind == "number"]


def safe(name):
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


# ----------------------------------------------------------------------------------------------
# summary.md


def table(header, rows):
    def row(cells):
        return "| " + " | ".join(str(x).replace("|", "\\|") for x in cells) + " |"
    return [row(header), "|" + "---|" * len(header)] + [row(r) for r in rows]


def summary_md(s, written):
    cols = s["columns"]
    n = s["cases_done"]
    reached = cols["goal_reached"].values != 0
    k = int(np.sum(reached))
    lines = [f"# Sweep report: {os.path.basename(s['path'])}", ""]
    lines.append(f"Written by scripts/sweep_report.py from `{s['path']}` (format {FORMAT} "
                 f"version {s['format_version']}, {s['software']}, git revision "
                 f"{s['git_revision']}, sweep file `{s['sweep_file']}`).")
    lines.append("")
    if not s["complete"]:
        lines.append(f"**Snapshot, not the final file:** root attribute complete = false; "
                     f"{n} of {s['cases']} cases done. The sweep is still running or was "
                     "stopped (the same `rnsim sweep` command resumes it); every number below "
                     "covers the finished cases only.")
        lines.append("")
    varied = [c for c in cols.values() if c.role == "varied"]

    def describe(c):
        d = len(c.distinct())
        shape = f", lists of {c.values.shape[1]}" if c.kind == "list" else ""
        how = "random samples" if c.random else ("strings" if c.kind == "text" else "values")
        return f"{c.name} ({d} {how}{shape})"

    head = [("cases (of the sweep)", s["cases"]), ("cases done (rows in this file)", n),
            ("complete", "true" if s["complete"] else "false (snapshot)"),
            ("goal reached", f"{k} of {n} ({rate_text(k, n)})"),
            ("varied keys", ", ".join(describe(c) for c in varied) if varied else "none")]
    wall = cols["wall_seconds"].values.astype(float)
    workers = len(set(cols["worker"].values.tolist()))
    if s["cases_per_second"] is not None:
        head.append(("cases/s", num(s["cases_per_second"]) + " (root attribute)"))
    elif s["wall_seconds"] is not None and s["wall_seconds"] > 0:
        head.append(("cases/s", f"{num(n / s['wall_seconds'])} ({n} cases in "
                                f"{num(s['wall_seconds'])} s, root attribute wall_seconds)"))
    elif n and np.sum(wall) > 0:
        per = n / float(np.sum(wall))
        head.append(("cases/s", f"at most {num(per * workers)}: {n} cases in "
                                f"{num(np.sum(wall))} s of case wall time on {workers} "
                                f"worker{'s' if workers != 1 else ''} (the file does not "
                                "record the sweep's elapsed time, which also holds the checks, "
                                "the waits and the file writes; `rnsim sweep` prints "
                                "cases_per_second in its JSON summary)"))
    else:
        head.append(("cases/s", "not derivable (no case done)"))
    lines += table(["", ""], head)
    lines.append("")

    cats, combos = groups(s)
    lines += ["## Success rate (goal_reached)", ""]
    rows = [["(all cases)", "", n, k, rate_text(k, n), interval(k, n)]]
    for c in cats:
        keys = c.keys()
        for v in c.distinct():
            mask = np.array([key == v for key in keys], dtype=bool)
            kk, nn = int(np.sum(reached & mask)), int(np.sum(mask))
            rows.append([c.name, value_text(v), nn, kk, rate_text(kk, nn), interval(kk, nn)])
    lines += table(["parameter", "value", "cases", "goal reached", "success rate",
                    "95 % interval (Wilson)"], rows)
    others = [c.name for c in varied if c not in cats]
    if others:
        lines += ["", "Against " + ", ".join(others) + " (random or many values): see the "
                  "success_rate_vs_*.png figures."]
    lines.append("")

    ge, seg, disp = cols["goal_error"], cols["segments"], cols["max_base_displacement"]
    if cats and len(combos) <= MAX_GROUPS_TABLE and n:
        lines += [f"## Per combination of {', '.join(c.name for c in cats)}", ""]
        rows = []
        for t, mask in combos:
            kk, nn = int(np.sum(reached & mask)), int(np.sum(mask))
            rows.append([value_text(v) for v in t] + [
                nn, kk, rate_text(kk, nn), num(np.median(ge.values[mask])),
                num(np.mean(seg.values[mask])), num(np.median(disp.values[mask]))])
        lines += table([c.name for c in cats] + [
            "cases", "goal reached", "success rate", f"median goal error ({ge.units})",
            "mean segments", f"median max base displacement ({disp.units})"], rows)
        lines.append("")

    lines += ["## Stop reasons", ""]
    reasons = {}
    for r in cols["stop_reason"].values:
        reasons[r] = reasons.get(r, 0) + 1
    lines += table(["stop_reason", "cases", "share"],
                   [[r, m, rate_text(m, n)] for r, m in sorted(reasons.items(),
                                                               key=lambda x: (-x[1], x[0]))])
    codes = {}
    for e in cols["exit_code"].values.tolist():
        codes[e] = codes.get(e, 0) + 1
    if codes:
        lines += ["", "Exit codes (as `rnsim plan` would exit): " + ", ".join(
            f"{e}: {m}" for e, m in sorted(codes.items())) + "."]
    errors = {}
    for e in cols["error"].values:
        if e:
            errors[e] = errors.get(e, 0) + 1
    if errors:
        lines += ["", "Failure messages (`error`), most frequent first:", ""]
        for e, m in sorted(errors.items(), key=lambda x: (-x[1], x[0]))[:10]:
            lines.append(f"* {m} × {e}")
        if len(errors) > 10:
            lines.append(f"* ... and {len(errors) - 10} other messages")
    lines.append("")

    lines += ["## Distributions", ""]
    rows = []
    for name in HEADLINE + [c.name for c in extra_numbers(s)]:
        c = cols[name]
        med, p95, mx, zeros, bad = stats(c.values)
        rows.append([name, c.units, num(med), num(p95), num(mx), zeros]
                    + ([bad] if any(stats(cols[x].values)[4] for x in HEADLINE) else []))
    header = ["quantity", "units", "median", "95th percentile", "max", "zero values"]
    if any(len(r) > len(header) for r in rows):
        header.append("not finite")
        rows = [r + [0] * (len(header) - len(r)) for r in rows]
    lines += table(header, rows)
    for c in s["columns"].values():
        if c.role == "extra" and c.kind == "text":
            values = {}
            for v in c.values:
                values[v] = values.get(v, 0) + 1
            lines += ["", f"`{c.name}`: " + ", ".join(
                f"{v!r}: {m}" for v, m in sorted(values.items(), key=lambda x: -x[1])[:20])]
    lines.append("")
    if written:
        lines += ["## Figures", ""] + [f"* `{w}`" for w in written] + [""]
    return "\n".join(lines)


def interval(k, n):
    if not n:
        return "n/a"
    lo, hi = wilson(k, n)
    return f"{100 * lo:.1f} to {100 * hi:.1f} %"


# ----------------------------------------------------------------------------------------------
# writing


def write_all(s, out):
    """Every figure and summary.md, each under a temporary name in out, renamed once all are
    complete (os.replace); returns the lines for stdout. On WriteError no file of this run and
    no temporary file is left (and out is removed if this call made it)."""
    made = not os.path.isdir(out)
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as err:
        raise FolderError(f"cannot create the output folder {out}: {err.strerror}") from None
    plan, skipped = figures(s)
    done, lines, names = [], [], []
    try:
        for name, make in plan:
            tmp = os.path.join(out, f".{name}.part-{os.getpid()}")
            done.append((tmp, os.path.join(out, name)))
            try:
                fig, note = make()
                try:
                    fig.tight_layout()
                    fig.savefig(tmp, dpi=DPI, format="png")
                finally:
                    plt.close(fig)
            except OSError as err:
                raise WriteError(f"cannot write {tmp}: {one_line(err)}") from None
            except Exception as err:  # noqa: BLE001 (values matplotlib cannot draw): one line
                raise WriteError(f"cannot draw {name}: {type(err).__name__}: {one_line(err)}") \
                    from None
            lines.append(f"wrote {os.path.join(out, name)} ({note})")
            names.append(name)
        tmp = os.path.join(out, f".summary.md.part-{os.getpid()}")
        done.append((tmp, os.path.join(out, "summary.md")))
        try:
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(summary_md(s, names))
        except OSError as err:
            raise WriteError(f"cannot write {tmp}: {one_line(err)}") from None
        lines.append(f"wrote {os.path.join(out, 'summary.md')}")
        for tmp, path in done:
            os.replace(tmp, path)
        done = []
    finally:
        for tmp, _ in done:
            if os.path.exists(tmp):
                os.unlink(tmp)
        if done and made and os.path.isdir(out) and not os.listdir(out):
            os.rmdir(out)
    return skipped + lines


def headline(s):
    """The lines printed before the file list: what the file is and its success rate."""
    cols = s["columns"]
    n, k = s["cases_done"], int(np.sum(cols["goal_reached"].values != 0))
    state = "complete" if s["complete"] else "snapshot (complete = false)"
    out = [f"{s['path']}: rnsim sweep results, {n} of {s['cases']} cases done, {state}",
           f"goal reached: {k} of {n} ({rate_text(k, n)})"]
    if n:
        for name in ("goal_error", "max_attitude_deviation", "max_base_displacement",
                     "wall_seconds"):
            med, p95, _, _, _ = stats(cols[name].values)
            out.append(f"{name}: median {num(med)}, 95th percentile {num(p95)} "
                       f"{cols[name].units}")
    return out


def parse_args(argv):
    figs = "\n".join(textwrap.fill(f"{name}: {desc}", 96, initial_indent="  ",
                                   subsequent_indent="      ") for name, desc in FIGURE_HELP)
    parser = Parser(
        prog=PROG, formatter_class=argparse.RawDescriptionHelpFormatter,
        description=__doc__.strip(),
        epilog=f"files written to DIR:\n{figs}\n\nExit status 2, one line on stderr and "
               "nothing written, when RESULTS.h5 is missing, not HDF5, not an rnsim sweep\n"
               "results file (root attribute format), or lacks a result column, or when DIR cannot be\n"
               "created; 1 when a "
               "figure cannot be drawn\nor written (then no file of this run is left).")
    parser.add_argument("file", metavar="RESULTS.h5", help="a file written by rnsim sweep")
    parser.add_argument("--out", metavar="DIR", required=True,
                        help="output folder, created if missing; files in it are replaced")
    return parser.parse_args(argv)


def main(argv):
    args = parse_args(argv)
    source = args.file
    try:
        s = load(source)
    except BadFile as err:
        sys.stderr.write(f"{PROG}: {source}: {err}\n")
        return 2
    s["path"] = source
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        sys.stderr.write(f"{PROG}: {source}: output {args.out} exists and is not a folder\n")
        return 2
    try:
        lines = write_all(s, args.out)
    except FolderError as err:
        sys.stderr.write(f"{PROG}: {source}: {err}\n")
        return 2
    except WriteError as err:
        sys.stderr.write(f"{PROG}: {source}: {err}\n")
        return 1
    print("\n".join(headline(s) + lines))
    return 0


if __name__ == "__main__":
    run_main(main)  # SIGTERM / SIGHUP end the run through the cleanup of write_all
