"""Model: vectorised evaluation against the rspm command's `eval`, shapes, and errors."""

from __future__ import annotations

import json
import re
import subprocess

import numpy as np
import pytest

import rspm
from conftest import cli_eval, seeded_states

N = 60


@pytest.mark.parametrize("implementation", ["numeric", "generated"])
def test_model_matches_the_command_at_seeded_states(rspm_bin, implementation):
    x, xdot, xddot = seeded_states(N, seed=1)
    expected = cli_eval(rspm_bin, x, xdot, xddot, implementation)
    model = rspm.Model(implementation=implementation)
    k = model.ik(x)
    t = model.terms(x, xdot)
    d = model.dynamics(x, xdot, xddot)
    # The command prints shortest round-trip decimals of the same functions: equal to rounding.
    for name, got in [
        ("theta", k["theta"]),
        ("beta", k["beta"]),
        ("j_sigma", k["j_sigma"]),
        ("h", d["h"]),
        ("c", d["c"]),
        ("c_xdot", d["c_xdot"]),
        ("g", d["g"]),
        ("hdot_xdot", d["hdot_xdot"]),
        ("tau", d["tau"]),
    ]:
        want = np.array([e[name] for e in expected])
        assert got.shape == want.shape, name
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-13, err_msg=name)
    for name in ["h", "c_xdot", "g", "hdot_xdot", "j_sigma"]:
        np.testing.assert_allclose(t[name], d.get(name, k.get(name)), rtol=1e-12, atol=1e-13, err_msg=name)


def test_generated_matches_numeric_reference():
    x, xdot, _ = seeded_states(N, seed=2)
    g = rspm.Model().terms(x, xdot)
    n = rspm.Model(implementation="numeric").terms(x, xdot)
    for name in g:
        np.testing.assert_allclose(g[name], n[name], rtol=1e-9, atol=1e-12, err_msg=name)


def test_forward_dynamics_inverts_the_inverse_dynamics():
    x, xdot, xddot = seeded_states(N, seed=3)
    model = rspm.Model(implementation="numeric")
    tau = model.dynamics(x, xdot, xddot)["tau"]
    np.testing.assert_allclose(model.forward_dynamics(x, xdot, tau), xddot, rtol=1e-9, atol=1e-9)


def test_fk_inverts_ik():
    x, _, _ = seeded_states(N, seed=5)
    model = rspm.Model()
    np.testing.assert_allclose(model.fk(model.ik(x)["theta"]), x, rtol=0, atol=1e-12)
    one = model.fk(model.ik(x[0])["theta"], guess=x[0] + 0.01)
    np.testing.assert_allclose(one, x[0], rtol=0, atol=1e-12)


def test_one_state_gives_unbatched_shapes_equal_to_its_row():
    x, xdot, xddot = seeded_states(4, seed=4)
    model = rspm.Model()
    batch = model.dynamics(x, xdot, xddot)
    one = model.dynamics(x[2], xdot[2], list(xddot[2]))
    assert one["h"].shape == (3, 3) and one["tau"].shape == (3,)
    for name in one:
        np.testing.assert_array_equal(one[name], batch[name][2], err_msg=name)
    assert model.ik(x)["j_p"].shape == (4, 3, 3)


def test_a_parametric_model_file_matches_its_numeric_reference(repository):
    path = repository / "models/aras-3rrr.toml"
    x = np.radians([[5.0, -3.0, 2.0], [0.0, 0.0, 0.0]])
    xdot = np.array([[0.1, 0.2, -0.1], [0.0, 0.0, 0.0]])
    g = rspm.Model(path).terms(x, xdot)
    n = rspm.Model(path, implementation="numeric").terms(x, xdot)
    assert rspm.Model(path).name != rspm.Model().name
    for name in g:
        np.testing.assert_allclose(g[name], n[name], rtol=1e-9, atol=1e-12, err_msg=name)


