//! The optimisation passes against the interpreter over the IR (`Function::eval`): a seeded
//! property test that every pass alone and every combination of them computes the same bits
//! as the unoptimised function on random straight-line functions of every op at random
//! inputs (special values included), and each pass's own effect on a function where it
//! has work.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rsp_codegen::ir::{Binary, Function, Op, Port, Unary, ValueId};
use rsp_codegen::optimize::{Passes, optimize};

/// Every one-operand op.
const UNARY: [Unary; 15] = [
    Unary::Neg,
    Unary::Sq,
    Unary::Twice,
    Unary::Inv,
    Unary::Sqrt,
    Unary::Abs,
    Unary::Sin,
    Unary::Cos,
    Unary::Tan,
    Unary::Asin,
    Unary::Acos,
    Unary::Atan,
    Unary::Tanh,
    Unary::Exp,
    Unary::Log,
];

/// Every two-operand op.
const BINARY: [Binary; 10] = [
    Binary::Add,
    Binary::Sub,
    Binary::Mul,
    Binary::Div,
    Binary::Atan2,
    Binary::Pow,
    Binary::ConstPow,
    Binary::Min,
    Binary::Max,
    Binary::CopySign,
];

/// The eight settings: none, each pass alone, each pair, all.
fn every_setting() -> Vec<Passes> {
    (0..8u8)
        .map(|m| Passes {
            fold_constants: m & 1 != 0,
            eliminate_common_subexpressions: m & 2 != 0,
            eliminate_dead_code: m & 4 != 0,
        })
        .collect()
}

fn port(name: &str, len: usize) -> Port {
    Port {
        name: name.into(),
        rows: len,
        cols: 1,
        units: "1".into(),
        doc: String::new(),
        columns: Vec::new(),
    }
}

/// One instruction to append, its operands taken modulo the values defined so far.
#[derive(Debug, Clone)]
enum Step {
    Const(f64),
    Unary(usize, ValueId),
    Binary(usize, ValueId, ValueId),
    /// A copy of an earlier instruction (work for CSE).
    Repeat(ValueId),
    /// A copy of an earlier instruction with its operands swapped.
    Swapped(ValueId),
}

/// Constants the folding identities key on, and arbitrary finite ones (graph constants
/// are finite after validation).
fn constant() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, 2.0, 0.5, 3.0, -2.5]),
        prop::num::f64::NORMAL | prop::num::f64::SUBNORMAL | prop::num::f64::ZERO,
    ]
}

/// Inputs: the special values, and any `f64` (infinities and NaN included).
fn input() -> impl Strategy<Value = f64> {
    prop_oneof![
        prop::sample::select(vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
        ]),
        -4.0..4.0f64,
        any::<f64>(),
    ]
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        constant().prop_map(Step::Const),
        (0..UNARY.len(), any::<usize>()).prop_map(|(u, a)| Step::Unary(u, a)),
        (0..BINARY.len(), any::<usize>(), any::<usize>())
            .prop_map(|(b, x, y)| Step::Binary(b, x, y)),
        (0..BINARY.len(), any::<usize>(), any::<usize>())
            .prop_map(|(b, x, y)| Step::Binary(b, x, y)),
        any::<usize>().prop_map(Step::Repeat),
        any::<usize>().prop_map(Step::Swapped),
    ]
}

/// A function of `ports` inputs (their entries first), `steps` instructions and outputs
/// picking values (modulo the count).
fn build(ports: &[usize], steps: &[Step], outputs: &[Vec<usize>]) -> Function {
    let mut body = Vec::new();
    for (port, len) in ports.iter().enumerate() {
        body.extend((0..*len).map(|index| Op::Input { port, index }));
    }
    for s in steps {
        let n = body.len();
        let op = match *s {
            Step::Const(c) => Op::Const(c),
            Step::Unary(u, a) => Op::Unary(UNARY[u], a % n),
            Step::Binary(b, x, y) => Op::Binary(BINARY[b], x % n, y % n),
            Step::Repeat(k) => body[k % n],
            Step::Swapped(k) => match body[k % n] {
                Op::Binary(b, x, y) => Op::Binary(b, y, x),
                other => other,
            },
        };
        body.push(op);
    }
    let n = body.len();
    Function {
        name: "f".into(),
        doc: String::new(),
        inputs: ports
            .iter()
            .enumerate()
            .map(|(i, len)| port(&format!("in{i}"), *len))
            .collect(),
        outputs: outputs
            .iter()
            .enumerate()
            .map(|(i, vs)| {
                (
                    port(&format!("out{i}"), vs.len()),
                    vs.iter().map(|v| v % n).collect(),
                )
            })
            .collect(),
        body,
    }
}

/// Equal bits, or both NaN (a NaN's payload is not part of any pass's promise).
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

