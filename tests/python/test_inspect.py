"""model.inspect(q) against `rnsim inspect --json`: every matrix equal to the bit; the end-effector
Jacobians against central differences of the positions and the generalized Jacobian's identity."""
import os

import numpy as np
import pytest

import rnsim
from conftest import MODELS, cli_json, listing

MODEL_FILES = ["paper_dual6dof.urdf", "kuka7_base.urdf", "tri_arm.urdf"]


def configurations(model):
    rng = np.random.default_rng(7)
    lo = np.maximum(model.lower_limits, -2.0)
    hi = np.minimum(model.upper_limits, 2.0)
    return [np.zeros(len(model.joint_names)), rng.uniform(lo, hi)]


def same(a, b):
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))


@pytest.mark.parametrize("name", MODEL_FILES)
def test_inspect_equals_cli_json_to_the_bit(name):
    path = os.path.join(MODELS, name)
    model = rnsim.Model.from_urdf(path)
    for q in configurations(model):
        j = cli_json("inspect", "--model", path, "--json", f"--q={listing(q)}")
        d = model.inspect(q)
        assert model.joint_names == j["joints"] and model.total_mass == j["total_mass"]
        assert [a["name"] for a in model.arms] == [a["name"] for a in j["arms"]]
        assert model.end_effectors == [e["name"] for e in j["end_effectors"]]
        for key in ("q", "center_of_mass", "H_b", "H_bm", "H_m", "Ht_b", "Ht_bm"):
            assert same(d[key], j[key]), key
        assert d["total_mass"] == j["total_mass"]
        for a, ja in zip(d["arms"], j["arms"], strict=True):
            assert a["name"] == ja["name"] and list(a["joints"]) == ja["joints"]
            assert list(a["end_effectors"]) == ja["end_effectors"]
            assert same(a["Ht_bm"], ja["Ht_bm"]) and same(a["Ht_bm_singular_values"], ja["Ht_bm_singular_values"])
            assert a["rns_block"] == ja["rns_block"]
        for e, je in zip(d["end_effectors"], j["end_effectors"], strict=True):
            assert e["name"] == je["name"]
            for key in ("position", "quaternion", "jacobian", "generalized_jacobian"):
                assert same(e[key], je[key]), (e["name"], key)
        # keys of the CLI's objects (its top object also lists the model's joints, types, file...),
        # and each quantity as an attribute is the item itself
        for ours, cli in [(d, j)] + list(zip(d["arms"], j["arms"])) + list(zip(d["end_effectors"], j["end_effectors"])):
            assert list(ours) == list(ours.keys()) and set(ours) <= set(cli)
            for key in ours:
                if ours is d and key in ("arms", "end_effectors"):  # new tuples of new objects at each read
                    assert [x.name for x in getattr(ours, key)] == [x["name"] for x in ours[key]]
                else:
                    assert getattr(ours, key) is ours[key] or getattr(ours, key) == ours[key], key


def test_jacobian_columns_are_the_positions_central_differences(paper):
    q = configurations(paper)[1]
    n, h = len(q), 1e-6
    d = paper.inspect(q)
    for e_index, e in enumerate(d["end_effectors"]):
        for j in range(n):
            dq = np.zeros(n)
            dq[j] = h
            plus = paper.inspect(q + dq)["end_effectors"][e_index]["position"]
            minus = paper.inspect(q - dq)["end_effectors"][e_index]["position"]
            fd = (plus - minus) / (2 * h)
            assert np.max(np.abs(fd - e["jacobian"][:3, 6 + j])) < 1e-8, (e["name"], j)


def test_generalized_jacobian_is_jm_minus_jb_hb_inverse_hbm(paper):
    d = paper.inspect(configurations(paper)[1])
    for e in d["end_effectors"]:
        J = e["jacobian"]
        expected = J[:, 6:] - J[:, :6] @ np.linalg.solve(d["H_b"], d["H_bm"])
        assert np.max(np.abs(e["generalized_jacobian"] - expected)) < 1e-12 * max(1.0, np.max(np.abs(expected)))


