"""MuJoCo as the real robot of identification (docs/identification.md, "Validated").

The real robot of ``scenarios/identification/robot.toml`` assembled in MuJoCo
(``Scenario.plant_mjcf``: its friction as joint ``damping`` and ``frictionloss``, a
constraint rather than rspm's smoothed Coulomb term), tracking the designed excitation and
the held-out motion under CTC believing the nominal model, co-simulated at 1 kHz as
``cosim_mujoco.py`` does, at each noise level with a 16-bit encoder's quantisation. Each
run is written as a robot's log (time, the measured pose and rates, the sent torques; the
CSV ``rspm identify`` reads), and ``manifest.json`` lists them for
``rspm validate-identification --plant-logs``:

    .venv/bin/python examples/python/identification_mujoco.py --out out/mujoco-logs
    cargo run --release -- validate-identification --plant-logs out/mujoco-logs/manifest.json

About 30 s for the four noise levels on a shared 2-core machine.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import mujoco
import numpy as np
from cosim_mujoco import cosimulate

import rspm

REPOSITORY = Path(__file__).resolve().parents[2]
INPUTS = REPOSITORY / "scenarios/identification"
# The noise levels relative to each signal's peak, and the quantum wherever there is noise:
# those of rspm validate-identification's own plant.
LEVELS = [0.0, 1e-4, 3e-4, 1e-3]
QUANTUM_DEG = 360.0 / 65536.0
SEED = 2024
HEADER = "t_s,x_phi_rad,x_theta_rad,x_psi_rad,xdot_phi_rad_s,xdot_theta_rad_s,xdot_psi_rad_s,tau1_nm,tau2_nm,tau3_nm"


def write_log(run: dict, path: Path) -> None:
    """A co-simulated run as a robot's log: what the controller measured and sent."""
    if not run["stable"]:
        raise RuntimeError(f"{path.name}: the MuJoCo run went unstable")
    rows = np.column_stack([run["t"], run["x_m"], run["xdot_m"], run["tau"]])
    np.savetxt(path, rows, delimiter=",", header=HEADER, comments="", fmt="%.17g")


def write_logs(out: Path, levels: list[float] = LEVELS) -> Path:
    """The excitation's and the held-out motion's MuJoCo logs at each of ``levels``, and
    their manifest; its path."""
    out.mkdir(parents=True, exist_ok=True)
    entries = []
    for i, level in enumerate(levels):
        quantum = QUANTUM_DEG if level > 0 else 0.0
        names = {}
        for offset, motion in enumerate(["excite", "held-out"]):
            scenario = rspm.Scenario(INPUTS / f"{motion}.toml").with_noise(level, SEED + offset, quantum)
            name = f"{motion}-{i}.csv"
            write_log(cosimulate(scenario, "ctc"), out / name)
            names[motion] = name
        entries.append({"noise": level, "quantum_deg": quantum, "excite": names["excite"], "held_out": names["held-out"]})
    manifest = out / "manifest.json"
    manifest.write_text(json.dumps({"plant": f"MuJoCo {mujoco.__version__}", "levels": entries}, indent=2) + "\n")
    return manifest


def main() -> None:
    parser = argparse.ArgumentParser(description="MuJoCo logs of the real robot for rspm validate-identification")
    parser.add_argument("--out", type=Path, default=REPOSITORY / "out/mujoco-logs", help="folder of the logs")
    args = parser.parse_args()
    print(write_logs(args.out))


if __name__ == "__main__":
    main()
