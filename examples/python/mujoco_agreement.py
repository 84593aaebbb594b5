"""MuJoCo against rspm's numeric reference: the measurement behind the MJCF's solver
settings (docs/python.md).

1. Forward dynamics at seeded workspace states with seeded torques: MuJoCo's platform
   acceleration mapped to xddot against the numeric reference's, relative error.
2. A passive drop from home under gravity over 0.2 s: MuJoCo's platform pose against the
   numeric reference integrated by RK4 at 0.05 ms.

Run: .venv/bin/python examples/python/mujoco_agreement.py [--states N] [--sweep]
(--sweep tries the integrators, steps and impedances the choice was made from).
"""

from __future__ import annotations

import argparse

import numpy as np

import rspm
from rspm.mujoco_plant import MujocoPlant

#: The workspace box the seeded states are drawn from [rad] (Table IV's motions stay in it).
WORKSPACE = np.radians([25.0, 25.0, 15.0])
#: The largest seeded rate [rad/s] and torque [N·m].
MAX_RATE, MAX_TORQUE = 2.0, 2.0
DROP_S = 0.2


def seeded_states(n: int, seed: int = 15):
    """``n`` states ``(x, xdot)`` and torques, uniform in the workspace box."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1, 1, (n, 3)) * WORKSPACE
    xdot = rng.uniform(-1, 1, (n, 3)) * MAX_RATE
    tau = rng.uniform(-1, 1, (n, 3)) * MAX_TORQUE
    return x, xdot, tau


def forward_dynamics_errors(plant: MujocoPlant, reference: rspm.Model, n: int) -> np.ndarray:
    """``|xddot_mujoco − xddot_ref| / |xddot_ref|`` at ``n`` seeded states."""
    x, xdot, tau = seeded_states(n)
    expected = reference.forward_dynamics(x, xdot, tau)
    errors = np.empty(n)
    for i in range(n):
        plant.set_state(x[i], xdot[i])
        plant.data.ctrl[:] = tau[i]
        errors[i] = np.linalg.norm(plant.xddot() - expected[i]) / np.linalg.norm(expected[i])
    return errors


def rk4_drop(reference: rspm.Model, duration: float = DROP_S, dt: float = 5e-5):
    """The numeric reference released at rest at home with zero torques, by RK4:
    times (K,) and poses (K, 3)."""
    y = np.zeros(6)
    zero = np.zeros(3)

    def f(y):
        return np.concatenate([y[3:], reference.forward_dynamics(y[:3], y[3:], zero)])

    steps = round(duration / dt)
    xs = [y[:3].copy()]
    for _ in range(steps):
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        xs.append(y[:3].copy())
    return np.arange(steps + 1) * dt, np.array(xs)


def mujoco_drop(plant: MujocoPlant, times: np.ndarray) -> np.ndarray:
    """MuJoCo released at rest at home with zero torques: poses (K, 3) at ``times``."""
    plant.set_state(np.zeros(3), np.zeros(3))
    out = []
    for t in times:
        while plant.time < t - 1e-12:
            plant.step(np.zeros(3))
        out.append(plant.state()[0])
    return np.array(out)


def drop_error(plant: MujocoPlant, reference_drop) -> tuple[float, float]:
    """Max over the drop of ``|x_mujoco − x_ref|`` [rad], and the reference's largest
    excursion ``|x_ref|`` [rad], at the reference's samples every 10 ms."""
    t, x_ref = reference_drop
    every = max(1, round(0.01 / (t[1] - t[0])))
    t, x_ref = t[::every], x_ref[::every]
    x = mujoco_drop(plant, t)
    return float(np.max(np.linalg.norm(x - x_ref, axis=1))), float(np.max(np.linalg.norm(x_ref, axis=1)))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=1000)
    parser.add_argument("--sweep", action="store_true")
    args = parser.parse_args()
    reference = rspm.Model(implementation="numeric")
    drop = rk4_drop(reference)
    candidates = [{}]
    if args.sweep:
        candidates = [
            dict(integrator=i, timestep=dt, solref=[2 * dt, 1.0], solimp=[d, d, 0.001, 0.5, 2])
            for i in ("Euler", "implicitfast", "RK4")
            for dt in (1e-3, 5e-4, 2.5e-4)
            for d in (0.999, 0.9999)
        ]
    print("| integrator | timestep [ms] | solref | solimp d | FD rel. error max | median | drop max |x - x_ref| [rad] | drop excursion [rad] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for c in candidates:
        mjcf = rspm.export_mjcf(**c)
        plant = MujocoPlant(mjcf=mjcf, model=reference)
        errors = forward_dynamics_errors(plant, reference, args.states)
        drop_max, excursion = drop_error(plant, drop)
        o = plant.mj.opt
        solref = plant.mj.eq_solref[0]
        print(
            f"| {('Euler', 'RK4', 'implicit', 'implicitfast')[o.integrator]} | {o.timestep * 1e3:g} | "
            f"{solref[0]:g} {solref[1]:g} | {plant.mj.eq_solimp[0][0]:g} | {errors.max():.2e} | "
            f"{np.median(errors):.2e} | {drop_max:.2e} | {excursion:.3f} |"
        )


if __name__ == "__main__":
    main()
