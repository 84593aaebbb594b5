"""Writes the JSON expression graphs (docs/graph-format.md) of one robot.

Usage: python codegen/python/generate.py OUT_DIR [--no-c] < RESOLVED.json

With --no-c, CasADi's C code (a benchmark baseline) is not written beside the graphs.

`rspm regen` runs this: it loads and validates a model file and writes on this script's
standard input
{"model": name, "model_file": path, "model_sha256": hex, "names": [...], "values": [...],
 "limits": {"min_abs_j_theta": .., "max_cond_j_x": .., "min_abs_cos_theta": ..},
 "base_columns": [...]}
with the parameter vector laid out as codegen/contract.json's `parameters`
(`derive.layout()`), and the base parameters' leads (names of the regressor's standard
parameters, in pivot order) that rspm found for the model file: the columns of the
parametric graph's `base_regressor`. The op set, the model interface's ports and the parameter names come
from that contract. The step is deterministic: the same input gives byte-identical output,
with the CasADi pinned in requirements.txt beside this script (any other version is
refused).
"""

import json
import sys
from pathlib import Path


def pinned_casadi():
    """The CasADi version requirements.txt beside this script pins."""
    for line in Path(__file__).with_name("requirements.txt").read_text().splitlines():
        if line.startswith("casadi=="):
            return line.split("==", 1)[1].strip()
    raise SystemExit("requirements.txt beside generate.py pins no casadi version")


try:
    import casadi as ca
except ImportError:
    raise SystemExit(
        f"{sys.executable} has no casadi: the generation step needs casadi=={pinned_casadi()} "
        "(scripts/setup-python.sh installs it in the repository's .venv; or set RSPM_PYTHON)"
    ) from None
if ca.__version__ != pinned_casadi():
    raise SystemExit(
        f"{sys.executable} has casadi {ca.__version__}, the generation step is pinned to "
        f"{pinned_casadi()} (codegen/python/requirements.txt): other versions make other graphs"
    )

import contract  # noqa: E402 (after the CasADi check, which they need)
import derive  # noqa: E402

GENERATOR = "rspm-codegen 1"
SCHEMA = 1

# Units and meaning of each port: the contract's, plus those of functions outside the
# model interface.
PORTS = contract.ports() | {
    "j": ("m, 1", "stacked body Jacobian of Eq. (29): t = J xdot, 6 rows per body [omega; v]"),
    "jdot": ("m/s, 1/s", "dJ/dt along xdot"),
    "y_base": (
        "mixed SI",
        "base regressor Y_b(x, xdot, xddot): the columns of Y its `columns` name, tau = Y_b pi_base",
    ),
}


def interface_inputs(name):
    """The inputs of the contract's interface function `name`, in order."""
    return tuple(i["name"] for i in contract.INTERFACE[name]["inputs"])


# Each function: name, doc, its inputs (3-vectors; the parametric form adds `p`), builder.
# Those of the model interface take their inputs from the contract, and `check_interface`
# holds their outputs to it.
STATE = ("x", "xdot")
FUNCTIONS = [
    ("ik", "Inverse kinematics in closed form with the Jacobians (docs/model.md §3-4).", interface_inputs("ik"), derive.ik),
    ("jacobians", "Jacobians, the 42x3 J and Jdot (Eqs. 8-15, 29).", STATE, derive.direct_jacobians),
    ("dynamics", "H, C, G and Hdot by the paper's route (Eqs. 25-35).", interface_inputs("dynamics"), derive.direct_dynamics),
    ("terms", "The per-tick bundle, compact derivation.", interface_inputs("terms"), derive.compact_terms),
    ("terms_direct", "The per-tick bundle by the paper's route (check and benchmark).", STATE, derive.direct_terms),
    (
        "forward_dynamics",
        "The plant's acceleration: xddot of H xddot + C xdot + G = tau + J_a^-T moment, solved in omega coordinates (LDL^T of M).",
        interface_inputs("forward_dynamics"),
        derive.forward_dynamics,
    ),
]


