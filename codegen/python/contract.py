"""The contract between this generation step, the emitter and the runtime:
`codegen/contract.json` (the graph ops, the model interface, the parameter vector, the
regressor).

Read here once; `generate.py` takes its op set, the interface's ports and the parameter
names from it, `derive.py` its parameter layout. Nothing in this directory lists them
a second time.
"""

import json
from pathlib import Path

PATH = Path(__file__).resolve().parent.parent / "contract.json"
VERSION = 1

CONTRACT = json.loads(PATH.read_text(encoding="utf-8"))
if CONTRACT.get("contract") != VERSION:
    raise SystemExit(f"{PATH}: contract version {CONTRACT.get('contract')}, expected {VERSION}")

# Op name -> operand count.
OPS = {op["name"]: op["arity"] for op in CONTRACT["ops"]}

# Interface function name -> its entry (inputs, outputs, runtime type).
INTERFACE = {f["name"]: f for f in CONTRACT["interface"]}

DIAGNOSTICS = CONTRACT["diagnostics"]

PARAMETER_INPUT = CONTRACT["parameter_input"]

# The dynamics regressor of the parametric form and its standard parameters.
REGRESSOR = CONTRACT["regressor"]


def parameter_names():
    """Names of the parameter vector p, in order."""
    return [p["name"] for p in CONTRACT["parameters"]]


def regressor_parameter_names():
    """Names of the regressor's standard parameters pi, in order (its columns)."""
    return [p["name"] for p in REGRESSOR["parameters"]]


def ports():
    """Units and meaning of every port the contract names: name -> (units, doc). A name
    used twice must mean the same both times."""
    found = {PARAMETER_INPUT["name"]: (PARAMETER_INPUT["units"], PARAMETER_INPUT["doc"])}
    functions = CONTRACT["interface"] + [REGRESSOR]
    specs = [p for f in functions for p in f["inputs"] + f["outputs"]] + DIAGNOSTICS
    for p in specs:
        entry = (p["units"], p["doc"])
        if found.setdefault(p["name"], entry) != entry:
            raise SystemExit(f"{PATH}: port `{p['name']}` is described two ways")
    return found
