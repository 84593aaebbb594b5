//! The control loop of a 3-RCC ankle rehabilitation robot as a Cortex-M firmware runs it:
//! `no_std`, no allocator, no panic path but one unreachable bounds check in nalgebra's LU
//! (`docs/embedded.md`). Every tick evaluates the generated closed-form model of
//! `generated/ankle-3rcc.json` once, in `f64` or `f32` (`terms`: `H`, `C·xdot`, `G`,
//! `Hdot·xdot`, `J_sigma`, `J_a`) and hands it to the self-tuning backstepping controller
//! (STBC, the paper's "PC") wrapped with the RLPM: the ankle's linear predictive model and
//! the momentum observer of its residual (Eq. 69). The reference pose's actuator angles
//! come from the generated inverse kinematics (`ik`), for the drive's position limits.
//!
//! Gains are the project's Table III/V values (`rsp-experiment/src/scenario/gains.rs`,
//! `scenarios/table5-case4.toml`) at a 1 kHz tick. SI units and radians throughout.
//!
//! This library is what the image (`src/main.rs`) runs; it builds for any target, which is
//! the fallback `no_std` check where the Cortex-M target cannot be installed.

#![no_std]

#[cfg(test)]
extern crate std;
#[cfg(test)]
mod std_agreement;

use core::fmt;

use rsp_runtime::control::{Controller, Measurement, PdGains, Reference, Stbc, StbcGains};
use rsp_runtime::resistance::{Compensated, Lpm, MomentumObserver};
use rsp_runtime::{GeneratedModel, Model, ModelError, Real, Scalar, Vec3};

/// The generated model, parameters baked in (`rsp_gen_macros::model!`): each function
/// generic over `rsp_runtime::Real`, whose methods are libm's here.
pub mod ankle {
    rsp_gen_macros::model!("../../generated/ankle-3rcc.json", model_interface = true);
}

/// The control tick [s] (1 kHz).
pub const PERIOD: f64 = 1e-3;

/// The controller: STBC with the RLPM.
pub type Controller3Rcc = Compensated<Stbc>;

/// The model, the controller and its observer: everything a tick needs, no heap.
/// The model is evaluated in the precision `S` (`f64`, or `f32` for a single-precision
/// FPU); the controller, the observer and the plant-side quantities stay `f64`.
pub struct ControlLoop<S: Scalar + Default = f64> {
    model: GeneratedModel<ankle::Functions<S>>,
    controller: Controller3Rcc,
}

impl<S: Scalar + Default> Default for ControlLoop<S> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Scalar + Default> ControlLoop<S> {
    /// The loop with the project's gains: STBC (Table III: `Kp = Kd = 220·I`,
    /// `Ga = 300·I`; `B = 20·I` [1/s], `Upsilon = 40·I` [1/s²], `epsilon = 0.2` [rad/s²]),
    /// the LPM of Table V case 4 (`F_r0 = −2 N·m`, `K_df = 0.1`, `K_pf = 0.55` N·m/deg) and
    /// the observer gain `50·I` [1/s].
    #[must_use]
    pub fn new() -> Self {
        let gains = StbcGains {
            pd: PdGains::uniform(220.0, 220.0),
            ga: Vec3::repeat(300.0),
            b: Vec3::repeat(20.0),
            upsilon: Vec3::repeat(40.0),
            epsilon: 0.2,
            period: PERIOD,
        };
        let degrees_per_radian = 180.0 / core::f64::consts::PI;
        let lpm = Lpm {
            f_r0: -2.0,
            k_df: 0.1 * degrees_per_radian,
            k_pf: 0.55 * degrees_per_radian,
        };
        let observer = MomentumObserver::new(Vec3::repeat(50.0), PERIOD);
        Self {
            model: GeneratedModel::new(ankle::Functions::default(), ankle::LIMITS),
            controller: Compensated::rlpm(Stbc::new(gains), lpm, observer, "stbc+rlpm"),
        }
    }

