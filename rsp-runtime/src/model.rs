//! The model interface: what a controller, an observer or the simulator asks of a robot.
//!
//! Two implementations exist: the numeric nalgebra reference (`rsp_model::numeric`) and the
//! closed-form code generated from CasADi graphs. Both return fixed-size values (`Copy`,
//! on the stack) and allocate nothing. The value types' fields are the outputs of the
//! model interface in `codegen/contract.json`: the emitted adapter fills them with struct
//! literals, so a field the contract lacks (or a shape it disagrees with) does not compile.

use nalgebra::Matrix3;

use crate::error::ModelError;
use crate::friction::JointFriction;
use crate::types::{Mat3, Vec3};

/// Kinematic quantities at a pose `x` [rad].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Kinematics {
    /// Actuated joint angles `Theta_i` [rad], right-handed about `u_i` from `w_i0`.
    pub theta: Vec3,
    /// Signed passive joint angles `beta_i` [rad] (docs/model.md §3).
    pub beta: Vec3,
    /// `thetadot = J_sigma · xdot` (Eq. 11-12).
    pub j_sigma: Mat3,
    /// `betadot = J_p · xdot` (Eq. 13-15).
    pub j_p: Mat3,
    /// `thetadot = J_a · omega`, `omega` the platform's angular velocity [rad/s] (Eq. 8-9).
    pub j_a: Mat3,
    /// `omega = E(x) · xdot`.
    pub e: Mat3,
}

/// The task-space dynamics `H(x)·xddot + C(x, xdot)·xdot + G(x) = tau` (Eq. 34-35) as
/// matrices, with `Hdot = dH/dt` along `xdot`.
///
/// `H` maps [rad/s²] to [N·m] and is not symmetric; only `J_sigma^T · H` is.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Dynamics {
    /// Inertia matrix `H(x)` [N·m·s²/rad].
    pub h: Mat3,
    /// Velocity matrix `C(x, xdot)` [N·m·s/rad].
    pub c: Mat3,
    /// Gravity torques `G(x)` [N·m].
    pub g: Vec3,
    /// `Hdot(x, xdot)` [N·m·s/rad].
    pub hdot: Mat3,
}

/// What a controller and the observer need at one tick, from one evaluation that shares
/// every common subexpression.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Terms {
    /// `H(x)` [N·m·s²/rad].
    pub h: Mat3,
    /// `C(x, xdot)·xdot` [N·m].
    pub c_xdot: Vec3,
    /// `G(x)` [N·m].
    pub g: Vec3,
    /// `Hdot(x, xdot)·xdot` [N·m/s].
    pub hdot_xdot: Vec3,
    /// `J_sigma(x)`, `thetadot = J_sigma · xdot`.
    pub j_sigma: Mat3,
    /// `J_a(x)`, `thetadot = J_a · omega`.
    pub j_a: Mat3,
}

/// The plant's response at one state: what [`Model::forward_dynamics`] returns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Acceleration {
    /// `xddot` [rad/s²].
    pub xddot: Vec3,
    /// `J_a(x)`, `thetadot = J_a · omega`, through which the external moment acted
    /// (its joint image is `J_a^-T · moment`).
    pub j_a: Mat3,
}

/// A spherical parallel manipulator's model.
///
/// Every method checks its inputs for finiteness, returns [`ModelError::Unreachable`] or
/// [`ModelError::Singular`] at poses the model's thresholds reject, and never writes a
/// non-finite number in a value it returns.
pub trait Model {
    /// Inverse kinematics and Jacobians at the pose `x` [rad].
    fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError>;

    /// The dynamics matrices at `x` [rad], `xdot` [rad/s].
    fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError>;

    /// The per-tick bundle at `x` [rad], `xdot` [rad/s].
    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError>;

    /// Forward dynamics, what a plant needs at every integration stage: the acceleration
    /// `xddot = H⁻¹ (tau − F(thetadot) + J_a^-T·moment − C·xdot − G)` [rad/s²] at `x`
    /// [rad], `xdot` [rad/s] for actuator torques `tau` [N·m], the model's joint friction
    /// `F` at the joint rates `thetadot = J_sigma·xdot` and an external moment on the
    /// platform `moment` [N·m] (about O, world frame), with the `J_a` it used.
    ///
    /// The default is the reference formulation of a model without joint friction
    /// ([`acceleration_from_terms`]): the full [`Model::terms`] bundle and two LU solves
    /// (`J_a^T`, then `H`). A model with friction, or with a cheaper route (the generated
    /// one solves in the platform's angular velocity, inside its graph), overrides it; a
    /// singular or non-finite result is an error either way.
    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        ensure_finite("tau", tau)?;
        ensure_finite("moment", moment)?;
        acceleration_from_terms(&self.terms(x, xdot)?, tau, moment)
    }
}

