//! The self-tuning backstepping controller (the paper's "PC", Section 6, Eqs. 44-56), as
//! docs/model.md §8 binds it.

use super::{Controller, Measurement, PdGains, Reference, computed_torque, errors, finite_torque};
use crate::error::ModelError;
use crate::model::Terms;
use crate::real::Real;
use crate::types::Vec3;

/// Gains of [`Stbc`], diagonal.
///
/// Units: `h = P^T zbar` enters the commanded acceleration directly (Eq. 53), so `P` is in
/// [1/s], `Upsilon` in [1/s²], and `h`, `eta_hat` and `epsilon` in [rad/s²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StbcGains {
    /// `Kp` [1/s²], `Kd` [1/s] (Table III: 220·I each).
    pub pd: PdGains,
    /// Adaptation gain `Ga` [1/s] of `d(eta_hat)/dt = 2·Ga·h` (Eq. 54; Table III: 300·I).
    pub ga: Vec3,
    /// `B` [1/s], diagonal positive definite (Eq. 46): the virtual control
    /// `phi(z1) = −B z1` (Eq. 44) and `zbar = z2 + B z1` (Eq. 47).
    pub b: Vec3,
    /// `Upsilon` [1/s²], diagonal positive definite: `P = Upsilon (2B)⁻¹` solves
    /// `(−B)^T P + P (−B) = −Upsilon` (Eq. 50).
    pub upsilon: Vec3,
    /// Boundary of the norm switch of Eq. (53) [rad/s², the unit of `h`]:
    /// `sat(h) = h/|h|` for `|h| > epsilon`, `h/epsilon` inside. Must be positive.
    pub epsilon: f64,
    /// The control period [s] over which the adaptation law is integrated.
    pub period: f64,
}

impl StbcGains {
    /// `P = Upsilon (2B)⁻¹` [1/s] (diagonal, so `P^T = P`), the solution of Eq. (50).
    pub fn p(&self) -> Vec3 {
        self.upsilon.component_div(&(self.b * 2.0))
    }
}

/// How Eq. (53)'s product `eta_hat {h/|h|}` of two vectors is read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StbcReading {
    /// `|eta_hat|·sat(h)`, `|eta_hat|` the Euclidean norm: the reading under which the
    /// paper's Lyapunov step (Eq. 55) holds (docs/model.md §8). This is `stbc`.
    Norm,
    /// `eta_hat ⊙ sat(h)`, component by component: a finding, not the law. The term
    /// `−eta_hat_i·sat(h)_i` has the sign of `h_i`, i.e. is positive feedback, wherever
    /// `eta_hat_i < 0` (docs/model.md §8: it leaves the workspace in every Table IV scenario).
    /// This is `stbc-elementwise`.
    Elementwise,
}

/// Self-tuning backstepping control (docs/model.md §8, Eqs. 44-56):
///
/// - `zbar = z2 + B z1` (Eqs. 44, 47), `h = P^T zbar`, `P = Upsilon (2B)⁻¹` (Eq. 50);
/// - `sat(h) = h/|h|` if `|h| > epsilon`, else `h/epsilon` (Euclidean norm);
/// - `delta_a = −h − |eta_hat|·sat(h)` (Eq. 53);
/// - `tau = Ĥ(xddot_d − Kd z2 − Kp z1 + delta_a) + Ĉ xdot + Ĝ` (Eq. 56);
/// - `d(eta_hat)/dt = 2·Ga·h`, `eta_hat(0) = 0` (Eq. 54), by forward Euler over the
///   period: tick `k` applies `eta_hat(k)`, then
///   `eta_hat(k+1) = eta_hat(k) + 2·Ga·h(k)·T`.
///
/// [`Stbc::elementwise`] builds the element-wise reading of Eq. (53) instead.
#[derive(Debug, Clone)]
pub struct Stbc {
    gains: StbcGains,
    /// `gains.p()`, once.
    p: Vec3,
    reading: StbcReading,
    /// `eta_hat` [rad/s²].
    eta_hat: Vec3,
}

impl Stbc {
    /// The STBC with `gains` (`stbc`, the norm reading).
    pub fn new(gains: StbcGains) -> Self {
        Self::with_reading(gains, StbcReading::Norm)
    }

    /// The element-wise reading of Eq. (53) (`stbc-elementwise`), a finding: unstable.
    pub fn elementwise(gains: StbcGains) -> Self {
        Self::with_reading(gains, StbcReading::Elementwise)
    }

    /// The STBC with `gains` and Eq. (53) read as `reading`.
    pub fn with_reading(gains: StbcGains, reading: StbcReading) -> Self {
        Self {
            gains,
            p: gains.p(),
            reading,
            eta_hat: Vec3::zeros(),
        }
    }

    /// The reading of Eq. (53).
    pub fn reading(&self) -> StbcReading {
        self.reading
    }

    /// The current estimate `eta_hat` [rad/s²].
    pub fn eta_hat(&self) -> Vec3 {
        self.eta_hat
    }
}

