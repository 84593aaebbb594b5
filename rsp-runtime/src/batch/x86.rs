//! The kernels compiled for wider x86-64 instruction sets than the baseline, over vector
//! types of their own: `F64x4` (AVX2 with FMA) and `F64x8` (AVX-512F), whose arithmetic,
//! square roots and multiply-adds are the instruction set's vector instructions, one per
//! operation of the generated function.
//!
//! Why not [`Lanes`] here: its operations are written lane by lane and left to LLVM's SLP
//! vectoriser, which over a 1,400-operation function packs eight lanes of fused
//! multiply-adds only in part (measured on `terms`'s AVX-512 kernel: 167 `zmm` FMAs
//! beside 293 `ymm` and 530 scalar ones, and the kernel 1.7 times slower than with the
//! products and sums unfused). Vector types leave nothing to that search.
//!
//! Soundness: the intrinsics need the instruction set at run time. These types are private
//! to this module, and a value of one is made only inside [`avx2`] or [`avx512`], whose
//! callers guarantee the CPU has its instructions (`super::dispatch`).
//!
//! `sin` and `cos` within π/4 are `crate::poly`'s polynomials, and `atan2` is reduced to
//! `poly::atan`'s interval by comparisons and blends ([`atan2`]) where its operands are
//! finite and not (0, 0); a lane outside those takes the scalar's function, lane by lane,
//! so that a lane's value never depends on its neighbours'. The other operations without
//! a vector instruction in the set (those functions elsewhere, `tan`, `min`, …) go
//! through [`Lanes`], each lane computing the scalar's own function. `F64x1` is the same
//! arithmetic one `f64` at a time ([`fma`]).

use core::arch::x86_64::{
    __m256d, __m512d, __mmask8, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_add_pd, _mm256_and_pd,
    _mm256_andnot_pd, _mm256_blendv_pd, _mm256_cmp_pd, _mm256_div_pd, _mm256_fmadd_pd,
    _mm256_loadu_pd, _mm256_movemask_pd, _mm256_mul_pd, _mm256_or_pd, _mm256_set1_pd,
    _mm256_sqrt_pd, _mm256_storeu_pd, _mm256_sub_pd, _mm256_xor_pd, _mm512_abs_pd, _mm512_add_pd,
    _mm512_and_si512, _mm512_castpd_si512, _mm512_castsi512_pd, _mm512_cmp_pd_mask, _mm512_div_pd,
    _mm512_fmadd_pd, _mm512_loadu_pd, _mm512_mask_blend_pd, _mm512_mul_pd, _mm512_or_si512,
    _mm512_set1_epi64, _mm512_set1_pd, _mm512_sqrt_pd, _mm512_storeu_pd, _mm512_sub_pd,
    _mm512_test_epi64_mask, _mm512_xor_si512,
};
use core::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};
use core::mem::MaybeUninit;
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
    output: &mut [MaybeUninit<f64>],
) -> Result<(), BatchError> {
    drive::<K, I, O, F64x4, 4>(len, input, output)
}

/// `K` over the batch, one state at a time with [`avx2`]'s arithmetic (so its bits).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(super) unsafe fn fma<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [MaybeUninit<f64>],
) -> Result<(), BatchError> {
    drive::<K, I, O, F64x1, 1>(len, input, output)
}

/// `K` over the batch, eight lanes at a time in AVX-512F.
///
/// # Safety
/// The CPU must have AVX-512F.
#[target_feature(enable = "avx512f")]
pub(super) unsafe fn avx512<K: Kernel<I, O>, const I: usize, const O: usize>(
    len: usize,
    input: &[f64],
    output: &mut [MaybeUninit<f64>],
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
                let near = poly::sin(self);
                if self.within() {
                    near
                } else {
                    Self::load(beyond_primary(self.store(), near.store(), <f64 as Real>::sin))
                }
            }
            #[inline(always)]
            fn cos(self) -> Self {
                let near = poly::cos(self);
                if self.within() {
                    near
                } else {
                    Self::load(beyond_primary(self.store(), near.store(), <f64 as Real>::cos))
                }
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                let reduced = atan2(self, x);
                if Self::atan2_within(self, x) {
                    reduced
                } else {
                    Self::load(atan2_beyond(self.store(), x.store(), reduced.store()))
                }
            }
            vector!(@lanes tan, asin, acos, atan, tanh, exp, ln; powf, min, max, copysign);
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

