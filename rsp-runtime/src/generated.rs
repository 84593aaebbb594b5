//! The adapter that makes generated straight-line code a [`Model`].
//!
//! The emitter (`rsp-codegen`) writes, for a graph emitted with the model interface of
//! `codegen/contract.json`, a type implementing [`ModelFunctions`]: each method calls the
//! generated function and returns the runtime's own value type ([`Kinematics`],
//! [`Dynamics`], [`Terms`], [`Acceleration`]) filled by a struct literal, so rustc checks
//! its fields and shapes against the contract, with the [`Diagnostics`] and the name of
//! the first non-finite output. [`GeneratedModel`] wraps it with the checks of
//! [`crate::checks`], so that the generated model rejects the same poses with the same
//! errors as the numeric reference, and never hands on a non-finite number. The graphs'
//! matrices are flat `[f64; 9]` in column-major order ([`matrix3`]).

use nalgebra::{Matrix3, Vector3};

use crate::checks::{self, Limits};
use crate::error::ModelError;
use crate::model::{Acceleration, Dynamics, Kinematics, Model, Terms, ensure_finite};
use crate::real::{Real, Scalar};
use crate::types::{Mat3, Vec3};

/// The quantities every generated evaluation reports for the pose checks (the contract's
/// `diagnostics`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    /// `|cos(alpha2) − D_i| − sqrt(A_i² + B_i²)`, positive when limb `i` cannot reach.
    pub reach_excess: [f64; 3],
    /// `J_theta,ii = (w_i × u_i) · v_i`.
    pub j_theta: [f64; 3],
    /// `J_x`, rows `(w_i × v_i)^T`, column-major.
    pub j_x: [f64; 9],
}

/// One evaluation of a generated interface function: its value, unchecked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluated<T> {
    /// The outputs, in the runtime's type.
    pub value: T,
    /// The pose checks' inputs.
    pub diagnostics: Diagnostics,
    /// The first output (in the contract's order) with a non-finite entry, if any.
    pub non_finite: Option<&'static str>,
}

/// The generated functions of one model graph (baked or parametric), one method per
/// function of the contract's model interface. Implemented by emitted code; evaluation is
/// straight-line arithmetic that never fails, allocates or panics, so every check happens
/// in [`GeneratedModel`].
pub trait ModelFunctions {
    /// Inverse kinematics with Jacobians at `x` [rad].
    fn ik(&self, x: &[f64; 3]) -> Evaluated<Kinematics>;
    /// `H, C, G, Hdot` at `x` [rad], `xdot` [rad/s].
    fn dynamics(&self, x: &[f64; 3], xdot: &[f64; 3]) -> Evaluated<Dynamics>;
    /// The per-tick bundle at `x` [rad], `xdot` [rad/s].
    fn terms(&self, x: &[f64; 3], xdot: &[f64; 3]) -> Evaluated<Terms>;
    /// The plant's acceleration at `x` [rad], `xdot` [rad/s] for net actuator torques
    /// `tau` [N·m] and an external platform moment `moment` [N·m, world frame].
    fn forward_dynamics(
        &self,
        x: &[f64; 3],
        xdot: &[f64; 3],
        tau: &[f64; 3],
        moment: &[f64; 3],
    ) -> Evaluated<Acceleration>;
}

/// A 3-vector from a graph output's 3 entries.
#[must_use]
pub fn vector3(v: [f64; 3]) -> Vec3 {
    Vector3::from(v)
}

/// A 3×3 matrix from a graph output's 9 entries, column-major.
#[must_use]
pub fn matrix3(m: [f64; 9]) -> Mat3 {
    let [a11, a21, a31, a12, a22, a32, a13, a23, a33] = m;
    Matrix3::new(a11, a12, a13, a21, a22, a23, a31, a32, a33)
}

