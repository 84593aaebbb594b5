//! The firmware's math (libm: rsp-runtime without std) against the std build's (the
//! host's math library), on the generated model and on the control loop; and the loop
//! with the model in `f32` against `f64`.
//!
//! `Std` is an `f64` whose elementary functions are the host's, exactly what `Real for
//! f64` calls with rsp-runtime's `std` feature on. The same generated code evaluated in
//! `f64` (libm, as on the microcontroller) and in `Std` may differ only through `sqrt`,
//! `sin`, `cos` and `atan2`, each within an ulp (`rsp-runtime/tests/libm_agreement.rs`):
//! the outputs agree to 1e-14 of each port's size at 2,000 states spread over the
//! workspace (measured: 7.3e-16 at worst, `h`; 92 of the states differ in some bit), and
//! the supervised closed loop's torques and estimates to 1e-14 of their size over its 300
//! agreement ticks, its poses to 1e-14 rad, its supervisor's states and faults the same.

use core::ops::{Add, Div, Mul, Neg, Sub};
use std::vec::Vec;
use std::{println, vec};

use rsp_runtime::batch::Kernel;
use rsp_runtime::{Real, Scalar};

use crate::{AGREEMENT_TICKS, agreement_ticks, ankle};

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Std(f64);

macro_rules! operators {
    ($($trait:ident $method:ident),*) => {$(
        impl $trait for Std {
            type Output = Self;
            fn $method(self, b: Self) -> Self {
                Self(self.0.$method(b.0))
            }
        }
    )*};
}
operators!(Add add, Sub sub, Mul mul, Div div);

