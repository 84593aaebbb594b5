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

    /// The predicted platform moment [N·m] at pose `x` [rad] (Eq. 59, docs/model.md's axes: the
    /// sagittal component is y; the small `delta` components are zero).
    pub fn moment(&self, x: &Vec3) -> Vec3 {
        super::sagittal_moment(self.torque(x.y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_v_stiffnesses_per_degree_are_the_si_ones_per_radian() {
        // Table V's case 1: F_r0 = 1.8 N·m, K_df = 0.04 and K_pf = 0.36 N·m/deg, given to
        // the LPM in N·m/rad (× 180/π): one degree of dorsiflexion adds 0.04 N·m, two of
        // plantarflexion take 0.72 N·m off, and the law is continuous at theta = 0.
        let lpm = Lpm {
            f_r0: 1.8,
            k_df: 0.04f64.to_degrees(),
            k_pf: 0.36f64.to_degrees(),
        };
        assert!((lpm.torque(1f64.to_radians()) - 1.84).abs() < 1e-14);
        assert!((lpm.torque(-2f64.to_radians()) - 1.08).abs() < 1e-14);
        assert_eq!(lpm.torque(0.0), 1.8);
        let h = 1e-9;
        assert!((lpm.torque(h) - 1.8 - lpm.k_df * h).abs() < 1e-15);
        assert!((lpm.torque(-h) - 1.8 + lpm.k_pf * h).abs() < 1e-15);
        assert_eq!(
            lpm.moment(&Vec3::new(0.3, 0.0, -0.2)),
            Vec3::new(0.0, -1.8, 0.0)
        );
    }
}