/// The name of the first of `outputs` with a non-finite entry.
#[must_use]
pub fn first_non_finite<S: Scalar>(outputs: &[(&'static str, &[S])]) -> Option<&'static str> {
    outputs
        .iter()
        .find(|(_, values)| !values.iter().all(|v| v.is_finite()))
        .map(|(name, _)| *name)
}

/// Generated functions with the model's thresholds: a [`Model`].
#[derive(Debug, Clone, PartialEq)]
pub struct GeneratedModel<F> {
    functions: F,
    limits: Limits,
}

impl<F: ModelFunctions> GeneratedModel<F> {
    /// The model evaluating `functions`, rejecting poses beyond `limits`.
    pub fn new(functions: F, limits: Limits) -> Self {
        Self { functions, limits }
    }

    /// The generated functions.
    pub fn functions(&self) -> &F {
        &self.functions
    }

    /// The singularity thresholds.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }

    fn checked<T>(&self, e: Evaluated<T>) -> Result<T, ModelError> {
        check_outputs(&self.limits, &e.diagnostics, e.non_finite).map(|()| e.value)
    }
}

/// The input checks of every [`Model`] method of a [`GeneratedModel`], in their order: the
/// pose `x` finite, the Euler-rate map invertible at it, then each of `further` (`xdot`,
/// `tau`, …) finite.
///
/// # Errors
/// The first check that fails.
pub fn check_inputs(
    limits: &Limits,
    x: &Vec3,
    further: impl IntoIterator<Item = (&'static str, Vec3)>,
) -> Result<(), ModelError> {
    ensure_finite("x", x)?;
    checks::euler_rate(limits, Real::cos(x.y))?;
    further
        .into_iter()
        .try_for_each(|(name, v)| ensure_finite(name, &v))
}

/// The output checks of every [`Model`] method of a [`GeneratedModel`], after
/// [`check_inputs`]: each limb's reach, the conditioning, then `non_finite` (the first
/// output with a non-finite entry, if any). For an evaluation made elsewhere (a lane of a
/// batch), so that it is refused with the same error.
///
/// # Errors
/// The first check that fails.
pub fn check_outputs(
    limits: &Limits,
    diagnostics: &Diagnostics,
    non_finite: Option<&'static str>,
) -> Result<(), ModelError> {
    for (limb, excess) in (1..).zip(diagnostics.reach_excess) {
        checks::reach(limb, excess)?;
    }
    let jx = matrix3(diagnostics.j_x);
    let rows = [0, 1, 2].map(|r| jx.row(r).transpose());
    checks::conditioning(limits, &diagnostics.j_theta, &rows)?;
    match non_finite {
        Some(output) => Err(ModelError::NonFiniteOutput { output }),
        None => Ok(()),
    }
}

/// What [`Model::forward_dynamics`] of a [`GeneratedModel`] with thresholds `limits`
/// returns, given the generated function's evaluation `e` at `x`, `xdot`, `tau`,
/// `moment` made elsewhere (a lane of a batch): the same checks in the same order, so
/// the same errors.
///
/// # Errors
/// As [`Model::forward_dynamics`].
pub fn accept_forward_dynamics(
    limits: &Limits,
    (x, xdot, tau, moment): (&Vec3, &Vec3, &Vec3, &Vec3),
    e: Evaluated<Acceleration>,
) -> Result<Acceleration, ModelError> {
    check_inputs(
        limits,
        x,
        [("xdot", *xdot), ("tau", *tau), ("moment", *moment)],
    )?;
    check_outputs(limits, &e.diagnostics, e.non_finite).map(|()| e.value)
}

/// What [`Model::terms`] of a [`GeneratedModel`] with thresholds `limits` returns, given
/// the generated function's evaluation `e` at `x`, `xdot` made elsewhere (a lane of a
/// batch): the same checks in the same order, so the same errors.
///
/// # Errors
/// As [`Model::terms`].
#[inline(always)]
pub fn accept_terms(
    limits: &Limits,
    (x, xdot): (&Vec3, &Vec3),
    e: Evaluated<Terms>,
) -> Result<Terms, ModelError> {
    check_inputs(limits, x, [("xdot", *xdot)])?;
    check_outputs(limits, &e.diagnostics, e.non_finite).map(|()| e.value)
}

impl<F: ModelFunctions> Model for GeneratedModel<F> {
    fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError> {
        check_inputs(&self.limits, x, core::iter::empty())?;
        self.checked(self.functions.ik(&(*x).into()))
    }

    fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError> {
        check_inputs(&self.limits, x, [("xdot", *xdot)])?;
        self.checked(self.functions.dynamics(&(*x).into(), &(*xdot).into()))
    }

    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
        check_inputs(&self.limits, x, [("xdot", *xdot)])?;
        self.checked(self.functions.terms(&(*x).into(), &(*xdot).into()))
    }

    /// The generated `forward_dynamics`: one graph evaluation, the 3×3 solve inside it.
    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        check_inputs(
            &self.limits,
            x,
            [("xdot", *xdot), ("tau", *tau), ("moment", *moment)],
        )?;
        self.checked(self.functions.forward_dynamics(
            &(*x).into(),
            &(*xdot).into(),
            &(*tau).into(),
            &(*moment).into(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matrix3_reads_the_entries_column_major() {
        let m = matrix3([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        assert_eq!(
            m,
            Matrix3::from_column_slice(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0])
        );
        assert_eq!((m.m21, m.m12), (2.0, 4.0));
    }

    #[test]
    fn first_non_finite_names_the_first_failing_output() {
        let (a, b, c) = ([1.0, 2.0], [0.0, f64::NAN], [f64::INFINITY]);
        assert_eq!(
            first_non_finite(&[("a", &a[..]), ("b", &b[..]), ("c", &c[..])]),
            Some("b")
        );
        assert_eq!(first_non_finite(&[("a", &a[..]), ("c", &c[..])]), Some("c"));
        assert_eq!(first_non_finite(&[("a", &a[..])]), None);
    }
}
