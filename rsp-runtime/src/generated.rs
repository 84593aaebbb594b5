//! The adapter that makes generated straight-line code a [`Model`].
//!
//! The emitter (`rsp-codegen`) writes, for a model graph, a type implementing
//! [`ModelFunctions`] by calling the generated functions; [`GeneratedModel`] wraps it with
//! the checks of [`crate::checks`], so that the generated model rejects the same poses
//! with the same errors as the numeric reference, and never hands on a non-finite number.
//! Matrices are flat `[f64; 9]` in column-major order, as the graphs lay them out.

use nalgebra::{Matrix3, Vector3};

use crate::checks::{self, Limits};
use crate::error::ModelError;
use crate::model::{Acceleration, Dynamics, Kinematics, Model, Terms, ensure_finite};
use crate::types::{Mat3, Vec3};

/// The quantities every generated evaluation reports for the pose checks.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Diagnostics {
    /// `|cos(alpha2) − D_i| − sqrt(A_i² + B_i²)`, positive when limb `i` cannot reach.
    pub reach_excess: [f64; 3],
    /// `J_theta,ii = (w_i × u_i) · v_i`.
    pub j_theta: [f64; 3],
    /// `J_x`, rows `(w_i × v_i)^T`, column-major.
    pub j_x: [f64; 9],
}

/// Output of the generated `ik` function.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IkValues {
    /// `Theta` [rad].
    pub theta: [f64; 3],
    /// `beta` [rad].
    pub beta: [f64; 3],
    /// `E(x)`, column-major.
    pub e: [f64; 9],
    /// `J_a`, column-major.
    pub j_a: [f64; 9],
    /// `J_sigma`, column-major.
    pub j_sigma: [f64; 9],
    /// `J_p`, column-major.
    pub j_p: [f64; 9],
    /// Pose checks.
    pub diagnostics: Diagnostics,
}

/// Output of the generated `dynamics` function.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DynamicsValues {
    /// `H` [N·m·s²/rad], column-major.
    pub h: [f64; 9],
    /// `C` [N·m·s/rad], column-major.
    pub c: [f64; 9],
    /// `G` [N·m].
    pub g: [f64; 3],
    /// `Hdot` [N·m·s/rad], column-major.
    pub hdot: [f64; 9],
    /// Pose checks.
    pub diagnostics: Diagnostics,
}

/// Output of the generated `terms` function.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TermsValues {
    /// `H` [N·m·s²/rad], column-major.
    pub h: [f64; 9],
    /// `C·xdot` [N·m].
    pub c_xdot: [f64; 3],
    /// `G` [N·m].
    pub g: [f64; 3],
    /// `Hdot·xdot` [N·m/s].
    pub hdot_xdot: [f64; 3],
    /// `J_sigma`, column-major.
    pub j_sigma: [f64; 9],
    /// `J_a`, column-major.
    pub j_a: [f64; 9],
    /// Pose checks.
    pub diagnostics: Diagnostics,
}

/// Output of the generated `forward_dynamics` function.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForwardDynamicsValues {
    /// `xddot` [rad/s²].
    pub xddot: [f64; 3],
    /// `J_a`, column-major.
    pub j_a: [f64; 9],
    /// Pose checks.
    pub diagnostics: Diagnostics,
}

/// The generated functions of one model graph (baked or parametric). Implemented by
/// emitted code; evaluation is straight-line arithmetic that never fails, allocates or
/// panics, so every check happens in [`GeneratedModel`].
pub trait ModelFunctions {
    /// Inverse kinematics with Jacobians at `x` [rad].
    fn ik(&self, x: &[f64; 3]) -> IkValues;
    /// `H, C, G, Hdot` at `x` [rad], `xdot` [rad/s].
    fn dynamics(&self, x: &[f64; 3], xdot: &[f64; 3]) -> DynamicsValues;
    /// The per-tick bundle at `x` [rad], `xdot` [rad/s].
    fn terms(&self, x: &[f64; 3], xdot: &[f64; 3]) -> TermsValues;
    /// The plant's acceleration at `x` [rad], `xdot` [rad/s] for net actuator torques
    /// `tau` [N·m] and an external platform moment `moment` [N·m, world frame].
    fn forward_dynamics(
        &self,
        x: &[f64; 3],
        xdot: &[f64; 3],
        tau: &[f64; 3],
        moment: &[f64; 3],
    ) -> ForwardDynamicsValues;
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

