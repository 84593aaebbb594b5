//! Controllers: one allocation-free, non-panicking step per control tick.
//!
//! Controllers hold no model: the caller evaluates the controller's model once per tick
//! (`Model::terms` at the measurement) and hands the result to the controller and, where
//! there is one, to the observer.
//!
//! All but SMC+TDE share the computed-torque shape of the paper's Eq. (36),
//! `tau = Ĥ(x)·v + Ĉ(x, xdot)·xdot + Ĝ(x)` with the controller's own model `Ĥ, Ĉ, Ĝ`
//! (perturbed in the uncertainty scenarios), and differ in the acceleration
//! `v = xddot_d − Kd·z2 − Kp·z1 + (robust or adaptive term)`, where `z1 = x − x_d` [rad]
//! and `z2 = xdot − xdot_d` [rad/s] (docs/model.md §8):
//!
//! | controller | name | term |
//! | --- | --- | --- |
//! | [`Ctc`] (computed torque) | `ctc` | none |
//! | [`Smc`] (sliding mode) | `smc` | `−gamma ⊙ sat(sigma/Phi)`, `sigma = A z1 + z2` |
//! | [`Stbc`] (the paper's self-tuning backstepping "PC") | `stbc` | `delta_a = −h − \|eta_hat\|·sat(h)`, `h = P^T (z2 + B z1)` |
//! | [`Stbc::elementwise`] (a finding: unstable) | `stbc-elementwise` | `−h − eta_hat ⊙ sat(h)` |
//! | [`StbcIntegral`] (this project's reconstruction) | `stbc-integral` | `−eta_hat`, integral action on `z2 + B z1` |
//!
//! [`SmcTde`] (`smc-tde`) uses no model: `tau = Mbar·u + tau(t − L) − Mbar·xddot(t − L)`
//! with a constant `Mbar` and `u` the SMC acceleration with an adaptive switching gain.
//!
//! Gains are diagonal (one value per axis, Table III), except `Mbar`.

mod ctc;
mod smc;
mod smc_tde;
mod stbc;
mod stbc_integral;

pub use ctc::Ctc;
pub use smc::{Smc, SmcGains};
pub use smc_tde::{AdaptiveSwitching, SmcTde, SmcTdeGains, mbar_at_home};
pub use stbc::{Stbc, StbcGains, StbcReading};
pub use stbc_integral::{StbcIntegral, StbcIntegralGains};

use crate::error::ModelError;
use crate::model::Terms;
use crate::types::Vec3;

/// The desired motion at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reference {
    /// `x_d` [rad].
    pub x: Vec3,
    /// `xdot_d` [rad/s].
    pub xdot: Vec3,
    /// `xddot_d` [rad/s²].
    pub xddot: Vec3,
}

/// What the controller measures at a tick.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurement {
    /// Time [s].
    pub t: f64,
    /// Pose `x` [rad].
    pub x: Vec3,
    /// Rate `xdot` [rad/s].
    pub xdot: Vec3,
}

/// A controller: once per tick, actuator torques [N·m] from a measurement, the reference,
/// and the controller's model evaluated at the measurement (`Terms`, evaluated once per
/// tick by the caller and shared with the observer). `step` allocates nothing and never
/// panics.
pub trait Controller {
    /// The controller's name as in scenario files and results (`stbc`, `ctc`, …).
    fn name(&self) -> &'static str;

    /// Forgets all internal state (adaptation, delayed samples).
    fn reset(&mut self);

    /// The torques to apply until the next tick; `model` is the controller's model at
    /// `measured`.
    fn step(
        &mut self,
        measured: &Measurement,
        reference: &Reference,
        model: &Terms,
    ) -> Result<Vec3, ModelError>;

    /// The controller's estimate of the external joint torques at its last step, if it
    /// makes one (the resistance-compensating controllers do).
    fn external_torque_estimate(&self) -> Option<ExternalEstimate> {
        None
    }
}

/// An estimate of the external joint torques [N·m]: a model's prediction and what an
/// observer adds to it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalEstimate {
    /// The predictive model's part (the LPM's `J_a^-T m`).
    pub predicted: Vec3,
    /// The observer's residual (zero without one).
    pub observed: Vec3,
}

impl ExternalEstimate {
    /// `predicted + observed`.
    pub fn total(&self) -> Vec3 {
        self.predicted + self.observed
    }
}