def test_errors_name_the_problem(tmp_path):
    model = rspm.Model()
    with pytest.raises(rspm.ModelError, match=r"row 1 \(x = \[0\.0, 1\.5, 0\.0\] rad\)"):
        model.ik([[0.0, 0.0, 0.0], [0.0, 1.5, 0.0]])
    with pytest.raises(rspm.ModelError, match="non-finite input `x`"):
        model.terms([np.nan, 0.0, 0.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"`x` must have shape \(3,\) or \(N, 3\)"):
        model.ik(np.zeros((2, 4)))
    with pytest.raises(ValueError, match="`x` and `xdot` must have the same shape"):
        model.terms(np.zeros((2, 3)), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="`implementation` must be"):
        rspm.Model(implementation="casadi")
    bad = tmp_path / "bad.toml"
    bad.write_text("schema = 1\nname = 1\n")
    with pytest.raises(rspm.FileError, match="bad.toml"):
        rspm.Model(bad)


def test_a_batch_row_is_the_state_alone_bit_for_bit():
    x, xdot, xddot = seeded_states(37, seed=6)
    model = rspm.Model()
    tau = model.dynamics(x, xdot, xddot)["tau"]
    batch = {
        "ik": model.ik(x),
        "terms": model.terms(x, xdot),
        "forward_dynamics": {"xddot": model.forward_dynamics(x, xdot, tau)},
    }
    for i in (0, 5, 36):
        alone = {
            "ik": model.ik(x[i]),
            "terms": model.terms(x[i], xdot[i]),
            "forward_dynamics": {"xddot": model.forward_dynamics(x[i], xdot[i], tau[i])},
        }
        for call, outputs in alone.items():
            for name, value in outputs.items():
                np.testing.assert_array_equal(value, batch[call][name][i], err_msg=f"{call} {name}")


@pytest.mark.parametrize("implementation", ["numeric", "generated"])
def test_a_refused_row_changes_no_other_row(implementation):
    x, xdot, xddot = seeded_states(12, seed=7)
    model = rspm.Model(implementation=implementation)
    good = {
        "ik": model.ik(x),
        "terms": model.terms(x, xdot),
        "dynamics": model.dynamics(x, xdot, xddot),
        "forward_dynamics": {"xddot": model.forward_dynamics(x, xdot, xddot)},
    }
    bad_x = x.copy()
    bad_x[4] = [0.0, 1.5, 0.0]  # singular: min |J_theta,ii| below its threshold
    bad_x[9] = [0.0, 40.0, 0.0]  # beyond the pose bound (degrees for radians)
    with pytest.raises(rspm.ModelError, match=r"^row 4 \(x = \[0\.0, 1\.5, 0\.0\] rad\): singular pose"):
        model.terms(bad_x, xdot)
    got = {
        "ik": model.ik(bad_x, errors="nan"),
        "terms": model.terms(bad_x, xdot, errors="nan"),
        "dynamics": model.dynamics(bad_x, xdot, xddot, errors="nan"),
        "forward_dynamics": {"xddot": model.forward_dynamics(bad_x, xdot, xddot, errors="nan")},
    }
    kept = [i for i in range(len(x)) if i not in (4, 9)]
    for call, outputs in got.items():
        for name, value in outputs.items():
            np.testing.assert_array_equal(value[kept], good[call][name][kept], err_msg=f"{call} {name}")
            assert np.isnan(value[[4, 9]]).all(), f"{call} {name}"
    with pytest.raises(ValueError, match="`errors` must be \"raise\" or \"nan\""):
        model.ik(x, errors="ignore")


def test_threads_evaluate_at_once_and_agree_with_one():
    import threading

    x, xdot, xddot = seeded_states(20_000, seed=8)
    model = rspm.Model()
    alone = model.terms(x, xdot)
    results = [None, None]

    def evaluate(slot):
        results[slot] = model.terms(x, xdot)

    threads = [threading.Thread(target=evaluate, args=(k,)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for result in results:
        for name in alone:
            np.testing.assert_array_equal(result[name], alone[name], err_msg=name)


def test_the_bindings_bound_their_inputs_as_the_command_does(rspm_bin):
    model = rspm.Model()
    message = "`x[0]` = 1000.0 rad lies outside ±2π rad"
    with pytest.raises(rspm.ModelError, match=r"^at x = \[1000\.0, 0\.0, 0\.0\] rad: " + re.escape(message) + "$"):
        model.ik([1000.0, 0.0, 0.0])
    line = json.dumps({"x": [1000.0, 0.0, 0.0], "xdot": [0.0, 0.0, 0.0], "xddot": [0.0, 0.0, 0.0]})
    done = subprocess.run([str(rspm_bin), "eval"], input=line + "\n", capture_output=True, text=True, check=False)
    assert json.loads(done.stdout)["error"] == message
    for call in (
        lambda: model.terms([0.0, 0.0, 0.0], [0.0, 2e3, 0.0]),
        lambda: model.dynamics([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 2e6]),
        lambda: model.forward_dynamics([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [2e6, 0.0, 0.0]),
        lambda: model.fk([0.0, 30.0, 0.0]),
    ):
        with pytest.raises(rspm.ModelError, match="lies outside"):
            call()
    # Every bound before the model's own checks, as the command and the numeric path make
    # them: a singular pose with an acceleration beyond its bound names the acceleration.
    for implementation in ("generated", "numeric"):
        with pytest.raises(rspm.ModelError, match=re.escape("`xddot[0]` = 2000000.0 rad/s² lies outside")):
            rspm.Model(implementation=implementation).dynamics([0.0, 1.55, 0.0], [0.0, 0.0, 0.0], [2e6, 0.0, 0.0])
    # The degrees hint, as the command gives it.
    with pytest.raises(rspm.ModelError, match=re.escape("(is it in degrees? the model takes radians)")):
        rspm.Model(implementation="numeric").ik([[0.0, 0.0, 0.0], [0.0, 25.0, 0.0]])


@pytest.mark.parametrize("implementation", ["numeric", "generated"])
def test_no_states_give_empty_arrays_of_the_batch_shapes(implementation):
    model = rspm.Model(implementation=implementation)
    x, xdot, xddot = seeded_states(2, seed=9)
    none = np.zeros((0, 3))
    calls = [
        (model.ik(x), model.ik(none)),
        (model.terms(x, xdot), model.terms(none, none)),
        (model.dynamics(x, xdot, xddot), model.dynamics(none, none, none)),
        ({"xddot": model.forward_dynamics(x, xdot, xddot)}, {"xddot": model.forward_dynamics(none, none, none)}),
    ]
    for two, empty in calls:
        assert empty.keys() == two.keys()
        for name, value in empty.items():
            assert value.shape == (0, *two[name].shape[1:]), name
