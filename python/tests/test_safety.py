"""Supervisor, Decision, Faults and a supervised simulate: a loop written in Python against
rspm's supervised simulator, the supervisor's answers and refusals, and the fault subset
with MuJoCo as the plant against rspm's own plant."""

from __future__ import annotations

import json
import math
import sys

import numpy as np
import pytest

import rspm
from conftest import REPOSITORY, rk4_period

sys.path.insert(0, str(REPOSITORY / "examples/python"))
import faults_mujoco  # noqa: E402

PROFILE = REPOSITORY / "scenarios/patients/example.toml"


def supervised_scenario(folder, fault: dict, duration: float = 0.5):
    """Table IV's upper bound cut to ``duration``, with the example profile and ``fault``."""
    text = (REPOSITORY / "scenarios/table4-upper.toml").read_text()
    assert "duration_s = 10.0" in text
    text = text.replace("duration_s = 10.0", f"duration_s = {duration}")
    text += f"\n[safety]\nprofile = {json.dumps(str(PROFILE))}\n\n[[faults]]\n"
    text += "".join(f"{k} = {json.dumps(v)}\n" for k, v in fault.items())
    path = folder / "supervised.toml"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "fault",
    [
        {"kind": "spike", "start_s": 0.3, "axis": "theta", "size_deg": 5.0},
        {"kind": "late", "start_s": 0.3, "end_s": 0.33},
        {"kind": "lost", "start_s": 0.3, "actuator": 2},
    ],
    ids=["spike", "late", "lost"],
)
def test_a_supervised_python_loop_reproduces_the_simulator(tmp_path, fault):
    """Scenario.supervisor, Scenario.faults, Supervisor.tick and RK4 written here: the
    supervised simulator's run with the fault, its torques, poses and states."""
    path = supervised_scenario(tmp_path, fault)
    scenario = rspm.Scenario(path)
    expected = rspm.simulate(path, ["stbc"])["stbc"]
    assert expected["stable"]
    plant, controller = scenario.plant_model(), scenario.controller("stbc")
    sensor, faults, supervisor = scenario.sensor(), scenario.faults(), scenario.supervisor()
    assert supervisor.state == "running" and supervisor.cause is None
    period = scenario.period
    x, xdot, sent, state = np.zeros(3), np.zeros(3), np.zeros(3), "running"
    states, found = [], []
    for k in range(scenario.ticks):
        t = k * period
        np.testing.assert_allclose(x, expected["x"][k], rtol=0, atol=1e-12)
        reference = faults.refer(t, *scenario.reference(t))
        fault_here = None
        if not faults.late(t):
            x_m, xdot_m = faults.sense(t, *sensor.measure(x, xdot))
            decision = supervisor.tick(controller, t, x_m, xdot_m, *reference)
            sent, state, fault_here = decision.tau, decision.state, decision.fault
        tau = faults.actuate(t, sent)
        np.testing.assert_allclose(tau, expected["tau"][k], rtol=1e-9, atol=1e-12)
        states.append(state)
        found.append(fault_here)
        x, xdot = rk4_period(scenario, plant, t, x, xdot, tau)
    assert states == expected["supervisor_state"]
    assert found == expected["supervisor_fault"]
    first = {"spike": "jump", "late": "late_tick", "lost": "interaction"}[fault["kind"]]
    at, name, message = supervisor.cause
    assert name == first and message
    assert found.index(first) == round(at / period)
    assert supervisor.state in ("stopping", "holding", "compliant")