/// One `f64` with the vector types' arithmetic: `mul_add` fused, `sin` and `cos` the
/// polynomials within π/4, `atan2` reduced as theirs ([`atan2`]), the scalar's own
/// functions where theirs fall back. Each operation is the one a lane of `F64x4` or
/// `F64x8` performs, so [`fma`] computes their bits one state at a time. (Plain `f64`
/// operations: its soundness needs nothing; its `mul_add` is one FMA instruction inside
/// [`fma`].)
#[derive(Debug, Clone, Copy, PartialEq)]
struct F64x1(f64);

impl Pack<1> for F64x1 {
    #[inline(always)]
    fn load([v]: [f64; 1]) -> Self {
        Self(v)
    }
    #[inline(always)]
    fn store(self) -> [f64; 1] {
        [self.0]
    }
}

macro_rules! scalar_ops {
    ($($trait:ident $method:ident $op:tt),*) => {$(
        impl $trait for F64x1 {
            type Output = Self;
            #[inline(always)]
            fn $method(self, other: Self) -> Self {
                Self(self.0 $op other.0)
            }
        }
    )*};
    (@unary $($f:ident),*) => {$(
        #[inline(always)]
        fn $f(self) -> Self {
            Self(<f64 as Real>::$f(self.0))
        }
    )*};
    (@binary $($f:ident),*) => {$(
        #[inline(always)]
        fn $f(self, other: Self) -> Self {
            Self(<f64 as Real>::$f(self.0, other.0))
        }
    )*};
}

scalar_ops!(Add add +, Sub sub -, Mul mul *, Div div /);

impl Neg for F64x1 {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(-self.0)
    }
}

impl Real for F64x1 {
    #[inline(always)]
    fn from_f64(c: f64) -> Self {
        Self(c)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Self(f64::mul_add(self.0, b.0, c.0))
    }
    #[inline(always)]
    fn sin(self) -> Self {
        let within = self.0.abs() <= poly::PRIMARY;
        if within {
            poly::sin(self)
        } else {
            Self(<f64 as Real>::sin(self.0))
        }
    }
    #[inline(always)]
    fn cos(self) -> Self {
        let within = self.0.abs() <= poly::PRIMARY;
        if within {
            poly::cos(self)
        } else {
            Self(<f64 as Real>::cos(self.0))
        }
    }
    #[inline(always)]
    fn atan2(self, x: Self) -> Self {
        if Self::atan2_within(self, x) {
            atan2(self, x)
        } else {
            Self(<f64 as Real>::atan2(self.0, x.0))
        }
    }
    scalar_ops!(@unary sqrt, abs, tan, asin, acos, atan, tanh, exp, ln);
    scalar_ops!(@binary powf, min, max, copysign);
}

impl Blend for F64x1 {
    type Mask = bool;
    #[inline(always)]
    fn greater(self, b: Self) -> bool {
        self.0 > b.0
    }
    #[inline(always)]
    fn select(mask: bool, yes: Self, no: Self) -> Self {
        if mask { yes } else { no }
    }
    #[inline(always)]
    fn negative(self) -> bool {
        self.0.is_sign_negative()
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        let bit = sign.0.to_bits() & (1 << 63);
        Self(f64::from_bits(self.0.to_bits() | bit))
    }
    #[inline(always)]
    fn atan2_within(y: Self, x: Self) -> bool {
        y.0.is_finite() && x.0.is_finite() && (y.0 != 0.0 || x.0 != 0.0)
    }
}

