#!/usr/bin/env bash
# Regenerates every committed expression graph from its model file through the pinned
# CasADi (the drift check in CI runs this and requires no change).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-python.sh
cargo build --quiet --bin rspm
rspm="${CARGO_TARGET_DIR:-target}/debug/rspm"
"$rspm" regen models/ankle-3rcc.toml --out generated
"$rspm" regen tests/fixtures/geometry-change/ankle-3rcc-changed.toml --out tests/fixtures/geometry-change --no-casadi-c --no-rust
