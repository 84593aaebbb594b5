"""A co-simulation master in fmpy: a controller FMU and a plant FMU of `rspm export-fmu`
connected at the scenario's control period, the controller stepped first (Gauss-Seidel),
as `rspm simulate` closes its loop (docs/fmi.md).

    python examples/fmi/cosimulate.py CONTROLLER.fmu PLANT.fmu [--figure FILE.png RUN.csv]

prints max and mean |e_x| [deg]; with --figure, draws the co-simulation beside the run CSV
of `rspm simulate`.
"""

import argparse
import math

import ctypes
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2ValueReference

AXES = ("phi", "theta", "psi")


class Unit:
    """One FMU instance, its variables by name, initialized at t = 0."""

    def __init__(self, path, name, stop, callbacks=None):
        md = read_model_description(path)
        self.description = md
        self.refs = {v.name: v.valueReference for v in md.modelVariables}
        self.step_size = float(md.defaultExperiment.stepSize)
        self.fmu = FMU2Slave(
            guid=md.guid,
            unzipDirectory=extract(path),
            modelIdentifier=md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=callbacks)
        self.fmu.setupExperiment(startTime=0.0, stopTime=stop)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def port(self, names):
        """The value references of `names` and a buffer of their values, for `get` and
        `set` (made once: a tick then converts nothing)."""
        refs = (fmi2ValueReference * len(names))(*(self.refs[n] for n in names))
        return refs, (ctypes.c_double * len(names))()

    def get(self, port):
        """The values at `port` (into its buffer)."""
        refs, values = port
        self.fmu.fmi2GetReal(self.fmu.component, refs, len(refs), values)
        return values

    def set(self, port, values):
        """Sets the values at `port`."""
        refs, buffer = port
        buffer[:] = values
        self.fmu.fmi2SetReal(self.fmu.component, refs, len(refs), buffer)

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()


def cosimulate(controller_fmu, plant_fmu, duration=None):
    """The closed loop over `duration` [s] (default: the FMUs' stop time): per tick the
    time [s], the true pose [rad], the reference [rad] and the torques [N.m]."""
    stop = duration or float(read_model_description(plant_fmu).defaultExperiment.stopTime)
    controller = Unit(controller_fmu, "controller", stop)
    plant = Unit(plant_fmu, "plant", stop)
    h = plant.step_size
    # The plant's measured and true state; the controller's inputs; its torques and
    # reference; the plant's torques.
    state = plant.port(
        [f"x_measured_{a}" for a in AXES] + [f"xdot_measured_{a}" for a in AXES] + [f"x_{a}" for a in AXES]
    )
    inputs = controller.port([f"x_{a}" for a in AXES] + [f"xdot_{a}" for a in AXES])
    command = controller.port(["tau_1", "tau_2", "tau_3"] + [f"reference_{a}" for a in AXES])
    torques = plant.port(["tau_1", "tau_2", "tau_3"])
    ticks = int(round(stop / h))
    t, x, x_d, tau = np.zeros(ticks), np.zeros((ticks, 3)), np.zeros((ticks, 3)), np.zeros((ticks, 3))
    step = (controller.fmu.doStep, plant.fmu.doStep)
    try:
        for k in range(ticks):
            now = k * h
            seen = plant.get(state)
            controller.set(inputs, seen[:6])
            step[0](now, h)
            out = controller.get(command)
            t[k] = now
            x[k] = seen[6:9]
            tau[k] = out[:3]
            x_d[k] = out[3:6]
            plant.set(torques, out[:3])
            step[1](now, h)
    finally:
        controller.close()
        plant.close()
    return {"t": t, "x": x, "x_d": x_d, "tau": tau}


def errors_deg(run):
    """Max and mean over the run of |e_x| [deg], as rspm's metrics."""
    norms = np.array([math.sqrt(sum(c * c for c in e)) for e in (run["x"] - run["x_d"])])
    return math.degrees(norms.max()), math.degrees(norms.mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("controller")
    parser.add_argument("plant")
    parser.add_argument("--figure", nargs=2, metavar=("FILE.png", "RUN.csv"))
    args = parser.parse_args()
    run = cosimulate(args.controller, args.plant)
    peak, mean = errors_deg(run)
    print(f"max |e_x| = {peak:.6f} deg, mean |e_x| = {mean:.6f} deg")
    if args.figure:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        figure, csv = args.figure
        rspm = np.genfromtxt(csv, delimiter=",", names=True)
        fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
        for i, a in enumerate(AXES):
            top.plot(run["t"], np.degrees(run["x"][:, i]), label=f"{a}, FMUs in fmpy")
            top.plot(rspm["t_s"], np.degrees(rspm[f"x_{a}_rad"]), "--", label=f"{a}, rspm simulate")
        top.set_ylabel("pose [deg]")
        top.legend(ncol=3, fontsize=7)
        e = np.linalg.norm(run["x"] - run["x_d"], axis=1)
        e_rspm = np.linalg.norm(np.column_stack([rspm[f"e_{a}_rad"] for a in AXES]), axis=1)
        bottom.plot(run["t"], np.degrees(e), label="FMUs in fmpy")
        bottom.plot(rspm["t_s"], np.degrees(e_rspm), "--", label="rspm simulate")
        bottom.set_ylabel("|e_x| [deg]")
        bottom.set_xlabel("t [s]")
        bottom.legend(fontsize=7)
        x_rspm = np.column_stack([rspm[f"x_{a}_rad"] for a in AXES])
        gap = np.abs(run["x"] - x_rspm).max()
        fig.suptitle(
            f"{Path(args.controller).name} with {Path(args.plant).name} in fmpy, beside rspm simulate: "
            f"largest pose difference {gap:.3g} rad",
            fontsize=9,
        )
        fig.tight_layout()
        fig.savefig(figure, dpi=110)
        print(f"wrote {figure}")


if __name__ == "__main__":
    main()
