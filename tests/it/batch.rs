//! The batch path (`rsp_runtime::batch`) against the scalar `f64` functions: every lane of
//! every width this CPU can run, at 10,000 seeded states of the workspace, and a tail that
//! does not fill the last lane group.

use rsp_test_support as common;

use rsp_model::shipped::ankle_3rcc::{self as g, IkKernel, TermsKernel};
use rsp_runtime::batch::{self, BatchError, DispatchError, Kernel, Width};

/// The target bound on each lane against the scalar function (relative to the output's
/// largest magnitude over the states). The lanes differ from the scalar only by rounding:
/// fused multiply-adds at AVX2 and AVX-512, polynomial sines and cosines within two ulps,
/// and (at AVX2 and AVX-512) a reduced `atan2` within two ulps (`rsp_runtime::batch`);
/// measured, 1.0e-15 (`terms`) and 8.3e-16 (`ik`) at the scalar and SSE2 widths, 1.3e-15
/// and 1.1e-15 at AVX2 and AVX-512.
const BOUND: f64 = 1e-14;

/// `n` seeded states `(x, xdot)`: poses uniform in the workspace, rates in ±2 rad/s.
fn states(n: usize, seed: u64) -> Vec<([f64; 3], [f64; 3])> {
    let mut rng = common::rng(seed);
    (0..n)
        .map(|_| {
            let x = common::random_pose(&mut rng);
            let xdot = common::random_rate(&mut rng, 2.0);
            (x.into(), xdot.into())
        })
        .collect()
}

/// The states as the batch's structure of arrays: `columns` flattened inputs per state.
fn soa(rows: &[Vec<f64>], columns: usize) -> Vec<f64> {
    (0..columns)
        .flat_map(|k| rows.iter().map(move |r| r[k]))
        .collect()
}

