//! The control loop of a 3-RCC ankle rehabilitation robot as a Cortex-M firmware runs it:
//! `no_std`, no allocator, no panic path but one unreachable bounds check in nalgebra's LU
//! (`docs/embedded.md`). Every tick evaluates the generated closed-form model of
//! `generated/ankle-3rcc.json` once, in `f64` or `f32` (`terms`: `H`, `C·xdot`, `G`,
//! `Hdot·xdot`, `J_sigma`, `J_a`) and hands it to the self-tuning backstepping controller
//! (STBC, the paper's "PC") wrapped with the RLPM: the ankle's linear predictive model and
//! the momentum observer of its residual (Eq. 69). The safety supervisor
//! (`rsp_runtime::safety`, docs/safety.md) stands between the controller and the drives,
//! enforcing the patient's profile: it checks every measurement and torque, shapes the
//! torques inside the profile, and stops and holds on a fault until [`ControlLoop::reset`].
//! The reference pose's actuator angles come from the generated inverse kinematics
//! (`ik`), for the drive's position limits.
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

pub mod profile;

use core::fmt;

use rsp_runtime::control::{Controller, Measurement, PdGains, Reference, Stbc, StbcGains};
use rsp_runtime::integrate::rk4;
use rsp_runtime::resistance::{Compensated, Lpm, MomentumObserver};
use rsp_runtime::safety::{Decision, Profile, ProfileError, ResetRefused, Settings, Supervisor};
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

/// The model, the controller with its observer, and the supervisor: everything a tick
/// needs, no heap. The model is evaluated in the precision `S` (`f64`, or `f32` for a
/// single-precision FPU); the controller, the observer, the supervisor and the plant-side
/// quantities stay `f64`.
pub struct ControlLoop<S: Scalar + Default = f64> {
    model: GeneratedModel<ankle::Functions<S>>,
    controller: Controller3Rcc,
    supervisor: Supervisor,
}

impl<S: Scalar + Default> ControlLoop<S> {
    /// The loop with the project's gains: STBC (Table III: `Kp = Kd = 220·I`,
    /// `Ga = 300·I`; `B = 20·I` [1/s], `Upsilon = 40·I` [1/s²], `epsilon = 0.2` [rad/s²]),
    /// the LPM of Table V case 4 (`F_r0 = −2 N·m`, `K_df = 0.1`, `K_pf = 0.55` N·m/deg) and
    /// the observer gain `50·I` [1/s]; the supervisor enforcing `profile` with its default
    /// settings at the 1 kHz tick (`Settings::at_period`).
    ///
    /// # Errors
    /// The profile's first invalid field ([`Profile::validate`], in the workspace box of
    /// [`profile::workspace`]).
    pub fn new(profile: Profile) -> Result<Self, ProfileError> {
        profile.validate(&profile::workspace())?;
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
        Ok(Self {
            model: GeneratedModel::new(ankle::Functions::default(), ankle::LIMITS),
            controller: Compensated::rlpm(Stbc::new(gains), lpm, observer, "stbc+rlpm"),
            supervisor: Supervisor::new(profile, Settings::at_period(PERIOD)),
        })
    }

    /// One tick: the supervisor's decision for the measured pose `x` [rad] and rate `xdot`
    /// [rad/s] at time `t` [s], tracking `reference`. Its torques [N·m] go to the drives
    /// whatever its state: the controller's (shaped to the profile where needed), or a
    /// stop's and a hold's once it has found a fault (a pose the model rejects, a
    /// measurement that is late, frozen, jumping or non-finite, a limit passed).
    pub fn tick(&mut self, t: f64, x: Vec3, xdot: Vec3, reference: &Reference) -> Decision {
        let measured = Measurement { t, x, xdot };
        self.supervisor
            .tick(&self.model, &mut self.controller, &measured, reference)
    }

    /// Resumes running after a stop (an operator's explicit reset) at the measurement
    /// `(t, x, xdot)`, which must be valid, inside the hard range and at rest; the
    /// controller starts afresh.
    ///
    /// # Errors
    /// Why the supervisor refuses, the state unchanged.
    pub fn reset(&mut self, t: f64, x: Vec3, xdot: Vec3) -> Result<(), ResetRefused> {
        self.supervisor.reset(&Measurement { t, x, xdot })?;
        self.controller.reset();
        Ok(())
    }

