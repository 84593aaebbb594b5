//! The emitter's own optimisations, each of which can be switched off (the benchmarks
//! measure what each buys): constant folding with a few exact identities, common
//! subexpression elimination, and dead-code elimination. Each computes the same bits as
//! the function it is given, for every input (NaN payloads aside): `codegen/tests/passes.rs`
//! checks it against the interpreter [`Function::eval`].

use std::collections::HashMap;

use crate::ir::{Binary, Function, Op, Unary, ValueId};

/// Which optimisations run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Passes {
    /// Evaluate ops whose operands are all constants (where the result is finite); drop
    /// `x + (−0)`, `x − (+0)`, `1 · x`, `x · 1`, `x / 1` and `−(−x)`, which are `x` in IEEE
    /// arithmetic for every `x`. Not `x + (+0)` (`−0 + 0 = +0`), `x − (−0)`, nor `x · 0`
    /// (NaN, ∞ and the sign of zero).
    pub fold_constants: bool,
    /// Reuse an earlier value computed by the same op on the same operands (operands of
    /// add and multiply in either order, [`crate::ir::Binary::commutes`]), and constants
    /// with the same bits.
    pub eliminate_common_subexpressions: bool,
    /// Drop values no output depends on.
    pub eliminate_dead_code: bool,
}

impl Default for Passes {
    fn default() -> Self {
        Self::all()
    }
}

impl Passes {
    /// Every optimisation.
    pub fn all() -> Self {
        Self {
            fold_constants: true,
            eliminate_common_subexpressions: true,
            eliminate_dead_code: true,
        }
    }

    /// None: the graph as CasADi wrote it.
    pub fn none() -> Self {
        Self {
            fold_constants: false,
            eliminate_common_subexpressions: false,
            eliminate_dead_code: false,
        }
    }
}

/// Hashable identity of an op, for CSE (constants by their bits).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Key {
    Input(usize, usize),
    Const(u64),
    Unary(Unary, ValueId),
    Binary(Binary, ValueId, ValueId),
}

fn key(op: &Op) -> Key {
    match *op {
        Op::Input { port, index } => Key::Input(port, index),
        Op::Const(v) => Key::Const(v.to_bits()),
        Op::Unary(u, a) => Key::Unary(u, a),
        Op::Binary(b, x, y) if b.commutes() && y < x => Key::Binary(b, y, x),
        Op::Binary(b, x, y) => Key::Binary(b, x, y),
    }
}

/// `op` with its operands renamed through `map` (old value id -> new).
fn remap(op: &Op, map: &[ValueId]) -> Op {
    let r = |v: ValueId| map.get(v).copied().unwrap_or(v);
    match *op {
        Op::Unary(u, a) => Op::Unary(u, r(a)),
        Op::Binary(b, x, y) => Op::Binary(b, r(x), r(y)),
        other => other,
    }
}

/// `f`'s outputs with their values renamed through `map`.
fn remap_outputs(f: &Function, map: &[ValueId]) -> Vec<(crate::ir::Port, Vec<ValueId>)> {
    f.outputs
        .iter()
        .map(|(p, values)| {
            (
                p.clone(),
                values
                    .iter()
                    .map(|v| map.get(*v).copied().unwrap_or(*v))
                    .collect(),
            )
        })
        .collect()
}

/// The function with `passes` applied; its outputs compute the same values.
pub fn optimize(f: &Function, passes: Passes) -> Function {
    let mut body: Vec<Op> = Vec::with_capacity(f.body.len());
    // Old value id -> new value id.
    let mut map: Vec<ValueId> = Vec::with_capacity(f.body.len());
    let mut seen: HashMap<Key, ValueId> = HashMap::new();
    for op in &f.body {
        let op = remap(op, &map);
        let op = if passes.fold_constants {
            match fold(&op, &body) {
                Folded::To(v) => {
                    map.push(v);
                    continue;
                }
                Folded::Op(op) => op,
            }
        } else {
            op
        };
        if passes.eliminate_common_subexpressions {
            let k = key(&op);
            if let Some(&existing) = seen.get(&k) {
                map.push(existing);
                continue;
            }
            seen.insert(k, body.len());
        }
        map.push(body.len());
        body.push(op);
    }
    let optimized = Function {
        name: f.name.clone(),
        doc: f.doc.clone(),
        inputs: f.inputs.clone(),
        outputs: remap_outputs(f, &map),
        body,
    };
    if passes.eliminate_dead_code {
        eliminate_dead_code(&optimized)
    } else {
        optimized
    }
}

enum Folded {
    /// The op's value is an existing value.
    To(ValueId),
    /// The op, possibly replaced by a constant.
    Op(Op),
}

fn constant(body: &[Op], v: ValueId) -> Option<f64> {
    match body.get(v) {
        Some(Op::Const(c)) => Some(*c),
        _ => None,
    }
}

/// `−0`, the additive identity of IEEE arithmetic (`+0` is not: `−0 + 0 = +0`).
fn is_negative_zero(c: f64) -> bool {
    c == 0.0 && c.is_sign_negative()
}

fn fold(op: &Op, body: &[Op]) -> Folded {
    let finite = |v: f64, op: &Op| {
        if v.is_finite() {
            Folded::Op(Op::Const(v))
        } else {
            Folded::Op(*op)
        }
    };
    match *op {
        Op::Unary(u, a) => match (u, constant(body, a), body.get(a)) {
            (_, Some(ca), _) => finite(u.eval(ca), op),
            (Unary::Neg, None, Some(Op::Unary(Unary::Neg, inner))) => Folded::To(*inner),
            _ => Folded::Op(*op),
        },
        Op::Binary(b, x, y) => match (b, constant(body, x), constant(body, y)) {
            (_, Some(cx), Some(cy)) => finite(b.eval(cx, cy), op),
            (Binary::Add, Some(c), None) if is_negative_zero(c) => Folded::To(y),
            (Binary::Add, None, Some(c)) if is_negative_zero(c) => Folded::To(x),
            (Binary::Sub, None, Some(c)) if c.to_bits() == 0 => Folded::To(x),
            (Binary::Mul, Some(1.0), None) => Folded::To(y),
            (Binary::Mul | Binary::Div, None, Some(1.0)) => Folded::To(x),
            _ => Folded::Op(*op),
        },
        _ => Folded::Op(*op),
    }
}

fn eliminate_dead_code(f: &Function) -> Function {
    let mut live = vec![false; f.body.len()];
    for (_, values) in &f.outputs {
        for v in values {
            if let Some(l) = live.get_mut(*v) {
                *l = true;
            }
        }
    }
    for (k, op) in f.body.iter().enumerate().rev() {
        if !live.get(k).copied().unwrap_or(false) {
            continue;
        }
        for v in op.operands() {
            if let Some(l) = live.get_mut(v) {
                *l = true;
            }
        }
    }
    let mut map = vec![0; f.body.len()];
    let mut body = Vec::new();
    for (k, op) in f.body.iter().enumerate() {
        if !live.get(k).copied().unwrap_or(false) {
            continue;
        }
        let op = remap(op, &map);
        if let Some(slot) = map.get_mut(k) {
            *slot = body.len();
        }
        body.push(op);
    }
    Function {
        name: f.name.clone(),
        doc: f.doc.clone(),
        inputs: f.inputs.clone(),
        outputs: remap_outputs(f, &map),
        body,
    }
}
