//! The kernels compiled for wider x86-64 instruction sets than the baseline, over vector
//! types of their own: `F64x4` (AVX2 with FMA) and `F64x8` (AVX-512F), whose arithmetic,
//! square roots and multiply-adds are the instruction set's vector instructions, one per
//! operation of the generated function.
//!
//! Why not [`Lanes`] here: its operations are written lane by lane and left to LLVM's SLP
//! vectoriser, which over a 1,400-operation function packs eight lanes of fused
//! multiply-adds only in part (measured on `terms`: of 433 multiply-adds a group, 167 as
//! `zmm`, the rest as `ymm` halves and scalars, and the kernel 1.7 times slower than with
//! the products and sums unfused). Vector types leave nothing to that search.
//!
//! Soundness: the intrinsics need the instruction set at run time. These types are private
//! to this module, and a value of one is made only inside [`avx2`] or [`avx512`], whose
//! callers guarantee the CPU has its instructions (`super::dispatch`).
//!
//! Operations without a vector instruction in the set (`sin` and `cos` outside π/4, `atan2`,
//! `min`, …) go through [`Lanes`], each lane computing the scalar's own function.

use core::arch::x86_64::{
    __m256d, __m512d, _CMP_LE_OQ, _mm256_add_pd, _mm256_andnot_pd, _mm256_cmp_pd, _mm256_div_pd,
    _mm256_fmadd_pd, _mm256_loadu_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_set1_pd,
    _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm256_xor_pd, _mm512_abs_pd, _mm512_add_pd,
    _mm512_castpd_si512, _mm512_castsi512_pd, _mm512_cmp_pd_mask, _mm512_div_pd, _mm512_fmadd_pd,
    _mm512_loadu_pd, _mm512_mul_pd, _mm512_set1_epi64, _mm512_set1_pd, _mm512_sqrt_pd,
    _mm512_storeu_pd, _mm512_sub_pd, _mm512_xor_si512,
};
use core::ops::{Add, Div, Mul, Neg, Sub};

use super::{BatchError, Kernel, Pack, drive};
use crate::lanes::Lanes;
use crate::poly;
use crate::real::Real;

/// `K` over the batch, four lanes at a time in AVX2 and FMA.
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn avx2<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), BatchError> {
    drive::<K, I, O, F64x4, 4>(len, input, output)
}

/// `K` over the batch, eight lanes at a time in AVX-512F.
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), BatchError> {
    drive::<K, I, O, F64x8, 8>(len, input, output)
}