impl Neg for Std {
    type Output = Self;
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

macro_rules! host {
    ($($name:ident),*; $($binary:ident),*) => {
        $(fn $name(self) -> Self { Self(self.0.$name()) })*
        $(fn $binary(self, b: Self) -> Self { Self(self.0.$binary(b.0)) })*
    };
}

impl Real for Std {
    fn from_f64(c: f64) -> Self {
        Self(c)
    }
    host!(sqrt, abs, sin, cos, tan, asin, acos, atan, tanh, exp, ln;
        atan2, powf, min, max, copysign);
}

impl Scalar for Std {
    fn to_f64(self) -> f64 {
        self.0
    }
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
}

/// States evenly spread over ±20° about home on every axis and rates of up to ±1 rad/s:
/// the additive recurrence `frac(k·alpha_d)` with `alpha_d` the fractional parts of the
/// square roots of six primes (a low-discrepancy sequence; deterministic).
fn states() -> impl Iterator<Item = [f64; 6]> {
    let alpha = [2.0f64, 3.0, 5.0, 7.0, 11.0, 13.0].map(|p| p.sqrt().fract());
    (1..=STATES).map(move |k| {
        let u = alpha.map(|a| (f64::from(k) * a).fract() * 2.0 - 1.0);
        let pose = 20f64.to_radians();
        [u[0] * pose, u[1] * pose, u[2] * pose, u[3], u[4], u[5]]
    })
}

/// States of [`states`].
const STATES: u32 = 2_000;

#[test]
fn the_generated_terms_in_libm_match_the_host_math() {
    let outputs = ankle::TermsKernel::OUTPUTS;
    // Per output port: the largest difference and the largest magnitude over the grid.
    let mut worst = vec![(0.0f64, 0.0f64); outputs.len()];
    let (mut count, mut differing) = (0, 0);
    for state in states() {
        let libm = ankle::TermsKernel::eval(state);
        let host = ankle::TermsKernel::eval(state.map(Std));
        differing += usize::from(libm.iter().zip(&host).any(|(a, b)| *a != b.0));
        let mut at = 0;
        for (port, &(_, len)) in worst.iter_mut().zip(outputs) {
            for (a, b) in libm[at..at + len].iter().zip(&host[at..at + len]) {
                assert!(a.is_finite() && b.0.is_finite(), "{state:?}: {a} vs {b:?}");
                *port = (port.0.max((a - b.0).abs()), port.1.max(b.0.abs()));
            }
            at += len;
        }
        count += 1;
    }
    assert_eq!(count, STATES);
    // The two maths differ (at a few per cent of these poses' angles, by an ulp), so the
    // comparison compares something.
    println!("{differing} of {count} states differ in some output bit");
    assert!(differing > 0);
    for (&(name, _), (difference, size)) in outputs.iter().zip(worst) {
        let relative = difference / size;
        println!("terms.{name}: libm vs host {relative:.2e} of its size {size:.3e}");
        assert!(relative <= 1e-14, "terms.{name}: {relative:e}");
    }
}

/// Each agreement tick's torques, resistance and interaction estimates [N·m] and pose
/// [rad], and the supervisor's state and fault, the model in `S`.
fn ticks<S: Scalar + Default>() -> Vec<([f64; 12], &'static str, &'static str)> {
    let mut ticks = Vec::new();
    agreement_ticks::<S>(|tick| {
        let mut values = [0.0; 12];
        let parts = [tick.decision.tau, tick.resistance, tick.interaction, tick.x];
        for (slot, v) in values.iter_mut().zip(parts.iter().flat_map(|p| p.iter())) {
            *slot = *v;
        }
        let fault = tick.decision.fault.as_ref().map_or("-", |f| f.name());
        ticks.push((values, tick.decision.state.name(), fault));
    });
    ticks
}

/// The largest `|a − b|` over the ticks' values `columns`, and the largest `|b|`.
fn worst(
    a: &[([f64; 12], &str, &str)],
    b: &[([f64; 12], &str, &str)],
    columns: core::ops::Range<usize>,
) -> (f64, f64) {
    a.iter().zip(b).fold((0.0f64, 0.0f64), |(d, size), (a, b)| {
        let (a, b) = (&a.0[columns.clone()], &b.0[columns.clone()]);
        let d = a.iter().zip(b).fold(d, |m, (a, b)| m.max((a - b).abs()));
        (d, b.iter().fold(size, |m, v| m.max(v.abs())))
    })
}

/// What the supervisor did over the ticks: `(state, fault)` wherever either changes.
fn transitions(
    ticks: &[([f64; 12], &'static str, &'static str)],
) -> Vec<(usize, &'static str, &'static str)> {
    let mut seen = Vec::new();
    let mut last = ("", "");
    for (k, (_, state, fault)) in ticks.iter().enumerate() {
        if (*state, *fault) != last {
            seen.push((k, *state, *fault));
            last = (state, fault);
        }
    }
    seen
}

#[test]
fn the_control_loop_in_libm_matches_the_host_math() {
    let (libm, host) = (ticks::<f64>(), ticks::<Std>());
    assert_eq!(libm.len(), AGREEMENT_TICKS as usize);
    assert_eq!(host.len(), AGREEMENT_TICKS as usize);
    let (torque, size) = worst(&libm, &host, 0..9);
    let (pose, _) = worst(&libm, &host, 9..12);
    println!(
        "torques and estimates: libm vs host {:.2e} of their size {size:.3} N·m; poses {pose:.2e} rad",
        torque / size
    );
    assert!(size > 1.0, "the ticks exert torque");
    assert!(
        libm.iter().zip(&host).any(|(a, b)| a.0 != b.0),
        "the ticks' poses reach the angles where libm and the host differ"
    );
    assert!(torque <= 1e-14 * size, "{torque:e} of {size}");
    assert!(pose <= 1e-14, "{pose:e}");
    assert_eq!(transitions(&libm), transitions(&host));
}

/// The supervisor in the loop: it shapes the first ticks (the platform starts 9° off its
/// reference, which asks for more than the profile's acceleration), runs the controller
/// after, stops at the spike's tick on the jump, and holds once at rest; every torque
/// inside the profile's `max_torque`.
#[test]
fn the_supervisor_shapes_the_start_stops_on_the_spike_and_holds() {
    let ticks = ticks::<f64>();
    let seen = transitions(&ticks);
    println!("{seen:?}");
    let spike = crate::SPIKE_TICK as usize;
    assert_eq!(seen.first().map(|s| s.1), Some("limiting"));
    assert!(
        seen.iter()
            .any(|&(k, state, fault)| k < spike && state == "running" && fault == "-")
    );
    assert!(seen.contains(&(spike, "stopping", "jump")));
    assert!(
        seen.iter()
            .all(|&(k, state, _)| k < spike || state != "running")
    );
    assert_eq!(seen.last().map(|s| s.1), Some("holding"));
    let max_torque = crate::profile::example().max_torque.amax();
    assert!(
        ticks
            .iter()
            .all(|t| t.0[..3].iter().all(|v| v.abs() <= max_torque))
    );
}

/// The firmware's `f32` image: the model in single precision (its inputs rounded to `f32`,
/// its outputs widened back), the controller, the observer and the supervisor in `f64`.
/// Over the agreement ticks its torques stay within 1e-5 of their size of the `f64`
/// model's, and the supervisor does the same at the same ticks.
#[test]
fn the_control_loop_with_the_model_in_f32_stays_near_f64() {
    let (single, double) = (ticks::<f32>(), ticks::<f64>());
    assert_eq!(single.len(), double.len());
    let (tau, size) = worst(&single, &double, 0..3);
    let (estimates, _) = worst(&single, &double, 3..9);
    println!(
        "f32 model: torques {:.2e}, estimates {:.2e} of {size:.3} N·m",
        tau / size,
        estimates / size
    );
    assert!(tau > 0.0, "f32 rounds somewhere");
    assert!(
        tau <= 1e-5 * size && estimates <= 1e-5 * size,
        "{tau:e}, {estimates:e}"
    );
    assert_eq!(transitions(&single), transitions(&double));
}
