"""Bad input raises rnsim.InputError carrying the command line's one-line message (the option
spelt as the keyword: `max_segments: ...` for the CLI's `--max-segments: max_segments: ...`);
nothing crashes the interpreter."""
import math
import os
import re
import tempfile

import numpy as np
import pytest

import rnsim
from conftest import PAPER, cli, listing
from test_plan import Q0, QF


def never_written(*args, status):
    """The CLI's stderr for a plan that fails with `status`, its --out in a directory of its own (runs
    of the suite side by side share nothing), which stays empty: nothing written, no temporary left."""
    with tempfile.TemporaryDirectory(prefix="rnsim-errors-") as d:
        _, _, err = cli("plan", "--model", PAPER, *args, "--out", os.path.join(d, "never-written.h5"),
                        check_status=(status,))
        assert os.listdir(d) == []
    return err


def cli_message(*args):
    """The CLI's one line for bad input (exit 2), the option spelt as Python spells it."""
    err = never_written(*args, status=2)
    line = err.strip()
    assert "\n" not in line
    line = line.removeprefix("rnsim: error: ")
    m = re.match(r"--([\w-]+): (.*)", line)
    if not m:  # the message names the field, not the option ("q0: expected 12 ...")
        return line
    name, rest = m.group(1).replace("-", "_"), m.group(2)
    return rest if rest.startswith(name + ": ") else f"{name}: {rest}"


def raises_input_error(call):
    with pytest.raises(rnsim.InputError) as e:
        call()
    message = str(e.value)
    assert "\n" not in message and message
    return message


def test_unknown_option_names_the_closest(paper):
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, QF, max_segment=2))
    assert m == "rnsim.plan: unknown option 'max_segment'; did you mean 'max_segments'?"
    m = raises_input_error(lambda: rnsim.simulate(rnsim.plan(paper, Q0, QF, max_segments=1, tf=2), kpp=1))
    assert m == "rnsim.simulate: unknown option 'kpp'; did you mean 'kp'?"
    # the CLI's own options are no plan options here
    raises_input_error(lambda: rnsim.plan(paper, Q0, QF, out="x.h5"))


def test_wrong_length_q0_is_the_cli_message(paper):
    m = raises_input_error(lambda: rnsim.plan(paper, Q0[:3], QF))
    assert m == cli_message(f"--q0={listing(Q0[:3])}", f"--qf={listing(QF)}")


def test_nan_is_the_cli_message(paper):
    q0 = Q0.copy()
    q0[2] = math.nan
    m = raises_input_error(lambda: rnsim.plan(paper, q0, QF))
    assert m == cli_message(f"--q0={','.join(repr(float(v)) for v in q0)}", f"--qf={listing(QF)}")
    raises_input_error(lambda: paper.inspect(np.full(12, math.nan)))
    raises_input_error(lambda: paper.inspect(np.zeros(3)))


@pytest.mark.parametrize("option,value", [("max_segments", 0), ("tf", -1.0), ("rns", "sideways"),
                                          ("integrator", "rk5"), ("rtol", "abc"), ("feedforward_x", 1)])
def test_bad_values_are_the_cli_messages(paper, option, value):
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, QF, **{option: value}))
    if option != "feedforward_x":
        assert m == cli_message(f"--q0={listing(Q0)}", f"--qf={listing(QF)}",
                                f"--{option.replace('_', '-')}={value}")


def test_files_and_types(paper, tmp_path):
    raises_input_error(lambda: rnsim.Model.from_urdf(tmp_path / "missing.urdf"))
    raises_input_error(lambda: rnsim.Model.from_string("<robot"))
    raises_input_error(lambda: rnsim.plan(paper, Q0, QF, tf=object()))
    raises_input_error(lambda: rnsim.plan(paper, "a,b", QF))
    raises_input_error(lambda: rnsim.load(tmp_path / "missing.h5"))
    (tmp_path / "not.h5").write_text("not hdf5")
    raises_input_error(lambda: rnsim.load(tmp_path / "not.h5"))
    # InputError is also a ValueError, both are rnsim.Error
    assert issubclass(rnsim.InputError, ValueError) and issubclass(rnsim.InputError, rnsim.Error)
    assert issubclass(rnsim.NumericalError, rnsim.Error)


def test_a_path_for_the_model_is_an_input_error_naming_model(paper):
    m = raises_input_error(lambda: rnsim.plan(PAPER, Q0, QF))
    assert m.startswith("rnsim.plan: model: expected an rnsim.Model") and "rnsim.Model.from_urdf(path)" in m


