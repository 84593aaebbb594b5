//! FMI 2.0 co-simulation units: the same shared library (`librspm.so`) is the binary of a
//! controller FMU and of a plant FMU (`rspm export-fmu`), which unit it is read from the
//! FMU's `resources/fmu.toml`. docs/fmi.md is the guide.
//!
//! - The **controller**: inputs the measured pose and rates (and the reference, with
//!   `external_reference`), outputs the joint torques and the reference it tracked; the
//!   selected controller's gains are tunable parameters. At each step it computes the
//!   torques from the inputs at the step's start and holds them over the step (a zero-order
//!   hold), behind the scenario's safety supervisor where it has one.
//! - The **plant**: inputs the joint torques and an external moment on the platform,
//!   outputs the true pose and rates and what the scenario's sensor measures of them;
//!   integrated inside by the scenario's RK4 sub-steps, with its ankle and disturbance, as
//!   `rspm simulate` integrates it.
//!
//! A master steps the controller first, then the plant (Gauss–Seidel): the loop of
//! `rspm simulate`, bit for bit.

mod controller;
pub mod description;
pub mod entry;
mod plant;

pub use description::{Kind, UnitFile, model_description};