/// The reference formulation of [`Model::forward_dynamics`] from the bundle `terms` at
/// `(x, xdot)`: `xddot = H⁻¹ (tau + J_a^-T·moment − C·xdot − G)` [rad/s²] for net joint
/// torques `tau` [N·m] (actuators less friction) and a platform moment `moment` [N·m].
///
/// # Errors
/// A singular `J_a^T` or `H`, or a non-finite result.
pub fn acceleration_from_terms(
    terms: &Terms,
    tau: &Vec3,
    moment: &Vec3,
) -> Result<Acceleration, ModelError> {
    // Without a moment (no ankle) no J_a^T solve.
    let external = if moment.iter().all(|m| *m == 0.0) {
        Vec3::zeros()
    } else {
        solve(&terms.j_a.transpose(), moment, "tau_ext")?
    };
    let net = tau + external - terms.c_xdot - terms.g;
    Ok(Acceleration {
        xddot: solve(&terms.h, &net, "xddot")?,
        j_a: terms.j_a,
    })
}

/// A model whose forward dynamics is the reference formulation (the full bundle and LU
/// solves, [`acceleration_from_terms`]) with the joint friction `friction`, whatever the
/// wrapped model overrides: the reference that a faster [`Model::forward_dynamics`] is
/// checked against, and a plant path of its own.
#[derive(Debug, Clone, Copy)]
pub struct ThroughTerms<'a, M> {
    /// The model whose bundle is used.
    pub model: &'a M,
    /// The joints' friction, taken from the actuator torques.
    pub friction: JointFriction,
}

impl<'a, M> ThroughTerms<'a, M> {
    /// `model`'s bundle with the joints' friction `friction`.
    pub fn new(model: &'a M, friction: JointFriction) -> Self {
        Self { model, friction }
    }
}

impl<M: Model> Model for ThroughTerms<'_, M> {
    fn kinematics(&self, x: &Vec3) -> Result<Kinematics, ModelError> {
        self.model.kinematics(x)
    }

    fn dynamics(&self, x: &Vec3, xdot: &Vec3) -> Result<Dynamics, ModelError> {
        self.model.dynamics(x, xdot)
    }

    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
        self.model.terms(x, xdot)
    }

    fn forward_dynamics(
        &self,
        x: &Vec3,
        xdot: &Vec3,
        tau: &Vec3,
        moment: &Vec3,
    ) -> Result<Acceleration, ModelError> {
        ensure_finite("tau", tau)?;
        ensure_finite("moment", moment)?;
        let terms = self.terms(x, xdot)?;
        let friction = self.friction.torque(&(terms.j_sigma * xdot));
        acceleration_from_terms(&terms, &(tau - friction), moment)
    }
}

/// `Err(NonFiniteInput)` naming the first non-finite component of `v`.
pub fn ensure_finite(input: &'static str, v: &Vec3) -> Result<(), ModelError> {
    match v.iter().position(|c| !c.is_finite()) {
        Some(index) => Err(ModelError::NonFiniteInput { input, index }),
        None => Ok(()),
    }
}

/// `Err(NonFiniteOutput)` unless every entry of `m` is finite.
pub fn ensure_finite_output<const R: usize, const C: usize>(
    output: &'static str,
    m: &nalgebra::SMatrix<f64, R, C>,
) -> Result<(), ModelError> {
    if m.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ModelError::NonFiniteOutput { output })
    }
}

/// Solves `a · y = b` for a 3×3 `a` by LU with partial pivoting; a singular or
/// non-finite result is reported as `NonFiniteOutput(output)`.
pub fn solve(a: &Matrix3<f64>, b: &Vec3, output: &'static str) -> Result<Vec3, ModelError> {
    let y = a
        .lu()
        .solve(b)
        .ok_or(ModelError::NonFiniteOutput { output })?;
    ensure_finite_output(output, &y)?;
    Ok(y)
}
