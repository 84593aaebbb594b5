//! The actuated joints' friction (docs/model.md §11).

use nalgebra::Vector3;

use crate::real::Real;

/// The friction of each actuated joint: the torque opposing joint `i`'s rate
/// `thetadot_i` [rad/s] is `viscous_i·thetadot_i + coulomb_i·tanh(thetadot_i / coulomb_rate)`
/// [N·m] (docs/model.md §11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointFriction {
    /// Viscous coefficients [N·m·s/rad], one per joint, non-negative.
    pub viscous: Vector3<f64>,
    /// Coulomb torques [N·m], one per joint, non-negative.
    pub coulomb: Vector3<f64>,
    /// The joint rate over which the Coulomb torque's sign is smoothed [rad/s], positive.
    pub coulomb_rate: f64,
}

impl JointFriction {
    /// The Coulomb smoothing rate of a model file that gives none [rad/s].
    pub const DEFAULT_COULOMB_RATE: f64 = 0.01;

    /// No friction.
    pub const NONE: Self = Self {
        viscous: Vector3::new(0.0, 0.0, 0.0),
        coulomb: Vector3::new(0.0, 0.0, 0.0),
        coulomb_rate: Self::DEFAULT_COULOMB_RATE,
    };

    /// The friction torques [N·m] at the joint rates `theta_dot` [rad/s].
    pub fn torque(&self, theta_dot: &Vector3<f64>) -> Vector3<f64> {
        self.viscous
            .zip_zip_map(&self.coulomb, theta_dot, |viscous, coulomb, rate| {
                viscous * rate + coulomb * Real::tanh(rate / self.coulomb_rate)
            })
    }
}

impl Default for JointFriction {
    fn default() -> Self {
        Self::NONE
    }
}