/// Proportional and derivative gains, diagonal: `Kp` [1/s²], `Kd` [1/s].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PdGains {
    /// Diagonal of `Kp`.
    pub kp: Vec3,
    /// Diagonal of `Kd`.
    pub kd: Vec3,
}

impl PdGains {
    /// `Kp = kp·I`, `Kd = kd·I`.
    pub fn uniform(kp: f64, kd: f64) -> Self {
        Self {
            kp: Vec3::repeat(kp),
            kd: Vec3::repeat(kd),
        }
    }

    /// `xddot_d − Kp·z1 − Kd·z2`.
    pub fn outer_loop(&self, z1: &Vec3, z2: &Vec3, reference: &Reference) -> Vec3 {
        reference.xddot - self.kp.component_mul(z1) - self.kd.component_mul(z2)
    }
}

/// `(z1, z2) = (x − x_d, xdot − xdot_d)`.
pub fn errors(measured: &Measurement, reference: &Reference) -> (Vec3, Vec3) {
    (measured.x - reference.x, measured.xdot - reference.xdot)
}

/// `Ĥ·v + Ĉ·xdot + Ĝ`.
fn computed_torque(terms: &Terms, v: &Vec3) -> Vec3 {
    terms.h * v + terms.c_xdot + terms.g
}

/// Componentwise saturation of `s/phi` to [−1, 1].
fn sat(s: &Vec3, phi: &Vec3) -> Vec3 {
    s.zip_map(phi, |s, p| (s / p).clamp(-1.0, 1.0))
}

/// `Err(NonFiniteOutput)` unless every torque is finite.
fn finite_torque(tau: Vec3) -> Result<Vec3, ModelError> {
    if tau.iter().all(|t| t.is_finite()) {
        Ok(tau)
    } else {
        Err(ModelError::NonFiniteOutput { output: "tau" })
    }
}

#[cfg(any(test, feature = "test-model"))]
pub mod test_model {
    //! A small exact model for unit tests of code that runs on a [`Model`] (the controllers
    //! here, `rsp-sim`'s simulator): constant, non-symmetric `H`, linear damping and a
    //! pose-dependent `G`. Not a robot; compiled for this crate's tests and, with the
    //! `test-model` feature, for other crates' tests.

    use super::*;
    use crate::model::{Dynamics, Kinematics, Model};
    use crate::real::Real;
    use crate::types::Mat3;

    /// The toy model.
    pub struct Toy;

    /// Its constant inertia matrix.
    pub fn h() -> Mat3 {
        Mat3::new(0.02, 0.003, 0.0, -0.002, 0.025, 0.001, 0.0, 0.004, 0.03)
    }

    impl Model for Toy {
        fn kinematics(&self, _: &Vec3) -> Result<Kinematics, ModelError> {
            Ok(Kinematics::default())
        }

        fn dynamics(&self, x: &Vec3, _: &Vec3) -> Result<Dynamics, ModelError> {
            Ok(Dynamics {
                h: h(),
                c: Mat3::identity() * 0.01,
                g: x.map(|a| 0.5 * Real::sin(a)),
                hdot: Mat3::zeros(),
            })
        }

        fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
            Ok(Terms {
                h: h(),
                c_xdot: xdot * 0.01,
                g: x.map(|a| 0.5 * Real::sin(a)),
                hdot_xdot: Vec3::zeros(),
                j_sigma: Mat3::identity(),
                j_a: Mat3::identity(),
            })
        }
    }

    /// The toy model's terms at a measurement.
    pub fn terms_at(m: &Measurement) -> Terms {
        Toy.terms(&m.x, &m.xdot).unwrap_or_default()
    }

    /// The computed-torque feed-forward `H xddot_d + C xdot + G` at the measurement.
    pub fn feed_forward(m: &Measurement, r: &Reference) -> Vec3 {
        h() * r.xddot + m.xdot * 0.01 + m.x.map(|a| 0.5 * Real::sin(a))
    }

    /// A measurement exactly on the reference.
    pub fn on_reference() -> (Measurement, Reference) {
        let r = Reference {
            x: Vec3::new(0.1, -0.2, 0.05),
            xdot: Vec3::new(0.3, 0.1, -0.2),
            xddot: Vec3::new(1.0, -2.0, 0.5),
        };
        let m = Measurement {
            t: 0.5,
            x: r.x,
            xdot: r.xdot,
        };
        (m, r)
    }
}
