//! The control loop of a 3-RCC ankle rehabilitation robot as a Cortex-M firmware runs it:
//! `no_std`, no allocator, nothing that panics. Every tick evaluates the generated
//! closed-form model of `generated/ankle-3rcc.json` once (`terms`: `H`, `C·xdot`, `G`,
//! `Hdot·xdot`, `J_sigma`, `J_a`) and hands it to the self-tuning backstepping controller
//! (STBC, the paper's "PC") wrapped with the RLPM: the ankle's linear predictive model and
//! the momentum observer of its residual (Eq. 69). The reference pose's actuator angles
//! come from the generated inverse kinematics (`ik`), for the drive's position limits.
//!
//! Gains are the project's Table III/V values (`src/scenario/gains.rs`,
//! `scenarios/table5-case4.toml`) at a 1 kHz tick. SI units and radians throughout.
//!
//! This library is what the image (`src/main.rs`) runs; it builds for any target, which is
//! the fallback `no_std` check where the Cortex-M target cannot be installed.

#![no_std]

use rsp_runtime::control::{Controller, Measurement, PdGains, Reference, Stbc, StbcGains};
use rsp_runtime::resistance::{Compensated, Lpm, MomentumObserver};
use rsp_runtime::{GeneratedModel, Model, ModelError, Vec3};

/// The generated model, parameters baked in (`rsp_gen_macros::model!`).
pub mod ankle {
    // The f64 code emitted today calls `a.sqrt()`, `a.sin()`, `a.cos()` and
    // `a.atan2(b)`: std's inherent methods, which a `no_std` crate does not have. With the
    // runtime's scalar trait in scope those calls resolve to its methods instead, which
    // are libm's without std.
    #[allow(unused_imports)]
    use rsp_runtime::Real as _;

    rsp_gen_macros::model!("../../generated/ankle-3rcc.json", model_interface = true);
}

/// The control tick [s] (1 kHz).
pub const PERIOD: f64 = 1e-3;

/// The controller: STBC with the RLPM.
pub type Controller3Rcc = Compensated<Stbc>;

/// The model, the controller and its observer: everything a tick needs, in static memory.
pub struct ControlLoop {
    model: GeneratedModel<ankle::Functions>,
    controller: Controller3Rcc,
}

impl Default for ControlLoop {
    fn default() -> Self {
        Self::new()
    }
}

impl ControlLoop {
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
        let per_degree = 180.0 / core::f64::consts::PI;
        let lpm = Lpm {
            f_r0: -2.0,
            k_df: 0.1 * per_degree,
            k_pf: 0.55 * per_degree,
        };
        let observer = MomentumObserver::new(Vec3::repeat(50.0), PERIOD);
        Self {
            model: ankle::model(),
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
