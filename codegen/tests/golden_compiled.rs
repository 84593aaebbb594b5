//! The blessed golden emission (`golden/every-op.rs`, checked byte for byte by
//! `golden.rs`) compiled: the emitted function, optimised, computes the bits the
//! interpreter computes on the graph as written, at seeded random inputs.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use rsp_codegen::Emitter;

const GRAPH: &str = include_str!("golden/every-op.json");

/// The blessed emission.
#[allow(clippy::all, dead_code)]
mod blessed {
    include!("golden/every-op.rs");
}

/// Equal bits, or both NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        -3.0..3.0f64,
        prop::sample::select(vec![0.0, -0.0, 1.0, -1.0, f64::INFINITY, f64::NAN]),
        any::<f64>(),
    ]
}

proptest! {
    #![proptest_config(Config {
        cases: 2_000,
        rng_seed: RngSeed::Fixed(0x901d),
        failure_persistence: None,
        ..Config::default()
    })]

    /// The compiled emission (optimised) against the interpreter on the graph as written;
    /// the unused entry `w[1]` is drawn too.
    #[test]
    fn the_emitted_function_computes_the_interpreters_bits(
        q in [value(), value()],
        w in [value(), value()],
    ) {
        let graph = Emitter::new().parse(GRAPH, "every-op.json").unwrap();
        let want = graph.functions[0].eval(&[&q, &w]).unwrap();
        let got = blessed::every_op(&q, &w);
        let got = [&got.unary[..], &got.binary[..], &got.rest[..], &got.fused[..]];
        for (expected, emitted) in want.iter().zip(got) {
            prop_assert_eq!(expected.len(), emitted.len());
            for (a, b) in expected.iter().zip(emitted) {
                prop_assert!(same(*a, *b), "{b:?} instead of {a:?} at q = {q:?}, w = {w:?}");
            }
        }
    }
}
