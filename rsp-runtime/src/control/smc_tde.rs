//! Sliding-mode control with time-delay estimation and an adaptive switching gain
//! (docs/model.md §8, the paper's ref. [47]).

use super::{Controller, Measurement, PdGains, Reference, errors, finite_torque, sat};
use crate::error::ModelError;
use crate::model::{Model, Terms};
use crate::types::{Mat3, Vec3};

/// The adaptive switching gain `K_hat` [rad/s²], per axis, of Plestan, Shtessel,
/// Brégeault and Poznyak, "New methodologies for adaptive sliding mode control",
/// Int. J. Control 83(9):1907–1919, 2010 (the law Baek, Jin and Han, IEEE TIE 63(6), 2016,
/// build on and compare against; Baek's own law was not available to this project):
///
/// `dK_i/dt = Kbar_i·|sigma_i|·sign(|sigma_i| − eps_i)` if `K_i > mu_i`, else `mu_i`,
///
/// so the gain grows while `sigma_i` is outside the vicinity `eps_i` of the sliding
/// manifold and shrinks inside it, never below the floor `mu_i`. Forward Euler per tick:
/// tick `k` applies `K(k)`, then `K(k+1) = max(K(k) + T·dK/dt(k), mu)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveSwitching {
    /// `K_hat(0)` [rad/s²].
    pub initial: Vec3,
    /// `Kbar` [1/s²]: `dK/dt = Kbar·|sigma|` [rad/s³] away from the vicinity.
    pub rate: Vec3,
    /// `eps`, the vicinity of the sliding manifold [rad/s] (the unit of `sigma`).
    pub vicinity: Vec3,
    /// `mu`, the floor of `K_hat` [rad/s²]; at or below it `K_hat` grows at `mu`
    /// read in [rad/s³], as in Plestan et al.
    pub floor: Vec3,
}

impl AdaptiveSwitching {
    /// The same constants on every axis: `initial` [rad/s²], `rate` [1/s²], `vicinity`
    /// [rad/s], `floor` [rad/s²].
    pub fn uniform(initial: f64, rate: f64, vicinity: f64, floor: f64) -> Self {
        Self {
            initial: Vec3::repeat(initial),
            rate: Vec3::repeat(rate),
            vicinity: Vec3::repeat(vicinity),
            floor: Vec3::repeat(floor),
        }
    }

    /// `K(k+1)` from `K(k)` and `sigma(k)` over `period` [s].
    fn advance(&self, k: &Vec3, sigma: &Vec3, period: f64) -> Vec3 {
        // Per axis over (K, |sigma|, Kbar, eps, mu), without indexing.
        let grown = k.zip_zip_map(sigma, &self.rate, |k, s, rate| (k, s.abs(), rate));
        let limits = self.vicinity.zip_map(&self.floor, |eps, mu| (eps, mu));
        grown.zip_map(&limits, |(k, s, rate), (eps, mu)| {
            let dk = if k > mu {
                let sign = if s > eps {
                    1.0
                } else if s < eps {
                    -1.0
                } else {
                    0.0
                };
                rate * s * sign
            } else {
                mu
            };
            (k + period * dk).max(mu)
        })
    }
}

/// Gains of [`SmcTde`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmcTdeGains {
    /// `Kp` [1/s²], `Kd` [1/s] (Table III: 175·I each).
    pub pd: PdGains,
    /// Sliding surface `sigma = A z1 + z2` [rad/s], `A` [1/s] diagonal (Table III: I).
    pub a: Vec3,
    /// `Mbar` [N·m·s²/rad], the constant inertia of the time-delay estimate: a full 3×3
    /// matrix, not diagonal (docs/model.md §8: every diagonal choice breaks TDE's stability
    /// condition `|I − H⁻¹ Mbar|₂ < 1` on this robot). See [`mbar_at_home`].
    pub mbar: Mat3,
    /// The adaptive switching gain `K_hat`.
    pub switching: AdaptiveSwitching,
    /// Boundary-layer half-width `Phi` [rad/s] of the element-wise `sat(sigma/Phi)`.
    pub boundary_layer: Vec3,
    /// The control period `L = T` [s]: the delay, and the step of the backward difference
    /// and of the gain's adaptation.
    pub period: f64,
}

/// `scale·Ĥ(x = 0)` [N·m·s²/rad], the controller model's inertia at home: the `Mbar` of
/// [`SmcTdeGains`] (docs/model.md §8; `docs/controllers.md` gives the measured margin of
/// `|I − H⁻¹ Mbar|₂ < 1` for each `scale`).
pub fn mbar_at_home(model: &impl Model, scale: f64) -> Result<Mat3, ModelError> {
    if !scale.is_finite() {
        return Err(ModelError::NonFiniteInput {
            input: "scale",
            index: 0,
        });
    }
    Ok(model.terms(&Vec3::zeros(), &Vec3::zeros())?.h * scale)
}