def test_a_2d_joint_array_is_refused_not_flattened(paper):
    m = raises_input_error(lambda: rnsim.plan(paper, np.vstack([Q0, Q0]), QF))
    assert m == "q0: expected a 1-D list of 12 joint values, got an array of shape (2, 12)"
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, [list(QF)]))
    assert m == "qf: expected a 1-D list of 12 joint values, got an array of shape (1, 12)"
    # a 1-D array, list or tuple still plans
    assert rnsim.plan(paper, tuple(Q0), list(QF), tf=2, max_segments=1).summary["segments"] == 1


def test_messages_spell_options_as_keywords(paper, tmp_path):
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, ee_goal={"arm_a_ee": [1.0, 0.0, 0.0]}, method="rns"))
    assert m == "ee_goal: Cartesian goals need method shooting (method='shooting')"
    p = rnsim.plan(paper, Q0, QF, tf=2, max_segments=1)
    p.save(tmp_path / "p.h5")
    m = raises_input_error(lambda: p.save(tmp_path / "p.h5"))
    assert m.endswith("p.h5 exists: pass force=True to replace it")


def test_an_integrator_that_gives_up_is_a_numerical_error(paper):
    err = never_written(f"--q0={listing(Q0)}", f"--qf={listing(QF)}", "--max-steps=3", status=1)
    with pytest.raises(rnsim.NumericalError) as e:
        rnsim.plan(paper, Q0, QF, max_steps=3)
    assert str(e.value) == err.strip().removeprefix("rnsim: numerical failure: ")


def test_a_shooting_plans_wall_clock_budget_is_a_numerical_error(paper):
    # a far goal whose solve takes many iterations, a budget of a small part of it: the budget's
    # NumericalError, as the CLI's exit 1 (not a stalled plan)
    far = [0.5, 0.8, 1, 0.7, 0.2, 0.9, 0.5, 0.8, 1, 0.7, 0.2, 0.9]
    with pytest.raises(rnsim.NumericalError) as e:
        rnsim.plan(paper, Q0, far, tf=2, method="shooting", max_iterations=1000, max_wall_seconds=0.02)
    assert str(e.value).startswith("max_wall_seconds: the run's wall-clock budget of 0.02 s ran out at ")


def test_a_quaternion_within_1e_6_of_unit_is_normalised_and_one_beyond_is_the_cli_message(paper):
    # copied at 8 digits: |norm - 1| = 1.7e-9; the plan starts from q / |q| and equals the plan given it
    h = 0.70710678
    unit = h / math.sqrt(2 * h * h)
    a = rnsim.plan(paper, Q0, QF, rns="none", max_segments=1, tf=2, base_quaternion=[h, h, 0, 0])
    b = rnsim.plan(paper, Q0, QF, rns="none", max_segments=1, tf=2, base_quaternion=[unit, unit, 0, 0])
    assert abs(np.linalg.norm(a.state[0, 3:7]) - 1) <= 1e-15
    np.testing.assert_allclose(a.state, b.state, rtol=0, atol=1e-14)
    goal = lambda w: f"arm_a_ee=0.5,0.5,0.5,{w!r},0,{w!r},0"
    opts = dict(method="shooting", modes=1, max_iterations=1, tf=2)
    c = rnsim.plan(paper, Q0, ee_goal=goal(h), **opts)
    d = rnsim.plan(paper, Q0, ee_goal=goal(unit), **opts)
    np.testing.assert_allclose(c.state, d.state, rtol=0, atol=1e-14)
    # 1e-3 off: refused, the norm and the tolerance named, as on the command line
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, QF, base_quaternion=[0.999, 0, 0, 0]))
    assert m == "base_quaternion: w,x,y,z has norm 0.999 (|norm - 1| = 0.001 > 1e-06): not a unit quaternion"
    assert m == cli_message(f"--q0={listing(Q0)}", f"--qf={listing(QF)}", "--base-quaternion=0.999,0,0,0")
    m = raises_input_error(lambda: rnsim.plan(paper, Q0, ee_goal="arm_a_ee=0.5,0.5,0.5,0,0,0,1.001", method="shooting"))
    assert m == ("ee_goal: end effector 'arm_a_ee': the orientation w,x,y,z has norm 1.001 (|norm - 1| = 0.001 > 1e-06): "
                 "not a unit quaternion")
    assert m == cli_message(f"--q0={listing(Q0)}", "--method=shooting", "--ee-goal=arm_a_ee=0.5,0.5,0.5,0,0,0,1.001")
