#!/usr/bin/env bash
# The project's test command (README): installs what the tests need (the pinned CasADi,
# MuJoCo and the bindings' build tools in the project's own .venv; Debian's chromium and
# the replay page's pinned npm packages, with the drift check of its three.js bundle;
# Debian's cmake and valgrind for the C ABI's examples),
# then builds and runs every test of the workspace (rspm/tests/it/replay_browser.rs opens a replay
# in headless Chromium), builds and installs the Python bindings (python/) into .venv
# and runs their pytest tests, which compare with the rspm command just built, with
# MuJoCo, and with fmpy co-simulating rspm's FMUs.
set -euo pipefail
cd "$(dirname "$0")/.."
# A fresh clone's build gains nothing from incremental compilation's caches and pays for
# writing them (the test profile's build of the workspace: 326 s without, 347 s with, on
# this project's 2-core machine): off for the build, the tests and what they build. A later
# `cargo test` without it rebuilds the workspace's own crates once.
export CARGO_INCREMENTAL=0
scripts/setup-python.sh
scripts/setup-replay.sh
scripts/setup-c.sh
# casadi-c: rspm bench's CasADi-C column, which rspm/tests/it/cli.rs checks (off by default).
# One build of every target in the test profile first: it also makes the C ABI's
# librspm.a and librspm.so (cargo test alone builds its rlib), which the C examples' test
# links and `rspm export-fmu` packs, with the same features as the tests (a build of
# rspm-c alone would compile the model layer again).
cargo build --profile test --workspace --all-targets --features rspm/casadi-c
RSPM_C_LIBRARY_DIR="${CARGO_TARGET_DIR:-$PWD/target}/debug" \
  cargo test --workspace --all-targets --features rspm/casadi-c
# maturin (pinned in .venv) builds the extension; no build isolation, so nothing is
# fetched beyond the pinned requirements.
PATH="$PWD/.venv/bin:$PATH" .venv/bin/pip install --quiet --disable-pip-version-check \
  --no-build-isolation ./python
RSPM_BIN="${CARGO_TARGET_DIR:-$PWD/target}/debug/rspm" .venv/bin/python -m pytest -q python/tests
