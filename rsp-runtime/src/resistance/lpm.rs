//! The linear predictive model of the ankle (Eqs. 58-59).

use crate::types::Vec3;

/// `F_rl = K_df·θ + F_r0` for `θ > 0`, `K_pf·θ + F_r0` for `θ ≤ 0`, with `θ` the platform's
/// theta [rad], `K` [N·m/rad] and `F_r0` [N·m]. Table V states its stiffnesses in
/// N·m/deg; the scenario file keeps that unit and converts at its edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lpm {
    /// `F_r0` [N·m].
    pub f_r0: f64,
    /// `K_df` [N·m/rad].
    pub k_df: f64,
    /// `K_pf` [N·m/rad].
    pub k_pf: f64,
}

impl Lpm {
    /// The predicted resistance [N·m] at platform theta `theta` [rad].
    pub fn torque(&self, theta: f64) -> f64 {
        self.f_r0
            + if theta > 0.0 {
                self.k_df * theta
            } else {
                self.k_pf * theta
            }
    }

    /// The predicted platform moment [N·m] at pose `x` [rad] (Eq. 59, the spec's axes: the
    /// sagittal component is y; the small `delta` components are zero).
    pub fn moment(&self, x: &Vec3) -> Vec3 {
        super::sagittal_moment(self.torque(x.y))
    }
}
