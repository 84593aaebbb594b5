//! The drift check of `codegen/contract.json` (as syn checks its `syn.json`): the IR's op
//! table, the emitter's model interface and the tables of `docs/graph-format.md` against
//! the contract. `RSPM_BLESS=1 cargo test -p rsp-codegen --test contract` rewrites the
//! docs' tables from the contract; without it a difference fails, printing both.

use std::collections::BTreeSet;
use std::path::PathBuf;

use rsp_codegen::contract::{self, Contract, PortSpec};
use rsp_codegen::ir::{OPS, Op0};
use rsp_codegen::{Emitter, GraphErrors};
use serde_json::{Value, json};

fn contract() -> &'static Contract {
    contract::get().unwrap()
}

#[test]
fn the_contract_parses_and_is_consistent() {
    let c = contract();
    assert_eq!(c.contract, contract::VERSION);
    let ops: BTreeSet<&str> = c.ops.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(ops.len(), c.ops.len(), "an op listed twice");
    let params: BTreeSet<&str> = c.parameter_names().collect();
    assert_eq!(params.len(), c.parameters.len(), "a parameter listed twice");
    for f in &c.interface {
        let outs: BTreeSet<&str> = f
            .outputs
            .iter()
            .chain(&c.diagnostics)
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(
            outs.len(),
            f.outputs.len() + c.diagnostics.len(),
            "{}",
            f.name
        );
        for p in f.inputs.iter().chain(&f.outputs) {
            assert!(!p.is_empty() && !p.units.is_empty() && !p.doc.is_empty());
        }
    }
}

#[test]
fn the_ir_accepts_exactly_the_contracts_ops() {
    let ir: BTreeSet<(&str, usize)> = OPS
        .iter()
        .map(|(name, op)| {
            let arity = match op {
                Op0::U(_) => 1,
                Op0::B(_) => 2,
            };
            (*name, arity)
        })
        .collect();
    let contract: BTreeSet<(&str, usize)> = contract()
        .ops
        .iter()
        .map(|o| (o.name.as_str(), o.arity))
        .collect();
    assert_eq!(ir, contract);
    assert!(!contract.iter().any(|(n, _)| *n == "sign"));
}

/// A port of the graph format from a contract port.
fn port(p: &PortSpec) -> Value {
    json!({"name": p.name, "rows": p.rows, "cols": p.cols, "units": p.units, "doc": p.doc})
}

/// A baked graph with the contract's model interface, every output entry the first input's
/// first entry.
/// A graph function with the ports `inputs` and `outputs` (and the diagnostics), every
/// output its first input's first entry.
fn stub(c: &Contract, name: &str, doc: &str, inputs: &[PortSpec], outputs: &[PortSpec]) -> Value {
    let outputs: Vec<Value> = outputs
        .iter()
        .chain(&c.diagnostics)
        .map(|p| {
            let mut o = port(p);
            o["values"] = json!(vec![0; p.len()]);
            o
        })
        .collect();
    json!({
        "name": name,
        "doc": doc,
        "inputs": inputs.iter().map(port).collect::<Vec<_>>(),
        "outputs": outputs,
        "instructions": [["input", 0, 0]],
    })
}

/// A baked graph with the model interface's functions.
fn interface_graph() -> Value {
    let c = contract();
    let functions: Vec<Value> = c
        .interface
        .iter()
        .map(|f| stub(c, &f.name, &f.doc, &f.inputs, &f.outputs))
        .collect();
    json!({
        "schema": 1,
        "model": "contract",
        "form": "baked",
        "provenance": {"generator": "tests/it/contract.rs", "casadi": "none", "model_file": "none", "model_sha256": "none"},
        "parameters": [],
        "limits": {"min_abs_j_theta": 0.1, "max_cond_j_x": 20.0, "min_abs_cos_theta": 0.1},
        "functions": functions,
    })
}

fn emit(graph: &Value, model_interface: bool) -> Result<String, GraphErrors> {
    Emitter::new()
        .model_interface(model_interface)
        .emit_file(&graph.to_string(), "contract.json")
        .map(|e| e.source)
}

/// Whether `source` contains `code`, whitespace aside (the emitted code is pretty-printed).
fn has(source: &str, code: &str) -> bool {
    let squash = |s: &str| s.split_whitespace().collect::<String>();
    squash(source).contains(&squash(code))
}

fn function_mut<'a>(g: &'a mut Value, name: &str) -> &'a mut Value {
    g["functions"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|f| f["name"] == name)
        .unwrap()
}