/// One vector type: its register type, lane count, and the intrinsics of its set.
macro_rules! vector {
    (
        $name:ident($reg:ty, $n:literal), $doc:literal, $feature:literal;
        load $load:ident, store $store:ident, splat $splat:ident,
        add $add:ident, sub $sub:ident, mul $mul:ident, div $div:ident,
        fma $fma:ident, sqrt $sqrt:ident,
        neg |$na:ident| $neg:expr, abs |$aa:ident| $abs:expr,
        within |$wa:ident| $within:expr
    ) => {
        #[doc = $doc]
        #[derive(Debug, Clone, Copy)]
        struct $name($reg);

        impl $name {
            /// The lanes as [`Lanes`], for the operations done lane by lane.
            #[inline(always)]
            fn lanes(self) -> Lanes<f64, $n> {
                Lanes(self.store())
            }

            /// Whether every lane is within the polynomials' interval (|a| ≤ π/4; not NaN).
            #[inline(always)]
            fn within(self) -> bool {
                let $wa = self.0;
                $within
            }
        }

        impl Pack<$n> for $name {
            #[inline(always)]
            fn load(lanes: [f64; $n]) -> Self {
                // SAFETY: a value of this type exists only where the CPU has $feature (the
                // module doc); the pointer reads the array's $n values.
                Self(unsafe { $load(lanes.as_ptr()) })
            }
            #[inline(always)]
            fn store(self) -> [f64; $n] {
                let mut lanes = [0.0; $n];
                // SAFETY: as in `load`; the pointer writes the array's $n values.
                unsafe { $store(lanes.as_mut_ptr(), self.0) };
                lanes
            }
        }

        impl From<Lanes<f64, $n>> for $name {
            #[inline(always)]
            fn from(lanes: Lanes<f64, $n>) -> Self {
                Self::load(lanes.0)
            }
        }

        impl PartialEq for $name {
            fn eq(&self, other: &Self) -> bool {
                self.store() == other.store()
            }
        }

        vector!(@op $name, $feature, Add add $add, Sub sub $sub, Mul mul $mul, Div div $div);

        impl Neg for $name {
            type Output = Self;
            #[inline(always)]
            fn neg(self) -> Self {
                let $na = self.0;
                Self($neg)
            }
        }

        impl Real for $name {
            #[inline(always)]
            fn from_f64(c: f64) -> Self {
                // SAFETY: as in `load`.
                Self(unsafe { $splat(c) })
            }
            #[inline(always)]
            fn mul_add(self, b: Self, c: Self) -> Self {
                // SAFETY: as in `load`.
                Self(unsafe { $fma(self.0, b.0, c.0) })
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                // SAFETY: as in `load`.
                Self(unsafe { $sqrt(self.0) })
            }
            #[inline(always)]
            fn abs(self) -> Self {
                let $aa = self.0;
                Self($abs)
            }
            #[inline(always)]
            fn sin(self) -> Self {
                if self.within() {
                    poly::sin(self)
                } else {
                    Self::load(self.store().map(<f64 as Real>::sin))
                }
            }
            #[inline(always)]
            fn cos(self) -> Self {
                if self.within() {
                    poly::cos(self)
                } else {
                    Self::load(self.store().map(<f64 as Real>::cos))
                }
            }
            vector!(@lanes tan, asin, acos, atan, tanh, exp, ln; atan2, powf, min, max, copysign);
        }
    };
    (@op $name:ident, $feature:literal, $($trait:ident $method:ident $intrinsic:ident),*) => {$(
        impl $trait for $name {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                // SAFETY: a value of this type exists only where the CPU has $feature.
                Self(unsafe { $intrinsic(self.0, other.0) })
            }
        }
    )*};
    (@lanes $($unary:ident),*; $($binary:ident),*) => {
        $(
            #[inline(always)]
            fn $unary(self) -> Self {
                self.lanes().$unary().into()
            }
        )*
        $(
            #[inline(always)]
            fn $binary(self, other: Self) -> Self {
                self.lanes().$binary(other.lanes()).into()
            }
        )*
    };
}

vector!(
    F64x4(__m256d, 4), "Four `f64` lanes in an AVX register.", "AVX2 and FMA";
    load _mm256_loadu_pd, store _mm256_storeu_pd, splat _mm256_set1_pd,
    add _mm256_add_pd, sub _mm256_sub_pd, mul _mm256_mul_pd, div _mm256_div_pd,
    fma _mm256_fmadd_pd, sqrt _mm256_sqrt_pd,
    // SAFETY (these three): as in `load`. The sign bit flipped or cleared, as the scalar's.
    neg |a| unsafe { _mm256_xor_pd(a, _mm256_set1_pd(-0.0)) },
    abs |a| unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), a) },
    within |a| unsafe {
        let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), a);
        _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LE_OQ>(abs, _mm256_set1_pd(poly::PRIMARY))) == 0b1111
    }
);

