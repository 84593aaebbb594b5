//! Parsing and validation: graph text in, a typed [`Graph`] or every problem out.

use std::collections::HashSet;

use serde_json::Value;

use crate::error::{GraphErrors, Sink};
use crate::ir::{Function, Graph, OPS, Op, Op0, Port, ValueId};
use crate::schema::{FunctionDef, GraphFile, SCHEMA_VERSION, Versioned};

/// Size limits beyond which a graph is refused rather than handed to rustc.
pub mod limits {
    /// Bytes of graph text.
    pub const FILE_BYTES: usize = 64 << 20;
    /// Functions in a graph.
    pub const FUNCTIONS: usize = 64;
    /// Instructions in a function.
    pub const INSTRUCTIONS: usize = 250_000;
    /// Constants in a function.
    pub const CONSTANTS: usize = 50_000;
    /// Longest chain of dependent instructions in a function (the expression nesting).
    pub const DEPTH: usize = 10_000;
    /// Entries of one input or output.
    pub const PORT_ENTRIES: usize = 4_096;
    /// Bytes of one column's name.
    pub const COLUMN_NAME: usize = 256;
}

/// Parses and validates the graph `text`; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Graph, GraphErrors> {
    let mut sink = Sink::new(file);
    if text.len() > limits::FILE_BYTES {
        sink.file(format!(
            "{} bytes exceed the limit of {} bytes",
            text.len(),
            limits::FILE_BYTES
        ));
        return Err(sink.into_errors());
    }
    match serde_json::from_str::<Versioned>(text) {
        Ok(v) if v.schema != SCHEMA_VERSION => {
            sink.file(format!(
                "unknown graph format version {} (this build reads version {SCHEMA_VERSION}); \
                 regenerate the graph with this version of rspm",
                v.schema
            ));
            return Err(sink.into_errors());
        }
        Ok(_) => {}
        Err(e) => {
            sink.file(format!("not a graph file: {e}"));
            return Err(sink.into_errors());
        }
    }
    let raw: GraphFile = match serde_json::from_str(text) {
        Ok(raw) => raw,
        Err(e) => {
            sink.file(format!("not a graph file: {e}"));
            return Err(sink.into_errors());
        }
    };
    if raw.functions.len() > limits::FUNCTIONS {
        sink.file(format!(
            "{} functions exceed the limit of {}",
            raw.functions.len(),
            limits::FUNCTIONS
        ));
    }
    for (what, value) in [
        ("min_abs_j_theta", raw.limits.min_abs_j_theta),
        ("max_cond_j_x", raw.limits.max_cond_j_x),
        ("min_abs_cos_theta", raw.limits.min_abs_cos_theta),
    ] {
        if !(value.is_finite() && value > 0.0) {
            sink.file(format!(
                "limits.{what} must be a positive finite number, got {value}"
            ));
        }
    }
    let mut names = HashSet::new();
    let mut functions = Vec::new();
    for def in &raw.functions {
        if !names.insert(def.name.as_str()) {
            sink.push(Some(&def.name), None, "defined twice");
        }
        if let Some(f) = function(def, &mut sink) {
            functions.push(f);
        }
    }
    let graph = Graph {
        file: file.to_owned(),
        model: raw.model,
        form: raw.form,
        provenance: raw.provenance,
        parameters: raw.parameters,
        limits: raw.limits,
        functions,
    };
    sink.finish(graph)
}

fn identifier(name: &str) -> bool {
    syn::parse_str::<syn::Ident>(name).is_ok()
        && name.chars().all(|c| c == '_' || c.is_ascii_alphanumeric())
}

fn port(name: &str, rows: usize, cols: usize, units: &str, doc: &str) -> Port {
    Port {
        name: name.to_owned(),
        rows,
        cols,
        units: units.to_owned(),
        doc: doc.to_owned(),
        columns: Vec::new(),
    }
}

/// What is wrong with an output's column names, if anything: none, or one distinct,
/// non-empty name per column.
fn columns_error(columns: &[String], cols: usize) -> Option<String> {
    if columns.is_empty() {
        return None;
    }
    if columns.len() != cols {
        return Some(format!("{} column names for {cols} columns", columns.len()));
    }
    let mut seen = HashSet::new();
    columns.iter().find_map(|c| {
        if c.is_empty() || c.len() > limits::COLUMN_NAME {
            Some(format!(
                "a column name must be 1 to {} bytes, got {}",
                limits::COLUMN_NAME,
                c.len()
            ))
        } else if !seen.insert(c.as_str()) {
            Some(format!("column `{c}` is named twice"))
        } else {
            None
        }
    })
}