/// The inputs of `f` drawn from `values`, cycled.
fn inputs_of(f: &Function, values: &[f64]) -> Vec<Vec<f64>> {
    let mut it = values.iter().cycle();
    f.inputs
        .iter()
        .map(|p| (0..p.len()).map(|_| *it.next().unwrap_or(&0.0)).collect())
        .collect()
}

fn eval(f: &Function, inputs: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let slices: Vec<&[f64]> = inputs.iter().map(Vec::as_slice).collect();
    f.eval(&slices).unwrap()
}

/// The cases of the property test.
const CASES: u32 = 20_000;

proptest! {
    #![proptest_config(Config {
        cases: CASES,
        rng_seed: RngSeed::Fixed(0x0b7e),
        failure_persistence: None,
        ..Config::default()
    })]

    /// Every setting of the passes computes the unoptimised function's bits (NaN as NaN),
    /// at three input vectors per function.
    #[test]
    fn every_pass_alone_and_together_is_bit_exact(
        ports in prop::collection::vec(1usize..4, 1..3),
        steps in prop::collection::vec(step(), 1..48),
        outputs in prop::collection::vec(prop::collection::vec(any::<usize>(), 1..5), 1..4),
        values in prop::collection::vec(prop::collection::vec(input(), 8), 3),
    ) {
        let f = build(&ports, &steps, &outputs);
        for values in &values {
            let inputs = inputs_of(&f, values);
            let want = eval(&f, &inputs);
            for passes in every_setting() {
                let got = eval(&optimize(&f, passes), &inputs);
                let shape = |o: &[Vec<f64>]| o.iter().map(Vec::len).collect::<Vec<_>>();
                prop_assert_eq!(shape(&want), shape(&got), "{:?}: the outputs' shape", passes);
                for (w, g) in want.iter().zip(&got) {
                    for (a, b) in w.iter().zip(g) {
                        prop_assert!(
                            same(*a, *b),
                            "{passes:?}: {b:?} instead of {a:?}\n{:?}\ninputs {inputs:?}",
                            f.body
                        );
                    }
                }
            }
        }
    }
}

/// `x = in0[0]`, `y = in0[1]`: the function with `body` after the two inputs and
/// `outputs`.
fn two_inputs(body: &[Op], outputs: &[ValueId]) -> Function {
    let mut all = vec![
        Op::Input { port: 0, index: 0 },
        Op::Input { port: 0, index: 1 },
    ];
    all.extend_from_slice(body);
    Function {
        name: "f".into(),
        doc: String::new(),
        inputs: vec![port("in0", 2)],
        outputs: vec![(port("out", outputs.len()), outputs.to_vec())],
        body: all,
    }
}

fn only(pass: &str) -> Passes {
    Passes {
        fold_constants: pass == "fold",
        eliminate_common_subexpressions: pass == "cse",
        eliminate_dead_code: pass == "dce",
    }
}

/// Same values at a few inputs (the property test covers the rest).
fn assert_same_values(a: &Function, b: &Function) {
    for xy in [[0.3, -1.7], [-0.0, 2.0], [f64::INFINITY, 0.5]] {
        let inputs = vec![xy.to_vec()];
        let (va, vb) = (eval(a, &inputs), eval(b, &inputs));
        let shape = |o: &[Vec<f64>]| o.iter().map(Vec::len).collect::<Vec<_>>();
        assert_eq!(shape(&va), shape(&vb), "the outputs' shape");
        for (u, v) in va.iter().flatten().zip(vb.iter().flatten()) {
            assert!(same(*u, *v), "{u:?} vs {v:?} at {xy:?}");
        }
    }
}

#[test]
fn dead_code_elimination_alone_drops_exactly_the_dead_values() {
    use Binary::*;
    use Unary::*;
    // 2: sin x (live), 3: cos x (dead), 4: (cos x)² (dead), 5: sin x + y (live),
    // 6: sin x again (live: CSE is off), 7: x + 0 (live: folding is off), 8: 5 · 6 (live).
    let f = two_inputs(
        &[
            Op::Unary(Sin, 0),
            Op::Unary(Cos, 0),
            Op::Unary(Sq, 3),
            Op::Binary(Add, 2, 1),
            Op::Unary(Sin, 0),
            Op::Const(0.0),
            Op::Binary(Add, 0, 7),
            Op::Binary(Mul, 5, 6),
        ],
        &[9, 8],
    );
    let g = optimize(&f, only("dce"));
    // The two dead values go, nothing else.
    assert_eq!(
        g.body,
        vec![
            Op::Input { port: 0, index: 0 },
            Op::Input { port: 0, index: 1 },
            Op::Unary(Sin, 0),
            Op::Binary(Add, 2, 1),
            Op::Unary(Sin, 0),
            Op::Const(0.0),
            Op::Binary(Add, 0, 5),
            Op::Binary(Mul, 3, 4),
        ]
    );
    assert_eq!(g.outputs[0].1, vec![7, 6]);
    assert_same_values(&f, &g);
    // Unused inputs are dead values too.
    let h = optimize(&two_inputs(&[Op::Unary(Sin, 1)], &[2]), only("dce"));
    assert_eq!(
        h.body,
        vec![Op::Input { port: 0, index: 1 }, Op::Unary(Sin, 0)]
    );
}

