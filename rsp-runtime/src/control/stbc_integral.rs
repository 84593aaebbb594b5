//! An integral-action variant of the STBC: this project's reconstruction, made without the
//! paper's Eqs. (44)-(56). It is not the paper's law (that is [`Stbc`](super::Stbc)); it
//! runs under its own name, as a comparison.

use super::{Controller, Measurement, PdGains, Reference, computed_torque, errors, finite_torque};
use crate::error::ModelError;
use crate::model::Terms;
use crate::types::Vec3;

/// Gains of [`StbcIntegral`], diagonal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StbcIntegralGains {
    /// `Kp`, `Kd` (as the STBC's, Table III: 220·I each).
    pub pd: PdGains,
    /// Adaptation gain `Ga` [1/s] (as the STBC's, Table III: 300·I).
    pub ga: Vec3,
    /// `B`, diagonal positive definite (so `−B` is Hurwitz) [1/s]: the filtered error
    /// `s = z2 + B z1` on which the estimate adapts.
    pub b: Vec3,
    /// `Upsilon`, diagonal positive definite: `P = Upsilon (2B)⁻¹` solves
    /// `(−B)^T P + P (−B) = −Upsilon`.
    pub upsilon: Vec3,
    /// Leakage [dimensionless]: `eta_hat` decays at `Ga·leakage` without error, which
    /// keeps it bounded under measurement noise (sigma-modification).
    pub leakage: f64,
    /// The control period [s] over which the adaptation law is integrated.
    pub period: f64,
}

impl StbcIntegralGains {
    /// `P = Upsilon (2B)⁻¹` (diagonal).
    pub fn p(&self) -> Vec3 {
        self.upsilon.component_div(&(self.b * 2.0))
    }
}

/// Backstepping with integral action on the filtered error (`stbc-integral`), this
/// project's reconstruction, not the paper's law.
///
/// The first backstepping step stabilises `z1` through the virtual velocity error
/// `s = z2 + B z1` (with `V1 = z1^T P z1`, `dV1/dt = −z1^T Upsilon z1 + 2 z1^T P s`); the
/// second closes the loop with the controller's model and an estimate `eta_hat` [rad/s²]
/// of the lumped uncertainty (model error, disturbances, external torques, all at the
/// acceleration level):
///
/// `tau = Ĥ(xddot_d − Kp z1 − Kd z2 − eta_hat) + Ĉ xdot + Ĝ`,
/// `d(eta_hat)/dt = Ga (P s − leakage·eta_hat)`,
///
/// integrated by forward Euler over the control period. With the exact model and
/// `eta_hat = 0` it is computed-torque control; an error that persists drives `eta_hat`
/// until the uncertainty is cancelled (integral action on `s`).
#[derive(Debug, Clone)]
pub struct StbcIntegral {
    gains: StbcIntegralGains,
    eta_hat: Vec3,
}

impl StbcIntegral {
    /// The integral-action variant with `gains`.
    pub fn new(gains: StbcIntegralGains) -> Self {
        Self {
            gains,
            eta_hat: Vec3::zeros(),
        }
    }

    /// The current uncertainty estimate [rad/s²].
    pub fn eta_hat(&self) -> Vec3 {
        self.eta_hat
    }
}

impl Controller for StbcIntegral {
    fn name(&self) -> &'static str {
        "stbc-integral"
    }

    fn reset(&mut self) {
        self.eta_hat = Vec3::zeros();
    }

    fn step(&mut self, m: &Measurement, r: &Reference, t: &Terms) -> Result<Vec3, ModelError> {
        let (z1, z2) = errors(m, r);
        let g = &self.gains;
        let v = g.pd.outer_loop(&z1, &z2, r) - self.eta_hat;
        let tau = finite_torque(computed_torque(t, &v))?;
        let s = z2 + g.b.component_mul(&z1);
        let rate =
            g.ga.component_mul(&(g.p().component_mul(&s) - self.eta_hat * g.leakage));
        self.eta_hat += rate * g.period;
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_model::*;
    use super::*;

    fn gains() -> StbcIntegralGains {
        StbcIntegralGains {
            pd: PdGains::uniform(220.0, 220.0),
            ga: Vec3::repeat(300.0),
            b: Vec3::repeat(5.0),
            upsilon: Vec3::repeat(10.0),
            leakage: 0.0,
            period: 1e-3,
        }
    }

    #[test]
    fn p_solves_the_lyapunov_equation() {
        let g = gains();
        let (b, p, u) = (g.b.x, g.p().x, g.upsilon.x);
        assert!((-b * p - p * b + u).abs() < 1e-12);
    }

    #[test]
    fn zero_error_gives_the_feed_forward() {
        let (m, r) = on_reference();
        let mut c = StbcIntegral::new(gains());
        let tau = c.step(&m, &r, &terms_at(&m)).unwrap();
        assert!((tau - feed_forward(&m, &r)).amax() < 1e-15);
        assert_eq!(c.eta_hat(), Vec3::zeros());
        assert_eq!(c.name(), "stbc-integral");
    }

    #[test]
    fn adaptation_moves_eta_hat_against_the_error() {
        // x ahead of x_d on axis 1 and behind on axis 2: eta_hat grows on axis 1 and falls
        // on axis 2, and the commanded acceleration follows it down and up.
        let (mut m, r) = on_reference();
        m.x.x += 0.01;
        m.x.y -= 0.01;
        let mut c = StbcIntegral::new(gains());
        let first = c.step(&m, &r, &terms_at(&m)).unwrap();
        assert!(c.eta_hat().x > 0.0 && c.eta_hat().y < 0.0 && c.eta_hat().z == 0.0);
        let second = c.step(&m, &r, &terms_at(&m)).unwrap();
        let change = h().lu().solve(&(second - first)).unwrap();
        assert!(change.x < 0.0 && change.y > 0.0, "{change}");
        // And by Ga·P·s·T per tick: s = B·z1 = 0.05, P = 1, so 300 · 0.05 · 1e-3 = 0.015,
        // twice.
        assert!((c.eta_hat().x - 0.03).abs() < 1e-12);
    }

    #[test]
    fn leakage_decays_the_estimate_without_error() {
        let (m, r) = on_reference();
        let mut c = StbcIntegral::new(StbcIntegralGains {
            leakage: 0.5,
            ..gains()
        });
        c.eta_hat = Vec3::repeat(1.0);
        c.step(&m, &r, &terms_at(&m)).unwrap();
        assert!((c.eta_hat().x - (1.0 - 300.0 * 0.5 * 1e-3)).abs() < 1e-12);
    }
}