    fn check_input(&self, x: &Vec3) -> Result<(), ModelError> {
        ensure_finite("x", x)?;
        checks::euler_rate(&self.limits, x.y.cos())
    }

    fn check_pose(&self, d: &Diagnostics) -> Result<(), ModelError> {
        for (limb, excess) in (1..).zip(d.reach_excess) {
            checks::reach(limb, excess)?;
        }
        let jx = Matrix3::from_column_slice(&d.j_x);
        let rows = [0, 1, 2].map(|r| jx.row(r).transpose());
        checks::conditioning(&self.limits, &d.j_theta, &rows)
    }
}

fn mat(m: &[f64; 9], name: &'static str) -> Result<Mat3, ModelError> {
    finite(m, name)?;
    Ok(Matrix3::from_column_slice(m))
}

fn vec3(v: &[f64; 3], name: &'static str) -> Result<Vec3, ModelError> {
    finite(v, name)?;
    Ok(Vector3::from(*v))
}

fn finite(values: &[f64], output: &'static str) -> Result<(), ModelError> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFiniteOutput { output })
    }
}

impl<F: ModelFunctions> Model for GeneratedModel<F> {
    fn kinematics(&self, x: &Vec3, out: &mut Kinematics) -> Result<(), ModelError> {
        self.check_input(x)?;
        let v = self.functions.ik(&(*x).into());
        self.check_pose(&v.diagnostics)?;
        *out = Kinematics {
            theta: vec3(&v.theta, "theta")?,
            beta: vec3(&v.beta, "beta")?,
            j_sigma: mat(&v.j_sigma, "j_sigma")?,
            j_p: mat(&v.j_p, "j_p")?,
            j_a: mat(&v.j_a, "j_a")?,
            e: mat(&v.e, "e")?,
        };
        Ok(())
    }

    fn dynamics(&self, x: &Vec3, xdot: &Vec3, out: &mut Dynamics) -> Result<(), ModelError> {
        self.check_input(x)?;
        ensure_finite("xdot", xdot)?;
        let v = self.functions.dynamics(&(*x).into(), &(*xdot).into());
        self.check_pose(&v.diagnostics)?;
        *out = Dynamics {
            h: mat(&v.h, "h")?,
            c: mat(&v.c, "c")?,
            g: vec3(&v.g, "g")?,
            hdot: mat(&v.hdot, "hdot")?,
        };
        Ok(())
    }

    fn terms(&self, x: &Vec3, xdot: &Vec3, out: &mut Terms) -> Result<(), ModelError> {
        self.check_input(x)?;
        ensure_finite("xdot", xdot)?;
        let v = self.functions.terms(&(*x).into(), &(*xdot).into());
        self.check_pose(&v.diagnostics)?;
        *out = Terms {
            h: mat(&v.h, "h")?,
            c_xdot: vec3(&v.c_xdot, "c_xdot")?,
            g: vec3(&v.g, "g")?,
            hdot_xdot: vec3(&v.hdot_xdot, "hdot_xdot")?,
            j_sigma: mat(&v.j_sigma, "j_sigma")?,
            j_a: mat(&v.j_a, "j_a")?,
        };
        Ok(())
    }

    /// The generated `forward_dynamics`: one graph evaluation, the 3×3 solve inside it.
    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        self.check_input(x)?;
        ensure_finite("xdot", xdot)?;
        ensure_finite("tau", tau)?;
        ensure_finite("moment", moment)?;
        let v = self.functions.forward_dynamics(
            &(*x).into(),
            &(*xdot).into(),
            &(*tau).into(),
            &(*moment).into(),
        );
        self.check_pose(&v.diagnostics)?;
        Ok(Acceleration {
            xddot: vec3(&v.xddot, "xddot")?,
            j_a: mat(&v.j_a, "j_a")?,
        })
    }
}
