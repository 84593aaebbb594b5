//! Shared pieces of the tests, checked by the tests that use them: a constant-torque
//! controller, a linear plant whose motion has a closed form, short-run settings, and the bit
//! patterns of a sample for bit-for-bit comparisons.

use rsp_runtime::control::{Controller, Measurement, Reference};
use rsp_runtime::{Dynamics, Kinematics, Mat3, Model, ModelError, Terms, Vec3};
use rsp_sim::{MeasurementModel, Sample, Settings};

/// Commands the same torques [N·m] on every tick, whatever it measures.
pub struct Constant(pub Vec3);

impl Controller for Constant {
    fn name(&self) -> &'static str {
        "constant"
    }

    fn reset(&mut self) {}

    fn step(&mut self, _: &Measurement, _: &Reference, _: &Terms) -> Result<Vec3, ModelError> {
        Ok(self.0)
    }
}

/// Three decoupled mass–spring–dampers `m·xddot + c·xdot + k·x = tau`: `H = m·I`,
/// `C = c·I`, `G(x) = k·x`, `J_a = I`. Not a robot: a plant whose motion has a closed form.
#[derive(Debug, Clone, Copy)]
pub struct Linear {
    /// `m` [N·m·s²/rad].
    pub mass: f64,
    /// `c` [N·m·s/rad].
    pub damping: f64,
    /// `k` [N·m/rad].
    pub stiffness: f64,
}

impl Linear {
    /// A free mass: `m·xddot = tau`.
    pub fn free(mass: f64) -> Self {
        Self {
            mass,
            damping: 0.0,
            stiffness: 0.0,
        }
    }
}

impl Model for Linear {
    fn kinematics(&self, _: &Vec3) -> Result<Kinematics, ModelError> {
        Ok(Kinematics {
            j_sigma: Mat3::identity(),
            j_a: Mat3::identity(),
            e: Mat3::identity(),
            ..Kinematics::default()
        })
    }

    fn dynamics(&self, x: &Vec3, _: &Vec3) -> Result<Dynamics, ModelError> {
        Ok(Dynamics {
            h: Mat3::identity() * self.mass,
            c: Mat3::identity() * self.damping,
            g: x * self.stiffness,
            hdot: Mat3::zeros(),
        })
    }

    fn terms(&self, x: &Vec3, xdot: &Vec3) -> Result<Terms, ModelError> {
        Ok(Terms {
            h: Mat3::identity() * self.mass,
            c_xdot: xdot * self.damping,
            g: x * self.stiffness,
            hdot_xdot: Vec3::zeros(),
            j_sigma: Mat3::identity(),
            j_a: Mat3::identity(),
        })
    }
}

/// 1 kHz, `substeps` RK4 steps per period, `duration` [s], no torque limit, a ±1 rad box,
/// pose and rate measured.
pub fn settings(duration: f64, substeps: usize) -> Settings {
    Settings {
        period: 1e-3,
        substeps,
        duration,
        torque_limit: None,
        workspace: Vec3::repeat(1.0),
        measurement: MeasurementModel::PoseAndRate,
    }
}

/// Every number of a sample as its bits (so that `-0.0` and `0.0`, or two NaNs, are told
/// apart), then whether it carries an estimate (1) or not (0).
pub fn bits(s: &Sample) -> Vec<u64> {
    let mut v = vec![s.t.to_bits(), s.resistance.to_bits()];
    let vectors = [s.x_d, s.x, s.e, s.xdot, s.tau, s.disturbance, s.external];
    for w in vectors {
        v.extend(w.iter().map(|c| c.to_bits()));
    }
    if let Some(e) = s.estimate {
        v.extend(
            e.predicted
                .iter()
                .chain(e.observed.iter())
                .map(|c| c.to_bits()),
        );
    }
    v.push(u64::from(s.estimate.is_some()));
    v
}
