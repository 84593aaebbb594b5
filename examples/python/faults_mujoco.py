"""Faults with MuJoCo as the plant: a subset of ``rspm faults``' catalogue, supervised.

Each fault is injected into a scenario without an ankle (the MuJoCo co-simulation has no
ankle model, so the catalogue's spasm, a pulse of the ankle's resistance, is not in the
subset), by default Table IV's disturbance scenario (the nominal model, the sensor's
noise, the joint-space disturbance), with the example patient's profile enforced, and run
twice: on rspm's own simulator (``rspm.simulate``: RK4 on the generated model) and on
MuJoCo through the bindings, the loop written here with the same sensor noise, the same
fault transforms (``Scenario.faults``) and the same supervisor (``Scenario.supervisor``)
between the controller and the plant. The figures of each run are those of
``rspm faults`` (docs/safety.md): the largest excursion beyond the soft and the hard range
[deg], the largest speed [deg/s], the detection latency from the fault's start [ms], the
time to rest [s] and the peak torque [N·m], and how the run ended (a run leaving the
workspace box ends there, on both plants without the pose beyond it).

Run (about a minute on a shared 2-core machine):

    .venv/bin/python examples/python/faults_mujoco.py
    .venv/bin/python examples/python/faults_mujoco.py --controller ctc --fault lost --json out.json
    .venv/bin/python examples/python/faults_mujoco.py --base scenarios/table4-upper.toml

It prints one Markdown table, rspm's plant beside MuJoCo for each fault.
"""

from __future__ import annotations

import argparse
import json
import math
import tempfile
from pathlib import Path

import numpy as np

import rspm
from rspm.mujoco_plant import MujocoPlant

REPOSITORY = Path(__file__).resolve().parents[2]
BASE = REPOSITORY / "scenarios/table4-disturbance.toml"
PROFILE = REPOSITORY / "scenarios/patients/example.toml"

#: When each fault starts [s]: after the reference's 2 s ramp, mid-motion.
FAULT_START_S = 3.0

#: The subset: the catalogue's faults that need no ankle, as ``[[faults]]`` tables.
FAULTS = {
    "freeze": {"kind": "freeze"},
    "spike": {"kind": "spike", "axis": "theta", "size_deg": 5.0},
    "nan": {"kind": "nan", "axis": "theta", "end_s": FAULT_START_S + 0.05},
    "drift": {"kind": "drift", "axis": "theta", "rate_deg_s": 20.0},
    "lost": {"kind": "lost", "actuator": 1},
    "reversed": {"kind": "reversed", "actuator": 3},
    "late": {"kind": "late", "end_s": FAULT_START_S + 0.03},
    "reference": {"kind": "reference", "axis": "theta", "offset_deg": 40.0},
}


def scenario_file(base: Path, fault: str, folder: Path) -> Path:
    """The scenario file ``base`` with the example profile and ``fault``."""
    text = base.read_text()
    table = {"start_s": FAULT_START_S, **FAULTS[fault]}
    lines = [f"{k} = {json.dumps(v)}" for k, v in table.items()]
    text += f"\n[safety]\nprofile = {json.dumps(str(PROFILE))}\n\n[[faults]]\n" + "\n".join(lines) + "\n"
    path = folder / f"faults-{fault}.toml"
    path.write_text(text)
    return path


def cosimulate(scenario: rspm.Scenario, controller: str) -> dict:
    """``controller``'s supervised run of ``scenario`` on MuJoCo, from rest at home, as
    rspm's simulator runs it: at each tick the reference moved by the reference faults;
    at a tick the loop misses, the last torques held; otherwise the platform measured with
    the seeded noise, the sensor faults applied, and the controller's torques through the
    supervisor, clipped at the torque limit; the actuator faults on what reaches MuJoCo.
    Returns the series ``t`` (K,), ``x``, ``xdot`` (K, 3), ``tau`` (K, 3) applied and the
    supervisor's ``supervisor_state`` and ``supervisor_fault`` (K,), up to the tick before
    the platform left the workspace box if it did (as rspm's runs end), and ``outcome``."""
    if scenario.has_ankle or scenario.measurement != "pose-and-rate":
        raise ValueError(f"{scenario.name}: the co-simulation has no ankle and measures the rate")
    period = scenario.period
    plant = MujocoPlant(mjcf=scenario.plant_mjcf(timestep=period / scenario.substeps), model=scenario.plant_model())
    substeps = round(period / plant.timestep)
    ctrl = scenario.controller(controller)
    sensor, faults, supervisor = scenario.sensor(), scenario.faults(), scenario.supervisor()
    limit = scenario.torque_limit
    plant.set_state(np.zeros(3), np.zeros(3))
    ticks = scenario.ticks
    out = {key: np.full((ticks, 3), np.nan) for key in ("x", "xdot", "tau")}
    out["t"] = np.arange(ticks) * period
    states, found = [], []
    sent, state, done, outcome = np.zeros(3), "running", ticks, "completed"
    for k in range(ticks):
        t = k * period
        x, xdot = plant.state()
        if np.any(np.abs(x) > scenario.workspace) or not np.all(np.isfinite(x)):
            # As rspm's runs end: the pose beyond the box is the outcome's, not a sample's.
            done, outcome = k, f"left the workspace at t = {t:.3f} s"
            break
        x_d, xdot_d, xddot_d = faults.refer(t, *scenario.reference(t))
        fault = None
        if not faults.late(t):
            x_m, xdot_m = faults.sense(t, *sensor.measure(x, xdot))
            decision = supervisor.tick(ctrl, t, x_m, xdot_m, x_d, xdot_d, xddot_d)
            sent = decision.tau if limit is None else np.clip(decision.tau, -limit, limit)
            state, fault = decision.state, decision.fault
        tau = faults.actuate(t, sent)
        out["x"][k], out["xdot"][k], out["tau"][k] = x, xdot, tau
        states.append(state)
        found.append(fault)
        for j in range(substeps):
            plant.step(tau + scenario.disturbance(t + j * plant.timestep))
    out = {key: value[:done] for key, value in out.items()}
    out["supervisor_state"], out["supervisor_fault"], out["outcome"] = states, found, outcome
    return out