    /// The supervisor, for its state, its first fault and its interaction estimate.
    #[must_use]
    pub fn supervisor(&self) -> &Supervisor {
        &self.supervisor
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
pub const AGREEMENT_TICKS: u32 = 300;

/// The agreement tick whose reading of theta is [`SPIKE`] off.
pub const SPIKE_TICK: u32 = 150;

/// The spike [rad] (3°).
pub const SPIKE: f64 = 3.0 * core::f64::consts::PI / 180.0;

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

/// [`AGREEMENT_TICKS`] ticks of a fresh [`ControlLoop`] enforcing the example profile, in
/// closed loop with the generated model as the plant (`f64`, one RK4 step per tick under
/// the torques sent), each tick's outcome handed to `out`. The platform starts at rest
/// 6 to 9° off the reference at its peak dorsiflexion (t = 1.25 s) on every axis, so that
/// the supervisor shapes the first ticks, the STBC's adaptation and the observers move,
/// and the poses reach the angles where two math libraries' last bits differ; at
/// [`SPIKE_TICK`] theta reads [`SPIKE`] off, a jump the supervisor stops on, then holds.
/// The same IEEE-754 operations wherever it runs, so a Cortex-M image (under QEMU,
/// `scripts/embedded.sh`) and the host print the same bits. The controller's model is
/// evaluated in `S`. It ends early only where the plant's model refuses a pose.
pub fn agreement_ticks<S: Scalar + Default>(mut out: impl FnMut(Tick)) {
    let Ok(mut control) = ControlLoop::<S>::new(profile::example()) else {
        return;
    };
    let plant = GeneratedModel::new(ankle::Functions::<f64>::default(), ankle::LIMITS);
    let start = 1.25;
    let r0 = reference(start);
    let mut state = Vec6::from_iterator(
        (r0.x + Vec3::new(0.12, 0.15, -0.10))
            .iter()
            .chain(r0.xdot.iter())
            .copied(),
    );
    for k in 0..AGREEMENT_TICKS {
        let t = start + f64::from(k) * PERIOD;
        let (x, xdot) = split(&state);
        let seen = if k == SPIKE_TICK {
            x + Vec3::new(0.0, SPIKE, 0.0)
        } else {
            x
        };
        let decision = control.tick(t, seen, xdot, &reference(t));
        out(Tick {
            k,
            x,
            decision,
            resistance: control.resistance_estimate(),
            interaction: control
                .supervisor()
                .interaction()
                .unwrap_or_else(Vec3::zeros),
        });
        let zero = Vec3::zeros();
        let step = rk4(t, &state, PERIOD, |_, y| {
            let (x, xdot) = split(y);
            let a = plant.forward_dynamics(&x, &xdot, &decision.tau, &zero)?;
            Ok::<_, ModelError>(Vec6::from_iterator(
                xdot.iter().chain(a.xddot.iter()).copied(),
            ))
        });
        match step {
            Ok(next) => state = next,
            Err(_) => return,
        }
    }
}

/// The plant's state `(x, xdot)`.
type Vec6 = rsp_runtime::nalgebra::SVector<f64, 6>;

fn split(y: &Vec6) -> (Vec3, Vec3) {
    (y.fixed_rows::<3>(0).into(), y.fixed_rows::<3>(3).into())
}

/// One tick's outcome.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// The tick's number.
    pub k: u32,
    /// The plant's pose at the tick [rad].
    pub x: Vec3,
    /// The supervisor's decision: the torques sent [N·m], its state, the fault it found.
    pub decision: Decision,
    /// The controller's resistance estimate [N·m] (the LPM's prediction plus the residual).
    pub resistance: Vec3,
    /// The supervisor's interaction estimate [N·m] (zero before its first).
    pub interaction: Vec3,
}

/// `k`, each value's IEEE-754 bits in hexadecimal (exact): the torques, the resistance and
/// interaction estimates, the pose; the supervisor's state and fault; the torques in
/// decimal.
impl fmt::Display for Tick {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:4}", self.k)?;
        let tau = &self.decision.tau;
        for v in [tau, &self.resistance, &self.interaction, &self.x] {
            for c in v.iter() {
                write!(f, " {:016x}", c.to_bits())?;
            }
        }
        let fault = self.decision.fault.as_ref().map_or("-", |e| e.name());
        write!(
            f,
            " {} {fault}  tau {:.6e} {:.6e} {:.6e}",
            self.decision.state.name(),
            tau.x,
            tau.y,
            tau.z
        )
    }
}
