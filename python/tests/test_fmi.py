"""rspm's FMUs in an FMI tool nobody here wrote: fmpy validates each `rspm export-fmu`
unit, and its co-simulation of a plant FMU and a controller FMU at 1 kHz reproduces
`rspm simulate`'s Table IV runs bit for bit (docs/fmi.md)."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from conftest import REPOSITORY, run_cli

sys.path.insert(0, str(REPOSITORY / "examples" / "fmi"))
import cosimulate  # noqa: E402

TABLE_IV = ("table4-lower", "table4-upper", "table4-disturbance")
CONTROLLERS = ("stbc", "ctc", "smc", "smc-tde")
# With the ankle, the compensating controllers (LPM, RLPM) and the safety supervisor.
SUPERVISED = "supervised-table5-case1"
SCENARIOS = {**{name: CONTROLLERS for name in TABLE_IV}, SUPERVISED: ("stbc+lpm", "stbc+rlpm", "ctc+rlpm")}


@pytest.fixture(scope="module")
def units(rspm_bin, tmp_path_factory):
    """Every scenario's plant FMU and its controllers' FMUs, and rspm simulate's runs of
    them."""
    out = tmp_path_factory.mktemp("fmi")
    made = {}
    for name, names in SCENARIOS.items():
        scenario = str(REPOSITORY / "scenarios" / f"{name}.toml")
        plant = out / f"{name}-plant.fmu"
        run_cli(rspm_bin, "export-fmu", scenario, "--kind", "plant", "--out", str(plant))
        controllers = {}
        for c in names:
            fmu = out / f"{name}-{c}.fmu"
            run_cli(rspm_bin, "export-fmu", scenario, "--kind", "controller", "--controller", c, "--out", str(fmu))
            controllers[c] = fmu
        runs = out / f"{name}-simulate"
        run_cli(rspm_bin, "simulate", "--scenario", scenario, *sum((["--controller", c] for c in names), []), "--out", str(runs))
        made[name] = (plant, controllers, runs)
    return made


def test_fmpy_validates_every_unit(units):
    for plant, controllers, _ in units.values():
        for fmu in (plant, *controllers.values()):
            assert validate_fmu(str(fmu)) == [], fmu.name


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_the_cosimulation_is_rspm_simulate_bit_for_bit(units, scenario):
    plant, controllers, runs = units[scenario]
    results = {r["controller"]: r for r in json.loads((runs / "results.json").read_text())}
    for c, fmu in controllers.items():
        run = cosimulate.cosimulate(str(fmu), str(plant))
        csv = np.genfromtxt(runs / f"{scenario}-{c}.csv", delimiter=",", names=True)
        axes = cosimulate.AXES
        simulated_x = np.column_stack([csv[f"x_{a}_rad"] for a in axes])
        simulated_tau = np.column_stack([csv[f"tau{i}_nm"] for i in (1, 2, 3)])
        simulated_x_d = np.column_stack([csv[f"xd_{a}_rad"] for a in axes])
        assert len(run["t"]) == len(csv), c
        # Every tick's pose, reference and torques: the same doubles.
        assert np.array_equal(run["x"], simulated_x), f"{scenario} {c}: pose"
        assert np.array_equal(run["x_d"], simulated_x_d), f"{scenario} {c}: reference"
        assert np.array_equal(run["tau"], simulated_tau), f"{scenario} {c}: torques"
        peak, mean = cosimulate.errors_deg(run)
        metrics = results[c]
        assert math.isclose(peak, metrics["max_err_deg"], rel_tol=0, abs_tol=1e-9), (c, peak, metrics)
        assert math.isclose(mean, metrics["mean_err_deg"], rel_tol=0, abs_tol=1e-9), (c, mean, metrics)


def test_a_unit_refuses_a_wrong_step_and_names_why(units):
    from fmpy.fmi2 import (
        calloc,
        fmi2CallbackAllocateMemoryTYPE,
        fmi2CallbackFreeMemoryTYPE,
        fmi2CallbackFunctions,
        fmi2CallbackLoggerTYPE,
        free,
    )

    messages = []

    def logger(environment, instance, status, category, message):
        messages.append((status, message.decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    plant, _, _ = units["table4-upper"]
    unit = cosimulate.Unit(str(plant), "plant", 1.0, callbacks=callbacks)
    try:
        with pytest.raises(Exception):
            unit.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.01)
    finally:
        unit.fmu.freeInstance()
    assert messages == [(3, "the communication step must be the control period 0.001 s, not 0.01 s")]
