//! Allocation-free runtime for a 3-RCC spherical parallel manipulator (SPM).
//!
//! This crate is what a control loop links: the [`Model`] interface that both the
//! generated closed-form model and the numeric nalgebra reference implement, the pose
//! checks they share, the adapter that makes generated code a [`Model`], the controllers,
//! the ankle's linear predictive model, the momentum observer and the RLPM, and a
//! fixed-step RK4 integrator. The simulator, its seeded noise, the plant-side ankle and
//! the run's metrics are `rsp-sim`'s: nothing here draws random numbers.
//!
//! Conventions (binding, from the project's model specification):
//! - SI units and radians everywhere; degrees never cross this crate's API.
//! - `x = [phi, theta, psi]` are the platform's intrinsic XYZ Euler angles [rad],
//!   `Q(x) = Rx(phi)·Ry(theta)·Rz(psi)`.
//! - `tau` are the three actuator torques [N·m], right-handed about the actuated axes
//!   `u_i`, so that `tau · thetadot` is the input power.
//! - Matrices are `nalgebra` fixed-size types; a 3×3 matrix's row `i` belongs to limb `i`
//!   wherever rows are per limb (`J_sigma`, `J_p`, `J_a`).
//!
//! With the default `std` feature off the crate is `no_std` and needs no allocator: a
//! Cortex-M firmware links it as it is (`embedded/` is one). The elementary functions then
//! come from `libm` through [`Real`] (and nalgebra's from simba's libm); with `std` they
//! are the host's.

#![cfg_attr(not(any(feature = "std", test)), no_std)]

pub mod batch;
pub mod bounds;
pub mod checks;
pub mod control;
pub mod error;
pub mod friction;
pub mod generated;
pub mod integrate;
pub mod lanes;
pub mod model;
mod poly;
pub mod real;
pub mod regressor;
pub mod resistance;
pub mod safety;
pub mod types;

pub use checks::Limits;
pub use error::{Check, ModelError};
pub use generated::GeneratedModel;
pub use lanes::Lanes;
pub use model::{Acceleration, Dynamics, Kinematics, Model, Terms, ThroughTerms};
pub use nalgebra;
pub use real::{Real, Scalar};
pub use types::{Mat3, Vec3};
