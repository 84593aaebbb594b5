//! Sliding-mode control with a boundary layer (docs/model.md §8).

use super::{
    Controller, Measurement, PdGains, Reference, computed_torque, errors, finite_torque, sat,
};
use crate::error::ModelError;
use crate::model::Terms;
use crate::types::Vec3;

/// Gains of [`Smc`], diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmcGains {
    /// `Kp`, `Kd` (Table III: 220·I each).
    pub pd: PdGains,
    /// Sliding surface `sigma = A z1 + z2` [rad/s], `A` [1/s] (Table III: I).
    pub a: Vec3,
    /// Switching gain `gamma` [rad/s²], the bound on the uncertainty `gamma >= |eta|`
    /// (Table III: 60·I).
    pub gamma: Vec3,
    /// Boundary-layer half-width `Phi` [rad/s]: inside it the switching term is linear in
    /// `sigma`, which removes chattering.
    pub boundary_layer: Vec3,
}

/// Sliding-mode control (docs/model.md §8): `tau = Ĥ·v + Ĉ xdot + Ĝ` with
/// `v = xddot_d − Kd z2 − Kp z1 − gamma ⊙ sat(sigma/Phi)`, `sigma = A z1 + z2`, `sat`
/// element-wise.
#[derive(Debug, Clone)]
pub struct Smc {
    gains: SmcGains,
}

impl Smc {
    /// SMC with `gains`.
    pub fn new(gains: SmcGains) -> Self {
        Self { gains }
    }
}

impl Controller for Smc {
    fn name(&self) -> &'static str {
        "smc"
    }

    fn reset(&mut self) {}

    fn step(&mut self, m: &Measurement, r: &Reference, t: &Terms) -> Result<Vec3, ModelError> {
        let (z1, z2) = errors(m, r);
        let g = &self.gains;
        let sigma = g.a.component_mul(&z1) + z2;
        let v =
            g.pd.outer_loop(&z1, &z2, r) - g.gamma.component_mul(&sat(&sigma, &g.boundary_layer));
        finite_torque(computed_torque(t, &v))
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_model::*;
    use super::*;

    fn gains() -> SmcGains {
        SmcGains {
            pd: PdGains::uniform(220.0, 220.0),
            a: Vec3::repeat(1.0),
            gamma: Vec3::repeat(60.0),
            boundary_layer: Vec3::repeat(0.05),
        }
    }

    #[test]
    fn zero_error_gives_the_feed_forward() {
        let (m, r) = on_reference();
        let tau = Smc::new(gains()).step(&m, &r, &terms_at(&m)).unwrap();
        assert!((tau - feed_forward(&m, &r)).amax() < 1e-15);
    }

    #[test]
    fn the_switching_term_saturates_outside_the_boundary_layer() {
        let (mut m, r) = on_reference();
        m.xdot.y += 1.0; // sigma = 1 rad/s, far outside Phi = 0.05
        let tau = Smc::new(gains()).step(&m, &r, &terms_at(&m)).unwrap();
        let accel = h().lu().solve(&(tau - feed_forward(&m, &r))).unwrap();
        // −Kd·z2 − gamma = −220 − 60.
        assert!((accel.y + 280.0).abs() < 1e-9, "{accel}");
    }
}
