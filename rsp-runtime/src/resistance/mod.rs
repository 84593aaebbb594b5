//! The ankle's resistance torque (the paper's Section 7, docs/model.md §7).
//!
//! The plant's "actual" ankle, a torque–angle law with hysteresis, is the simulator's
//! (`rsp_sim::Ankle`); a control loop has only the models below.
//!
//! - [`Lpm`]: the controller's linear predictive model of it (Eqs. 58-59).
//! - [`MomentumObserver`]: the residual observer of Eq. (60).
//! - [`Compensated`]: a controller with the LPM alone, or with the RLPM (LPM plus the
//!   observer's residual, Eq. 69), subtracted from its torques.
//!
//! The ankle exerts on the platform the moment `m = [0, −F_r, 0]` (world frame) with
//! `F_r` about the sagittal axis y: a positive `F_r` resists dorsiflexion. Its joint-space
//! image is `tau_ext = J_a^-T m` (Eq. 59), so the plant obeys
//! `H xddot + C xdot + G = tau + tau_ext`.

mod compensated;
mod lpm;
mod observer;

pub use compensated::Compensated;
pub use lpm::Lpm;
pub use observer::MomentumObserver;

use crate::error::ModelError;
use crate::model::solve;
use crate::types::{Mat3, Vec3};

/// The platform moment [N·m] of a sagittal resistance `f_r` [N·m]: `[0, −f_r, 0]`.
pub fn sagittal_moment(f_r: f64) -> Vec3 {
    Vec3::new(0.0, -f_r, 0.0)
}

/// The joint torques [N·m] equivalent to a platform moment `m` [N·m]: `J_a^-T m`.
pub fn joint_image(j_a: &Mat3, m: &Vec3) -> Result<Vec3, ModelError> {
    solve(&j_a.transpose(), m, "tau_ext")
}
