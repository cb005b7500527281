"""rnsim.plan / rnsim.simulate against the command line: the summary has the CLI's keys and
values, and the saved files equal the CLI's dataset by dataset and attribute by attribute, to the
bit (only the wall time and the output path differ)."""
import numpy as np
import pytest

import rnsim
from conftest import PAPER, cli, listing

h5py = pytest.importorskip("h5py")

Q0 = np.array([0.1, -0.2, 0.3, 0.0, 0.2, -0.1, -0.1, 0.2, -0.3, 0.0, -0.2, 0.1])
QF = Q0 + np.array([0.3, 0.2, -0.2, 0.1, -0.1, 0.2, -0.3, -0.2, 0.2, 0.1, 0.1, -0.2])
# a plan of each kind: Extended RNS, and one combined/full segment with a non-default integrator row
CASES = {
    "extended": dict(tf=5.0, max_segments=3),
    "combined": dict(tf=4, max_segments=1, rns="combined", coupling="full", rtol=1e-9, sample_dt=0.1),
    # the summary's reaction object, and tf_auto true (the files record the tf chosen)
    "reaction_tf_auto": dict(tf="auto", max_segments=1, allow_reaction=True),
    # two shooting segments: the summary's shooting object counts them (read back from /shooting)
    "shooting_two_segments": dict(method="shooting", tf=2, shooting_segments=2, max_iterations=4),
}
# attributes that differ between two runs of the same plan: the wall time, and the git revision
# (provenance: the binary and the module may have been linked at different commits of a tree)
VOLATILE = {"wall_seconds", "git_revision"}


def cli_args(options):
    out = []
    for k, v in options.items():
        # the rows with their own CLI names
        name = {"arms": "--arm", "shooting_segments": "--segments"}.get(k, f"--{k.replace('_', '-')}")
        if isinstance(v, dict):  # repeated options (--ee-goal, --arm): one per item
            text = lambda vs: ",".join(x if isinstance(x, str) else repr(float(x)) for x in vs)
            out += [f"{name}={item}={text(value)}" for item, value in v.items()]
        elif isinstance(v, bool):
            out.append(f"{name}={str(v).lower()}")
        else:
            out.append(f"{name}={v}")
    return out


def contents(path, out_path):
    """Every dataset (values) and attribute of the file, by path; the output path replaced."""
    items = {}

    def visit(name, obj):
        for k, v in obj.attrs.items():
            if k in VOLATILE:
                continue
            if isinstance(v, bytes):
                v = v.decode()
            if isinstance(v, str):
                v = v.replace(out_path, "OUT")
            items[f"{name}@{k}"] = v
        if isinstance(obj, h5py.Dataset):
            items[name] = obj[()]

    with h5py.File(path, "r") as f:
        visit("/", f)
        f.visititems(visit)
    return items


def assert_same_files(a, a_out, b, b_out):
    ca, cb = contents(a, a_out), contents(b, b_out)
    assert sorted(ca) == sorted(cb)
    for k in ca:
        va, vb = ca[k], cb[k]
        if isinstance(va, np.ndarray) and va.dtype.kind == "f":
            assert va.shape == vb.shape and np.array_equal(va.view(np.int64), vb.view(np.int64)), k
        elif isinstance(va, np.ndarray):
            assert np.array_equal(va, vb), k
        else:
            assert va == vb or (isinstance(va, float) and np.isnan(va) and np.isnan(vb)), (k, va, vb)


def plan_both(tmp_path, paper, qf, options, extra_cli=(), q0=Q0, loadable=True):
    """The same plan by the CLI and here; checks summary and file; returns the Python plan.
    loadable=False: rnsim.load refuses the files (as `rnsim simulate` would), their summary is read
    by the function rnsim.load's summary calls."""
    import json
    cli_out, py_out = str(tmp_path / "cli.h5"), str(tmp_path / "py.h5")
    qf_args = [f"--qf={listing(qf)}"] if qf is not None else []
    status, stdout, _ = cli("plan", "--model", PAPER, f"--q0={listing(q0)}", *qf_args,
                            *cli_args(options), *extra_cli, "--out", cli_out)
    summary = json.loads(stdout)
    p = rnsim.plan(paper, q0, qf, **options)
    s = p.summary
    assert sorted(s) == sorted(summary)
    assert s["out"] is None
    for k in summary:
        if k not in ("out", "wall_seconds"):
            assert s[k] == summary[k], k
    p.save(py_out)
    assert p.summary["out"] == py_out and p.path == py_out
    assert_same_files(cli_out, cli_out, py_out, py_out)
    # each file read back gives the summary of its run: the CLI's keys, the printed values (its
    # wall time too: the file records the run's), out the file
    for path, printed in ((cli_out, summary), (py_out, p.summary)):
        loaded = rnsim.load(path).summary if loadable else rnsim._rnsim._summary_of_file(path)
        assert sorted(loaded) == sorted(summary), path
        assert loaded["out"] == path
        for k in summary:
            if k != "out":
                assert loaded[k] == printed[k], (path, k)
    assert status == (0 if s["goal_reached"] else 3)
    return p


