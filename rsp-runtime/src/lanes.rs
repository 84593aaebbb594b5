//! `N` independent evaluations at once: a portable SIMD vector for the batch path.
//!
//! [`Lanes<S, N>`] is `N` scalars side by side, and every [`Real`] operation is that
//! operation on each lane, written out lane by lane over a fixed-size array (`f64` at 1, 2,
//! 4 and 8 lanes, `f32` at 1, 4, 8 and 16), which the compiler packs into vector
//! instructions as wide as the function it is inlined into allows. [`crate::batch`] runs
//! its scalar and SSE2 widths on `Lanes<f64, 1>` and `Lanes<f64, 2>`; its AVX2 and AVX-512
//! kernels have vector types of their own, with fused multiply-adds.
//!
//! A lane computes what the scalar computes, with one exception: `f64` lanes take `sin` and
//! `cos` of |a| ≤ π/4 from the straight-line polynomials of `crate::poly` (within two ulps
//! of the library). A library call clobbers every vector register, so a function that makes
//! one per lane spills and reloads all its live vectors around it; the generated models'
//! sines and cosines are of the pose angles, inside that interval over the workspace. A
//! lane outside it (or at a NaN) calls the scalar's own function, and so do the lanes of
//! the other elementary functions (`atan2`, …).
//!
//! Either way a lane's value is a function of that lane's operands alone, never of its
//! neighbours': a batch computes each state's result whatever states share its vector
//! (what a lockstep simulation of many runs relies on, `rsp_sim::Lockstep`).
//!
//! Why not a SIMD crate's vector type: `wide` (which nalgebra's `simba` brings in) picks
//! its representation when it is compiled, from `cfg(target_feature)`. In a binary built
//! for the x86-64 baseline its `f64x8` is four SSE2 halves even inside an AVX-512
//! function (measured: `xmm` instructions only), which defeats run-time dispatch; a plain
//! array is compiled at the width of the function that uses it.

use core::ops::{Add, Div, Mul, Neg, Sub};

use crate::poly;
use crate::real::Real;

/// `N` values of the scalar `S`, one per independent evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
#[repr(transparent)]
pub struct Lanes<S, const N: usize>(pub [S; N]);

impl<S: Copy, const N: usize> Lanes<S, N> {
    /// Every lane `v`.
    #[inline(always)]
    #[must_use]
    pub fn splat(v: S) -> Self {
        Self([v; N])
    }
}

/// `Real` for `Lanes<S, N>` at one width, written out lane by lane (destructured arrays,
/// no loop): the compiler gets straight-line code to vectorise, which keeps the build of
/// a 1,400-operation function at eight lanes fast (a loop per operation took LLVM over ten
/// minutes on the default robot's `terms`).
macro_rules! width {
    ($s:ty, $n:literal, $trig:ident: $($a:ident $b:ident),*) => {
        width!(@op $s, $n, Add add +, $($a $b),*);
        width!(@op $s, $n, Sub sub -, $($a $b),*);
        width!(@op $s, $n, Mul mul *, $($a $b),*);
        width!(@op $s, $n, Div div /, $($a $b),*);
        impl Neg for Lanes<$s, $n> {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                let [$($a),*] = self.0;
                Self([$(-$a),*])
            }
        }
        impl Real for Lanes<$s, $n> {
            #[inline(always)]
            fn from_f64(c: f64) -> Self {
                Self::splat(<$s as Real>::from_f64(c))
            }
            width!(@trig $trig, $s, [$($a),*]; sin, cos);
            width!(@unary $s, [$($a),*]; sqrt, abs, tan, asin, acos, atan, tanh, exp, ln);
            width!(@binary $s, [$($a $b),*]; atan2, powf, min, max, copysign);
        }
    };
    (@trig library, $s:ty, $lanes:tt; $($f:ident),*) => {
        width!(@unary $s, $lanes; $($f),*);
    };
    (@trig poly, $s:ty, $lanes:tt; $($f:ident),*) => {
        $(width!(@poly $s, $lanes, $f);)*
    };
    (@poly $s:ty, [$($a:ident),*], $f:ident) => {
        #[inline(always)]
        fn $f(self) -> Self {
            let [$($a),*] = self.0;
            // `&`, not `&&`: one vector comparison, no branch per lane (false at a NaN).
            if $(($a.abs() <= poly::PRIMARY))&* {
                Self([$(poly::$f($a)),*])
            } else {
                // Lane by lane, so that a lane's value never depends on its neighbours.
                Self([$(if $a.abs() <= poly::PRIMARY {
                    poly::$f($a)
                } else {
                    <$s as Real>::$f($a)
                }),*])
            }
        }
    };
    (@op $s:ty, $n:literal, $trait:ident $method:ident $op:tt, $($a:ident $b:ident),*) => {
        impl $trait for Lanes<$s, $n> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                let [$($a),*] = self.0;
                let [$($b),*] = other.0;
                Self([$($a $op $b),*])
            }
        }
    };
    (@unary $s:ty, $lanes:tt; $($f:ident),*) => {
        $(width!(@one $s, $lanes, $f);)*
    };
    (@binary $s:ty, $pairs:tt; $($f:ident),*) => {
        $(width!(@two $s, $pairs, $f);)*
    };
    (@one $s:ty, [$($a:ident),*], $f:ident) => {
        #[inline(always)]
        fn $f(self) -> Self {
            let [$($a),*] = self.0;
            Self([$(<$s as Real>::$f($a)),*])
        }
    };
    (@two $s:ty, [$($a:ident $b:ident),*], $f:ident) => {
        #[inline(always)]
        fn $f(self, other: Self) -> Self {
            let [$($a),*] = self.0;
            let [$($b),*] = other.0;
            Self([$(<$s as Real>::$f($a, $b)),*])
        }
    };
}