def parametric_functions(base_columns):
    """Functions of the parametric form only: the regressor's columns are the standard
    parameters, and the geometry they depend on is the model file's; the base regressor's
    are those of `base_columns`, names of standard parameters in pivot order."""
    names = derive.inertial_names()
    unknown = [c for c in base_columns if c not in names]
    if unknown or not base_columns or len(set(base_columns)) != len(base_columns):
        raise SystemExit(f"base_columns {base_columns} must be distinct standard parameters of codegen/contract.json")
    columns = [names.index(c) for c in base_columns]
    inputs = tuple(i["name"] for i in contract.REGRESSOR["inputs"])
    return [
        (
            contract.REGRESSOR["name"],
            "The dynamics regressor: tau = Y pi in the standard parameters (docs/model.md §11).",
            inputs,
            derive.regressor,
        ),
        (
            "base_regressor",
            "The base regressor: tau = Y_b pi_base, Y's columns of the base parameters' leads (docs/model.md §11).",
            inputs,
            lambda p, x, xdot, xddot: derive.base_regressor(p, x, xdot, xddot, columns),
        ),
    ]


def named_columns(resolved):
    """The output ports whose columns have names, by port: the base regressor's."""
    return {"y_base": resolved["base_columns"]}


OPS = {getattr(ca, name): name[3:].lower() for name in dir(ca) if name.startswith("OP_")}
# The graph ops: CasADi's, lower-cased without `OP_`, that codegen/contract.json lists.
SUPPORTED = contract.OPS


def instructions(f):
    """SSA instruction list and per-output value ids of an SX function."""
    slot = {}  # CasADi work slot -> SSA id
    out = []
    outputs = [[None] * f.sparsity_out(i).nnz() for i in range(f.n_out())]
    for k in range(f.n_instructions()):
        op = OPS[f.instruction_id(k)]
        args = f.instruction_input(k)
        res = f.instruction_output(k)
        if op == "output":
            outputs[res[0]][res[1]] = slot[args[0]]
            continue
        if op == "input":
            out.append(["input", args[0], args[1]])
        elif op == "const":
            out.append(["const", repr(float(f.instruction_constant(k)))])
        elif op in SUPPORTED:
            if len(args) != SUPPORTED[op]:
                raise SystemExit(f"{f.name()}: instruction {k}: {op} has {len(args)} operands, the contract says {SUPPORTED[op]}")
            out.append([op] + [slot[a] for a in args])
        else:
            raise SystemExit(f"{f.name()}: instruction {k}: CasADi op {op} has no graph op")
        slot[res[0]] = len(out) - 1
    return out, outputs


def check_interface(name, outs):
    """A function of the contract's model interface must have its outputs, then the
    diagnostics, with the contract's shapes, in that order."""
    spec = contract.INTERFACE.get(name)
    if name == contract.REGRESSOR["name"]:
        spec = contract.REGRESSOR
    if spec is None:
        return
    want = [(p["name"], p["rows"], p["cols"]) for p in spec["outputs"] + contract.DIAGNOSTICS]
    have = [(n, e.shape[0], e.shape[1]) for n, e in outs]
    if have != want:
        raise SystemExit(f"{name}: outputs {have} differ from codegen/contract.json's {want}")


def build(name, builder, inputs, params_expr, p_sym):
    syms = [ca.SX.sym(n, 3) for n in inputs]
    outs = builder(params_expr, *syms)
    check_interface(name, outs)
    ins = syms + ([p_sym] if p_sym is not None else [])
    names_in = list(inputs) + ([contract.PARAMETER_INPUT["name"]] if p_sym is not None else [])
    f = ca.Function(name, ins, [ca.densify(e) for _, e in outs], names_in, [n for n, _ in outs])
    return f, ins, outs


def port(name, shape):
    units, doc = PORTS[name]
    return {"name": name, "rows": shape[0], "cols": shape[1], "units": units, "doc": doc}