def test_model_properties(paper):
    assert len(paper.joint_names) == 12
    assert [a["name"] for a in paper.arms] and all(a["end_effectors"] for a in paper.arms)
    assert paper.total_mass > 0 and paper.source.endswith("paper_dual6dof.urdf")
    again = rnsim.Model.from_string(paper.urdf, source="again")
    assert again.joint_names == paper.joint_names and again.total_mass == paper.total_mass
    assert same(again.inspect()["H_m"], paper.inspect()["H_m"])


def test_the_arrays_are_independent_and_outlive_the_result(paper):
    """inspect's arrays share one buffer: writing one changes no other, and each stays valid
    after the result is gone."""
    q = np.linspace(-0.3, 0.3, len(paper.joint_names))
    m, ref = paper.inspect(q), paper.inspect(q)
    arrays = [m[k] for k in ("q", "center_of_mass", "H_b", "H_bm", "H_m", "Ht_b", "Ht_bm")]
    arrays += [a[k] for a in m["arms"] for k in ("Ht_bm", "Ht_bm_singular_values")]
    arrays += [e[k] for e in m["end_effectors"] for k in ("position", "quaternion", "jacobian", "generalized_jacobian")]
    for i, a in enumerate(arrays):
        assert a.flags["C_CONTIGUOUS"] and a.flags["WRITEABLE"] and a.dtype == np.float64
        a[...] = np.nan
        for b in arrays[i + 1:]:
            assert not np.isnan(b).any()
    h_m = ref["H_m"]
    expected = h_m.copy()
    del ref, m, arrays
    import gc
    gc.collect()
    paper.inspect(-q)  # new arrays where the old buffer was, if it had been freed
    assert np.array_equal(h_m, expected)


def test_the_result_reads_as_the_dict_it_was(paper):
    """to_dict() gives the nested dicts and lists of `rnsim inspect --json`'s shape; the result,
    its arms and end effectors are Mappings; an unknown key is a KeyError; an arm outlives the
    result it came from."""
    import collections.abc
    import gc
    m = paper.inspect(configurations(paper)[1])
    plain = m.to_dict()
    assert type(plain) is dict and list(plain) == list(m)
    assert all(type(a) is dict for a in plain["arms"] + plain["end_effectors"])
    assert same(plain["end_effectors"][1]["jacobian"], m.end_effectors[1].jacobian)
    assert plain["arms"][0]["rns_block"] == m.arms[0].rns_block
    for x in (m, m.arms[0], m.end_effectors[0]):
        assert isinstance(x, collections.abc.Mapping) and len(x) == len(list(x))
        assert [k for k, _ in x.items()] == list(x) and len(x.values()) == len(x)
        assert x.get("nothing") is None and "nothing" not in x and x.get("q" if x is m else "name") is x[next(iter(x))]
        with pytest.raises(KeyError):
            x["nothing"]
    with pytest.raises(TypeError):
        rnsim.Inspection()
    arm, expected = m.arms[1], m.arms[1].Ht_bm.copy()
    del m, plain
    gc.collect()
    paper.inspect(-configurations(paper)[1])
    assert np.array_equal(arm["Ht_bm"], expected) and arm.name == paper.arms[1]["name"]


def test_a_mimic_model_takes_the_independent_joints_as_plan_does():
    """q for every joint, or for the joints that mimic none (the followers filled in), as `rnsim
    inspect --q` and plan take it; a follower off its leader is evaluated with a warning."""
    path = os.path.join(os.path.dirname(MODELS), "tests", "models", "odd_two_arms.urdf")
    m = rnsim.Model.from_urdf(path)  # r_j4 = -0.5 r_j3 + 0.1
    six = m.inspect([0, 0, 0.1, 0, 0, 0.4])
    full = np.array([0, 0, 0.1, 0, 0, 0.4, -0.5 * 0.4 + 0.1])
    assert same(six["q"], full)
    assert same(six["H_b"], m.inspect(full)["H_b"])
    assert same(six["H_b"], cli_json("inspect", "--model", path, "--json", "--q", listing(full[:6]))["H_b"])
    with pytest.warns(UserWarning, match="mimics 'r_j3'"):
        m.inspect([0, 0, 0.1, 0, 0, 0.4, 0])
    with pytest.raises(rnsim.InputError, match="or 6, one per joint that mimics none"):
        m.inspect([0, 0, 0])
