"""rnsim: reactionless motion of free-floating multi-arm robots, from Python (docs/python.md).

    import rnsim
    model = rnsim.Model.from_urdf("models/paper_dual6dof.urdf")
    m = model.inspect(q)                                   # H_b, H_bm, H_m, Ht_b, Ht_bm, arms, Jacobians
    p = rnsim.plan(model, q0, qf, tf=10, max_segments=1)   # the options of `rnsim plan`, '-' as '_'
    p.summary, p.time, p.state, p.trajectory               # dict, numpy arrays, the file's /trajectory
    p.save("run.h5")                                       # the HDF5 file `rnsim plan` writes
    s = rnsim.simulate(p, kp=100, kd=20)                   # the options of `rnsim simulate`
    rnsim.load("run.h5")                                   # a plan, simulation or sweep file back

Bad input raises rnsim.InputError (also a ValueError), an integrator that gives up
rnsim.NumericalError, both with the command line's one-line message. What the command line
warns about on stderr is a warnings.warn of category rnsim.RnsimWarning. plan and simulate release
the GIL: a thread pool of plans runs on every core.
"""
import collections.abc as _abc
import operator as _operator
import os
import shutil
import tempfile
import warnings as _warnings

from . import _rnsim
from ._rnsim import Error, InputError, NumericalError, RnsimWarning, version, git_revision

__all__ = ["Model", "Inspection", "Plan", "Simulation", "Sweep", "plan", "simulate", "load", "Error", "InputError",
           "NumericalError", "RnsimWarning", "version", "git_revision"]
__version__ = version

Model = _rnsim.Model


def _warn(model):
    for w in model.warnings:
        _warnings.warn(w, RnsimWarning, stacklevel=3)  # w names the file and line already
    return model


def _from_urdf(path, locked=None):
    """A model from a URDF file or a composition file (.yaml: arm URDFs on a base, docs/models.md);
    locked: {joint: value} joints fixed at load (as `rnsim plan --lock`)."""
    return _warn(Model._from_file(os.fspath(path), dict(locked or {})))


def _from_string(text, source="<string>", locked=None):
    """A model from URDF text; source names it in messages."""
    return _warn(Model._from_string(text, source, dict(locked or {})))


Model.from_urdf = staticmethod(_from_urdf)
Model.from_string = staticmethod(_from_string)
Model.__repr__ = lambda m: (f"<rnsim.Model {m.name!r}: {len(m.joint_names)} joints, {len(m.arms)} arms, "
                            f"{m.total_mass:g} kg>")


def _plain(value):
    """A tuple of arms or end effectors as a list of dicts; any other value as it is."""
    if isinstance(value, tuple) and value and hasattr(value[0], "to_dict"):
        return [v.to_dict() for v in value]
    return value


def _as_mapping(cls):
    """model.inspect's result, its arms and end effectors read like the dicts of `rnsim inspect
    --json` (m["H_b"], keys(), items(), ...), besides their attributes (m.H_b). Arrays are made at
    their first read and kept."""
    keys = cls._keys
    cls.keys = lambda self: list(keys)
    cls.__iter__ = lambda self: iter(keys)
    cls.__len__ = lambda self: len(keys)
    cls.__contains__ = lambda self, key: key in keys
    cls.get = lambda self, key, default=None: self[key] if key in keys else default
    cls.items = lambda self: [(k, self[k]) for k in keys]
    cls.values = lambda self: [self[k] for k in keys]
    cls.to_dict = lambda self: {k: _plain(self[k]) for k in keys}
    cls.__repr__ = lambda self: f"<rnsim.{cls.__name__}: {', '.join(keys)}>"
    _abc.Mapping.register(cls)


for _cls in (_rnsim.Inspection, _rnsim.InspectionArm, _rnsim.InspectionEndEffector):
    _as_mapping(_cls)
Inspection = _rnsim.Inspection


def _h5():
    import h5py  # python3-h5py: only to read files back
    return h5py


def _attrs(attrs):
    """HDF5 attributes as Python values (bytes as str, numpy scalars as int/float/bool)."""
    out = {}
    for k, v in attrs.items():
        if isinstance(v, bytes):
            v = v.decode()
        elif hasattr(v, "tolist"):
            v = v.tolist()
        out[k] = v
    return out


def _location(path):
    """(file, group) of a plan's path, as `rnsim simulate --plan` reads it: the whole path when it
    names a file, else FILE:/GROUP split at its last ':/' (a case a sweep kept)."""
    i = path.rfind(":/")
    if os.path.exists(path) or i <= 0:
        return path, "/"
    return path[:i], path[i + 1:]