/// SMC with time-delay estimation (docs/model.md §8, ref. [47]): no model, only a constant `Mbar`,
///
/// `tau(t) = Mbar·u(t) + N_hat(t)`, `N_hat(t) = tau(t − L) − Mbar·xddot(t − L)`,
/// `u = xddot_d − Kd z2 − Kp z1 − K_hat ⊙ sat(sigma/Phi)`, `sigma = A z1 + z2`,
///
/// with `L` one control period, `xddot(t − L) = (xdot(t) − xdot(t − L)) / L` from the
/// measured rates (so the measurement noise reaches the torque amplified by `Mbar/L`), and
/// `K_hat` the [`AdaptiveSwitching`] gain. Everything but `Mbar·xddot` (Coriolis, gravity,
/// the rest of the inertia, disturbances, external torques) is taken from the previous
/// tick; the `Terms` argument of [`Controller::step`] is ignored.
///
/// First tick (no history): `tau(−L) = 0` and `xdot(−L) = xdot(0)`, so `N_hat(0) = 0` and
/// `tau(0) = Mbar·u(0)`; from the second tick on the estimate is the delayed one. The same
/// holds after [`Controller::reset`].
#[derive(Debug, Clone)]
pub struct SmcTde {
    gains: SmcTdeGains,
    /// `xdot(t − L)` [rad/s] and `tau(t − L)` [N·m].
    previous_xdot: Vec3,
    previous_tau: Vec3,
    /// Whether a tick has been taken since construction or reset.
    started: bool,
    /// `K_hat` [rad/s²].
    k_hat: Vec3,
}

impl SmcTde {
    /// SMC+TDE with `gains`.
    pub fn new(gains: SmcTdeGains) -> Self {
        Self {
            gains,
            previous_xdot: Vec3::zeros(),
            previous_tau: Vec3::zeros(),
            started: false,
            k_hat: gains.switching.initial,
        }
    }

    /// The switching gain `K_hat` [rad/s²] the next tick applies.
    pub fn switching_gain(&self) -> Vec3 {
        self.k_hat
    }
}

