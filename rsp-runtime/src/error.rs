//! The one error type of model evaluation.

use core::fmt;

use crate::bounds::Bound;

/// Which conditioning check a pose failed (see [`ModelError::Singular`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Check {
    /// `min_i |J_theta,ii|`, `J_theta,ii = (w_i × u_i) · v_i`: the limb is at (or near) the
    /// boundary of its reach, where its two inverse-kinematics roots meet.
    JTheta,
    /// The Frobenius condition number of `J_x` (rows `(w_i × v_i)^T`): a parallel
    /// singularity, where the platform gains a degree of freedom.
    JxCondition,
    /// `|cos theta|`, the determinant of the Euler-rate map `E(x)`.
    EulerRate,
}

impl fmt::Display for Check {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Check::JTheta => "min |J_theta,ii|",
            Check::JxCondition => "Frobenius condition number of J_x",
            Check::EulerRate => "|det E(x)| = |cos theta|",
        })
    }
}

/// Why a model could not be evaluated at a state.
///
/// Every evaluation of a [`crate::Model`] either fills its outputs with finite numbers or
/// returns one of these; it never passes a NaN on.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ModelError {
    /// An input held NaN or an infinity.
    #[error("non-finite input `{input}` (component {index})")]
    NonFiniteInput {
        /// The input's name (`x`, `xdot`, `tau`, …).
        input: &'static str,
        /// The offending component, 0-based.
        index: usize,
    },
    /// An input component beyond its [`crate::bounds`] (a unit slip or garbage).
    #[error(
        "`{input}[{index}]` = {value:?} {unit} lies outside ±{text}{hint}",
        unit = .bound.unit,
        text = .bound.text,
        hint = degrees_hint(.bound, *.value)
    )]
    OutOfRange {
        /// The input's name (`x`, `xdot`, `tau`, …).
        input: &'static str,
        /// The offending component, 0-based.
        index: usize,
        /// Its value.
        value: f64,
        /// The bound it lies beyond.
        bound: &'static Bound,
    },
    /// Limb `limb` cannot reach the pose: the loop closure `w_i · v_i = cos(alpha2)` has no
    /// real root.
    #[error(
        "pose unreachable by limb {limb}: |cos(alpha2) - D| exceeds sqrt(A² + B²) by {excess:.3e}"
    )]
    Unreachable {
        /// 1-based limb number.
        limb: usize,
        /// `|cos(alpha2) - D_i| - sqrt(A_i² + B_i²)` (> 0), dimensionless.
        excess: f64,
    },
    /// The pose is reachable but too close to a singularity for the model's thresholds.
    #[error("singular pose: {check} = {value:.4e} is beyond the threshold {threshold:.4e}")]
    Singular {
        /// Which check failed.
        check: Check,
        /// The measured value.
        value: f64,
        /// The model's threshold for it.
        threshold: f64,
    },
    /// The evaluation produced a non-finite output although every check passed (a bug or
    /// an extreme input); the output is not handed on.
    #[error("non-finite output `{output}`")]
    NonFiniteOutput {
        /// The output's name (`h`, `c_xdot`, …).
        output: &'static str,
    },
    /// Forward kinematics did not converge.
    #[error(
        "forward kinematics did not converge in {iterations} iterations (residual {residual:.3e})"
    )]
    NoConvergence {
        /// Newton iterations taken.
        iterations: usize,
        /// Max-norm of the loop-closure residual at the last iterate.
        residual: f64,
    },
    /// Forward kinematics converged to a pose whose inverse kinematics is on the other root
    /// for limb `limb`: the given joint angles are not of this model's working mode.
    #[error("forward kinematics left the working mode at limb {limb}")]
    LeftWorkingMode {
        /// 1-based limb number.
        limb: usize,
    },
}

/// The note of an out-of-range angle that may be in degrees.
fn degrees_hint(bound: &Bound, value: f64) -> &'static str {
    if bound.maybe_degrees(value) {
        " (is it in degrees? the model takes radians)"
    } else {
        ""
    }
}