def _read_trajectory(path):
    file, group = _location(path)
    with _h5().File(file, "r") as f:
        return {k: v[()] for k, v in f[group]["trajectory"].items()}


def _copy_group(path, out):
    """The plan of group GROUP of FILE (path FILE:/GROUP) as a plan file of its own: the group's
    members and attributes at the root of out."""
    file, group = _location(path)
    h5 = _h5()
    with h5.File(file, "r") as f, h5.File(out, "w") as o:
        g = f[group]
        for k in g:
            f.copy(g[k], o, name=k)
        for k in g.attrs:
            a = g.attrs.get_id(k)
            o.attrs.create(k, g.attrs[k], shape=a.shape, dtype=a.dtype)


class _Result:
    """What Plan and Simulation share: summary, time, trajectory, save."""

    def __init__(self, handle=None, path=None):
        self._h = handle          # run in this process (None: read from a file)
        self._path = path         # the file it was read from
        self._trajectory = None
        self._summary = None

    @property
    def summary(self):
        """The JSON summary the command line prints, same keys: run here ('out' the saved file or
        None), or rebuilt from the file read (the run's values as the file records them; 'out'
        the file)."""
        if self._h is not None:
            return self._h.summary
        if self._summary is None:
            self._summary = _rnsim._summary_of_file(self._path)
        return self._summary

    @property
    def attributes(self):
        """The file's root attributes (format, provenance, the summary and more, e.g.
        goal_error_norm): of the file read or saved (None for a result never saved)."""
        path = self.path
        if path is None:
            return None
        file, group = _location(path)
        with _h5().File(file, "r") as f:
            return _attrs(f[group].attrs)

    @property
    def trajectory(self):
        """Every /trajectory dataset of the file this result is (or would be) saved as, by name:
        time, joint_position, base_orientation, attitude_deviation, ... (docs/hdf5-layout.md)."""
        if self._trajectory is None:
            if self._h is not None:
                with tempfile.TemporaryDirectory(prefix="rnsim-") as d:
                    self._h._write(os.path.join(d, "result.h5"))
                    self._trajectory = _read_trajectory(os.path.join(d, "result.h5"))
            else:
                self._trajectory = _read_trajectory(self._path)
        return self._trajectory

    @property
    def time(self):
        """Sample times, s (run here: a view of the result's own storage)."""
        return self._h.time if self._h is not None else self.trajectory["time"]

    @property
    def path(self):
        """The file it was saved to or read from (None before)."""
        if self._h is not None:
            return self._h.path or None
        return self._path

    def save(self, path, force=False):
        """Writes the HDF5 file the command line writes (an existing file only with force=True)."""
        path = os.fspath(path)
        if self._h is not None:
            self._h.save(path, force)
            return
        file, group = _location(self._path)
        if os.path.exists(path) and os.path.samefile(path, file):
            raise InputError(f"save: {path}: is the file this result was read from")
        if os.path.exists(path) and not force:
            raise InputError(f"save: {path}: exists (force=True replaces it)")
        if group == "/":
            shutil.copyfile(file, path)
            return
        # a case a sweep kept: its group, written under a temporary name and renamed when complete
        part = f"{path}.part-{os.getpid()}"
        try:
            _copy_group(self._path, part)
            os.replace(part, path)
        finally:
            if os.path.exists(part):
                os.remove(part)


class Plan(_Result):
    """A reactionless plan: run by rnsim.plan, or read from a plan file by rnsim.load."""

    def __init__(self, handle):
        super().__init__(handle, handle.path if not handle.in_memory else None)
        self._loaded = handle if not handle.in_memory else None
        if not handle.in_memory:
            self._h = None

    @property
    def model(self):
        return (self._h or self._loaded).model

    @property
    def state(self):
        """(S, 7 + N): [base position (3), base quaternion w x y z (4), joint positions (N)]."""
        if self._h is not None:
            return self._h.state
        import numpy as np
        t = self.trajectory
        return np.hstack([t["base_position"], t["base_orientation"], t["joint_position"]])

    @property
    def joint_position(self):
        """(S, N), rad or m."""
        return self.state[:, 7:] if self._h is not None else self.trajectory["joint_position"]

    def __repr__(self):
        s = self.summary
        return f"<rnsim.Plan {s.get('stop_reason')}: {len(self.time)} samples, goal error {s.get('goal_error'):.3g}>"