def figures(run: dict, profile: dict, start: float) -> dict:
    """``rspm faults``' figures of a run: excursions beyond the profile's ranges [deg], the
    largest speed [deg/s], the first response (a fault, or the torques shaped) from
    ``start`` [ms], the first tick holding from ``start`` [s], the peak torque [N·m]."""

    def beyond(lower: np.ndarray, upper: np.ndarray) -> float:
        x = run["x"]
        return math.degrees(max(0.0, float(np.nanmax(np.maximum(x - upper, lower - x)))))

    t = run["t"]
    after = t >= start - 1e-12
    respond = [
        ti
        for ti, s, f, a in zip(t, run["supervisor_state"], run["supervisor_fault"], after)
        if a and (f is not None or s == "limiting")
    ]
    holding = [ti for ti, s, a in zip(t, run["supervisor_state"], after) if a and s == "holding"]
    return {
        "max_hard_excursion_deg": beyond(profile["hard_lower"], profile["hard_upper"]),
        "max_soft_excursion_deg": beyond(profile["soft_lower"], profile["soft_upper"]),
        "max_speed_deg_s": math.degrees(float(np.nanmax(np.abs(run["xdot"])))),
        "detect_ms": (respond[0] - start) * 1e3 if respond else None,
        "rest_s": holding[0] - start if holding else None,
        "peak_tau_nm": float(np.nanmax(np.abs(run["tau"]))),
        "outcome": run["outcome"],
    }


def study(base: Path, faults: list[str], controller: str) -> list[dict]:
    """Each fault's figures on rspm's plant and on MuJoCo."""
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for fault in faults:
            path = scenario_file(base, fault, Path(folder))
            scenario = rspm.Scenario(path)
            profile = scenario.supervisor().profile
            rk4 = rspm.simulate(path, [controller])[controller]
            rk4["outcome"] = (
                "completed" if rk4["stable"] else f"ended at t = {rk4['unstable_at']:.3f} s: {rk4['instability']}"
            )
            mujoco = cosimulate(scenario, controller)
            rows.append(
                {
                    "scenario": scenario.name,
                    "fault": fault,
                    "controller": controller,
                    "rspm": figures(rk4, profile, FAULT_START_S),
                    "mujoco": figures(mujoco, profile, FAULT_START_S),
                    "first_fault": {
                        "rspm": next((f for f in rk4["supervisor_fault"] if f is not None), None),
                        "mujoco": next((f for f in mujoco["supervisor_fault"] if f is not None), None),
                    },
                }
            )
    return rows


def markdown(rows: list[dict]) -> str:
    """The table: each figure on rspm's plant, then on MuJoCo."""

    def cell(v: float | None, digits: int) -> str:
        return "–" if v is None else f"{v:.{digits}f}"

    def ended(f: dict) -> str:
        return "no" if f["outcome"] == "completed" else f["outcome"]

    head = (
        "| fault | controller | first fault (rspm / MuJoCo) | beyond hard [deg] | beyond soft [deg] "
        "| max speed [deg/s] | detected [ms] | at rest [s] | peak torque [N·m] | ended early |\n"
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n"
    )
    body = ""
    for r in rows:
        a, b = r["rspm"], r["mujoco"]
        pair = lambda key, digits: f"{cell(a[key], digits)} / {cell(b[key], digits)}"  # noqa: E731
        body += (
            f"| {r['fault']} | {r['controller']} | {r['first_fault']['rspm']} / {r['first_fault']['mujoco']} "
            f"| {pair('max_hard_excursion_deg', 4)} | {pair('max_soft_excursion_deg', 4)} "
            f"| {pair('max_speed_deg_s', 2)} | {pair('detect_ms', 0)} | {pair('rest_s', 3)} "
            f"| {pair('peak_tau_nm', 3)} | {ended(a)} / {ended(b)} |\n"
        )
    return head + body


def main() -> None:
    parser = argparse.ArgumentParser(description="rspm faults' subset with MuJoCo as the plant, supervised")
    parser.add_argument("--fault", action="append", choices=sorted(FAULTS), help="fault (default: the whole subset)")
    parser.add_argument("--controller", default="stbc", choices=rspm.CONTROLLERS, help="controller (default stbc)")
    parser.add_argument("--base", type=Path, default=BASE, help="scenario without an ankle (default table4-disturbance)")
    parser.add_argument("--json", type=Path, help="also write the rows as JSON here")
    args = parser.parse_args()
    rows = study(args.base, args.fault or list(FAULTS), args.controller)
    print(markdown(rows), end="")
    if args.json:
        args.json.write_text(json.dumps(rows, indent=2) + "\n")


if __name__ == "__main__":
    main()
