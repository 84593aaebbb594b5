//! The batch benchmarks' buffers (`rsp_model::bench_inputs::Soa`) feed `rsp_runtime::batch` the states
//! they were made from and read back what it computed for each: checked with a kernel that
//! echoes its inputs beside a function of them, at every width this CPU runs, over the
//! benchmark's 4,000 seeded states and over a batch whose last group is partial; and the
//! flattened inputs it makes are the emitted kernels' ports in order.

use rsp_model::bench_inputs::{BATCH_STATES, Soa, State, batch_states, ik_input, terms_input};
use rsp_model::shipped::ankle_3rcc::{IkKernel, TermsKernel};
use rsp_runtime::Real;
use rsp_runtime::batch::{Kernel, Width};

/// Echoes `terms`' six flattened inputs, then x0·xdot0 + √|x1| and min(x2, xdot2): operations
/// every lane computes exactly as the scalar does (IEEE arithmetic and square roots, the
/// scalar's own `min`), so that a read-back is checked bit for bit.
struct Echo;

impl Kernel<6, 8> for Echo {
    const NAME: &'static str = "echo";
    const INPUTS: &'static [(&'static str, usize)] = &[("x", 3), ("xdot", 3)];
    const OUTPUTS: &'static [(&'static str, usize)] = &[("echo", 6), ("f", 2)];

    fn eval<T: Real>(input: [T; 6]) -> [T; 8] {
        let [a, b, c, d, e, f] = input;
        [a, b, c, d, e, f, a * d + b.abs().sqrt(), c.min(f)]
    }
}

/// What [`Echo`] computes at one state, in `f64`.
fn echo(state: &State) -> [f64; 8] {
    Echo::eval(terms_input(state))
}

fn every_state_reads_back_its_own_outputs(states: &[State]) {
    let points: Vec<[f64; 6]> = states.iter().map(terms_input).collect();
    let mut soa = Soa::<6, 8>::new(&points);
    assert_eq!(soa.len(), states.len());
    for width in Width::ALL.into_iter().filter(|w| w.available()) {
        soa.run::<Echo>(width).unwrap();
        for (s, state) in states.iter().enumerate() {
            // Each lane runs the scalar's exact operations, so the same bits.
            assert_eq!(soa.output(s), Some(echo(state)), "{width}, state {s}");
        }
        assert_eq!(soa.output(states.len()), None, "{width}");
    }
}

#[test]
fn the_benchmark_batch_reads_back_each_states_outputs_at_every_width() {
    let states = batch_states();
    assert_eq!(states.len(), BATCH_STATES);
    every_state_reads_back_its_own_outputs(&states);
}

#[test]
fn a_batch_with_a_partial_last_group_reads_back_each_states_outputs() {
    // 13 = 8 + 4 + 1: a partial group at every width wider than one.
    every_state_reads_back_its_own_outputs(&batch_states()[..13]);
}

#[test]
fn the_batch_states_lie_in_the_workspace_box_and_the_rate_bound() {
    let half = rsp_model::workspace_box::half_widths();
    let states = batch_states();
    for (x, v) in &states {
        for i in 0..3 {
            assert!(x[i].abs() <= half[i], "{x:?}");
            assert!(v[i].abs() <= 2.0, "{v:?}");
        }
    }
    assert_eq!(ik_input(&states[0]), states[0].0);
    // Seeded apart from the per-call states: not a prefix of them.
    assert_ne!(states[0], rsp_model::bench_inputs::states()[0]);
}

/// (Only the ports: running the emitted kernels here would compile them at every width once
/// more, minutes of build time; `rspm bench`, which tests/cli runs, evaluates them.)
#[test]
fn the_flattened_inputs_are_the_emitted_kernels_ports_in_order() {
    assert_eq!(
        <TermsKernel as Kernel<6, 51>>::INPUTS,
        &[("x", 3), ("xdot", 3)]
    );
    assert_eq!(<IkKernel as Kernel<3, 57>>::INPUTS, &[("x", 3)]);
}