vector!(
    F64x8(__m512d, 8), "Eight `f64` lanes in an AVX-512 register.", "AVX-512F";
    load _mm512_loadu_pd, store _mm512_storeu_pd, splat _mm512_set1_pd,
    add _mm512_add_pd, sub _mm512_sub_pd, mul _mm512_mul_pd, div _mm512_div_pd,
    fma _mm512_fmadd_pd, sqrt _mm512_sqrt_pd,
    // SAFETY (these three): as in `load`. The sign bit flipped or cleared, as the scalar's.
    neg |a| unsafe {
        _mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(a), _mm512_set1_epi64(i64::MIN)))
    },
    abs |a| unsafe { _mm512_abs_pd(a) },
    within |a| unsafe {
        _mm512_cmp_pd_mask::<_CMP_LE_OQ>(_mm512_abs_pd(a), _mm512_set1_pd(poly::PRIMARY)) == 0xff
    }
);

#[cfg(test)]
mod tests {
    use super::*;

    /// Each operation of `V` lane by lane against the scalar's (fused for `mul_add`), at
    /// values that include signed zeros, a NaN and a lane past π/4.
    fn each_operation_is_the_scalars<V: Pack<N> + core::fmt::Debug, const N: usize>() {
        let values = [0.5, -0.0, 0.0, -2.0, 3.25, f64::NAN, 0.7, -0.75];
        let a: [f64; N] = core::array::from_fn(|k| values[k % 8]);
        let b: [f64; N] = core::array::from_fn(|k| values[(k + 3) % 8] + 0.125);
        let c: [f64; N] = core::array::from_fn(|k| values[(k + 5) % 8] - 1.0);
        let (va, vb, vc) = (V::load(a), V::load(b), V::load(c));
        let same = |got: V, want: [f64; N], what: &str| {
            for (g, w) in got.store().iter().zip(want) {
                assert!(
                    g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                    "{what}: {g} vs {w}"
                );
            }
        };
        same(va + vb, core::array::from_fn(|k| a[k] + b[k]), "add");
        same(va - vb, core::array::from_fn(|k| a[k] - b[k]), "sub");
        same(va * vb, core::array::from_fn(|k| a[k] * b[k]), "mul");
        same(va / vb, core::array::from_fn(|k| a[k] / b[k]), "div");
        same(-va, a.map(|x| -x), "neg");
        same(va.abs(), a.map(f64::abs), "abs");
        same(vb.sqrt(), b.map(f64::sqrt), "sqrt");
        same(
            va.mul_add(vb, vc),
            core::array::from_fn(|k| a[k].mul_add(b[k], c[k])),
            "mul_add",
        );
        same(
            va.atan2(vb),
            core::array::from_fn(|k| a[k].atan2(b[k])),
            "atan2",
        );
        same(va.min(vb), core::array::from_fn(|k| a[k].min(b[k])), "min");
        // A NaN (and a lane past π/4) sends the vector's sines to the scalar function.
        same(va.sin(), a.map(f64::sin), "sin");
        same(va.cos(), a.map(f64::cos), "cos");
        // Within π/4 on every lane: the polynomials, within two ulps.
        let inside: [f64; N] = core::array::from_fn(|k| 0.1 * k as f64 - 0.35);
        for (got, x) in V::load(inside).sin().store().iter().zip(inside) {
            assert!(
                (got - x.sin()).abs() <= 2.0 * f64::EPSILON * x.sin().abs(),
                "sin {x}"
            );
        }
        for (got, x) in V::load(inside).cos().store().iter().zip(inside) {
            assert!((got - x.cos()).abs() <= 2.0 * f64::EPSILON, "cos {x}");
        }
        assert_eq!(V::from_f64(1.5).store(), [1.5; N]);
        assert_eq!(V::from_f64(1.5), V::load([1.5; N]));
        assert_ne!(V::from_f64(1.5), V::from_f64(2.0));
    }

    #[test]
    fn the_avx2_vector_computes_the_scalar_operations() {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            each_operation_is_the_scalars::<F64x4, 4>();
        }
    }

    #[test]
    fn the_avx512_vector_computes_the_scalar_operations() {
        if std::is_x86_feature_detected!("avx512f") {
            each_operation_is_the_scalars::<F64x8, 8>();
        }
    }
}
