"""Shared fixtures: the repository, the rspm command the tests compare with, seeded states."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

REPOSITORY = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def repository() -> Path:
    return REPOSITORY


@pytest.fixture(scope="session")
def rspm_bin() -> Path:
    """The rspm command: $RSPM_BIN (scripts/test.sh sets it to the one cargo test built)."""
    path = os.environ.get("RSPM_BIN")
    if not path or not Path(path).is_file():
        pytest.fail(f"RSPM_BIN must name the rspm command built from this repository (got {path!r})")
    return Path(path)


def run_cli(rspm_bin: Path, *args: str, stdin: str | None = None) -> str:
    """Runs `rspm ARGS`; its standard output."""
    done = subprocess.run([str(rspm_bin), *args], input=stdin, capture_output=True, text=True, check=False)
    assert done.returncode == 0, done.stderr
    return done.stdout


def cli_eval(rspm_bin: Path, x, xdot, xddot, implementation: str) -> list[dict]:
    """`rspm eval --impl IMPLEMENTATION` on the states, one dict per state."""
    lines = "".join(
        json.dumps({"x": list(a), "xdot": list(b), "xddot": list(c)}) + "\n" for a, b, c in zip(x, xdot, xddot)
    )
    out = run_cli(rspm_bin, "eval", "--impl", implementation, stdin=lines)
    return [json.loads(line) for line in out.splitlines()]


def seeded_states(n: int, seed: int):
    """`n` states uniform in Table IV's workspace box (±25°, ±25°, ±15°, ±2 rad/s) and
    accelerations (±10 rad/s²)."""
    rng = np.random.default_rng(seed)
    x = rng.uniform(-1, 1, (n, 3)) * np.radians([25.0, 25.0, 15.0])
    xdot = rng.uniform(-1, 1, (n, 3)) * 2.0
    xddot = rng.uniform(-1, 1, (n, 3)) * 10.0
    return x, xdot, xddot


def rk4_period(scenario, plant, t: float, x, xdot, tau):
    """One control period from ``t`` [s] of ``plant`` (a ``Model``) under the torques
    ``tau`` [N·m] held, plus ``scenario``'s disturbance, by RK4 at the scenario's
    sub-step, as rspm's simulator integrates it: ``(x, xdot)`` after it."""
    n = scenario.substeps
    dt = scenario.period / n

    def f(time, y):
        u = tau + scenario.disturbance(time)
        return np.concatenate([y[3:], plant.forward_dynamics(y[:3], y[3:], u)])

    y = np.concatenate([x, xdot])
    for j in range(n):
        s = t + j * dt
        k1 = f(s, y)
        k2 = f(s + dt / 2, y + dt / 2 * k1)
        k3 = f(s + dt / 2, y + dt / 2 * k2)
        k4 = f(s + dt, y + dt * k3)
        y = y + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y[:3], y[3:]
