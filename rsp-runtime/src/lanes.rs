//! `N` independent evaluations at once: the batch path's SIMD vector.
//!
//! [`Lanes<S, N>`] is `N` scalars side by side, and every [`Real`] operation is that
//! operation on each lane. Arithmetic, square roots and comparisons are written as loops
//! over a fixed-size array, which the compiler turns into vector instructions as wide as
//! the function it is inlined into allows: SSE2 on any x86-64, AVX2 or AVX-512 inside the
//! `#[target_feature]` kernels of [`crate::batch`]. The other elementary functions (the
//! graphs' few `sin`, `cos`, `atan2`) call the scalar's own function on each lane, so a
//! lane computes exactly what the scalar function computes: every lane of a batch is bit
//! for bit the scalar result, on every target.
//!
//! Why not a SIMD crate's vector type: `wide` (which nalgebra's `simba` brings in) picks
//! its representation when it is compiled, from `cfg(target_feature)`. In a binary built
//! for the x86-64 baseline its `f64x8` is four SSE2 halves even inside an AVX-512
//! function (measured: `xmm` instructions only), which defeats run-time dispatch; a plain
//! array is compiled at the width of the function that uses it.

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::real::{Real, Scalar};

/// `N` values of the scalar `S`, one per independent evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Lanes<S, const N: usize>(pub [S; N]);

impl<S: Scalar, const N: usize> Lanes<S, N> {
    /// Every lane `v`.
    #[inline(always)]
    #[must_use]
    pub fn splat(v: S) -> Self {
        Self([v; N])
    }

    #[inline(always)]
    fn map(self, f: impl Fn(S) -> S) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    fn zip(self, b: Self, f: impl Fn(S, S) -> S) -> Self {
        let mut out = self.0;
        for (a, b) in out.iter_mut().zip(b.0) {
            *a = f(*a, b);
        }
        Self(out)
    }
}

macro_rules! elementwise {
    ($($trait:ident $method:ident),*) => {
        $(
            impl<S: Scalar, const N: usize> $trait for Lanes<S, N> {
                type Output = Self;
                #[inline(always)]
                fn $method(self, b: Self) -> Self {
                    self.zip(b, S::$method)
                }
            }
        )*
    };
}

elementwise!(Add add, Sub sub, Mul mul, Div div);

impl<S: Scalar, const N: usize> Neg for Lanes<S, N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(S::neg)
    }
}

macro_rules! lanewise {
    (unary: $($u:ident),*; binary: $($b:ident),*) => {
        $(
            #[inline(always)]
            fn $u(self) -> Self {
                self.map(S::$u)
            }
        )*
        $(
            #[inline(always)]
            fn $b(self, b: Self) -> Self {
                self.zip(b, S::$b)
            }
        )*
    };
}

impl<S: Scalar, const N: usize> Real for Lanes<S, N> {
    #[inline(always)]
    fn from_f64(c: f64) -> Self {
        Self::splat(S::from_f64(c))
    }
    lanewise!(
        unary: sqrt, abs, sin, cos, tan, asin, acos, atan, tanh, exp, ln;
        binary: atan2, powf, min, max, copysign
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_lane_is_the_scalar_operation() {
        let a = Lanes([0.5_f64, -2.0, 3.0, f64::NAN]);
        let b = Lanes([4.0_f64, 0.25, -0.0, 1.0]);
        let sum = a + b;
        let angle = a.atan2(b);
        let root = b.sqrt();
        for k in 0..4 {
            assert_eq!((a.0[k] + b.0[k]).to_bits(), sum.0[k].to_bits());
            assert_eq!(a.0[k].atan2(b.0[k]).to_bits(), angle.0[k].to_bits());
            assert_eq!(b.0[k].sqrt().to_bits(), root.0[k].to_bits());
        }
        assert_eq!(Lanes::<f32, 2>::from_f64(0.1).0, [0.1_f32; 2]);
    }
}
