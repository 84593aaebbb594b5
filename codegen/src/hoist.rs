//! Hoisting: a parametric function split into the part that depends on the parameter
//! vector alone (a prelude, evaluated once per parameter vector) and the rest (evaluated
//! at every call, reading the prelude's values as an input).
//!
//! The split moves instructions; it changes none: the two halves perform the original
//! operations on the same operands, so their composition is bit for bit the original.

use crate::ir::{Function, Op, Port, ValueId};

/// A function split at its parameter input.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// `<name>_prelude(p) -> pre`: every parameter-only value the rest reads.
    pub prelude: Function,
    /// `<name>_hoisted(…, pre)`: the original inputs with `p` replaced by `pre`.
    pub rest: Function,
}

/// `f` split at its input `parameter` (a port index); `None` if no value depends on the
/// parameters alone, or if `parameter` is not an input of `f`.
pub fn split(f: &Function, parameter: usize) -> Option<Split> {
    let p_port = f.inputs.get(parameter)?.clone();
    let n = f.body.len();
    // Whether each value depends on the parameters and constants alone.
    let mut param_only = vec![false; n];
    for (k, op) in f.body.iter().enumerate() {
        let of = |v: ValueId| param_only.get(v).copied().unwrap_or(false);
        let p = match *op {
            Op::Input { port, .. } => port == parameter,
            Op::Const(_) => true,
            Op::Unary(_, a) => of(a),
            Op::Binary(_, a, b) => of(a) && of(b),
        };
        if let Some(slot) = param_only.get_mut(k) {
            *slot = p;
        }
    }
    let hoisted = |v: ValueId| {
        param_only.get(v).copied().unwrap_or(false) && !matches!(f.body.get(v), Some(Op::Const(_)))
    };
    // The hoisted values the rest reads: operands of its instructions, and outputs.
    let mut exported = vec![false; n];
    for (k, op) in f.body.iter().enumerate() {
        if hoisted(k) {
            continue;
        }
        let operands = match *op {
            Op::Unary(_, a) => [Some(a), None],
            Op::Binary(_, a, b) => [Some(a), Some(b)],
            Op::Input { .. } | Op::Const(_) => [None, None],
        };
        for v in operands.into_iter().flatten() {
            if hoisted(v)
                && let Some(e) = exported.get_mut(v)
            {
                *e = true;
            }
        }
    }
    for v in f.outputs.iter().flat_map(|(_, values)| values) {
        if hoisted(*v)
            && let Some(e) = exported.get_mut(*v)
        {
            *e = true;
        }
    }
    let exports: Vec<ValueId> = (0..n)
        .filter(|k| exported.get(*k).copied().unwrap_or(false))
        .collect();
    if exports.is_empty() {
        return None;
    }
    let pre_port = Port {
        name: "pre".to_owned(),
        rows: exports.len(),
        cols: 1,
        units: "mixed SI".to_owned(),
        doc: format!(
            "the parameter-only values of `{}`, from `{}_prelude`",
            f.name, f.name
        ),
    };
    Some(Split {
        prelude: prelude(f, p_port, &param_only, &exports, pre_port.clone()),
        rest: rest(f, parameter, &param_only, &exports, pre_port),
    })
}

/// The remapped operand `v`, or `usize::MAX` (never produced for a valid graph).
fn remap(map: &[Option<ValueId>], v: ValueId) -> ValueId {
    map.get(v).copied().flatten().unwrap_or(usize::MAX)
}

fn renumber(op: &Op, map: &[Option<ValueId>]) -> Op {
    match *op {
        Op::Unary(u, a) => Op::Unary(u, remap(map, a)),
        Op::Binary(b, x, y) => Op::Binary(b, remap(map, x), remap(map, y)),
        other => other,
    }
}

fn prelude(
    f: &Function,
    p_port: Port,
    param_only: &[bool],
    exports: &[ValueId],
    pre_port: Port,
) -> Function {
    let mut map = vec![None; f.body.len()];
    let mut body = Vec::new();
    for (k, op) in f.body.iter().enumerate() {
        if !param_only.get(k).copied().unwrap_or(false) {
            continue;
        }
        let op = match *op {
            Op::Input { index, .. } => Op::Input { port: 0, index },
            _ => renumber(op, &map),
        };
        if let Some(slot) = map.get_mut(k) {
            *slot = Some(body.len());
        }
        body.push(op);
    }
    Function {
        name: format!("{}_prelude", f.name),
        doc: format!(
            "The part of `{}` that depends on the parameters alone, evaluated once per parameter vector.",
            f.name
        ),
        inputs: vec![p_port],
        outputs: vec![(pre_port, exports.iter().map(|v| remap(&map, *v)).collect())],
        body,
    }
}

fn rest(
    f: &Function,
    parameter: usize,
    param_only: &[bool],
    exports: &[ValueId],
    pre_port: Port,
) -> Function {
    let mut map = vec![None; f.body.len()];
    let mut body = Vec::new();
    for (k, op) in f.body.iter().enumerate() {
        let is_const = matches!(op, Op::Const(_));
        let op = if param_only.get(k).copied().unwrap_or(false) && !is_const {
            match exports.iter().position(|v| *v == k) {
                Some(index) => Op::Input {
                    port: parameter,
                    index,
                },
                None => continue,
            }
        } else {
            renumber(op, &map)
        };
        if let Some(slot) = map.get_mut(k) {
            *slot = Some(body.len());
        }
        body.push(op);
    }
    let mut inputs = f.inputs.clone();
    if let Some(slot) = inputs.get_mut(parameter) {
        *slot = pre_port;
    }
    Function {
        name: format!("{}_hoisted", f.name),
        doc: format!(
            "`{}` with its parameter-only part read from `{}_prelude`; bit for bit the same.",
            f.name, f.name
        ),
        inputs,
        outputs: f
            .outputs
            .iter()
            .map(|(port, values)| {
                (
                    port.clone(),
                    values.iter().map(|v| remap(&map, *v)).collect(),
                )
            })
            .collect(),
        body,
    }
}