@pytest.mark.parametrize("case", sorted(CASES))
def test_plan_file_equals_the_cli_dataset_by_dataset(tmp_path, paper, case):
    p = plan_both(tmp_path, paper, QF, CASES[case])
    # the arrays of the result are the file's
    t = p.trajectory
    assert np.array_equal(p.time, t["time"]) and np.array_equal(p.joint_position, t["joint_position"])
    assert np.array_equal(p.state[:, :3], t["base_position"]) and np.array_equal(p.state[:, 3:7], t["base_orientation"])


def test_shooting_plan_to_cartesian_goals_equals_the_cli(tmp_path, paper):
    goal = {e["name"]: list(e["position"]) for e in paper.inspect(QF)["end_effectors"]}
    # the solve puts arm_a_joint6 at -9.5 rad, beyond its limit: the timed plan stops there
    # (joint_limit), and the file still loads (its /config/qf is the solve's, not the user's)
    # (the shooting alone, without the limit rows: with them the solve stays inside the limits)
    p = plan_both(tmp_path, paper, None, dict(method="shooting", tf=5, ee_goal=goal, cartesian_path="free",
                                              shooting_limits=False))
    assert p.summary["method"] == "shooting" and "ee_goal_error" in p.summary
    assert p.summary["stop_reason"] == "joint_limit"


def test_a_model_with_a_locked_joint_and_own_arms_equals_the_cli(tmp_path):
    model = rnsim.Model.from_urdf(PAPER, locked={"arm_a_joint1": 0.2})
    assert len(model.joint_names) == 11 and model.locked == {"arm_a_joint1": 0.2}
    arms = {"a": ["arm_a_joint2..arm_a_joint6"], "b": ["arm_b_joint1..arm_b_joint6"]}
    p = plan_both(tmp_path, model, np.delete(QF, 0), dict(tf=4, max_segments=2, arms=arms),
                  extra_cli=["--lock=arm_a_joint1=0.2"], q0=np.delete(Q0, 0))
    assert p.state.shape[1] == 7 + 11


def test_simulate_equals_the_cli(tmp_path, paper):
    plan_file, cli_sim, py_sim, mem_sim = (str(tmp_path / n) for n in ("plan.h5", "cli_sim.h5", "py_sim.h5", "mem_sim.h5"))
    cli("plan", "--model", PAPER, f"--q0={listing(Q0)}", f"--qf={listing(QF)}", "--tf=4", "--max-segments=1",
        "--out", plan_file)
    import json
    summary = json.loads(cli("simulate", "--plan", plan_file, "--kp=100", "--kd=20", "--out", cli_sim)[1])
    # the CLI's plan file read back, simulated here: the same file as `rnsim simulate` writes
    sim = rnsim.simulate(rnsim.load(plan_file), kp=100, kd=20)
    assert sorted(sim.summary) == sorted(summary)
    for k in summary:
        if k not in ("out", "wall_seconds"):
            assert sim.summary[k] == summary[k], k
    sim.save(py_sim)
    assert_same_files(cli_sim, cli_sim, py_sim, py_sim)
    # the files read back: the printed summaries
    for path, printed in ((cli_sim, summary), (py_sim, sim.summary)):
        loaded = rnsim.load(path).summary
        assert sorted(loaded) == sorted(summary) and loaded["out"] == path
        for k in summary:
            if k != "out":
                assert loaded[k] == printed[k], (path, k)
    # the plan run here, simulated from memory: the same trajectory and summary as from its file
    p = rnsim.plan(paper, Q0, QF, tf=4, max_segments=1)
    mem = rnsim.simulate(p, kp=100, kd=20)
    for k in summary:
        if k not in ("out", "wall_seconds"):
            assert mem.summary[k] == summary[k], k
    mem_t, cli_t = mem.trajectory, rnsim.load(cli_sim).trajectory
    assert sorted(mem_t) == sorted(cli_t)
    for k in cli_t:
        assert np.array_equal(mem_t[k], cli_t[k]), k


def test_an_ee_goal_without_method_plans_by_shooting_as_on_the_command_line(paper):
    goal = {e["name"]: list(e["position"]) for e in paper.inspect(QF)["end_effectors"]}
    a = rnsim.plan(paper, Q0, ee_goal=goal, tf=5)
    b = rnsim.plan(paper, Q0, ee_goal=goal, tf=5, method="shooting")
    assert a.summary["method"] == "shooting"
    for k in ("goal_reached", "stop_reason", "ee_goal_error", "rhs_evaluations"):
        assert a.summary[k] == b.summary[k], k
    with pytest.raises(rnsim.InputError):
        rnsim.plan(paper, Q0, ee_goal=goal, tf=5, method="rns")