width!(f64, 1, poly: a0 b0);
width!(f64, 2, poly: a0 b0, a1 b1);
width!(f64, 4, poly: a0 b0, a1 b1, a2 b2, a3 b3);
width!(f64, 8, poly: a0 b0, a1 b1, a2 b2, a3 b3, a4 b4, a5 b5, a6 b6, a7 b7);
width!(f32, 1, library: a0 b0);
width!(f32, 4, library: a0 b0, a1 b1, a2 b2, a3 b3);
width!(f32, 8, library: a0 b0, a1 b1, a2 b2, a3 b3, a4 b4, a5 b5, a6 b6, a7 b7);
width!(f32, 16, library: a0 b0, a1 b1, a2 b2, a3 b3, a4 b4, a5 b5, a6 b6, a7 b7,
    a8 b8, a9 b9, a10 b10, a11 b11, a12 b12, a13 b13, a14 b14, a15 b15);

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
        assert_eq!(Lanes::<f32, 4>::from_f64(0.1).0, [0.1_f32; 4]);
    }

    #[test]
    fn sine_and_cosine_are_the_polynomials_inside_pi_over_4_and_the_scalars_outside() {
        // A lane past π/4 (or at a NaN) takes the scalar function, its neighbours the
        // polynomial, as they would in a vector of their own.
        let a = Lanes([0.1_f64, -0.7, 2.5, 0.3]);
        let b = Lanes([0.1_f64, f64::NAN, 0.2, 0.3]);
        let inside = Lanes([0.1_f64, -0.7, 0.5, 0.2]);
        // (The scalar's own: with `std` off, libm's, not the inherent `f64::sin`.)
        let (sin, cos) = (<f64 as Real>::sin, <f64 as Real>::cos);
        assert_eq!(a.sin().0[2].to_bits(), sin(2.5).to_bits());
        assert_eq!(a.cos().0[2].to_bits(), cos(2.5).to_bits());
        assert!(b.cos().0[1].is_nan());
        for (mixed, k) in [(a, 0), (a, 1), (a, 3), (b, 0), (b, 2), (b, 3)] {
            let alone = Lanes::<f64, 4>::splat(mixed.0[k]);
            assert_eq!(mixed.sin().0[k].to_bits(), alone.sin().0[0].to_bits());
            assert_eq!(mixed.cos().0[k].to_bits(), alone.cos().0[0].to_bits());
            assert_eq!(mixed.sin().0[k], poly::sin(mixed.0[k]));
        }
        // Inside it, the polynomial, within two ulps of the library.
        for k in 0..4 {
            assert_eq!(inside.sin().0[k], poly::sin(inside.0[k]));
            assert!((inside.cos().0[k] - cos(inside.0[k])).abs() <= 2.0 * f64::EPSILON);
        }
    }
}
