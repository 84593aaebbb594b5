//! The pose checks every [`crate::Model`] applies, in this order: the Euler-rate map,
//! each limb's reach, then the conditioning of `J_theta` and `J_x`. One place for both
//! the numeric reference and the generated code, so that both reject the same poses with
//! the same errors.

use nalgebra::Vector3;

use crate::error::{Check, ModelError};
use crate::real::Real;

/// Thresholds beyond which a reachable pose is reported as singular.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Smallest accepted `min_i |J_theta,ii|` (dimensionless).
    pub min_abs_j_theta: f64,
    /// Largest accepted Frobenius condition number `‖J_x‖_F · ‖J_x⁻¹‖_F`.
    pub max_cond_j_x: f64,
    /// Smallest accepted `|cos theta|` (the Euler-rate map's determinant).
    pub min_abs_cos_theta: f64,
}

impl Default for Limits {
    /// Defaults for the default robot. Over docs/model.md's workspace (|phi| ≤ 30°,
    /// |theta| ≤ 40°, |psi| ≤ 20°) `min |J_theta,ii|` ≥ 0.41 and the Frobenius condition
    /// number of `J_x` ≤ 6.97 (`tests/it/kinematics.rs` measures both), so these leave a
    /// margin of three to four; docs/model.md's ill-conditioned pose (35°, −50°, −30°), where
    /// it is 23.4, is rejected.
    fn default() -> Self {
        Self {
            min_abs_j_theta: 0.1,
            max_cond_j_x: 20.0,
            min_abs_cos_theta: 0.1,
        }
    }
}

/// `|cos theta|` must reach `limits.min_abs_cos_theta`.
pub fn euler_rate(limits: &Limits, cos_theta: f64) -> Result<(), ModelError> {
    let value = cos_theta.abs();
    if value.is_nan() || value < limits.min_abs_cos_theta {
        return Err(ModelError::Singular {
            check: Check::EulerRate,
            value,
            threshold: limits.min_abs_cos_theta,
        });
    }
    Ok(())
}

/// Limb `limb` (1-based) reaches the pose unless `excess = |cos(alpha2) − D| − sqrt(A² + B²)`
/// is positive (or NaN).
pub fn reach(limb: usize, excess: f64) -> Result<(), ModelError> {
    if excess > 0.0 || excess.is_nan() {
        return Err(ModelError::Unreachable { limb, excess });
    }
    Ok(())
}

/// `min |J_theta,ii|` and the Frobenius condition number of `J_x` (rows `j_x`).
pub fn conditioning(
    limits: &Limits,
    j_theta: &[f64; 3],
    j_x: &[Vector3<f64>; 3],
) -> Result<(), ModelError> {
    // A NaN anywhere makes the minimum NaN (f64::min would skip it).
    let min_j_theta = j_theta.iter().map(|v| v.abs()).fold(f64::INFINITY, |m, v| {
        if v < m || v.is_nan() { v } else { m }
    });
    if min_j_theta.is_nan() || min_j_theta < limits.min_abs_j_theta {
        return Err(ModelError::Singular {
            check: Check::JTheta,
            value: min_j_theta,
            threshold: limits.min_abs_j_theta,
        });
    }
    let [r1, r2, r3] = j_x;
    let adjugate = Adjugate::of(r1, r2, r3);
    if clearly_within(limits.max_cond_j_x, &adjugate) {
        return Ok(());
    }
    let cond = adjugate.condition();
    if cond.is_nan() || cond > limits.max_cond_j_x {
        return Err(ModelError::Singular {
            check: Check::JxCondition,
            value: cond,
            threshold: limits.max_cond_j_x,
        });
    }
    Ok(())
}

/// What the Frobenius condition number of a 3×3 matrix is made of: by the adjugate, whose
/// rows are `r2 × r3`, `r3 × r1`, `r1 × r2` for the matrix's rows `r1, r2, r3`.
struct Adjugate {
    /// `|det A|`.
    det: f64,
    /// `‖A‖_F²`.
    norm_sq: f64,
    /// `‖adj A‖_F²`.
    adj_norm_sq: f64,
}

impl Adjugate {
    fn of(r1: &Vector3<f64>, r2: &Vector3<f64>, r3: &Vector3<f64>) -> Self {
        Self::of_rows([r1.x, r1.y, r1.z], [r2.x, r2.y, r2.z], [r3.x, r3.y, r3.z])
    }

