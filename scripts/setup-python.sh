#!/usr/bin/env bash
# Creates the project's own Python environment (.venv): the pinned CasADi of the
# generation step (codegen/python/requirements.txt) and the Python bindings' pinned
# packages (python/requirements.txt: maturin, numpy, pytest, MuJoCo, matplotlib), and fmpy
# for the FMUs' checks (python/requirements-fmi.txt, without the dependencies it declares
# but does not use there: that file says which).
# Idempotent: does nothing when .venv was made from these very requirement files.
set -euo pipefail
cd "$(dirname "$0")/.."
requirements=(codegen/python/requirements.txt python/requirements.txt)
without_dependencies=python/requirements-fmi.txt
stamp=.venv/requirements.sha256
wanted=$(cat "${requirements[@]}" "$without_dependencies" | sha256sum | cut -d' ' -f1)
if [ -x .venv/bin/python ] && [ "$(cat "$stamp" 2>/dev/null)" = "$wanted" ]; then
  exit 0
fi
python3 -m venv .venv
.venv/bin/pip install --quiet --disable-pip-version-check "${requirements[@]/#/-r}"
.venv/bin/pip install --quiet --disable-pip-version-check --no-deps -r "$without_dependencies"
echo "$wanted" > "$stamp"
echo "set up .venv from ${requirements[*]}" >&2