impl Controller for Stbc {
    fn name(&self) -> &'static str {
        match self.reading {
            StbcReading::Norm => "stbc",
            StbcReading::Elementwise => "stbc-elementwise",
        }
    }

    fn reset(&mut self) {
        self.eta_hat = Vec3::zeros();
    }

    fn step(&mut self, m: &Measurement, r: &Reference, t: &Terms) -> Result<Vec3, ModelError> {
        let (z1, z2) = errors(m, r);
        let g = &self.gains;
        let zbar = z2 + g.b.component_mul(&z1);
        let h = self.p.component_mul(&zbar);
        // sat(h) = h / max(|h|, epsilon), compared and divided in squares: the norm
        // reading's |eta_hat|·sat(h) = h·sqrt(|eta_hat|² / max(|h|², epsilon²)) takes one
        // square root.
        let (h2, eps2) = (h.norm_squared(), g.epsilon * g.epsilon);
        let denominator2 = if h2 > eps2 { h2 } else { eps2 };
        let switching = match self.reading {
            StbcReading::Norm => h * Real::sqrt(self.eta_hat.norm_squared() / denominator2),
            StbcReading::Elementwise => self.eta_hat.component_mul(&h) / Real::sqrt(denominator2),
        };
        let delta_a = -h - switching;
        let v = g.pd.outer_loop(&z1, &z2, r) + delta_a;
        let tau = finite_torque(computed_torque(t, &v))?;
        self.eta_hat += g.ga.component_mul(&h) * (2.0 * g.period);
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_model::*;
    use super::*;
    use crate::types::Mat3;

    /// `B = 4·I` [1/s], `Upsilon = 20·I` [1/s²], so `P = 20 / (2·4) = 2.5·I` [1/s].
    fn gains(epsilon: f64) -> StbcGains {
        StbcGains {
            pd: PdGains::uniform(220.0, 220.0),
            ga: Vec3::repeat(300.0),
            b: Vec3::repeat(4.0),
            upsilon: Vec3::repeat(20.0),
            epsilon,
            period: 1e-3,
        }
    }

    /// `z1 = (0.001, −0.002, 0.002)` rad, `z2 = 0`: `zbar = B z1 = (0.004, −0.008, 0.008)`,
    /// `h = P zbar = (0.01, −0.02, 0.02)`, `|h| = sqrt(1e-4 + 4e-4 + 4e-4) = 0.03`.
    fn off_reference() -> (Measurement, Reference) {
        let (mut m, r) = on_reference();
        m.x += Vec3::new(0.001, -0.002, 0.002);
        (m, r)
    }

    /// `eta_hat = (2, 2, −1)`, `|eta_hat| = sqrt(4 + 4 + 1) = 3`.
    fn adapted(c: &mut Stbc) {
        c.eta_hat = Vec3::new(2.0, 2.0, -1.0);
    }

    /// The commanded acceleration less `xddot_d`: `H⁻¹(tau − feed-forward)`.
    fn feedback(c: &mut Stbc, m: &Measurement, r: &Reference) -> Vec3 {
        let tau = c.step(m, r, &terms_at(m)).unwrap();
        h().lu().solve(&(tau - feed_forward(m, r))).unwrap()
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).amax() < 1e-12
    }

    #[test]
    fn p_solves_the_lyapunov_equation() {
        let g = StbcGains {
            b: Vec3::new(4.0, 10.0, 0.5),
            upsilon: Vec3::new(20.0, 5.0, 3.0),
            ..gains(1.0)
        };
        // 20/8, 5/20, 3/1.
        assert!(close(g.p(), Vec3::new(2.5, 0.25, 3.0)));
        let (b, p) = (Mat3::from_diagonal(&g.b), Mat3::from_diagonal(&g.p()));
        let residual = (-b).transpose() * p + p * (-b) + Mat3::from_diagonal(&g.upsilon);
        assert!(residual.amax() < 1e-12, "{residual}");
    }

    #[test]
    fn zero_error_gives_the_feed_forward_whatever_eta_hat() {
        // h = 0, so sat(h) = 0/epsilon = 0 and delta_a = 0; eta_hat does not move.
        let (m, r) = on_reference();
        for reading in [StbcReading::Norm, StbcReading::Elementwise] {
            let mut c = Stbc::with_reading(gains(0.05), reading);
            let tau = c.step(&m, &r, &terms_at(&m)).unwrap();
            assert!((tau - feed_forward(&m, &r)).amax() < 1e-15);
            assert_eq!(c.eta_hat(), Vec3::zeros());
            adapted(&mut c);
            let tau = c.step(&m, &r, &terms_at(&m)).unwrap();
            assert!((tau - feed_forward(&m, &r)).amax() < 1e-15);
            assert_eq!(c.eta_hat(), Vec3::new(2.0, 2.0, -1.0));
        }
    }

    #[test]
    fn inside_the_boundary_layer() {
        // |h| = 0.03 <= epsilon = 0.05: sat(h) = h/0.05 = (0.2, −0.4, 0.4);
        // delta_a = −h − 3·sat = (−0.01 − 0.6, 0.02 + 1.2, −0.02 − 1.2) = (−0.61, 1.22, −1.22);
        // −Kp z1 = (−0.22, 0.44, −0.44), so v − xddot_d = (−0.83, 1.66, −1.66).
        let (m, r) = off_reference();
        let mut c = Stbc::new(gains(0.05));
        adapted(&mut c);
        assert!(close(
            feedback(&mut c, &m, &r),
            Vec3::new(-0.83, 1.66, -1.66)
        ));
    }

    #[test]
    fn outside_the_boundary_layer() {
        // |h| = 0.03 > epsilon = 0.02: sat(h) = h/0.03 = (1/3, −2/3, 2/3);
        // delta_a = −h − 3·sat = (−0.01 − 1, 0.02 + 2, −0.02 − 2) = (−1.01, 2.02, −2.02);
        // with −Kp z1, v − xddot_d = (−1.23, 2.46, −2.46).
        let (m, r) = off_reference();
        let mut c = Stbc::new(gains(0.02));
        adapted(&mut c);
        assert!(close(
            feedback(&mut c, &m, &r),
            Vec3::new(-1.23, 2.46, -2.46)
        ));
    }

    #[test]
    fn the_first_tick_applies_eta_hat_zero_then_adapts_by_2_ga_h_t() {
        // Tick 0: eta_hat = 0, so delta_a = −h and v − xddot_d = −Kp z1 − h
        // = (−0.22 − 0.01, 0.44 + 0.02, −0.44 − 0.02) = (−0.23, 0.46, −0.46).
        // Then eta_hat(1) = 2·300·h·1e-3 = 0.6·h = (0.006, −0.012, 0.012).
        let (m, r) = off_reference();
        let mut c = Stbc::new(gains(0.05));
        assert!(close(
            feedback(&mut c, &m, &r),
            Vec3::new(-0.23, 0.46, -0.46)
        ));
        assert!(close(c.eta_hat(), Vec3::new(0.006, -0.012, 0.012)));
        // From eta_hat = (2, 2, −1) the same increment: (2.006, 1.988, −0.988).
        adapted(&mut c);
        feedback(&mut c, &m, &r);
        assert!(close(c.eta_hat(), Vec3::new(2.006, 1.988, -0.988)));
    }

    #[test]
    fn the_elementwise_reading_is_positive_feedback_where_eta_hat_is_negative() {
        // Inside the boundary layer, sat(h) = (0.2, −0.4, 0.4) as above.
        // Norm: −|eta_hat|·sat = −3·sat = (−0.6, 1.2, −1.2), always against h.
        // Element-wise: −eta_hat ⊙ sat = (−2·0.2, −2·(−0.4), −(−1)·0.4) = (−0.4, 0.8, 0.4):
        // against h where eta_hat_i > 0 (axis 1, h_1 > 0; axis 2, h_2 < 0 and eta_hat_2
        // of opposite sign), along h where eta_hat_3 < 0 (h_3 > 0, opposite sign).
        // v − xddot_d = −Kp z1 − h − eta_hat ⊙ sat = (−0.63, 1.26, −0.06).
        let (m, r) = off_reference();
        let mut norm = Stbc::new(gains(0.05));
        let mut elementwise = Stbc::elementwise(gains(0.05));
        adapted(&mut norm);
        adapted(&mut elementwise);
        assert_eq!(
            (norm.name(), elementwise.name()),
            ("stbc", "stbc-elementwise")
        );
        let common = Vec3::new(-0.22 - 0.01, 0.44 + 0.02, -0.44 - 0.02);
        let n = feedback(&mut norm, &m, &r) - common;
        let e = feedback(&mut elementwise, &m, &r) - common;
        assert!(close(n, Vec3::new(-0.6, 1.2, -1.2)));
        assert!(close(e, Vec3::new(-0.4, 0.8, 0.4)));
        let h = Vec3::new(0.01, -0.02, 0.02);
        let along = |s: Vec3, h: Vec3| <[bool; 3]>::from(s.component_mul(&h).map(|p| p > 0.0));
        assert_eq!(along(n, h), [false, false, false]);
        assert_eq!(along(e, h), [false, false, true]);
        // Mirrored error (h → −h, eta_hat kept): axis 3 now has eta_hat_3 and h_3 of the
        // same sign, and the element-wise term is still along h there: it is the sign of
        // eta_hat_i that decides, −(−1)·(−0.4) = −0.4 with h_3 = −0.02.
        let mirrored = Measurement {
            x: r.x * 2.0 - m.x,
            ..m
        };
        adapted(&mut elementwise);
        let e = feedback(&mut elementwise, &mirrored, &r) + common;
        assert!(close(e, Vec3::new(0.4, -0.8, -0.4)));
        assert_eq!(along(e, -h), [false, false, true]);
    }

    #[test]
    fn a_non_finite_measurement_is_an_error_not_a_panic() {
        let (mut m, r) = on_reference();
        m.x.y = f64::NAN;
        let mut c = Stbc::new(gains(0.05));
        assert!(c.step(&m, &r, &terms_at(&on_reference().0)).is_err());
        assert_eq!(c.eta_hat(), Vec3::zeros());
    }
}