def test_a_supervisor_of_a_profile_file_finds_a_spike_and_refuses_to_resume_while_moving():
    supervisor = rspm.Supervisor(PROFILE, 1e-3)
    p = supervisor.profile
    np.testing.assert_array_equal(p["hard_upper"], np.radians([24.0, 35.0, 18.0]))
    np.testing.assert_array_equal(p["max_speed"], np.radians([60.0] * 3))
    assert (p["spasm_magnitude"], p["spasm_rate"]) == (4.0, 300.0)
    model = rspm.Model()
    x, xdot = np.zeros(3), np.zeros(3)
    decisions = []
    for k in range(20):
        seen = x + np.array([0.0, math.radians(5.0), 0.0]) if k == 10 else x
        tau = model.dynamics(x, xdot, np.zeros(3))["tau"]
        decisions.append(supervisor.step(model, k * 1e-3, seen, xdot, tau))
    assert [d.fault for d in decisions[:10]] == [None] * 10
    assert all(d.state == "running" for d in decisions[:10])
    # Gravity held at rest, the supervisor's torques are the model's.
    np.testing.assert_allclose(decisions[0].tau, model.dynamics(x, xdot, np.zeros(3))["tau"], rtol=1e-12)
    spike = decisions[10]
    assert (spike.fault, spike.state) == ("jump", "stopping")
    assert "theta jumped 0.0872" in spike.message
    assert "state='stopping'" in repr(spike)
    with pytest.raises(ValueError, match="cannot resume: the platform moves at 0.5 rad/s"):
        supervisor.reset(0.02, x, np.array([0.0, 0.5, 0.0]))
    with pytest.raises(ValueError, match="lies outside the hard range"):
        supervisor.reset(0.02, np.array([0.0, 0.7, 0.0]), xdot)
    assert supervisor.state in ("stopping", "holding", "compliant")
    supervisor.reset(0.02, x, xdot)
    assert supervisor.state == "running" and supervisor.cause is None


def test_a_supervisor_refuses_a_bad_period_and_a_bad_profile(tmp_path):
    with pytest.raises(ValueError, match="500 to 10000 Hz"):
        rspm.Supervisor(PROFILE, 0.01)
    bad = tmp_path / "bad.toml"
    bad.write_text(PROFILE.read_text().replace("upper_deg = [24, 35, 18]", "upper_deg = [24, 45, 18]"))
    with pytest.raises(rspm.FileError, match=r"hard\.upper.*theta|theta.*hard\.upper|45"):
        rspm.Supervisor(bad, 1e-3)
    with pytest.raises(rspm.FileError, match="cannot read"):
        rspm.Supervisor(tmp_path / "missing.toml", 1e-3)


def test_simulate_reports_the_supervisors_columns_only_when_supervised(repository):
    plain = rspm.Scenario(repository / "scenarios/table5-case1.toml")
    assert plain.supervisor() is None
    path = repository / "scenarios/supervised-table5-case1.toml"
    run = rspm.simulate(path, ["stbc+rlpm"])["stbc+rlpm"]
    assert len(run["supervisor_state"]) == len(run["t"]) == len(run["supervisor_fault"])
    assert set(run["supervisor_state"]) <= {"running", "limiting"}
    assert all(f is None for f in run["supervisor_fault"])
    short = rspm.simulate(repository / "scenarios/table4-upper.toml", ["stbc"])["stbc"]
    assert short["supervisor_state"] is None and short["supervisor_fault"] is None


def test_the_fault_subset_on_mujoco_agrees_with_rspms_plant():
    """The subset of examples/python/faults_mujoco.py that needs no ankle, on Table IV's
    disturbance scenario: the supervisor finds the same fault at the same tick on both
    plants; where the sensor's fault is transient or the loop is late, neither run leaves
    the hard range; the runs' figures agree to the plants' difference."""
    rows = faults_mujoco.study(faults_mujoco.BASE, ["spike", "late", "lost"], "stbc")
    for row in rows:
        a, b = row["rspm"], row["mujoco"]
        assert row["first_fault"]["rspm"] == row["first_fault"]["mujoco"], row
        assert a["detect_ms"] == pytest.approx(b["detect_ms"], abs=1e-9), row
        assert a["detect_ms"] <= 30.0 + 1e-9, row
        if row["fault"] in ("spike", "late"):
            assert a["max_hard_excursion_deg"] == b["max_hard_excursion_deg"] == 0.0, row
            assert a["outcome"] == b["outcome"] == "completed", row
            assert a["max_speed_deg_s"] == pytest.approx(b["max_speed_deg_s"], abs=0.1), row
    assert [r["first_fault"]["rspm"] for r in rows] == ["jump", "late_tick", "interaction"]
