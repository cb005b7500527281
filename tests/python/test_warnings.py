"""What the command line warns about on stderr ("warning: ..."), Python gets as warnings.warn of
category rnsim.RnsimWarning (a UserWarning) with the same text: a pose outside the joint limits
given to inspect, a plan whose projection was damped; a run without them warns nothing."""
import warnings

import numpy as np
import pytest

import rnsim
from conftest import PAPER, cli, listing
from test_plan import Q0, QF


def cli_warnings(stderr):
    return [line[len("warning: "):] for line in stderr.splitlines() if line.startswith("warning: ")]


def test_the_warning_category_is_a_user_warning():
    assert issubclass(rnsim.RnsimWarning, UserWarning) and rnsim.RnsimWarning.__module__ == "rnsim"


def test_inspect_outside_the_limits_warns_as_the_cli(paper):
    q = Q0.copy()
    q[1] = paper.upper_limits[1] + 0.25
    q[7] = paper.lower_limits[7] - 0.5
    _, _, stderr = cli("inspect", "--model", PAPER, f"--q={listing(q)}", "--json", check_status=(0,))
    expected = [w.replace("--q: ", "q: ", 1) for w in cli_warnings(stderr)]
    assert len(expected) == 2  # one per joint outside
    with pytest.warns(rnsim.RnsimWarning) as record:
        m = paper.inspect(q)
    assert [str(w.message) for w in record] == expected
    assert record[0].filename == __file__  # pointed at the caller
    assert np.array_equal(m["q"], q)  # evaluated all the same
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        paper.inspect(Q0)  # within the limits: none


def test_a_damped_projection_warns_as_the_cli(tmp_path, paper):
    options = ["--tf=4", "--max-segments=1", "--damping-threshold=0.999", "--singular-stop=0"]
    _, _, stderr = cli("plan", "--model", PAPER, f"--q0={listing(Q0)}", f"--qf={listing(QF)}", *options,
                       "--out", tmp_path / "damped.h5")
    expected = cli_warnings(stderr)
    assert len(expected) == 1 and expected[0].startswith("the projection was damped in ")
    with pytest.warns(rnsim.RnsimWarning) as record:
        p = rnsim.plan(paper, Q0, QF, tf=4, max_segments=1, damping_threshold=0.999, singular_stop=0)
    assert [str(w.message) for w in record] == expected
    assert record[0].filename == __file__
    assert p.summary["damped_rhs_evaluations"] == p.summary["rhs_evaluations"] > 0
    # warnings turned into errors by a filter: raised from rnsim.plan
    with warnings.catch_warnings():
        warnings.simplefilter("error", rnsim.RnsimWarning)
        with pytest.raises(rnsim.RnsimWarning, match="damped"):
            rnsim.plan(paper, Q0, QF, tf=4, max_segments=1, damping_threshold=0.999, singular_stop=0)
        rnsim.plan(paper, Q0, QF, tf=4, max_segments=1)  # undamped: no warning


def test_model_warnings_have_the_category(tmp_path):
    # a joint whose limits the URDF leaves out: the parser warns (rnsim inspect prints it)
    text = open(PAPER).read().replace(
        '<limit lower="-3.141592653589793" upper="3.141592653589793" effort="1000" velocity="10"/>', "", 1)
    path = tmp_path / "nolimit.urdf"
    path.write_text(text)
    _, _, stderr = cli("inspect", "--model", path, check_status=(0,))
    expected = cli_warnings(stderr)
    assert len(expected) == 1 and "without <limit>" in expected[0]
    with pytest.warns(rnsim.RnsimWarning) as record:
        rnsim.Model.from_urdf(path)
    assert [str(w.message) for w in record] == expected  # the CLI's line, naming the file once
    assert all(str(w.message).count(str(path)) == 1 for w in record)


def test_an_optimised_finish_simulated_without_gains_warns_as_the_cli(tmp_path, paper):
    options = ["--method=shooting", "--modes=1", "--max-iterations=2", "--allow-reaction", "--finish=optimal"]
    plan_file = tmp_path / "optimal.h5"
    cli("plan", "--model", PAPER, f"--q0={listing(Q0)}", f"--qf={listing(QF)}", *options, "--out", plan_file,
        check_status=(0,))
    _, _, stderr = cli("simulate", "--plan", plan_file, "--out", tmp_path / "sim.h5", check_status=(0, 3))
    expected = cli_warnings(stderr)
    assert len(expected) == 1 and "optimised finish" in expected[0]
    plan = rnsim.load(str(plan_file))
    with pytest.warns(rnsim.RnsimWarning) as record:
        rnsim.simulate(plan)
    assert [str(w.message) for w in record] == expected  # the same line, naming the same file
    with warnings.catch_warnings():
        warnings.simplefilter("error", rnsim.RnsimWarning)
        rnsim.simulate(plan, kp=100, kd=20)  # with tracking gains: none