/// The fallback of a vector `sin` or `cos` with a lane beyond |a| ≤ π/4 (or at a NaN):
/// `near` (the polynomial's lanes) where the lane of `a` is within it, `far` of the lane
/// elsewhere. Lane by lane, so that a lane's value never depends on its neighbours'.
#[cold]
fn beyond_primary<const N: usize>(a: [f64; N], near: [f64; N], far: fn(f64) -> f64) -> [f64; N] {
    let mut out = near;
    for (o, a) in out.iter_mut().zip(a) {
        // Beyond the interval, or NaN.
        let within = a.abs() <= poly::PRIMARY;
        if !within {
            *o = far(a);
        }
    }
    out
}

/// The fallback of a vector `atan2` with a lane where [`Blend::atan2_within`] fails:
/// `reduced` (the lanes of [`atan2`]) where `y` and `x` are finite and not both zero, the
/// scalar's `atan2` elsewhere, lane by lane as in [`beyond_primary`].
#[cold]
fn atan2_beyond<const N: usize>(y: [f64; N], x: [f64; N], reduced: [f64; N]) -> [f64; N] {
    let mut out = reduced;
    for ((o, y), x) in out.iter_mut().zip(y).zip(x) {
        let within = y.is_finite() && x.is_finite() && (y != 0.0 || x != 0.0);
        if !within {
            *o = <f64 as Real>::atan2(y, x);
        }
    }
    out
}

/// The comparisons and blends of [`atan2`], lane by lane.
trait Blend: Real {
    /// One flag per lane.
    type Mask: Copy;
    /// Where `self > b` (false at a NaN).
    fn greater(self, b: Self) -> Self::Mask;
    /// `yes` where `mask` is set, else `no`.
    fn select(mask: Self::Mask, yes: Self, no: Self) -> Self;
    /// Where the sign bit is set (−0 included).
    fn negative(self) -> Self::Mask;
    /// `self` (not negative) with the sign bit of `sign`.
    fn with_sign_of(self, sign: Self) -> Self;
    /// Whether on every lane `y` and `x` are finite and not both zero: where [`atan2`]
    /// holds.
    fn atan2_within(y: Self, x: Self) -> bool;
}

/// `(bound, c, atan c)`: above `bound`, `t` is reduced around `c` = tan(jπ/12).
const REDUCTION: [(f64, f64, f64); 3] = [
    (poly::ATAN_REDUCED, 0.267_949_192_431_122_7, PI / 12.0),
    (0.414_213_562_373_095_03, 0.577_350_269_189_625_8, PI / 6.0),
    (0.767_326_987_978_960_4, 1.0, FRAC_PI_4),
];

/// atan2(y, x) where [`Blend::atan2_within`] holds: t = min(|x|, |y|) / max(|x|, |y|) in
/// [0, 1], reduced by atan t = atan c + atan((t − c)/(1 + t·c)) with c = tan(jπ/12) to
/// |u| ≤ tan 7.5° ([`poly::atan`]), then carried to the octant and the sign of (x, y).
/// Within three ulps of the library (the tests below).
#[inline(always)]
fn atan2<V: Blend>(y: V, x: V) -> V {
    let k = V::from_f64;
    let (ax, ay) = (x.abs(), y.abs());
    let steep = ay.greater(ax);
    let t = V::select(steep, ax, ay) / V::select(steep, ay, ax);
    let (mut c, mut base) = (k(0.0), k(0.0));
    for (bound, cj, aj) in REDUCTION {
        let above = t.greater(k(bound));
        c = V::select(above, k(cj), c);
        base = V::select(above, k(aj), base);
    }
    let angle = base + poly::atan((t - c) / t.mul_add(c, k(1.0)));
    let angle = V::select(steep, k(FRAC_PI_2) - angle, angle);
    let angle = V::select(x.negative(), k(PI) - angle, angle);
    angle.with_sign_of(y)
}

