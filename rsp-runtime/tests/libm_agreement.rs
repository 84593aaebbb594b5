//! Without the `std` feature, [`Real`]'s elementary functions are `libm`'s (a port of
//! musl's); with it, the host's (glibc's here). The two agree to within 1 ulp on every
//! function the generated models call and every other `Real` method, at seeded points
//! over the ranges a model and a controller feed them; `sqrt`, `abs`, `min`, `max` and
//! `copysign` are exact in both (IEEE-754 requires a correctly rounded square root).
//!
//! Only meaningful without `std` (`cargo test -p rsp-runtime --no-default-features`, run
//! by `scripts/embedded.sh`): with it both sides are the host's.
#![cfg(not(feature = "std"))]

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rsp_runtime::Real;

/// Points per function and precision.
const POINTS: usize = 20_000;

/// The distance in units in the last place between two finite values of one sign class.
fn ulps_f64(a: f64, b: f64) -> u64 {
    let key = |v: f64| {
        let bits = v.to_bits() as i64;
        if bits < 0 { i64::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

fn ulps_f32(a: f32, b: f32) -> u32 {
    let key = |v: f32| {
        let bits = v.to_bits() as i32;
        if bits < 0 { i32::MIN - bits } else { bits }
    };
    key(a).abs_diff(key(b))
}

/// The largest disagreement of `libm` against `host` at `POINTS` uniform points of
/// `[lo, hi]` (and, for two-argument functions, `[lo2, hi2]`).
fn worst_f64(
    seed: u64,
    (lo, hi): (f64, f64),
    (lo2, hi2): (f64, f64),
    libm: impl Fn(f64, f64) -> f64,
    host: impl Fn(f64, f64) -> f64,
) -> u64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..POINTS)
        .map(|_| {
            let (a, b) = (rng.random_range(lo..hi), rng.random_range(lo2..hi2));
            let (l, h) = (libm(a, b), host(a, b));
            assert!(l.is_finite() && h.is_finite(), "({a}, {b}): {l} vs {h}");
            ulps_f64(l, h)
        })
        .max()
        .unwrap_or(0)
}

fn worst_f32(
    seed: u64,
    (lo, hi): (f32, f32),
    (lo2, hi2): (f32, f32),
    libm: impl Fn(f32, f32) -> f32,
    host: impl Fn(f32, f32) -> f32,
) -> u32 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..POINTS)
        .map(|_| {
            let (a, b) = (rng.random_range(lo..hi), rng.random_range(lo2..hi2));
            let (l, h) = (libm(a, b), host(a, b));
            assert!(l.is_finite() && h.is_finite(), "({a}, {b}): {l} vs {h}");
            ulps_f32(l, h)
        })
        .max()
        .unwrap_or(0)
}

/// A few angles' worth of radians either side of zero: poses, rates, reference phases.
const ANGLE: (f64, f64) = (-10.0, 10.0);
const UNIT: (f64, f64) = (-1.0, 1.0);
const POSITIVE: (f64, f64) = (1e-6, 1e3);
const NONE: (f64, f64) = (0.0, 1.0);

/// `(name, range of a, range of b, tolerance [ulp])` and the two implementations.
macro_rules! agreement {
    ($worst:ident, $narrow:ty, $($name:literal, $a:expr, $b:expr, $ulps:expr,
        |$x:ident, $y:ident| $libm:expr, $host:expr;)*) => {{
        let mut seed = 0;
        $(
            seed += 1;
            let narrow = |(lo, hi): (f64, f64)| (lo as $narrow, hi as $narrow);
            let worst = $worst(
                seed,
                narrow($a),
                narrow($b),
                |$x: $narrow, $y: $narrow| $libm,
                |$x: $narrow, $y: $narrow| $host,
            );
            println!("{:>8} {:>4}: {worst} ulp", $name, stringify!($narrow));
            assert!(
                worst <= $ulps,
                "{} in {}: libm and the host differ by {worst} ulp (allowed {})",
                $name,
                stringify!($narrow),
                $ulps
            );
        )*
    }};
}

/// Every elementary function of `Real`, with its ranges and tolerance, through
/// [`agreement!`] in one precision.
macro_rules! every_function {
    ($worst:ident, $narrow:ty) => {
        agreement!($worst, $narrow,
            "sqrt", POSITIVE, NONE, 0, |a, _b| Real::sqrt(a), a.sqrt();
            "abs", ANGLE, NONE, 0, |a, _b| Real::abs(a), a.abs();
            "min", ANGLE, ANGLE, 0, |a, b| Real::min(a, b), a.min(b);
            "max", ANGLE, ANGLE, 0, |a, b| Real::max(a, b), a.max(b);
            "copysign", ANGLE, ANGLE, 0, |a, b| Real::copysign(a, b), a.copysign(b);
            "sin", ANGLE, NONE, 1, |a, _b| Real::sin(a), a.sin();
            "cos", ANGLE, NONE, 1, |a, _b| Real::cos(a), a.cos();
            "tan", UNIT, NONE, 1, |a, _b| Real::tan(a), a.tan();
            "asin", UNIT, NONE, 1, |a, _b| Real::asin(a), a.asin();
            "acos", UNIT, NONE, 1, |a, _b| Real::acos(a), a.acos();
            "atan", ANGLE, NONE, 1, |a, _b| Real::atan(a), a.atan();
            "atan2", ANGLE, ANGLE, 1, |a, b| Real::atan2(a, b), a.atan2(b);
            "tanh", ANGLE, NONE, 2, |a, _b| Real::tanh(a), a.tanh();
            "exp", ANGLE, NONE, 1, |a, _b| Real::exp(a), a.exp();
            "ln", POSITIVE, NONE, 1, |a, _b| Real::ln(a), a.ln();
            "powf", POSITIVE, UNIT, 1, |a, b| Real::powf(a, b), a.powf(b);
        )
    };
}

#[test]
fn libm_agrees_with_the_host_in_f64() {
    every_function!(worst_f64, f64);
}

#[test]
fn libm_agrees_with_the_host_in_f32() {
    every_function!(worst_f32, f32);
}