/// Largest relative difference, per output column group, between the batch output and
/// the scalar rows.
fn worst(output: &[f64], scalar: &[Vec<f64>]) -> f64 {
    let len = scalar.len();
    let columns = scalar[0].len();
    (0..columns)
        .map(|j| {
            let column = &output[j * len..(j + 1) * len];
            let scale = scalar.iter().map(|r| r[j].abs()).fold(1e-300, f64::max);
            column
                .iter()
                .zip(scalar)
                .map(|(b, r)| {
                    // Every output is finite over the workspace, in both: a NaN anywhere
                    // is a failure (`f64::max` would pass over it).
                    if b.is_finite() && r[j].is_finite() {
                        (b - r[j]).abs() / scale
                    } else {
                        f64::INFINITY
                    }
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

fn check<K: Kernel<I, O>, const I: usize, const O: usize>(
    inputs: &[Vec<f64>],
    scalar: &[Vec<f64>],
) {
    let len = inputs.len();
    let input = soa(inputs, I);
    let widths: Vec<Width> = Width::ALL.into_iter().filter(|w| w.available()).collect();
    assert!(
        widths.contains(&Width::Sse2),
        "the baseline width always runs"
    );
    for width in widths {
        let mut output = vec![f64::NAN; O * len];
        batch::run_at::<K, I, O>(width, len, &input, &mut output).unwrap();
        let e = worst(&output, scalar);
        println!(
            "{} at {width}: {len} states, max relative difference {e:.1e}",
            K::NAME
        );
        assert!(e <= BOUND, "{} at {width}: {e:e}", K::NAME);
    }
}

#[test]
fn every_lane_of_terms_is_the_scalar_function() {
    // 10,003: the last group of 8 (4, 2) lanes is partial.
    let states = states(10_003, 14);
    let inputs: Vec<Vec<f64>> = states.iter().map(|(x, v)| [*x, *v].concat()).collect();
    let scalar: Vec<Vec<f64>> = states
        .iter()
        .map(|(x, v)| {
            let o = g::terms(x, v);
            [&o.h[..], &o.c_xdot, &o.g, &o.hdot_xdot, &o.j_sigma, &o.j_a]
                .concat()
                .into_iter()
                .chain(o.reach_excess.into_iter().chain(o.j_theta).chain(o.j_x))
                .collect()
        })
        .collect();
    assert_eq!(scalar[0].len(), 51);
    check::<TermsKernel, 6, 51>(&inputs, &scalar);
}

#[test]
fn every_lane_of_ik_is_the_scalar_function() {
    let states = states(10_001, 15);
    let inputs: Vec<Vec<f64>> = states.iter().map(|(x, _)| x.to_vec()).collect();
    let scalar: Vec<Vec<f64>> = states
        .iter()
        .map(|(x, _)| {
            let o = g::ik(x);
            [
                &o.theta[..],
                &o.beta,
                &o.e,
                &o.j_a,
                &o.j_sigma,
                &o.j_p,
                &o.reach_excess,
                &o.j_theta,
                &o.j_x,
            ]
            .concat()
        })
        .collect();
    check::<IkKernel, 3, 57>(&inputs, &scalar);
}

#[test]
fn the_kernels_name_their_flattened_ports() {
    let sum = |ports: &[(&str, usize)]| ports.iter().map(|(_, n)| n).sum::<usize>();
    assert_eq!(
        <TermsKernel as Kernel<6, 51>>::INPUTS,
        &[("x", 3), ("xdot", 3)]
    );
    assert_eq!(sum(<TermsKernel as Kernel<6, 51>>::OUTPUTS), 51);
    assert_eq!(<IkKernel as Kernel<3, 57>>::OUTPUTS[0], ("theta", 3));
    assert_eq!(sum(<IkKernel as Kernel<3, 57>>::OUTPUTS), 57);
}

#[test]
fn short_batches_and_bad_buffers() {
    let widest = Width::widest();
    // No states: nothing to do.
    assert_eq!(
        batch::run_widest::<IkKernel, 3, 57>(0, &[], &mut []),
        Ok(widest)
    );
    // One state, fewer than any lane group: the scalar function's result.
    let x = [0.1, -0.2, 0.05];
    let mut out = [0.0; 57];
    batch::run_widest::<IkKernel, 3, 57>(1, &x, &mut out).unwrap();
    for (b, s) in out.iter().zip(g::ik(&x).theta) {
        assert!((b - s).abs() <= BOUND * s.abs(), "{b} vs {s}");
    }
    let e = batch::run_widest::<IkKernel, 3, 57>(2, &x, &mut out).unwrap_err();
    assert_eq!(
        e,
        BatchError::InputLength {
            function: "ik",
            expected: 6,
            found: 3
        }
    );
    assert_eq!(
        e.to_string(),
        "batch ik: the input buffer holds 3 values, not 6 (one column of len values per flattened input)"
    );
    let e = batch::run_at::<IkKernel, 3, 57>(Width::Sse2, 1, &x, &mut out[..56]).unwrap_err();
    assert!(matches!(
        e,
        DispatchError::Batch(BatchError::OutputLength {
            expected: 57,
            found: 56,
            ..
        })
    ));
}

#[test]
fn collect_gives_each_state_its_own_bits_at_any_batch_size() {
    // Every batch size from one state to past two of the widest vectors, and each state
    // alone: the same bits (fewer states than a vector holds run one at a time with the
    // vector's arithmetic), and the values of the width `run_widest` uses.
    let lanes = Width::widest().lanes();
    let rows: Vec<Vec<f64>> = states(2 * lanes + 3, 0x0c01_1ec7)
        .iter()
        .map(|(x, v)| x.iter().chain(v).copied().collect())
        .collect();
    let alone: Vec<Vec<f64>> = rows
        .iter()
        .map(|row| batch::collect::<TermsKernel, 6, 51>(1, row).unwrap().0)
        .collect();
    for len in 1..=rows.len() {
        let input = soa(&rows[..len], 6);
        let (output, width) = batch::collect::<TermsKernel, 6, 51>(len, &input).unwrap();
        assert_eq!(output.len(), 51 * len);
        assert_eq!(width.fused(), Width::widest().fused(), "{width}");
        for (s, own) in alone.iter().enumerate().take(len) {
            for (j, v) in own.iter().enumerate() {
                assert_eq!(
                    output[j * len + s].to_bits(),
                    v.to_bits(),
                    "len {len}, state {s}"
                );
            }
        }
        if len >= lanes {
            let mut widest = vec![0.0; 51 * len];
            batch::run_widest::<TermsKernel, 6, 51>(len, &input, &mut widest).unwrap();
            assert_eq!(output, widest, "len {len}");
        }
    }
    assert!(
        batch::collect::<TermsKernel, 6, 51>(0, &[])
            .unwrap()
            .0
            .is_empty()
    );
    assert_eq!(
        batch::collect::<TermsKernel, 6, 51>(2, &[0.0; 6]).unwrap_err(),
        BatchError::InputLength {
            function: "terms",
            expected: 12,
            found: 6
        }
    );
}
