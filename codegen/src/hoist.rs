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
        for v in op.operands() {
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
        columns: Vec::new(),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::{Binary, Unary};

    fn port(name: &str, rows: usize) -> Port {
        Port {
            name: name.to_owned(),
            rows,
            cols: 1,
            units: "1".to_owned(),
            doc: String::new(),
            columns: Vec::new(),
        }
    }

    /// Evaluates `f` on `inputs` (one slice per port).
    fn eval(f: &Function, inputs: &[&[f64]]) -> Vec<Vec<f64>> {
        let mut v: Vec<f64> = Vec::new();
        for op in &f.body {
            let x = match *op {
                Op::Input { port, index } => inputs[port][index],
                Op::Const(c) => c,
                Op::Unary(u, a) => u.eval(v[a]),
                Op::Binary(b, a, c) => b.eval(v[a], v[c]),
            };
            v.push(x);
        }
        f.outputs
            .iter()
            .map(|(_, values)| values.iter().map(|k| v[*k]).collect())
            .collect()
    }

    /// `y = [x·sqrt(p0·p1) + 2, p1 + 2]`: `p0·p1` stays inside the prelude, its square
    /// root and `p1 + 2` (an output) are exported; the constant is in both halves.
    fn sample() -> Function {
        Function {
            name: "f".to_owned(),
            doc: String::new(),
            inputs: vec![port("x", 1), port("p", 2)],
            outputs: vec![(port("y", 2), vec![7, 8])],
            body: vec![
                Op::Input { port: 0, index: 0 },
                Op::Input { port: 1, index: 0 },
                Op::Input { port: 1, index: 1 },
                Op::Const(2.0),
                Op::Binary(Binary::Mul, 1, 2),
                Op::Unary(Unary::Sqrt, 4),
                Op::Binary(Binary::Mul, 0, 5),
                Op::Binary(Binary::Add, 6, 3),
                Op::Binary(Binary::Add, 2, 3),
            ],
        }
    }

    #[test]
    fn the_halves_compose_to_the_function_and_export_only_what_the_rest_reads() {
        let f = sample();
        let s = split(&f, 1).unwrap();
        assert_eq!(s.prelude.name, "f_prelude");
        assert_eq!(s.rest.inputs[1].name, "pre");
        assert_eq!(s.rest.inputs[1].len(), 2);
        // The rest holds x, two exported values, the constant and its two instructions.
        assert_eq!(s.rest.body.len(), 6);
        let (x, p) = ([0.7], [3.0, 5.0]);
        let pre = eval(&s.prelude, &[&p]).remove(0);
        assert_eq!(pre, vec![15f64.sqrt(), 7.0]);
        assert_eq!(eval(&s.rest, &[&x, &pre]), eval(&f, &[&x, &p]));
    }

    #[test]
    fn nothing_to_hoist_or_no_such_input_is_no_split() {
        let mut f = sample();
        f.body.truncate(4);
        f.outputs = vec![(port("y", 1), vec![0])];
        assert_eq!(split(&f, 1), None);
        assert_eq!(split(&sample(), 5), None);
    }
}