fn function(def: &FunctionDef, sink: &mut Sink) -> Option<Function> {
    let f = Some(def.name.as_str());
    let before = sink.len();
    if !identifier(&def.name) {
        sink.push(f, None, "the name is not a Rust identifier");
    }
    let inputs: Vec<Port> = def
        .inputs
        .iter()
        .map(|p| port(&p.name, p.rows, p.cols, &p.units, &p.doc))
        .collect();
    let mut port_names = HashSet::new();
    let all_ports = inputs
        .iter()
        .map(|p| (p.name.as_str(), p.len(), "input"))
        .chain(
            def.outputs
                .iter()
                .map(|o| (o.name.as_str(), o.rows * o.cols, "output")),
        );
    for (name, len, kind) in all_ports {
        if !identifier(name) {
            sink.push(
                f,
                None,
                format!("{kind} `{name}`: the name is not a Rust identifier"),
            );
        }
        if !port_names.insert(name) {
            sink.push(f, None, format!("{kind} `{name}`: the name is used twice"));
        }
        if len == 0 || len > limits::PORT_ENTRIES {
            sink.push(
                f,
                None,
                format!(
                    "{kind} `{name}`: {len} entries (must be 1 to {})",
                    limits::PORT_ENTRIES
                ),
            );
        }
    }
    let n = def.instructions.len();
    if n > limits::INSTRUCTIONS {
        sink.push(
            f,
            None,
            format!(
                "{n} instructions exceed the limit of {}",
                limits::INSTRUCTIONS
            ),
        );
        return None;
    }
    let mut body = Vec::with_capacity(n);
    let mut depth = Vec::with_capacity(n);
    let mut constants = 0usize;
    for (k, raw) in def.instructions.iter().enumerate() {
        match instruction(raw, k, &inputs) {
            Ok(op) => {
                // One more than the deepest operand; inputs and constants at 0.
                let d = op
                    .operands()
                    .map(|v| depth.get(v).copied().unwrap_or(0) + 1)
                    .max()
                    .unwrap_or(0);
                constants += usize::from(matches!(op, Op::Const(_)));
                depth.push(d);
                body.push(op);
            }
            Err(message) => {
                sink.push(f, Some(k), message);
                depth.push(0);
                body.push(Op::Const(0.0));
            }
        }
    }
    if constants > limits::CONSTANTS {
        sink.push(
            f,
            None,
            format!(
                "{constants} constants exceed the limit of {}",
                limits::CONSTANTS
            ),
        );
    }
    if let Some(d) = depth.iter().copied().max().filter(|d| *d > limits::DEPTH) {
        sink.push(
            f,
            None,
            format!(
                "expression nesting {d} exceeds the limit of {}",
                limits::DEPTH
            ),
        );
    }
    let mut outputs = Vec::with_capacity(def.outputs.len());
    for o in &def.outputs {
        let mut p = port(&o.name, o.rows, o.cols, &o.units, &o.doc);
        if let Some(message) = columns_error(&o.columns, o.cols) {
            sink.push(f, None, format!("output `{}`: {message}", o.name));
        }
        p.columns.clone_from(&o.columns);
        if o.values.len() != p.len() {
            sink.push(
                f,
                None,
                format!(
                    "output `{}`: a {}×{} output needs {} values, got {}",
                    o.name,
                    o.rows,
                    o.cols,
                    p.len(),
                    o.values.len()
                ),
            );
        }
        if let Some(bad) = o.values.iter().find(|v| **v >= n) {
            sink.push(
                f,
                None,
                format!(
                    "output `{}`: reference to undefined value {bad} (the function has {n})",
                    o.name
                ),
            );
        }
        outputs.push((p, o.values.clone()));
    }
    // Named columns become the constant `<PORT>_COLUMNS`: two such ports must not share it.
    let mut constants = HashSet::new();
    for o in def.outputs.iter().filter(|o| !o.columns.is_empty()) {
        let constant = format!("{}_COLUMNS", o.name.to_uppercase());
        if !constants.insert(constant.clone()) {
            sink.push(
                f,
                None,
                format!(
                    "output `{}`: its column names' constant `{constant}` is another output's",
                    o.name
                ),
            );
        }
    }
    (sink.len() == before).then(|| Function {
        name: def.name.clone(),
        doc: def.doc.clone(),
        inputs,
        outputs,
        body,
    })
}

/// Decodes instruction `k`.
fn instruction(raw: &[Value], k: usize, inputs: &[Port]) -> Result<Op, String> {
    let (name, operands) = match raw.split_first() {
        Some((Value::String(name), rest)) => (name.as_str(), rest),
        _ => return Err("expected an array [op, operands...] beginning with the op's name".into()),
    };
    let index = |v: &Value| -> Result<usize, String> {
        v.as_u64()
            .and_then(|i| usize::try_from(i).ok())
            .ok_or_else(|| format!("op `{name}`: operand {v} is not a value index"))
    };
    let value = |v: &Value| -> Result<ValueId, String> {
        let a = index(v)?;
        if a < k {
            Ok(a)
        } else {
            Err(format!(
                "op `{name}`: reference to undefined value {a} (only values 0..{k} are defined here)"
            ))
        }
    };
    let arity = |n: usize| -> Result<(), String> {
        if operands.len() == n {
            Ok(())
        } else {
            Err(format!(
                "op `{name}` takes {n} operand(s), got {}",
                operands.len()
            ))
        }
    };
    match name {
        "input" => {
            arity(2)?;
            let (port, entry) = (index(&operands[0])?, index(&operands[1])?);
            let p = inputs.get(port).ok_or_else(|| {
                format!(
                    "op `input`: no input {port} (the function has {})",
                    inputs.len()
                )
            })?;
            if entry >= p.len() {
                return Err(format!(
                    "op `input`: input `{}` has {} entries, not {}",
                    p.name,
                    p.len(),
                    entry + 1
                ));
            }
            Ok(Op::Input { port, index: entry })
        }
        "const" => {
            arity(1)?;
            let text = operands[0]
                .as_str()
                .ok_or("op `const`: the value must be a decimal string, e.g. \"0.5\"")?;
            let v: f64 = text
                .parse()
                .map_err(|_| format!("op `const`: `{text}` is not a number"))?;
            if v.is_finite() {
                Ok(Op::Const(v))
            } else {
                Err(format!("op `const`: non-finite constant `{text}`"))
            }
        }
        _ => match OPS.iter().find(|(n, _)| *n == name) {
            Some((_, Op0::U(u))) => {
                arity(1)?;
                Ok(Op::Unary(*u, value(&operands[0])?))
            }
            Some((_, Op0::B(b))) => {
                arity(2)?;
                Ok(Op::Binary(*b, value(&operands[0])?, value(&operands[1])?))
            }
            None => Err(format!("unknown op `{name}`")),
        },
    }
}
