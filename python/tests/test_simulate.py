"""simulate, Scenario, Controller, Sensor, MomentumObserver: against the rspm command,
and a loop written in Python against rspm's simulator."""

from __future__ import annotations

import csv

import numpy as np
import pytest

import rspm
from conftest import rk4_period, run_cli

CONTROLLERS = ["stbc", "ctc", "smc", "smc-tde"]


@pytest.fixture(scope="module")
def short_scenario(repository, tmp_path_factory):
    """Table IV's upper-bound scenario cut to 0.5 s."""
    text = (repository / "scenarios/table4-upper.toml").read_text()
    assert "duration_s = 10.0" in text
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    path.write_text(text.replace("duration_s = 10.0", "duration_s = 0.5"))
    return path


def test_simulate_matches_the_command(rspm_bin, short_scenario, tmp_path):
    out = tmp_path / "out"
    args = [a for c in CONTROLLERS for a in ("--controller", c)]
    run_cli(rspm_bin, "simulate", "--scenario", str(short_scenario), "--out", str(out), *args)
    runs = rspm.simulate(short_scenario, CONTROLLERS)
    assert list(runs) == CONTROLLERS
    with open(out / "summary.csv") as f:
        rows = {r["controller"]: r for r in csv.DictReader(f)}
    for name, run in runs.items():
        row, m = rows[name], run["metrics"]
        assert m["ticks"] == int(row["ticks"]) == len(run["t"]) == 500
        for key in ["max_err_deg", "max_err_at_s", "mean_err_deg", "peak_tau_nm", "roughness_nm"]:
            assert m[key] == pytest.approx(float(row[key]), rel=1e-12), (name, key)
        assert run["stable"] and run["unstable_at"] is None and run["instability"] is None
        series = np.loadtxt(out / f"table4-upper-{name}.csv", delimiter=",", skiprows=1)
        np.testing.assert_allclose(series[:, 0], run["t"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(series[:, 4:7], run["x"], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(series[:, 7:10], run["e"], rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(series[:, 13:16], run["tau"], rtol=1e-12, atol=1e-15)


def test_a_python_loop_reproduces_the_simulator(short_scenario):
    """Scenario.controller, Scenario.sensor and the plant's forward dynamics, with RK4
    written here: the simulator's run, to rounding."""
    scenario = rspm.Scenario(short_scenario)
    plant = scenario.plant_model()
    expected = rspm.simulate(short_scenario, ["stbc"])["stbc"]
    controller = scenario.controller("stbc")
    sensor = scenario.sensor()
    period = scenario.period
    x, xdot = np.zeros(3), np.zeros(3)
    for k in range(scenario.ticks):
        t = k * period
        np.testing.assert_allclose(x, expected["x"][k], rtol=0, atol=1e-12)
        x_m, xdot_m = sensor.measure(x, xdot)
        tau = controller.step(t, x_m, xdot_m, *scenario.reference(t))
        np.testing.assert_allclose(tau, expected["tau"][k], rtol=1e-9, atol=1e-12)
        x, xdot = rk4_period(scenario, plant, t, x, xdot, tau)


def test_controller_step_with_given_terms_equals_its_own_evaluation(short_scenario):
    scenario = rspm.Scenario(short_scenario)
    a, b = scenario.controller("smc"), scenario.controller("smc")
    x, xdot = np.radians([2.0, -1.0, 0.5]), np.array([0.1, -0.2, 0.05])
    terms = b.model.evaluate_terms(x, xdot)
    ref = scenario.reference(0.3)
    np.testing.assert_array_equal(a.step(0.3, x, xdot, *ref), b.step(0.3, x, xdot, *ref, terms=terms))
    # The controller's model is the scenario's perturbed one, not the plant's.
    assert not np.allclose(terms.h, scenario.plant_model().evaluate_terms(x, xdot).h)


def test_the_observer_recovers_an_unmodelled_torque():
    """A constant torque the model does not know acts on the plant: the momentum observer's
    estimate converges to it at its rate K = 50/s."""
    model = rspm.Model(implementation="numeric")
    observer = rspm.MomentumObserver(50.0, 1e-3)
    tau_ext = np.array([0.08, -0.05, 0.03])
    x, xdot = np.zeros(3), np.zeros(3)
    terms = None
    for k in range(1000):
        t = k * 1e-3
        terms = model.evaluate_terms(x, xdot, out=terms)
        observer.estimate(terms, xdot)
        # A PD hold on the model about a slow sinusoid keeps the plant in the workspace.
        x_d = 0.1 * np.sin(2 * np.pi * t) * np.array([1.0, -1.0, 0.5])
        tau = terms.g + terms.c_xdot + terms.h @ (-100.0 * (x - x_d) - 20.0 * xdot)
        observer.advance(terms, tau)
        dt = 2.5e-4
        for _ in range(4):
            a = model.forward_dynamics(x, xdot, tau + tau_ext)
            x, xdot = x + dt * xdot + 0.5 * dt * dt * a, xdot + dt * a
    # e^{-50 s^-1 · 1 s} of the start-up is gone; what is left is the discretisation.
    np.testing.assert_allclose(observer.last, tau_ext, atol=3e-3)


def test_scenario_errors_name_the_problem(short_scenario, tmp_path):
    scenario = rspm.Scenario(short_scenario)
    with pytest.raises(ValueError, match='no controller "pid"'):
        scenario.controller("pid")
    with pytest.raises(ValueError, match='no controller "pid"'):
        rspm.simulate(short_scenario, ["pid"])
    with pytest.raises(rspm.FileError, match="stbc\\+lpm"):
        rspm.simulate(short_scenario, ["stbc+lpm"])
    with pytest.raises(rspm.FileError, match="missing.toml"):
        rspm.Scenario(tmp_path / "missing.toml")
    with pytest.raises(ValueError, match="`x_d` must be 3 numbers"):
        scenario.controller("ctc").step(0.0, [0, 0, 0], [0, 0, 0], [0, 0], [0, 0, 0], [0, 0, 0])
    with pytest.raises(ValueError, match="`gain` must be positive"):
        rspm.MomentumObserver(-1.0, 1e-3)