// SAFETY (every intrinsic below): a value of these types exists only where the CPU has
// their instruction set (the module doc).
impl Blend for F64x4 {
    type Mask = __m256d;
    #[inline(always)]
    fn greater(self, b: Self) -> __m256d {
        unsafe { _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, b.0) }
    }
    #[inline(always)]
    fn select(mask: __m256d, yes: Self, no: Self) -> Self {
        Self(unsafe { _mm256_blendv_pd(no.0, yes.0, mask) })
    }
    #[inline(always)]
    fn negative(self) -> __m256d {
        // `blendv` reads each lane's sign bit.
        self.0
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        Self(unsafe { _mm256_or_pd(self.0, _mm256_and_pd(sign.0, _mm256_set1_pd(-0.0))) })
    }
    #[inline(always)]
    fn atan2_within(y: Self, x: Self) -> bool {
        let (ax, ay) = (x.abs().0, y.abs().0);
        unsafe {
            let inf = _mm256_set1_pd(f64::INFINITY);
            let zero = _mm256_set1_pd(0.0);
            let finite = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_LT_OQ>(ax, inf),
                _mm256_cmp_pd::<_CMP_LT_OQ>(ay, inf),
            );
            let some = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(ax, zero),
                _mm256_cmp_pd::<_CMP_GT_OQ>(ay, zero),
            );
            _mm256_movemask_pd(_mm256_and_pd(finite, some)) == 0b1111
        }
    }
}