#[test]
fn the_model_interface_is_an_option_not_a_name_match() {
    let g = interface_graph();
    let plain = emit(&g, false).unwrap();
    assert!(plain.contains(
        "pub fn terms<T: ::rsp_runtime::Real>(x: &[T; 3], xdot: &[T; 3]) -> TermsOutputs<T>"
    ));
    assert!(!plain.contains("ModelFunctions"), "{plain}");
    let model = emit(&g, true).unwrap();
    assert!(has(
        &model,
        "impl<S: ::rsp_runtime::Scalar> ::rsp_runtime::generated::ModelFunctions for Functions<S>"
    ));
    // The runtime's own types, one per interface function, filled by struct literals.
    for f in &contract().interface {
        let ty = format!(
            "::rsp_runtime::generated::Evaluated<::rsp_runtime::{}>",
            f.ty
        );
        assert!(has(&model, &ty), "{ty}");
        let literal = format!("value: ::rsp_runtime::{} {{", f.ty);
        assert!(has(&model, &literal), "{literal}");
    }
    assert!(
        has(&model, "first_non_finite(&[(\"theta\", &o.theta[..]),"),
        "{model}"
    );
}

#[test]
fn an_instantiated_interface_is_one_implementation_per_precision() {
    let g = interface_graph();
    let generic = emit(&g, true).unwrap();
    let instantiated = Emitter::for_model()
        .emit_file(&g.to_string(), "contract.json")
        .unwrap()
        .source;
    let implementation =
        |s: &str| format!("impl ::rsp_runtime::generated::ModelFunctions for Functions<{s}>");
    for precision in ["f64", "f32"] {
        assert!(
            has(&instantiated, &implementation(precision)),
            "{instantiated}"
        );
        assert!(!has(&generic, &implementation(precision)));
        let conversion =
            format!("let x = (*x).map(<{precision} as ::rsp_runtime::Real>::from_f64);");
        assert!(has(&instantiated, &conversion), "{conversion}");
    }
    assert!(
        !instantiated
            .contains("impl<S: ::rsp_runtime::Scalar> ::rsp_runtime::generated::ModelFunctions")
    );
    // Everything else is the same code: the generic functions and their kernels stay.
    let without_interface = |s: &str| {
        s.split("impl")
            .filter(|item| !item.contains("ModelFunctions"))
            .collect::<Vec<_>>()
            .join("impl")
    };
    assert_eq!(
        without_interface(&generic),
        without_interface(&instantiated)
    );
}

#[test]
fn a_lone_terms_is_emitted_plainly_without_the_option() {
    let mut g = interface_graph();
    g["functions"]
        .as_array_mut()
        .unwrap()
        .retain(|f| f["name"] == "terms");
    assert!(emit(&g, false).is_ok());
    let e = emit(&g, true).unwrap_err().to_string();
    for missing in ["ik", "dynamics", "forward_dynamics"] {
        let m = format!(
            "contract.json: the model interface needs a function `{missing}`, which is missing"
        );
        assert!(e.contains(&m), "{e}");
    }
}

#[test]
fn mis_shaped_interface_ports_are_errors_naming_them() {
    let mut g = interface_graph();
    let ik = function_mut(&mut g, "ik");
    let j_a = ik["outputs"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|o| o["name"] == "j_a")
        .unwrap();
    j_a["rows"] = json!(9);
    j_a["cols"] = json!(1);
    let terms = function_mut(&mut g, "terms");
    terms["outputs"]
        .as_array_mut()
        .unwrap()
        .retain(|o| o["name"] != "j_x");
    terms["inputs"][1]["name"] = json!("v");
    let e = emit(&g, true).unwrap_err().to_string();
    assert!(
        e.contains("contract.json: function `ik`: output `j_a` must be 3×3 (9 entries) for the model interface, found 9×1"),
        "{e}"
    );
    assert!(
        e.contains("function `terms`: the model interface needs an output `j_x`"),
        "{e}"
    );
    assert!(
        e.contains(
            "function `terms`: the model interface needs inputs [(\"x\", 3), (\"xdot\", 3)], found [(\"x\", 3), (\"v\", 3)]"
        ),
        "{e}"
    );
}