    /// From the rows as arrays: plain arithmetic, which vectorises across a batch's rows.
    #[inline(always)]
    fn of_rows(r1: [f64; 3], r2: [f64; 3], r3: [f64; 3]) -> Self {
        let cross = |[a1, a2, a3]: [f64; 3], [b1, b2, b3]: [f64; 3]| {
            [a2 * b3 - a3 * b2, a3 * b1 - a1 * b3, a1 * b2 - a2 * b1]
        };
        let dot = |[a1, a2, a3]: [f64; 3], [b1, b2, b3]: [f64; 3]| a1 * b1 + a2 * b2 + a3 * b3;
        let (a1, a2, a3) = (cross(r2, r3), cross(r3, r1), cross(r1, r2));
        Self {
            det: dot(r1, a1).abs(),
            norm_sq: dot(r1, r1) + dot(r2, r2) + dot(r3, r3),
            adj_norm_sq: dot(a1, a1) + dot(a2, a2) + dot(a3, a3),
        }
    }

    /// `‖A‖_F · ‖A⁻¹‖_F = ‖A‖_F · ‖adj A‖_F / |det A|`; infinite for a singular matrix.
    fn condition(&self) -> f64 {
        let norm = Real::sqrt(self.norm_sq);
        let adj_norm = Real::sqrt(self.adj_norm_sq);
        if self.det > 0.0 {
            norm * adj_norm / self.det
        } else {
            f64::INFINITY
        }
    }
}

/// Whether the condition number is below `max` by a margin (1e-9 relative) far wider
/// than the rounding of either form, compared without square roots or a division: where
/// it holds, [`frobenius_condition`] is below `max` too, so the check passes without it
/// (it is computed only where the pose may fail). False at a NaN, a singular matrix or a
/// threshold that is not positive.
#[inline(always)]
fn clearly_within(max: f64, a: &Adjugate) -> bool {
    let bound = max * a.det;
    bound > 0.0 && a.norm_sq * a.adj_norm_sq < bound * bound * (1.0 - 1e-9)
}

/// A quick test of many poses against [`Limits`], for batches: where [`Screen::mark`]
/// leaves a row unmarked, [`euler_rate`], [`reach`] and [`conditioning`] all pass, so a
/// batch need not run them; where it marks one, they say which fails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screen {
    limits: Limits,
    /// `|theta|` below which `|cos theta|` clearly reaches `min_abs_cos_theta`.
    max_abs_theta: f64,
}

impl Screen {
    /// The screen of `limits` (one `acos`).
    #[must_use]
    pub fn new(limits: &Limits) -> Self {
        let c = limits.min_abs_cos_theta;
        // cos falls from 1 at 0 to c at acos(c); within (1 − 1e-9) acos(c) it stays above
        // c by at least 2e-9 (1 − c), many roundings of cos while 1 − c ≥ 1e-6. A threshold
        // closer to 1 (or NaN) clears no pose: the Euler-rate check decides each.
        let max_abs_theta = if c <= 1.0 - 1e-6 {
            Real::acos(c.max(0.0)) * (1.0 - 1e-9)
        } else {
            -1.0
        };
        Self {
            limits: *limits,
            max_abs_theta,
        }
    }

    /// Marks with NaN in `poison` each row of a batch that may fail a pose check, given
    /// its pitch `theta` [rad], each limb's reach `excess`, `j_theta` and `J_x` (its 9
    /// entries column-major), one column of the batch's rows each: the rows left as they
    /// were clearly pass every check. A NaN anywhere in a row marks it; a row that may
    /// fail is always marked. Column by column, so that it compiles to vector code.
    pub fn mark(
        &self,
        theta: &[f64],
        excess: [&[f64]; 3],
        j_theta: [&[f64]; 3],
        j_x: [&[f64]; 9],
        poison: &mut [f64],
    ) {
        let poisoned = |ok: bool, p: f64| if ok { p } else { f64::NAN };
        for (p, t) in poison.iter_mut().zip(theta) {
            *p = poisoned(t.abs() < self.max_abs_theta, *p);
        }
        for column in excess {
            for (p, e) in poison.iter_mut().zip(column) {
                *p = poisoned(*e <= 0.0, *p);
            }
        }
        for column in j_theta {
            for (p, j) in poison.iter_mut().zip(column) {
                *p = poisoned(j.abs() >= self.limits.min_abs_j_theta, *p);
            }
        }
        // Rows r of J_x: entries r, 3 + r, 6 + r of the column-major 9.
        let [a11, a21, a31, a12, a22, a32, a13, a23, a33] = j_x;
        let rows = a11.iter().zip(a12).zip(a13);
        let rows = rows.zip(a21.iter().zip(a22).zip(a23));
        let rows = rows.zip(a31.iter().zip(a32).zip(a33));
        for (p, ((((r11, r12), r13), ((r21, r22), r23)), ((r31, r32), r33))) in
            poison.iter_mut().zip(rows)
        {
            let a = Adjugate::of_rows([*r11, *r12, *r13], [*r21, *r22, *r23], [*r31, *r32, *r33]);
            *p = poisoned(clearly_within(self.limits.max_cond_j_x, &a), *p);
        }
    }
}

