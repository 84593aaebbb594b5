//! The experiment layer of rspm: scenario files ([`scenario`]), the closed-loop runs of the
//! controllers on them ([`run`]), the batch plant that answers every run's RK4 stages in
//! one call ([`batch_plant`]), a run's result files ([`results`]) and output folders
//! written all or nothing ([`output`]).
//!
//! It depends on the model layer (`rsp-model`), the runtime and the simulator, nothing
//! above: the studies and the command build on it.

pub mod batch_plant;
pub mod batch_terms;
pub mod error;
pub mod output;
pub mod parallel;
pub mod results;
pub mod run;
pub mod scenario;
mod screen;
pub use error::Error;