def graph(resolved, parametric):
    values = resolved["values"]
    if resolved["names"] != derive.layout():
        raise SystemExit("parameter names differ from derive.layout(): regenerate with a matching rspm")
    if parametric:
        p_sym = ca.SX.sym(contract.PARAMETER_INPUT["name"], len(values))
        params = derive.params_from([p_sym[i] for i in range(len(values))])
    else:
        p_sym = None
        params = derive.params_from([float(v) for v in values])
    functions, casadi_functions = [], []
    extra = parametric_functions(resolved["base_columns"]) if parametric else []
    columns = named_columns(resolved)
    for name, doc, inputs, builder in FUNCTIONS + extra:
        f, ins, outs = build(name, builder, inputs, params, p_sym)
        body, out_ids = instructions(f)
        functions.append({
            "name": name,
            "doc": doc,
            "inputs": [port(n, (s.shape[0], s.shape[1])) for n, s in zip(f.name_in(), ins)],
            "outputs": [
                dict(port(n, e.shape), values=ids) | ({"columns": columns[n]} if n in columns else {})
                for (n, e), ids in zip(outs, out_ids)
            ],
            "instructions": body,
        })
        casadi_functions.append(f)
    g = {
        "schema": SCHEMA,
        "model": resolved["model"],
        "form": "parametric" if parametric else "baked",
        "provenance": {
            "generator": GENERATOR,
            "casadi": ca.__version__,
            "model_file": resolved["model_file"],
            "model_sha256": resolved["model_sha256"],
        },
        "parameters": derive.layout() if parametric else [],
        "limits": resolved["limits"],
        "functions": functions,
    }
    return g, casadi_functions


def dump(g):
    """JSON with one instruction per line: stable, diffable."""
    lines = ["{"]
    head = {k: v for k, v in g.items() if k != "functions"}
    for k, v in head.items():
        lines.append(f"  {json.dumps(k)}: {json.dumps(v)},")
    lines.append('  "functions": [')
    for fi, f in enumerate(g["functions"]):
        lines.append("    {")
        for k in ("name", "doc", "inputs", "outputs"):
            lines.append(f"      {json.dumps(k)}: {json.dumps(f[k])},")
        lines.append('      "instructions": [')
        body = f["instructions"]
        for i, ins in enumerate(body):
            lines.append("        " + json.dumps(ins, separators=(",", ":")) + ("," if i + 1 < len(body) else ""))
        lines.append("      ]")
        lines.append("    }" + ("," if fi + 1 < len(g["functions"]) else ""))
    lines.append("  ]")
    lines.append("}")
    return "\n".join(lines) + "\n"


# The functions whose CasADi C goes beside each graph, for the benchmarks.
C_FUNCTIONS = ("ik", "terms", "terms_direct")


def casadi_c(stem, functions):
    """CasADi's own C code for the benchmarked functions, names prefixed by the graph's
    module name (`ankle_3rcc_terms`, `ankle_3rcc_parametric_terms`, ...)."""
    prefix = stem.replace("-", "_").replace(".", "_")
    cg = ca.CodeGenerator(prefix, {"with_header": False, "casadi_int": "long long int"})
    for f in functions:
        if f.name() in C_FUNCTIONS:
            args = f.sx_in()
            cg.add(ca.Function(f"{prefix}_{f.name()}", args, f.call(args), f.name_in(), f.name_out()))
    return cg.dump()


def main():
    args = sys.argv[1:]
    with_c = "--no-c" not in args
    args = [a for a in args if a != "--no-c"]
    if len(args) != 1:
        raise SystemExit(__doc__)
    resolved = json.loads(sys.stdin.read())
    out_dir = Path(args[0])
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = resolved["model"]
    for parametric in (False, True):
        g, fs = graph(resolved, parametric)
        suffix = ".parametric" if parametric else ""
        (out_dir / f"{stem}{suffix}.json").write_text(dump(g))
        if with_c:
            (out_dir / f"{stem}{suffix}.c").write_text(casadi_c(f"{stem}{suffix}", fs))
        for f in g["functions"]:
            print(f"{stem}{suffix}: {f['name']}: {len(f['instructions'])} instructions", file=sys.stderr)


if __name__ == "__main__":
    main()