/// Marks with NaN in `poison` each row of a batch with a non-finite value in any of
/// `columns` (one value per row each), leaving the others as they were: `v · 0` is zero
/// for a finite `v` and NaN otherwise. Four columns a pass, so that it compiles to vector
/// code with a quarter of the stores to `poison`.
pub fn mark_non_finite<'c>(columns: impl IntoIterator<Item = &'c [f64]>, poison: &mut [f64]) {
    let mut columns = columns.into_iter();
    loop {
        match [(); 4].map(|()| columns.next()) {
            [Some(a), Some(b), Some(c), Some(d)] => {
                let rows = poison.iter_mut().zip(a).zip(b).zip(c).zip(d);
                for ((((p, a), b), c), d) in rows {
                    *p += (a * 0.0 + b * 0.0) + (c * 0.0 + d * 0.0);
                }
            }
            rest => {
                for column in rest.into_iter().flatten() {
                    for (p, v) in poison.iter_mut().zip(column) {
                        *p += v * 0.0;
                    }
                }
                return;
            }
        }
    }
}

/// `‖A‖_F · ‖A⁻¹‖_F` of the 3×3 matrix with rows `r1, r2, r3`, by the adjugate
/// ([`Adjugate`]); infinite for a singular matrix.
/// It bounds the 2-norm condition number: `κ₂ ≤ κ_F ≤ 3 κ₂`.
pub fn frobenius_condition(r1: &Vector3<f64>, r2: &Vector3<f64>, r3: &Vector3<f64>) -> f64 {
    Adjugate::of(r1, r2, r3).condition()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frobenius_condition_of_orthogonal_and_scaled_matrices() {
        let (x, y, z) = (Vector3::x(), Vector3::y(), Vector3::z());
        // Identity: ‖I‖_F² = 3.
        assert!((frobenius_condition(&x, &y, &z) - 3.0).abs() < 1e-15);
        // diag(1, 1, 0.01): sqrt(2.0001) · sqrt(2 + 1e4).
        let c = frobenius_condition(&x, &y, &(z * 0.01));
        assert!((c - (2.0001f64).sqrt() * (10002.0f64).sqrt()).abs() < 1e-9);
        assert!(frobenius_condition(&x, &y, &x).is_infinite());
    }

    #[test]
    fn the_quick_test_passes_only_what_the_condition_number_passes() {
        // Seeded matrices with condition numbers from 3 to the thousands, at thresholds
        // at, just above and below each one's own value: the quick test passes only
        // beyond the margin, so never where the full value fails (nor a singular or NaN
        // matrix), and it does pass just beyond it.
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        for _ in 0..20_000 {
            let rows = [(); 3].map(|()| Vector3::new(next(), next(), next()));
            let [r1, r2, r3] = &rows;
            let cond = frobenius_condition(r1, r2, r3);
            let a = Adjugate::of(r1, r2, r3);
            for max in [cond, cond * (1.0 + 1e-12), cond * (1.0 - 1e-12), cond / 1.5] {
                assert!(!clearly_within(max, &a), "{cond} vs {max}");
            }
            assert!(clearly_within(cond * (1.0 + 1e-8), &a), "{cond}");
        }
        let (x, y) = (Vector3::x(), Vector3::y());
        assert!(!clearly_within(1e300, &Adjugate::of(&x, &y, &x)));
        let nan = Vector3::new(f64::NAN, 0.0, 1.0);
        assert!(!clearly_within(1e300, &Adjugate::of(&x, &y, &nan)));
        // A threshold below zero passes nothing (its square would).
        let identity = Adjugate::of(&x, &y, &Vector3::z());
        assert!(!clearly_within(-20.0, &identity) && !clearly_within(0.0, &identity));
    }

    #[test]
    fn nan_never_passes_a_check() {
        let limits = Limits::default();
        assert!(euler_rate(&limits, f64::NAN).is_err());
        assert!(reach(1, f64::NAN).is_err());
        let rows = [Vector3::x(), Vector3::y(), Vector3::z()];
        assert!(conditioning(&limits, &[f64::NAN, 1.0, 1.0], &rows).is_err());
    }
}