#[test]
fn common_subexpression_elimination_alone_merges_exactly_the_repeats() {
    use Binary::*;
    use Unary::*;
    // 2: x·y, 3: y·x (= 2, commutes), 4: x − y, 5: y − x (differs), 6: sin x, 7: sin x (= 6),
    // 8: 2.0, 9: 2.0 (= 8), 10: −0.0 (differs from 0.0 by its bits), 11: 0.0, 12: cos y (dead),
    // 13: 3 + 7 (= 2 + 6), 14: 2 + 6.
    let f = two_inputs(
        &[
            Op::Binary(Mul, 0, 1),
            Op::Binary(Mul, 1, 0),
            Op::Binary(Sub, 0, 1),
            Op::Binary(Sub, 1, 0),
            Op::Unary(Sin, 0),
            Op::Unary(Sin, 0),
            Op::Const(2.0),
            Op::Const(2.0),
            Op::Const(-0.0),
            Op::Const(0.0),
            Op::Unary(Cos, 1),
            Op::Binary(Add, 3, 7),
            Op::Binary(Add, 2, 6),
        ],
        &[13, 14, 4, 5, 9, 10, 11],
    );
    let g = optimize(&f, only("cse"));
    // Four repeats merged (3, 7, 9, 14); the dead `cos y` stays (DCE is off).
    assert_eq!(g.body.len(), f.body.len() - 4);
    assert_eq!(g.outputs[0].1[0], g.outputs[0].1[1]);
    assert_ne!(g.outputs[0].1[2], g.outputs[0].1[3]);
    assert_ne!(g.outputs[0].1[5], g.outputs[0].1[6]);
    assert!(g.body.contains(&Op::Unary(Cos, 1)));
    assert_same_values(&f, &g);
}

#[test]
fn constant_folding_alone_applies_exactly_its_identities() {
    use Binary::*;
    use Unary::*;
    let f = two_inputs(
        &[
            Op::Const(2.0),         // 2
            Op::Const(3.0),         // 3
            Op::Binary(Mul, 2, 3),  // 4: 6.0
            Op::Unary(Sqrt, 4),     // 5: √6
            Op::Const(-0.0),        // 6
            Op::Binary(Add, 0, 6),  // 7: x + (−0) = x
            Op::Const(1.0),         // 8
            Op::Binary(Mul, 8, 1),  // 9: 1 · y = y
            Op::Binary(Div, 0, 8),  // 10: x / 1 = x
            Op::Unary(Neg, 1),      // 11
            Op::Unary(Neg, 11),     // 12: −(−y) = y
            Op::Const(0.0),         // 13
            Op::Binary(Mul, 0, 13), // 14: x · 0 kept (NaN, −0 and ∞ · 0)
            Op::Binary(Div, 8, 13), // 15: 1 / 0 = ∞ kept (constants stay finite)
            Op::Binary(Mul, 0, 1),  // 16
            Op::Binary(Mul, 0, 1),  // 17: a repeat, kept (CSE is off)
            Op::Binary(Add, 0, 13), // 18: x + (+0) kept (−0 + 0 = +0)
            Op::Binary(Sub, 0, 6),  // 19: x − (−0) kept (−0 − (−0) = +0)
            Op::Binary(Sub, 0, 13), // 20: x − (+0) = x
        ],
        &[4, 5, 7, 9, 10, 12, 14, 15, 16, 17, 18, 19, 20],
    );
    let g = optimize(&f, only("fold"));
    let out: Vec<Op> = g.outputs[0].1.iter().map(|v| g.body[*v]).collect();
    assert_eq!(out[0], Op::Const(6.0));
    assert_eq!(out[1], Op::Const(6.0f64.sqrt()));
    assert_eq!(g.outputs[0].1[2], 0);
    assert_eq!(g.outputs[0].1[3], 1);
    assert_eq!(g.outputs[0].1[4], 0);
    assert_eq!(g.outputs[0].1[5], 1);
    assert!(matches!(out[6], Op::Binary(Mul, 0, _)));
    assert!(matches!(out[7], Op::Binary(Div, ..)));
    assert_ne!(g.outputs[0].1[8], g.outputs[0].1[9]);
    assert!(matches!(out[10], Op::Binary(Add, 0, _)));
    assert!(matches!(out[11], Op::Binary(Sub, 0, _)));
    assert_eq!(g.outputs[0].1[12], 0);
    // The five identities drop their instructions; the folded constants replace theirs.
    assert_eq!(g.body.len(), f.body.len() - 5);
    assert_same_values(&f, &g);
}