    /// One tick: the actuator torques [N·m] for the measured pose `x` [rad] and rate `xdot`
    /// [rad/s] at time `t` [s], tracking `reference`. A pose the model rejects (unreachable,
    /// singular, non-finite) is an error, and the drive should hold.
    ///
    /// # Errors
    /// The model's or the controller's [`ModelError`].
    pub fn tick(
        &mut self,
        t: f64,
        x: Vec3,
        xdot: Vec3,
        reference: &Reference,
    ) -> Result<Vec3, ModelError> {
        let terms = self.model.terms(&x, &xdot)?;
        let measured = Measurement { t, x, xdot };
        self.controller.step(&measured, reference, &terms)
    }

    /// The actuated joint angles `Theta_i` [rad] of the pose `x` [rad] (the generated `ik`),
    /// for the drives' position limits.
    ///
    /// # Errors
    /// A pose the model rejects.
    pub fn joint_angles(&self, x: &Vec3) -> Result<Vec3, ModelError> {
        Ok(self.model.kinematics(x)?.theta)
    }

    /// The observer's estimate of the ankle's resistance torques [N·m] at the last tick
    /// (the LPM's prediction plus the residual).
    #[must_use]
    pub fn resistance_estimate(&self) -> Vec3 {
        self.controller
            .external_torque_estimate()
            .map_or(Vec3::zeros(), |e| e.total())
    }
}

/// Ticks of [`agreement_ticks`].
pub const AGREEMENT_TICKS: u32 = 200;

/// The reference of the image's loop at time `t` [s]: a 0.2 Hz dorsiflexion of ±10°.
#[must_use]
pub fn reference(t: f64) -> Reference {
    const AMPLITUDE: f64 = 10.0 * core::f64::consts::PI / 180.0;
    const OMEGA: f64 = 2.0 * core::f64::consts::PI * 0.2;
    let (s, c) = (Real::sin(OMEGA * t), Real::cos(OMEGA * t));
    Reference {
        x: Vec3::new(0.0, AMPLITUDE * s, 0.0),
        xdot: Vec3::new(0.0, AMPLITUDE * OMEGA * c, 0.0),
        xddot: Vec3::new(0.0, -AMPLITUDE * OMEGA * OMEGA * s, 0.0),
    }
}

/// [`AGREEMENT_TICKS`] ticks of a fresh [`ControlLoop`] on the reference from its peak
/// dorsiflexion (t = 1.25 s), measured off it by a decaying error of 6 to 9° on every axis
/// (so that the STBC's adaptation and the observer move, and the poses reach the angles
/// where two math libraries' last bits differ), each tick's outcome handed to `out`. The
/// same IEEE-754 operations wherever it runs, so a Cortex-M image (under QEMU,
/// `scripts/embedded.sh`) and the host print the same bits. The model is evaluated in
/// `S`.
pub fn agreement_ticks<S: Scalar + Default>(mut out: impl FnMut(Tick)) {
    let mut control = ControlLoop::<S>::new();
    for k in 0..AGREEMENT_TICKS {
        let t = 1.25 + f64::from(k) * PERIOD;
        let r = reference(t);
        let decay = Real::exp(-f64::from(k) * PERIOD / 0.1);
        let error = Vec3::new(0.12, 0.15, -0.10) * decay;
        let x = r.x + error;
        let xdot = r.xdot - error / 0.1;
        let outcome = control
            .tick(t, x, xdot, &r)
            .map(|tau| (tau, control.resistance_estimate()));
        out(Tick { k, outcome });
    }
}

/// One tick's outcome: its torques and the resistance estimate [N·m], or the error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// The tick's number.
    pub k: u32,
    /// `(tau, resistance estimate)` or why the tick failed.
    pub outcome: Result<(Vec3, Vec3), ModelError>,
}

/// `k`, then each value's IEEE-754 bits in hexadecimal (exact) and in decimal.
impl fmt::Display for Tick {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:4}", self.k)?;
        match &self.outcome {
            Ok((tau, resistance)) => {
                for v in tau.iter().chain(resistance.iter()) {
                    write!(f, " {:016x}", v.to_bits())?;
                }
                write!(f, "  tau {:.6e} {:.6e} {:.6e}", tau.x, tau.y, tau.z)
            }
            Err(e) => write!(f, " error: {e}"),
        }
    }
}
