//! The scalar that generated code is written over.
//!
//! The emitter (`rsp-codegen`) writes each graph function once, generic over a [`Real`]:
//! the arithmetic operators and one method per graph op of `codegen/contract.json`. Three
//! kinds of scalar implement it:
//! - `f64`, the reference precision, whose methods are exactly the `std` functions;
//! - `f32`, for targets whose double-precision unit is slow or absent (a Cortex-M7's);
//! - [`Lanes<S, N>`](crate::lanes::Lanes), `N` independent evaluations at once, and the
//!   batch path's AVX2 and AVX-512 vectors (private to [`crate::batch`]).
//!
//! With the crate's `std` feature off, the elementary functions come from `libm` (a port
//! of musl's), so a `no_std` build computes the same model to within an ulp or so of the
//! host's C library.

use core::fmt::Debug;
use core::ops::{Add, Div, Mul, Neg, Sub};

/// A number the generated functions can be evaluated in: one value per op of
/// `codegen/contract.json`.
///
/// Every method is the IEEE-754 operation of the same name applied to each value (each
/// lane of a vector); constants enter through [`Real::from_f64`]. The graph ops `sq`,
/// `twice` and `inv` are spelled with the operators (`a * a`, `2 * a`, `1 / a`), so that
/// each scalar computes them exactly as the interpreter of `rsp_codegen::ir` does.
pub trait Real:
    Copy
    + Debug
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// `c` in this precision (rounded to nearest; every lane of a vector).
    fn from_f64(c: f64) -> Self;
    /// a·b + c, rounded twice (the product, then the sum) or once (fused), as suits the
    /// type. By default twice, as `f64`, `f32` and [`Lanes`](crate::lanes::Lanes) do: the
    /// emitted code then computes exactly the graph's two operations, and no target
    /// without a fused multiply-add calls a software `fma`. The vectors of
    /// [`crate::batch`]'s AVX2 and AVX-512 kernels fuse (one FMA instruction).
    #[inline(always)]
    #[must_use]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
    /// √a.
    fn sqrt(self) -> Self;
    /// |a|.
    fn abs(self) -> Self;
    /// sin a.
    fn sin(self) -> Self;
    /// cos a.
    fn cos(self) -> Self;
    /// tan a.
    fn tan(self) -> Self;
    /// asin a.
    fn asin(self) -> Self;
    /// acos a.
    fn acos(self) -> Self;
    /// atan a.
    fn atan(self) -> Self;
    /// tanh a.
    fn tanh(self) -> Self;
    /// exp a.
    fn exp(self) -> Self;
    /// ln a.
    fn ln(self) -> Self;
    /// atan2(a, b): the angle of (b, a).
    fn atan2(self, b: Self) -> Self;
    /// a^b.
    fn powf(self, b: Self) -> Self;
    /// min(a, b), IEEE minNum (a NaN operand yields the other).
    fn min(self, b: Self) -> Self;
    /// max(a, b), IEEE maxNum.
    fn max(self, b: Self) -> Self;
    /// |a|·sign(b).
    fn copysign(self, b: Self) -> Self;
}

/// A single number (not a vector): what a model evaluated in this precision hands back.
pub trait Scalar: Real {
    /// The value as an `f64` (exact for `f32` and `f64`).
    fn to_f64(self) -> f64;
    /// Whether the value is neither infinite nor NaN.
    fn is_finite(self) -> bool;
}

/// One implementation of [`Real`] for a primitive float: `std`'s methods with the `std`
/// feature, `libm`'s without it.
macro_rules! primitive {
    ($t:ty) => {
        impl Real for $t {
            #[inline(always)]
            fn from_f64(c: f64) -> Self {
                // Rounding to the nearest f32 is this conversion's purpose.
                #[allow(clippy::cast_possible_truncation, clippy::unnecessary_cast)]
                {
                    c as $t
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn min(self, b: Self) -> Self {
                <$t>::min(self, b)
            }
            #[inline(always)]
            fn max(self, b: Self) -> Self {
                <$t>::max(self, b)
            }
            #[inline(always)]
            fn copysign(self, b: Self) -> Self {
                <$t>::copysign(self, b)
            }
            primitive!(@unary $t, sqrt: sqrt, sin: sin, cos: cos, tan: tan, asin: asin,
                acos: acos, atan: atan, tanh: tanh, exp: exp, ln: log);
            primitive!(@binary $t, atan2: atan2, powf: pow);
        }

        impl Scalar for $t {
            #[inline(always)]
            fn to_f64(self) -> f64 {
                f64::from(self)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
        }
    };
    (@unary $t:ty, $($name:ident: $libm:ident),*) => {
        $(
            #[inline(always)]
            fn $name(self) -> Self {
                #[cfg(feature = "std")]
                {
                    <$t>::$name(self)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::Libm::<$t>::$libm(self)
                }
            }
        )*
    };
    (@binary $t:ty, $($name:ident: $libm:ident),*) => {
        $(
            #[inline(always)]
            fn $name(self, b: Self) -> Self {
                #[cfg(feature = "std")]
                {
                    <$t>::$name(self, b)
                }
                #[cfg(not(feature = "std"))]
                {
                    libm::Libm::<$t>::$libm(self, b)
                }
            }
        )*
    };
}

primitive!(f64);
primitive!(f32);
