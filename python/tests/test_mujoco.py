"""The MJCF in MuJoCo against the numeric reference: the bodies, forward dynamics at 200
seeded states, a passive drop, a short co-simulation against rspm's simulator, and MuJoCo
as the real robot whose logs rspm identifies."""

from __future__ import annotations

import json
import sys

import mujoco
import numpy as np
import pytest

import rspm
from conftest import REPOSITORY, run_cli
from rspm.mujoco_plant import MujocoPlant, euler, rotation

sys.path.insert(0, str(REPOSITORY / "examples/python"))
import cosim_mujoco  # noqa: E402
import identification_mujoco  # noqa: E402
import mujoco_agreement  # noqa: E402


@pytest.fixture(scope="module")
def plant():
    return MujocoPlant()


def test_the_command_writes_the_bindings_mjcf(rspm_bin, repository, tmp_path):
    assert run_cli(rspm_bin, "export-mjcf") == rspm.export_mjcf()
    out = tmp_path / "aras.xml"
    model = repository / "models/aras-3rrr.toml"
    run_cli(rspm_bin, "export-mjcf", str(model), "--out", str(out))
    assert out.read_text() == rspm.export_mjcf(model)


def test_the_bodies_are_the_model_files(plant):
    mj = plant.mj
    masses = {mj.body(i).name: mj.body_mass[i] for i in range(1, mj.nbody)}
    for n in (1, 2, 3):
        assert masses[f"proximal{n}"] == 0.51131 and masses[f"distal{n}"] == 0.37098
    assert masses["platform"] == 0.52241
    # Seven bodies, nine joint dofs, three loops of three rows, three motors.
    assert (mj.nbody, mj.nv, mj.neq, mj.nu) == (8, 9, 3, 3)
    # Assembled at home: the loops closed to rounding.
    plant.set_state(np.zeros(3), np.zeros(3))
    assert plant.constraint_violation() < 1e-12


def test_the_state_read_back_is_the_state_set(plant):
    x, xdot, _ = mujoco_agreement.seeded_states(20, seed=7)
    for a, b in zip(x, xdot):
        plant.set_state(a, b)
        assert plant.constraint_violation() < 1e-12
        got_x, got_xdot = plant.state()
        np.testing.assert_allclose(got_x, a, atol=1e-12)
        np.testing.assert_allclose(got_xdot, b, atol=1e-10)
        np.testing.assert_allclose(euler(rotation(a)), a, atol=1e-14)


def test_forward_dynamics_agrees_with_the_numeric_reference(plant):
    """MuJoCo's soft loop constraints (impedance 0.9999) bound the agreement at about
    1e-4 of the acceleration; measured 2.8e-4 at worst, 4.5e-5 median (docs/python.md)."""
    errors = mujoco_agreement.forward_dynamics_errors(plant, rspm.Model(implementation="numeric"), 200)
    assert errors.max() < 5e-4
    assert np.median(errors) < 1e-4


def test_a_passive_drop_follows_the_numeric_reference(plant):
    reference = rspm.Model(implementation="numeric")
    drop = mujoco_agreement.rk4_drop(reference)
    worst, excursion = mujoco_agreement.drop_error(plant, drop)
    # It falls a long way (0.4 rad in 0.2 s) and stays within 1e-7 rad of the reference.
    assert excursion > 0.3
    assert worst < 1e-7


def test_a_short_cosimulation_agrees_with_rspms_simulator(repository):
    path = repository / "scenarios/table4-upper.toml"
    scenario = rspm.Scenario(path)
    rk4 = rspm.simulate(path, ["stbc"])["stbc"]
    run = cosim_mujoco.cosimulate(scenario, "stbc", duration=0.3)
    assert run["stable"] and len(run["t"]) == 300
    np.testing.assert_array_equal(run["t"], rk4["t"][:300])
    # The same controller and noise on two plants: the poses agree to the plants' difference.
    assert np.max(np.abs(run["x"] - rk4["x"][:300])) < 1e-6
    assert run["max_violation_m"] < 1e-8
    assert mujoco.__version__ == "3.17.0"


def test_mujocos_logs_of_the_real_robot_identify_it(rspm_bin, tmp_path):
    """MuJoCo's logs at 0.1 % noise with the encoder's quantum, through
    `rspm validate-identification --plant-logs`: the base parameters within 3 % of the
    largest (MuJoCo's friction is a constraint, not rspm's smoothed term: 1.6 % measured),
    the held-out torque NRMSE a fifth of the nominal model's or less (a tenth measured), and
    CTC believing MuJoCo's identified model within 5 % of believing the true one."""
    manifest = identification_mujoco.write_logs(tmp_path / "logs", levels=[1e-3])
    out = tmp_path / "out"
    run_cli(rspm_bin, "validate-identification", "--plant-logs", str(manifest), "--out", str(out))
    result = json.loads((out / "validation.json").read_text())
    # The example's levels and quantum are the study's own plant's.
    rsp_sim = [c for c in result["cases"] if c["plant"] == "rsp-sim"]
    assert [c["noise"] for c in rsp_sim] == identification_mujoco.LEVELS
    assert all(c["quantum_deg"] == (identification_mujoco.QUANTUM_DEG if c["noise"] else 0.0) for c in rsp_sim)
    (case,) = [c for c in result["cases"] if c["plant"].startswith("MuJoCo")]
    assert case["plant"] == f"MuJoCo {mujoco.__version__}" and case["noise"] == 1e-3
    assert case["worst_error"] < 0.03
    held = case["held_out_nrmse"]
    assert max(held["identified"]) < 0.2 * min(held["nominal"])
    ctc = {t["believed"]: t["max_err_deg"] for t in result["tracking"] if t["controller"] == "ctc"}
    mujoco_identified = ctc["identified (MuJoCo 3.17.0, noise 0.1 %)"]
    assert abs(mujoco_identified - ctc["true"]) < 0.05 * ctc["true"]
    assert mujoco_identified < 0.8 * ctc["nominal"]
