"""save / load round trips: a plan and a simulation saved, read back by rnsim.load, saved again;
their trajectories, summaries and files agree; an existing file needs force=True."""
import filecmp

import numpy as np
import pytest

import rnsim
from test_plan import Q0, QF, assert_same_files


def test_plan_round_trip(tmp_path, paper):
    p = rnsim.plan(paper, Q0, QF, tf=4, max_segments=2)
    before = p.trajectory  # from a temporary file, before save
    path = tmp_path / "plan.h5"
    p.save(path)
    q = rnsim.load(path)
    assert isinstance(q, rnsim.Plan)
    assert sorted(q.trajectory) == sorted(before)
    for k in before:
        assert np.array_equal(q.trajectory[k], before[k]), k
    assert np.array_equal(q.time, p.time) and np.array_equal(q.state, p.state)
    assert np.array_equal(q.joint_position, p.joint_position)
    # the file's summary attributes are the run's summary values
    for k in ("goal_reached", "stop_reason", "goal_error", "max_attitude_deviation", "max_base_displacement",
              "max_angular_momentum", "rhs_evaluations", "segments", "frozen_blocks", "method"):
        assert q.summary[k] == p.summary[k], k
    assert q.model.joint_names == paper.joint_names
    # saved again: the same file
    q.save(tmp_path / "copy.h5")
    assert filecmp.cmp(path, tmp_path / "copy.h5", shallow=False)
    with pytest.raises(rnsim.InputError, match="exists: pass force=True to replace it$"):
        p.save(path)
    with pytest.raises(rnsim.InputError, match="exists"):
        q.save(tmp_path / "copy.h5")
    p.save(path, force=True)
    # a loaded plan simulates as the one run here
    a, b = rnsim.simulate(p, kp=80, kd=15), rnsim.simulate(q, kp=80, kd=15)
    for k in a.summary:
        if k not in ("wall_seconds", "out"):
            assert a.summary[k] == b.summary[k], k


def test_simulation_round_trip(tmp_path, paper):
    s = rnsim.simulate(rnsim.plan(paper, Q0, QF, tf=3, max_segments=1), kp=100, kd=20)
    before = s.trajectory
    s.save(tmp_path / "sim.h5")
    t = rnsim.load(tmp_path / "sim.h5")
    assert isinstance(t, rnsim.Simulation)
    for k in before:
        assert np.array_equal(t.trajectory[k], before[k]), k
    for k in ("goal_reached", "stop_reason", "goal_error", "max_attitude_deviation", "rhs_evaluations"):
        assert t.summary[k] == s.summary[k], k
    t.save(tmp_path / "sim2.h5")
    a, b = str(tmp_path / "sim.h5"), str(tmp_path / "sim2.h5")
    assert_same_files(a, a, b, a)  # a copy: its /config/yaml names the out it was written to
    with pytest.raises(rnsim.InputError, match="Plan"):
        rnsim.simulate(t)
    # a loaded simulation has no integrator state: an attribute it lacks, for hasattr and getattr
    assert not hasattr(t, "state") and getattr(t, "state", None) is None
    assert s.state.shape[0] == len(s.time)


def test_sweep_file_is_read_with_its_summary(tmp_path):
    import json
    from conftest import SOURCE, cli
    out = tmp_path / "sweep.h5"
    _, stdout, _ = cli("sweep", f"{SOURCE}/tests/cli/sweep_report_small.yaml", "--out", out, "--keep-trajectories",
                       "--threads=1", check_status=(0,))
    summary = json.loads(stdout)
    w = rnsim.load(out)
    assert isinstance(w, rnsim.Sweep)
    assert len(w.cases["case"]) == summary["cases"] == len(w.kept)
    assert int(np.sum(w.cases["goal_reached"])) == summary["goal_reached"]
    reasons = {r: int(np.sum(w.cases["stop_reason"] == r)) for r in set(w.cases["stop_reason"])}
    assert reasons == summary["stop_reasons"]
    t = w.trajectory(w.kept[0])
    assert isinstance(t, rnsim.Plan)
    assert t.trajectory["time"][0] == 0.0 and t.trajectory["joint_position"].shape[1] == 12
    with pytest.raises(rnsim.InputError, match=f"/trajectories/1000000: case 1000000 was not kept"):
        w.trajectory(10**6)
    with pytest.raises(rnsim.InputError, match="integer"):
        w.trajectory("3")


def test_a_kept_case_is_a_plan_that_simulates_as_the_cli_simulates_it(tmp_path):
    import h5py
    from conftest import SOURCE, cli
    from test_plan import assert_same_files
    out = str(tmp_path / "sweep.h5")
    cli("sweep", f"{SOURCE}/tests/cli/sweep_report_small.yaml", "--out", out, "--keep-trajectories", "--threads=1",
        check_status=(0,))
    w = rnsim.load(out)
    k = w.kept[5]
    row = int(np.flatnonzero(w.cases["case"] == k)[0])
    p = w.trajectory(k)
    assert p.path == f"{out}:/trajectories/{k}"
    # the group's datasets, read by h5py, and the row the sweep's worker wrote
    with h5py.File(out, "r") as f:
        g = f["trajectories"][str(k)]
        assert sorted(p.trajectory) == sorted(g["trajectory"])
        for name, v in g["trajectory"].items():
            assert np.array_equal(p.trajectory[name], v[()]), name
    for key in ("goal_error", "stop_reason", "segments", "max_attitude_deviation", "max_angular_momentum"):
        assert p.summary[key] == w.cases[key][row], key
        assert p.attributes[key] == w.cases[key][row], key
    assert p.model.joint_names == rnsim.Model.from_urdf(f"{SOURCE}/models/paper_dual6dof.urdf").joint_names
    # simulated here: the file `rnsim simulate --plan SWEEP.h5:/trajectories/K` writes
    cli_sim, py_sim = str(tmp_path / "cli_sim.h5"), str(tmp_path / "py_sim.h5")
    cli("simulate", "--plan", f"{out}:/trajectories/{k}", "--kp=100", "--kd=20", "--q0-offset=0.01" + ",0" * 11,
        "--out", cli_sim)
    s = rnsim.simulate(p, kp=100, kd=20, q0_offset=[0.01] + [0] * 11)
    s.save(py_sim)
    assert_same_files(cli_sim, cli_sim, py_sim, py_sim)
    with pytest.raises(rnsim.InputError, match="the plan file"):
        s.save(out, force=True)  # the sweep file is the plan's input
    # the same Plan by its path; saved as a plan file of its own, which simulates the same
    q = rnsim.load(f"{out}:/trajectories/{k}")
    assert isinstance(q, rnsim.Plan) and np.array_equal(q.joint_position, p.joint_position)
    p.save(tmp_path / "case.h5")
    with pytest.raises(rnsim.InputError, match="exists"):
        p.save(tmp_path / "case.h5")
    c = rnsim.load(tmp_path / "case.h5")
    with h5py.File(out, "r") as f, h5py.File(tmp_path / "case.h5", "r") as g:
        assert sorted(g.attrs) == sorted(f["trajectories"][str(k)].attrs)
        for name in g.attrs:
            assert np.array_equal(g.attrs[name], f["trajectories"][str(k)].attrs[name]), name
    for name in p.trajectory:
        assert np.array_equal(c.trajectory[name], p.trajectory[name]), name
    t = rnsim.simulate(c, kp=100, kd=20, q0_offset=[0.01] + [0] * 11)
    for key in s.summary:
        if key not in ("out", "wall_seconds"):
            assert t.summary[key] == s.summary[key], key
