//! Closed-loop simulation of a 3-RCC spherical parallel manipulator: what surrounds a
//! control loop in an experiment, not what a control loop links (that is `rsp-runtime`).
//!
//! - [`Simulation`]: the plant integrated by RK4 under a [`rsp_runtime::control::Controller`]
//!   at a fixed control period, with zero-order hold (docs/model.md §9); [`Lockstep`]: many such
//!   [`Run`]s stepped together, so that a [`Plant`] answers all their RK4 stages at once
//!   and [`Bundles`] all their controllers' models at each tick.
//! - [`Noise`]: seeded measurement noise, so that a run is reproducible bit for bit.
//! - [`Trajectory`], [`Disturbance`]: the desired motion and the actuator disturbances.
//! - [`Ankle`]: the plant-side ankle, the "actual" resistance the LPM predicts.
//! - [`Metrics`]: the figures reported per run.
//! - [`faults`]: faults injected into a run (sensor, actuators, patient, timing, reference).
//!
//! Physics in SI and radians, as in `rsp-runtime`. Degrees appear at two labelled edges:
//! the [`Ankle`]'s coefficients, in the units of the paper's Table V (N·m/deg, the field
//! docs say so), and the [`Metrics`]' error figures (`*_deg`), as the paper's tables
//! report them.

mod ankle;
mod bundles;
mod disturbance;
pub mod faults;
mod lockstep;
mod metrics;
mod noise;
mod plant;
mod simulation;
mod trajectory;

pub use ankle::Ankle;
pub use bundles::Bundles;
pub use disturbance::{Disturbance, Pulse, Sine};
pub use lockstep::Lockstep;
pub use metrics::{Metrics, MetricsAccumulator};
pub use noise::{Noise, Sensor};
pub use plant::{Answers, Plant, Query, STAGE_INPUTS, STAGE_OUTPUTS, Shared, Stage};
pub use rsp_runtime;
pub use simulation::{Instability, MeasurementModel, Outcome, Run, Sample, Settings, Simulation};
pub use trajectory::{Sinusoid, Trajectory};
