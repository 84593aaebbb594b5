//! The dynamics regressor: the actuator torques as a linear function of the robot's
//! standard parameters, `tau = Y(x, xdot, xddot)·pi` (docs/model.md §11).
//!
//! `tau` [N·m] are the actuator torques of `H·xddot + C·xdot + G + F(thetadot)`, the
//! rigid-body dynamics with each actuated joint's friction `F`. `pi` holds, for each of
//! the three kinds of body (proximal, distal, platform, in that order), its mass [kg], its
//! first moment `m·r` [kg·m] and its inertia about O [kg·m²] (`xx, yy, zz, xy, xz, yz`),
//! all in the body's own frame; then each joint's viscous [N·m·s/rad] and Coulomb [N·m]
//! friction coefficient. `codegen/contract.json`'s `regressor.parameters` names them.
//!
//! Every body of the mechanism turns about O, so its mass enters only through its first
//! moment and its inertia about O: the three mass columns of `Y` are zero, and masses are
//! not identifiable from joint torques (the base parameters leave them out).

use nalgebra::SMatrix;

use crate::error::ModelError;
use crate::types::Vec3;

/// The number of standard parameters: ten per kind of body, two per actuated joint.
pub const STANDARD_PARAMETER_COUNT: usize = 3 * 10 + 3 * 2;

/// `Y(x, xdot, xddot)`: row `i` is joint `i`'s torque, column `k` the standard
/// parameter `k`'s coefficient.
pub type Regressor = SMatrix<f64, 3, STANDARD_PARAMETER_COUNT>;

/// A standard parameter vector `pi`, laid out as [`Regressor`]'s columns.
pub type StandardParameters = SMatrix<f64, STANDARD_PARAMETER_COUNT, 1>;

/// A model whose torques are linear in its standard parameters.
pub trait DynamicsRegressor {
    /// `Y` at the pose `x` [rad], the rates `xdot` [rad/s] and the accelerations `xddot`
    /// [rad/s²].
    ///
    /// # Errors
    /// As [`crate::Model::terms`] at `x`, `xdot` (a pose the model's thresholds refuse, a
    /// non-finite input or output), or a non-finite `xddot`.
    fn regressor(&self, x: &Vec3, xdot: &Vec3, xddot: &Vec3) -> Result<Regressor, ModelError>;
}

/// A regressor from its graph output's `3 × STANDARD_PARAMETER_COUNT` entries, column-major.
#[must_use]
pub fn regressor_from(entries: &[f64; 3 * STANDARD_PARAMETER_COUNT]) -> Regressor {
    Regressor::from_column_slice(entries)
}
