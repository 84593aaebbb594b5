"""ns per state over 10^4 seeded states, in one run: the bindings' batch calls, the Rust
batch kernels as `rspm bench --json` times them, and CasADi's own Python route
(`Function.map` over the function the generation step builds) on the same model.

Not a test: it asserts no timing. docs/python.md quotes its table.

Run: .venv/bin/python examples/python/bench.py [--states N] [--rounds R] [--rspm PATH]
(PATH defaults to $RSPM_BIN, then target/release/rspm; build it with
`cargo build --release`).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import rspm
# The seeded states, torques included, of the MuJoCo comparison (the same workspace box).
from mujoco_agreement import seeded_states

ROOT = Path(__file__).resolve().parents[2]


def ns_per_state(call, n: int, rounds: int) -> float:
    """The median over ``rounds`` of one call's wall time, per state, after a warm-up."""
    call()
    times = []
    for _ in range(rounds):
        start = time.perf_counter_ns()
        call()
        times.append((time.perf_counter_ns() - start) / n)
    return float(np.median(times))


def threads_speedup(call, rounds: int, calls: int = 10) -> float:
    """Two threads each making ``call`` ``calls`` times at once, against one thread making
    all of them: the median over ``rounds`` of the ratio of their wall times. (A single call
    per thread would time the GIL's hand-over, whose switch interval is 5 ms.)"""
    import threading

    def work():
        for _ in range(calls):
            call()

    def pair():
        threads = [threading.Thread(target=work) for _ in range(2)]
        start = time.perf_counter_ns()
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        return time.perf_counter_ns() - start

    def serial():
        start = time.perf_counter_ns()
        work()
        work()
        return time.perf_counter_ns() - start

    pair(), serial()
    return float(np.median([serial() / pair() for _ in range(max(3, rounds // 4))]))


def casadi_terms(model: rspm.Model, n: int):
    """The generation step's `terms` of ``model`` (its parameters as constants, as the baked
    graph is built), mapped over ``n`` states (serially, CasADi's default)."""
    sys.path.insert(0, str(ROOT / "codegen/python"))
    import derive  # noqa: E402  (the generation step's own modules)
    import generate  # noqa: E402

    params = derive.params_from([float(v) for v in model.parameters])
    inputs = generate.interface_inputs("terms")
    f, _, _ = generate.build("terms", derive.compact_terms, inputs, params, None)
    return f.map(n)


def casadi_version() -> str:
    import casadi

    return casadi.__version__


def rust_batch(rspm_bin: str) -> dict:
    """`rspm bench --json`'s batch figures [ns per state]."""
    out = subprocess.run([rspm_bin, "bench", "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["batch_ns_per_state"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--states", type=int, default=10_000)
    parser.add_argument("--rounds", type=int, default=21)
    parser.add_argument("--rspm", default=os.environ.get("RSPM_BIN", str(ROOT / "target/release/rspm")))
    args = parser.parse_args()
    n, rounds = args.states, args.rounds
    x, xdot, tau = seeded_states(n)
    model = rspm.Model()
    width = model.batch_width

    bindings = {
        "terms": ns_per_state(lambda: model.terms(x, xdot), n, rounds),
        "ik": ns_per_state(lambda: model.ik(x), n, rounds),
        "forward_dynamics": ns_per_state(lambda: model.forward_dynamics(x, xdot, tau), n, rounds),
    }
    mapped = casadi_terms(model, n)
    xt, xdott = np.ascontiguousarray(x.T), np.ascontiguousarray(xdot.T)
    casadi = ns_per_state(lambda: mapped(xt, xdott), n, rounds)
    # CasADi's map returns the outputs of every state side by side: check one of them.
    h0 = np.array(mapped(xt, xdott)[0])[:, :3].reshape(3, 3, order="F")
    np.testing.assert_allclose(h0, model.terms(x[0], xdot[0])["h"], rtol=1e-12, atol=1e-14)
    rust = rust_batch(args.rspm)

    print(f"ns per state over {n} seeded states (medians of {rounds} rounds); "
          f"this CPU's batch width: {width}\n")
    print(f"{'':<18} {'bindings':>9} {'Rust batch':>11} {'bindings/Rust':>14} {'CasADi map':>11} {'CasADi/bindings':>16}")
    for name in ("terms", "ik", "forward_dynamics"):
        ours = bindings[name]
        theirs = rust[name]["widths"].get(width)
        ratio = f"{ours / theirs:.2f}x" if theirs else "–"
        cas = f"{casadi:.0f}" if name == "terms" else "–"
        cas_ratio = f"{casadi / ours:.1f}x" if name == "terms" else "–"
        rust_text = f"{theirs:.0f}" if theirs else "–"
        print(f"{name:<18} {ours:>9.0f} {rust_text:>11} {ratio:>14} {cas:>11} {cas_ratio:>16}")
    two = threads_speedup(lambda: model.terms(x, xdot), rounds)
    print(f"\nterms in two Python threads at once, each over the {n} states ten times: "
          f"{two:.2f}x the throughput of one thread (the GIL is released during the evaluation)")
    print(f"\n(Rust batch: `rspm bench --json` over its {rust['states']} batch states at "
          f"{width}; CasADi {casadi_version()}, `Function.map({n})`, serial)")


if __name__ == "__main__":
    main()
