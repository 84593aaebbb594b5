"""Co-simulation with MuJoCo as the plant (the paper's Fig. 10 architecture).

The robot assembled in MuJoCo from the scenario's plant model (``Scenario.plant_mjcf``),
the controller outside it through rspm's bindings, exchanging measurements and torques
every control tick (1 kHz): at each tick the platform's pose and rate are read from
MuJoCo's platform body, measured with the scenario's seeded noise (``Scenario.sensor``),
the controller computes torques on its own model, and MuJoCo integrates with those torques
held (zero-order hold) plus the scenario's disturbance, which is evaluated at every MuJoCo
step. rspm's own simulator runs the same scenario (RK4 on the generated model) for the
comparison.

Run (Table IV, three scenarios, four controllers; about a minute on a shared 2-core machine):

    .venv/bin/python examples/python/cosim_mujoco.py
    .venv/bin/python examples/python/cosim_mujoco.py --scenario scenarios/table4-upper.toml \\
        --controller stbc --duration 2

It prints the table of max and mean |e_x| [deg] per controller, RK4 beside MuJoCo, and
writes one figure per scenario (``--figures DIR``, default ``docs/figures``) with both error
histories overlaid.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import rspm
from rspm.mujoco_plant import MujocoPlant

REPOSITORY = Path(__file__).resolve().parents[2]
TABLE_IV = ["table4-upper", "table4-lower", "table4-disturbance"]
CONTROLLERS = ["stbc", "ctc", "smc", "smc-tde"]


def cosimulate(scenario: rspm.Scenario, controller: str, duration: float | None = None) -> dict:
    """One controller's run of ``scenario`` on MuJoCo, from rest at home, for the
    scenario's duration or ``duration`` [s]. Returns the series ``t`` (K,), ``x_d``, ``x``,
    ``e`` (K, 3) [rad], ``tau`` (K, 3) [N·m], the figures ``max_err_deg`` and
    ``mean_err_deg`` of ``|e_x|`` (as rspm's simulator reports them), ``stable`` and the
    largest loop-closure violation [m], and what the controller measured, ``x_m`` [rad] and
    ``xdot_m`` [rad/s] (K, 3)."""
    if scenario.has_ankle:
        raise ValueError(f"{scenario.name}: the co-simulation has no ankle model")
    period = scenario.period
    plant = MujocoPlant(mjcf=scenario.plant_mjcf(timestep=period / scenario.substeps), model=scenario.plant_model())
    substeps = round(period / plant.timestep)
    ctrl = scenario.controller(controller)
    sensor = scenario.sensor()
    limit = scenario.torque_limit
    workspace = scenario.workspace
    plant.set_state(np.zeros(3), np.zeros(3))
    ticks = round((duration if duration is not None else scenario.duration) / period)
    t_s, xd_s, x_s, tau_s = (np.zeros(ticks), np.zeros((ticks, 3)), np.zeros((ticks, 3)), np.zeros((ticks, 3)))
    xm_s, xmdot_s = np.zeros((ticks, 3)), np.zeros((ticks, 3))
    violation, stable, done = 0.0, True, ticks
    for k in range(ticks):
        t = k * period
        x, xdot = plant.state()
        if np.any(np.abs(x) > workspace) or not np.all(np.isfinite(x)):
            stable, done = False, k
            break
        x_d, xdot_d, xddot_d = scenario.reference(t)
        x_m, xdot_m = sensor.measure(x, xdot)
        try:
            tau = ctrl.step(t, x_m, xdot_m, x_d, xdot_d, xddot_d)
        except rspm.ModelError:
            stable, done = False, k
            break
        if limit is not None:
            tau = np.clip(tau, -limit, limit)
        t_s[k], xd_s[k], x_s[k], tau_s[k] = t, x_d, x, tau
        xm_s[k], xmdot_s[k] = x_m, xdot_m
        for j in range(substeps):
            plant.step(tau + scenario.disturbance(t + j * plant.timestep))
        violation = max(violation, plant.constraint_violation())
    e = x_s[:done] - xd_s[:done]  # z1 = x - x_d, as rspm.simulate's e (docs/model.md §8)
    err_deg = np.degrees(np.linalg.norm(e, axis=1))
    return {
        "t": t_s[:done],
        "x_d": xd_s[:done],
        "x": x_s[:done],
        "e": e,
        "tau": tau_s[:done],
        "x_m": xm_s[:done],
        "xdot_m": xmdot_s[:done],
        "max_err_deg": float(err_deg.max()) if done else float("nan"),
        "mean_err_deg": float(err_deg.mean()) if done else float("nan"),
        "stable": stable,
        "max_violation_m": violation,
    }


def figure(name: str, rk4: dict, cosim: dict, path: Path) -> None:
    """|e_x| [deg] of every controller, rspm's RK4 plant solid and MuJoCo dashed (they
    overlap), and below the distance between the two plants' poses [deg]."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, below) = plt.subplots(2, 1, figsize=(9, 6.5), dpi=110, sharex=True, height_ratios=[2, 1])
    for i, c in enumerate(cosim):
        color = f"C{i}"
        r, m = rk4[c], cosim[c]
        ax.plot(r["t"], np.degrees(np.linalg.norm(r["e"], axis=1)), color=color, lw=1.6, label=f"{c} (RK4)")
        ax.plot(m["t"], np.degrees(np.linalg.norm(m["e"], axis=1)), color="k", lw=0.7, ls="--", label="MuJoCo" if i == 0 else None)
        k = min(len(m["x"]), len(r["x"]))
        apart = np.degrees(np.linalg.norm(m["x"][:k] - r["x"][:k], axis=1))
        below.plot(m["t"][:k], np.maximum(apart, 1e-12), color=color, lw=1.0, label=c)
    ax.set_yscale("log")
    ax.set_ylabel("|e_x| [deg]")
    ax.set_title(f"{name}: tracking error on rspm's RK4 plant (colour) and on MuJoCo (black dashed)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(ncol=5, fontsize=8)
    below.set_yscale("log")
    below.set_xlabel("t [s]")
    below.set_ylabel("|x_MuJoCo - x_RK4| [deg]")
    below.grid(True, which="both", alpha=0.3)
    below.legend(ncol=4, fontsize=8)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description="Table IV co-simulated with MuJoCo as the plant")
    parser.add_argument("--scenario", action="append", help="scenario file (default: Table IV's three)")
    parser.add_argument("--controller", action="append", help="controller (default: the paper's four)")
    parser.add_argument("--duration", type=float, help="run length [s] (default: the scenario's)")
    parser.add_argument("--figures", type=Path, default=REPOSITORY / "docs/figures", help="folder of the figures")
    args = parser.parse_args()
    files = args.scenario or [str(REPOSITORY / f"scenarios/{s}.toml") for s in TABLE_IV]
    controllers = args.controller or CONTROLLERS
    print(
        "| scenario | controller | max abs(e_x) RK4 [deg] | MuJoCo | mean abs(e_x) RK4 [deg] | MuJoCo "
        "| max abs(x_MuJoCo - x_RK4) [deg] | max loop violation [m] |"
    )
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for file in files:
        scenario = rspm.Scenario(file)
        rk4 = rspm.simulate(file, controllers)
        if args.duration is not None:
            ticks = round(args.duration / scenario.period)
            for r in rk4.values():
                err = np.degrees(np.linalg.norm(r["e"][:ticks], axis=1))
                r["metrics"] = {"max_err_deg": err.max(), "mean_err_deg": err.mean()}
                r["t"], r["e"], r["x"] = r["t"][:ticks], r["e"][:ticks], r["x"][:ticks]
        cosim = {c: cosimulate(scenario, c, args.duration) for c in controllers}
        for c in controllers:
            r, m = rk4[c]["metrics"], cosim[c]
            mark = "" if m["stable"] else " (unstable)"
            k = min(len(m["x"]), len(rk4[c]["x"]))
            apart = np.degrees(np.max(np.linalg.norm(m["x"][:k] - rk4[c]["x"][:k], axis=1)))
            print(
                f"| {scenario.name} | {c} | {r['max_err_deg']:.4f} | {m['max_err_deg']:.4f}{mark} | "
                f"{r['mean_err_deg']:.4f} | {m['mean_err_deg']:.4f} | {apart:.1e} | {m['max_violation_m']:.1e} |"
            )
        figure(scenario.name, rk4, cosim, args.figures / f"cosim-{scenario.name}.png")


if __name__ == "__main__":
    main()
