//! Sine and cosine on the primary interval |a| ≤ π/4, and the arctangent near zero, as
//! straight-line polynomials for the batch path's lanes ([`crate::lanes`] and the x86
//! kernels' vectors): no branch and no call, so a vector of them stays in vector registers
//! where a library call per lane would spill every live vector.
//!
//! Both are the Taylor series, truncated where the next term is below 1e-17 of the result
//! on the interval (`sin` through a¹⁷, 1e-19 at π/4; `cos` through a¹⁶, 3e-18), evaluated
//! by Horner's rule in a² with the leading terms added last, so the rounding error stays
//! within about one ulp of the true value (`tests` below bound it against the library's at
//! 2 ulp). The coefficients are 1/k!, rounded once from exact quotients of integers.
//! [`atan`] is the series u − u³/3 + u⁵/5 − … through u¹⁷ on |u| ≤ tan 7.5° (next term
//! below 1e-17 of the result), for the x86 kernels' `atan2`, which reduce their argument
//! to that interval.
//!
//! Outside the interval (or at a NaN) the lanes call the scalar's own function instead:
//! the callers test [`PRIMARY`].

use crate::real::Real;

/// The largest |a| at which [`sin`] and [`cos`] are accurate: π/4 (rounded to `f64`).
pub(crate) const PRIMARY: f64 = core::f64::consts::FRAC_PI_4;

/// 1/k! for the odd k of `sin` from 3 (the signs alternate, applied in [`sin`]).
const SIN: [f64; 8] = [
    1.0 / 6.0,
    1.0 / 120.0,
    1.0 / 5_040.0,
    1.0 / 362_880.0,
    1.0 / 39_916_800.0,
    1.0 / 6_227_020_800.0,
    1.0 / 1_307_674_368_000.0,
    1.0 / 355_687_428_096_000.0,
];

/// 1/k! for the even k of `cos` from 4 (the signs alternate, applied in [`cos`]).
const COS: [f64; 7] = [
    1.0 / 24.0,
    1.0 / 720.0,
    1.0 / 40_320.0,
    1.0 / 3_628_800.0,
    1.0 / 479_001_600.0,
    1.0 / 87_178_291_200.0,
    1.0 / 20_922_789_888_000.0,
];

/// sin a for |a| ≤ [`PRIMARY`]: a − a³/3! + … + a¹⁷/17!, in any [`Real`].
#[inline(always)]
pub(crate) fn sin<T: Real>(a: T) -> T {
    let [c3, c5, c7, c9, c11, c13, c15, c17] = SIN.map(T::from_f64);
    let z = a * a;
    // −1/3! + z/5! − z²/7! + …, Horner in z from the smallest term.
    let p = c17
        .mul_add(z, -c15)
        .mul_add(z, c13)
        .mul_add(z, -c11)
        .mul_add(z, c9)
        .mul_add(z, -c7)
        .mul_add(z, c5)
        .mul_add(z, -c3);
    (a * z).mul_add(p, a)
}

/// cos a for |a| ≤ [`PRIMARY`]: 1 − a²/2! + a⁴/4! − … + a¹⁶/16!, in any [`Real`].
#[inline(always)]
pub(crate) fn cos<T: Real>(a: T) -> T {
    let [c4, c6, c8, c10, c12, c14, c16] = COS.map(T::from_f64);
    let z = a * a;
    // 1/4! − z/6! + z²/8! − …, Horner in z from the smallest term.
    let q = c16
        .mul_add(z, -c14)
        .mul_add(z, c12)
        .mul_add(z, -c10)
        .mul_add(z, c8)
        .mul_add(z, -c6)
        .mul_add(z, c4);
    let one = T::from_f64(1.0);
    let half = T::from_f64(0.5) * z;
    // 1 − z/2 rounded, then what that rounding dropped and the small terms.
    let high = one - half;
    high + (((one - high) - half) + (z * z) * q)
}

/// tan 7.5°: the largest |u| at which [`atan`] is accurate.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
pub(crate) const ATAN_REDUCED: f64 = 0.131_652_497_587_395_85;

/// atan u for |u| ≤ [`ATAN_REDUCED`]: u − u³/3 + … + u¹⁷/17, in any [`Real`]. Compiled
/// where the x86 kernels that use it are.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[inline(always)]
pub(crate) fn atan<T: Real>(u: T) -> T {
    let k = |n: f64| T::from_f64(1.0 / n);
    let z = u * u;
    // −1/3 + z/5 − z²/7 + …, Horner in z from the smallest term.
    let p = k(17.0)
        .mul_add(z, -k(15.0))
        .mul_add(z, k(13.0))
        .mul_add(z, -k(11.0))
        .mul_add(z, k(9.0))
        .mul_add(z, -k(7.0))
        .mul_add(z, k(5.0))
        .mul_add(z, -k(3.0));
    (u * z).mul_add(p, u)
}

#[cfg(all(test, feature = "std"))]
mod tests {
    use super::*;

    /// Ulps of `b` between `a` and `b`.
    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (b.abs() * f64::EPSILON).max(f64::MIN_POSITIVE)
    }

    #[test]
    fn within_two_ulps_of_the_library_on_the_interval() {
        let n = 100_000;
        let (mut s, mut c) = (0.0f64, 0.0f64);
        for k in 0..=n {
            let a = PRIMARY * (2.0 * f64::from(k) / f64::from(n) - 1.0);
            s = s.max(ulps(sin(a), a.sin()));
            c = c.max(ulps(cos(a), a.cos()));
        }
        assert!(s <= 2.0 && c <= 2.0, "sin {s} ulp, cos {c} ulp");
        // The endpoints and zero exactly as the library has them.
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        assert!(ulps(sin(PRIMARY), PRIMARY.sin()) <= 1.0);
        assert!(ulps(cos(-PRIMARY), PRIMARY.cos()) <= 1.0);
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_arctangent_is_within_two_ulps_on_its_interval() {
        let n = 100_000;
        let worst = (0..=n)
            .map(|k| ATAN_REDUCED * (2.0 * f64::from(k) / f64::from(n) - 1.0))
            .map(|u| ulps(atan(u), u.atan()))
            .fold(0.0, f64::max);
        assert!(worst <= 2.0, "atan {worst} ulp");
        assert!((ATAN_REDUCED - 7.5f64.to_radians().tan()).abs() <= f64::EPSILON * ATAN_REDUCED);
    }
}