#[test]
fn a_parametric_model_needs_the_contracts_parameters() {
    let c = contract();
    let mut g = interface_graph();
    g["form"] = json!("parametric");
    let mut names: Vec<&str> = c.parameter_names().collect();
    names.swap(0, 1);
    g["parameters"] = json!(names);
    let r = &c.regressor;
    let functions = g["functions"].as_array_mut().unwrap();
    functions.push(stub(c, &r.name, &r.doc, &r.inputs, &r.outputs));
    for f in functions {
        f["inputs"].as_array_mut().unwrap().push(json!({
            "name": "p", "rows": names.len(), "cols": 1, "units": "mixed SI", "doc": "parameters"
        }));
    }
    let e = emit(&g, true).unwrap_err().to_string();
    assert!(
        e.contains("the model interface needs the parameters of codegen/contract.json"),
        "{e}"
    );
    names.swap(0, 1);
    g["parameters"] = json!(names);
    let source = emit(&g, true).unwrap();
    let list: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    let want = format!(
        "pub const PARAMETERS: [&str; {}] = [{},",
        names.len(),
        list.join(", ")
    );
    assert!(has(&source, &want), "{source}");
    // Without its regressor a parametric model graph is refused, naming it.
    g["functions"].as_array_mut().unwrap().pop();
    let e = emit(&g, true).unwrap_err().to_string();
    assert!(
        e.contains("the model interface needs a function `regressor`, which is missing"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------
// docs/graph-format.md

fn shape(p: &PortSpec) -> String {
    if p.cols == 1 {
        format!("{}", p.rows)
    } else {
        format!("{}×{}", p.rows, p.cols)
    }
}

fn ports(ps: &[PortSpec]) -> String {
    ps.iter()
        .map(|p| format!("`{}` ({}, {})", p.name, shape(p), p.units))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A table cell: `|` escaped, as GitHub's tables need even inside code.
fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The docs' tables, rendered from the contract: (marker, table).
fn tables(c: &Contract) -> Vec<(&'static str, String)> {
    let mut ops = String::from("| op | operands | meaning |\n| --- | --- | --- |\n");
    for o in &c.ops {
        ops.push_str(&format!(
            "| `{}` | {} | `{}` |\n",
            o.name,
            o.arity,
            cell(&o.doc)
        ));
    }
    let mut interface = String::from(
        "| function | inputs | outputs (shape, units) | runtime type |\n| --- | --- | --- | --- |\n",
    );
    for f in &c.interface {
        interface.push_str(&format!(
            "| `{}` | {} | {} | `rsp_runtime::{}` |\n",
            f.name,
            ports(&f.inputs),
            ports(&f.outputs),
            f.ty
        ));
    }
    let mut diagnostics =
        String::from("| output | shape | units | meaning |\n| --- | --- | --- | --- |\n");
    for d in &c.diagnostics {
        diagnostics.push_str(&format!(
            "| `{}` | {} | {} | {} |\n",
            d.name,
            shape(d),
            d.units,
            cell(&d.doc)
        ));
    }
    let mut parameters =
        String::from("| entry | name | units | meaning |\n| --- | --- | --- | --- |\n");
    for (i, p) in c.parameters.iter().enumerate() {
        parameters.push_str(&format!(
            "| {i} | `{}` | {} | {} |\n",
            p.name,
            p.units,
            cell(&p.doc)
        ));
    }
    let r = &c.regressor;
    let regressor = format!(
        "| function | inputs | outputs (shape, units) |\n| --- | --- | --- |\n| `{}` | {} | {} |\n",
        r.name,
        ports(&r.inputs),
        ports(&r.outputs)
    );
    let mut standard =
        String::from("| column | name | units | meaning |\n| --- | --- | --- | --- |\n");
    for (i, p) in r.parameters.iter().enumerate() {
        standard.push_str(&format!(
            "| {i} | `{}` | {} | {} |\n",
            p.name,
            p.units,
            cell(&p.doc)
        ));
    }
    vec![
        ("ops", ops),
        ("interface", interface),
        ("diagnostics", diagnostics),
        ("parameters", parameters),
        ("regressor", regressor),
        ("standard-parameters", standard),
    ]
}

/// `text` with the table between `<!-- contract:NAME -->` and `<!-- /contract:NAME -->`
/// replaced by `table`, or `None` if the markers are missing.
fn with_table(text: &str, name: &str, table: &str) -> Option<String> {
    let (open, close) = (
        format!("<!-- contract:{name} -->\n"),
        format!("<!-- /contract:{name} -->"),
    );
    let start = text.find(&open)? + open.len();
    let end = start + text[start..].find(&close)?;
    Some(format!("{}{table}{}", &text[..start], &text[end..]))
}

#[test]
fn the_docs_tables_are_the_contracts() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/graph-format.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut expected = text.clone();
    for (name, table) in tables(contract()) {
        expected = with_table(&expected, name, &table)
            .unwrap_or_else(|| panic!("docs/graph-format.md lacks the markers of `{name}`"));
    }
    if std::env::var_os("RSPM_BLESS").is_some() {
        std::fs::write(&path, &expected).unwrap();
    } else {
        assert!(
            text == expected,
            "docs/graph-format.md's tables differ from codegen/contract.json \
             (RSPM_BLESS=1 rewrites them); expected:\n{expected}"
        );
    }
}