impl Controller for SmcTde {
    fn name(&self) -> &'static str {
        "smc-tde"
    }

    fn reset(&mut self) {
        self.started = false;
        self.previous_xdot = Vec3::zeros();
        self.previous_tau = Vec3::zeros();
        self.k_hat = self.gains.switching.initial;
    }

    fn step(&mut self, m: &Measurement, r: &Reference, _: &Terms) -> Result<Vec3, ModelError> {
        let (z1, z2) = errors(m, r);
        let g = &self.gains;
        let sigma = g.a.component_mul(&z1) + z2;
        let u = g.pd.outer_loop(&z1, &z2, r)
            - self.k_hat.component_mul(&sat(&sigma, &g.boundary_layer));
        let (xdot_prev, tau_prev) = if self.started {
            (self.previous_xdot, self.previous_tau)
        } else {
            (m.xdot, Vec3::zeros())
        };
        let xddot_prev = (m.xdot - xdot_prev) / g.period;
        let n_hat = tau_prev - g.mbar * xddot_prev;
        let tau = finite_torque(g.mbar * u + n_hat)?;
        self.previous_xdot = m.xdot;
        self.previous_tau = tau;
        self.started = true;
        self.k_hat = g.switching.advance(&self.k_hat, &sigma, g.period);
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::super::test_model::*;
    use super::*;

    /// `Mbar` = the toy model's (non-symmetric) `H`; `K_hat(0) = (0.5, 0.5, 0.1)`,
    /// `Kbar = 100/s²`, `eps = 0.01 rad/s`, `mu = 0.1`, `Phi = 1 rad/s`, `T = 1 ms`.
    fn gains() -> SmcTdeGains {
        SmcTdeGains {
            pd: PdGains::uniform(175.0, 175.0),
            a: Vec3::repeat(1.0),
            mbar: h(),
            switching: AdaptiveSwitching {
                initial: Vec3::new(0.5, 0.5, 0.1),
                ..AdaptiveSwitching::uniform(0.1, 100.0, 0.01, 0.1)
            },
            boundary_layer: Vec3::repeat(1.0),
            period: 1e-3,
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).amax() < 1e-12
    }

    #[test]
    fn zero_error_on_the_first_tick_gives_mbar_xddot_d() {
        // No history: N_hat = 0, and sigma = 0 so u = xddot_d. The model's terms (here the
        // toy's, with C xdot and G non-zero) are not used.
        let (m, r) = on_reference();
        let mut c = SmcTde::new(gains());
        let tau = c.step(&m, &r, &terms_at(&m)).unwrap();
        assert!(close(tau, h() * r.xddot), "{tau}");
        assert_eq!(c.name(), "smc-tde");
    }

    #[test]
    fn the_first_tick_applies_the_initial_gain() {
        // z1 = 0, z2 = sigma = (0.5, 0.005, 0.005) rad/s, inside Phi = 1: sat = sigma.
        // u − xddot_d = −Kd z2 − K_hat(0) ⊙ sigma
        // = (−87.5 − 0.25, −0.875 − 0.0025, −0.875 − 0.0005) = (−87.75, −0.8775, −0.8755).
        let (mut m, r) = on_reference();
        m.xdot += Vec3::new(0.5, 0.005, 0.005);
        let tau = SmcTde::new(gains())
            .step(&m, &r, &Terms::default())
            .unwrap();
        let u = h().lu().solve(&tau).unwrap() - r.xddot;
        assert!(close(u, Vec3::new(-87.75, -0.8775, -0.8755)), "{u}");
    }

    #[test]
    fn the_delayed_estimate_recovers_an_unmodelled_torque_after_one_tick() {
        // Plant: Mbar·xddot + n = tau, n constant and unknown. Tick 0 applies tau0 and the
        // plant accelerates at xddot0 = Mbar⁻¹(tau0 − n) for one period, so
        // xdot1 = xdot0 + T·xddot0. Tick 1: xddot(t − L) = (xdot1 − xdot0)/T = xddot0, and
        // N_hat = tau0 − Mbar·xddot0 = tau0 − (tau0 − n) = n. With zero error at tick 1,
        // sigma = 0, u = xddot_d, and tau1 = Mbar·xddot_d + n.
        let (m0, r) = on_reference();
        let mut c = SmcTde::new(gains());
        let tau0 = c.step(&m0, &r, &Terms::default()).unwrap();
        let n = Vec3::new(0.3, -0.1, 0.2);
        let xddot0 = h().lu().solve(&(tau0 - n)).unwrap();
        let m1 = Measurement {
            t: m0.t + 1e-3,
            x: m0.x,
            xdot: m0.xdot + xddot0 * 1e-3,
        };
        let r1 = Reference { xdot: m1.xdot, ..r };
        let tau1 = c.step(&m1, &r1, &Terms::default()).unwrap();
        assert!((tau1 - (h() * r.xddot + n)).amax() < 1e-12, "{tau1}");
    }

    #[test]
    fn the_gain_grows_outside_the_vicinity_and_shrinks_inside_never_below_the_floor() {
        // sigma = (0.5, 0.005, 0.005) rad/s, eps = 0.01, Kbar = 100, T = 1e-3, mu = 0.1.
        // Tick 0: axis 1 outside: 0.5 + 1e-3·100·0.5 = 0.55;
        //         axis 2 inside: 0.5 − 1e-3·100·0.005 = 0.4995;
        //         axis 3 at the floor (K = mu, not > mu): 0.1 + 1e-3·0.1 = 0.1001.
        // Tick 1: 0.60; 0.4990; 0.1001 − 0.0005 = 0.0996 < mu, so the floor 0.1.
        let (mut m, r) = on_reference();
        m.xdot += Vec3::new(0.5, 0.005, 0.005);
        let mut c = SmcTde::new(gains());
        assert_eq!(c.switching_gain(), Vec3::new(0.5, 0.5, 0.1));
        c.step(&m, &r, &Terms::default()).unwrap();
        assert!(close(c.switching_gain(), Vec3::new(0.55, 0.4995, 0.1001)));
        c.step(&m, &r, &Terms::default()).unwrap();
        assert!(close(c.switching_gain(), Vec3::new(0.60, 0.4990, 0.1)));
        c.reset();
        assert_eq!(c.switching_gain(), Vec3::new(0.5, 0.5, 0.1));
    }

    #[test]
    fn mbar_at_home_is_the_scaled_model_inertia() {
        let mbar = mbar_at_home(&Toy, 0.5).unwrap();
        assert!((mbar - h() * 0.5).amax() < 1e-15);
        assert!(mbar_at_home(&Toy, f64::NAN).is_err());
    }

    #[test]
    fn a_non_finite_rate_is_an_error_not_a_panic() {
        let (mut m, r) = on_reference();
        let mut c = SmcTde::new(gains());
        c.step(&m, &r, &Terms::default()).unwrap();
        m.xdot.z = f64::INFINITY;
        assert!(c.step(&m, &r, &Terms::default()).is_err());
    }
}