impl Blend for F64x8 {
    type Mask = __mmask8;
    #[inline(always)]
    fn greater(self, b: Self) -> __mmask8 {
        unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, b.0) }
    }
    #[inline(always)]
    fn select(mask: __mmask8, yes: Self, no: Self) -> Self {
        Self(unsafe { _mm512_mask_blend_pd(mask, no.0, yes.0) })
    }
    #[inline(always)]
    fn negative(self) -> __mmask8 {
        unsafe { _mm512_test_epi64_mask(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN)) }
    }
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        unsafe {
            let bit = _mm512_and_si512(_mm512_castpd_si512(sign.0), _mm512_set1_epi64(i64::MIN));
            Self(_mm512_castsi512_pd(_mm512_or_si512(
                _mm512_castpd_si512(self.0),
                bit,
            )))
        }
    }
    #[inline(always)]
    fn atan2_within(y: Self, x: Self) -> bool {
        let (ax, ay) = (x.abs().0, y.abs().0);
        unsafe {
            let inf = _mm512_set1_pd(f64::INFINITY);
            let zero = _mm512_set1_pd(0.0);
            let finite = _mm512_cmp_pd_mask::<_CMP_LT_OQ>(ax, inf)
                & _mm512_cmp_pd_mask::<_CMP_LT_OQ>(ay, inf);
            let some = _mm512_cmp_pd_mask::<_CMP_GT_OQ>(ax, zero)
                | _mm512_cmp_pd_mask::<_CMP_GT_OQ>(ay, zero);
            finite & some == 0xff
        }
    }
}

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
        same(va.min(vb), core::array::from_fn(|k| a[k].min(b[k])), "min");
        // Beside a NaN and lanes past π/4 (or at a zero or a NaN of atan2's), every lane is
        // what it is in a vector of its own: the scalar function where the vector one
        // does not hold, bit for bit, and the vector one elsewhere.
        for k in 0..N {
            let (alone_a, alone_b) = (V::load([a[k]; N]), V::load([b[k]; N]));
            let at = |v: V| v.store().get(k).copied().unwrap_or(f64::NAN);
            let first = |v: V| v.store().first().copied().unwrap_or(f64::NAN);
            same(
                V::load([at(va.sin()); N]),
                [first(alone_a.sin()); N],
                "sin alone",
            );
            same(
                V::load([at(va.cos()); N]),
                [first(alone_a.cos()); N],
                "cos alone",
            );
            same(
                V::load([at(va.atan2(vb)); N]),
                [first(alone_a.atan2(alone_b)); N],
                "atan2 alone",
            );
            let within = a[k].abs() <= poly::PRIMARY;
            if !within {
                same(
                    V::load([at(va.sin()); N]),
                    [a[k].sin(); N],
                    "sin beyond π/4",
                );
                same(
                    V::load([at(va.cos()); N]),
                    [a[k].cos(); N],
                    "cos beyond π/4",
                );
            }
            let reducible = a[k].is_finite() && b[k].is_finite() && (a[k] != 0.0 || b[k] != 0.0);
            if !reducible {
                same(
                    V::load([at(va.atan2(vb)); N]),
                    [a[k].atan2(b[k]); N],
                    "atan2 beyond",
                );
            }
        }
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
        // atan2 where every lane is finite and not (0, 0): within three ulps of the
        // library, over a circle of angles in every octant, at radii from 1e-3 to 1e3, the
        // axes and signed zeros included.
        let mut worst = 0.0f64;
        for step in 0..4_000 {
            let angle = -PI + 2.0 * PI * f64::from(step) / 4_000.0;
            let radius = 10f64.powi(step % 7 - 3);
            let y: [f64; N] = core::array::from_fn(|k| radius * (angle + 0.3 * k as f64).sin());
            let x: [f64; N] = core::array::from_fn(|k| radius * (angle + 0.3 * k as f64).cos());
            let got = V::load(y).atan2(V::load(x)).store();
            for ((g, y), x) in got.iter().zip(y).zip(x) {
                let want = y.atan2(x);
                worst = worst
                    .max((g - want).abs() / (want.abs() * f64::EPSILON).max(f64::MIN_POSITIVE));
            }
        }
        println!("atan2 at {N} lanes: {worst:.2} ulp at worst");
        assert!(worst <= 3.0, "atan2 {worst} ulp");
        let y = core::array::from_fn(|k| [0.0, -0.0, 1.0, -2.0][k % 4]);
        let x = core::array::from_fn(|k| [-1.0, -3.0, -0.0, 0.0][(k / 4 + k) % 4]);
        same(
            V::load(y).atan2(V::load(x)),
            core::array::from_fn(|k| y[k].atan2(x[k])),
            "atan2 axes",
        );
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
    fn the_one_lane_fused_type_computes_the_vectors_bits() {
        if !(std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma")) {
            return;
        }
        each_operation_is_the_scalars::<F64x1, 1>();
        // Every operation of F64x4, lane by lane, at the values of the test above and a
        // sweep of angles for the polynomials and atan2.
        let mut values = vec![
            0.5,
            -0.0,
            0.0,
            -2.0,
            3.25,
            f64::NAN,
            0.7,
            -0.75,
            f64::INFINITY,
        ];
        values.extend((0..400).map(|k| -4.0 + 0.02 * f64::from(k)));
        for w in values.windows(3) {
            let (a, b, c) = ([w[0]; 4], [w[1]; 4], [w[2]; 4]);
            let (va, vb, vc) = (F64x4::load(a), F64x4::load(b), F64x4::load(c));
            let (sa, sb, sc) = (F64x1(w[0]), F64x1(w[1]), F64x1(w[2]));
            let pairs = [
                (va.mul_add(vb, vc), sa.mul_add(sb, sc)),
                (va.sin(), sa.sin()),
                (va.cos(), sa.cos()),
                (va.atan2(vb), sa.atan2(sb)),
                (va.abs(), sa.abs()),
                (-va, -sa),
            ];
            for (k, (v, s)) in pairs.into_iter().enumerate() {
                let (v, s) = (v.store()[0], s.0);
                assert!(
                    v.to_bits() == s.to_bits() || (v.is_nan() && s.is_nan()),
                    "{k}: {w:?}"
                );
            }
        }
    }

    #[test]
    fn the_avx512_vector_computes_the_scalar_operations() {
        if std::is_x86_feature_detected!("avx512f") {
            each_operation_is_the_scalars::<F64x8, 8>();
        }
    }
}