class Simulation(_Result):
    """A torque-level simulation of a plan: run by rnsim.simulate, or read by rnsim.load."""

    @property
    def model(self):
        return self._h.model if self._h is not None else None

    @property
    def state(self):
        """(S, 2 (7 + N) - 1 + ...): FreeFloatingOde's state per sample (run here only)."""
        if self._h is None:
            # AttributeError, so that hasattr() and getattr(sim, "state", None) work on a loaded file
            raise AttributeError("state: only a simulation run here keeps it (read trajectory instead)")
        return self._h.state

    def __repr__(self):
        s = self.summary
        return f"<rnsim.Simulation {s.get('stop_reason')}: {len(self.time)} samples>"


class Sweep:
    """A sweep results file (`rnsim sweep`, docs/sweeps.md), read by rnsim.load."""

    def __init__(self, path):
        self.path = path
        with _h5().File(path, "r") as f:
            self.summary = _attrs(f.attrs)
            self.cases = {}
            for k, v in f["cases"].items():
                a = v[()]
                self.cases[k] = a.astype(str) if a.dtype.kind in "OS" else a
            self.kept = sorted(int(k) for k in f["trajectories"]) if "trajectories" in f else []

    def trajectory(self, case):
        """Case `case`'s plan, kept by --keep-trajectories, as rnsim.load gives a plan file: a Plan
        read from group /trajectories/CASE (checked as `rnsim simulate` checks it; its path is
        'SWEEP.h5:/trajectories/CASE', what `rnsim simulate --plan` takes), which rnsim.simulate
        drives and .trajectory, .summary, .attributes and .save read."""
        try:
            i = _operator.index(case)
        except TypeError:
            raise InputError(f"{self.path}: case: expected an integer index, got {case!r}") from None
        return Plan(_rnsim._load_plan(f"{self.path}:/trajectories/{i}"))

    def save(self, path, force=False):
        _Result.save(_Result(None, self.path), path, force)

    def __repr__(self):
        return f"<rnsim.Sweep {self.path!r}: {len(self.cases.get('case', []))} cases>"


def plan(model, q0, qf=None, **options):
    """Plans q0 -> qf on model with the options of `rnsim plan` (docs/cli.md), dashes written as
    underscores: plan(model, q0, qf, tf=10, max_segments=1, rns="combined"). Values: numbers, bool,
    str (the command line's text), lists / numpy arrays of numbers, {name: value} for arms and
    ee_goal. Checked by the same option table as the command line (rnsim.InputError with its
    message). Releases the GIL while it runs."""
    if not isinstance(model, Model):
        raise InputError(f"rnsim.plan: model: expected an rnsim.Model (rnsim.Model.from_urdf(path)), "
                         f"got a {type(model).__name__}")
    return Plan(_rnsim._plan(model, q0, qf, options))


def simulate(plan, **options):
    """Drives plan at torque level, base free, with the options of `rnsim simulate`
    (kp, kd, integrator, ...). Releases the GIL while it runs."""
    if not isinstance(plan, Plan):
        raise InputError("rnsim.simulate: expected an rnsim.Plan (rnsim.plan or rnsim.load of a plan file)")
    return Simulation(_rnsim._simulate(plan._h or plan._loaded, options))


def load(path):
    """A plan, simulation or sweep file (written by rnsim or by save) as a Plan, Simulation or
    Sweep; 'SWEEP.h5:/trajectories/I' (a case a sweep kept) as a Plan. A plan file is checked as `rnsim simulate` checks it (rnsim.InputError naming the file
    and dataset)."""
    path = os.fspath(path)
    if _location(path)[1] != "/":  # SWEEP.h5:/trajectories/I, a case a sweep kept
        return Plan(_rnsim._load_plan(path))
    try:
        with _h5().File(path, "r") as f:
            fmt = f.attrs.get("format")
            is_simulation = "trajectory" in f and "joint_torque" in f["trajectory"]
    except OSError as e:
        raise InputError(f"{path}: cannot open the file: {e}") from None
    if isinstance(fmt, bytes):
        fmt = fmt.decode()
    if fmt == "rnsim.sweep":
        return Sweep(path)
    if fmt != "rnsim.trajectory":
        raise InputError(f"{path}: not a plan, simulation or sweep file of rnsim (format {fmt!r})")
    if is_simulation:
        return Simulation(None, path)
    return Plan(_rnsim._load_plan(path))
