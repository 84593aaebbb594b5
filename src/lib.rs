//! rspm: the dynamics of a 3-RCC spherical parallel manipulator (an ankle-rehabilitation
//! robot), its model files, and the numeric nalgebra reference that generated code is
//! checked against.
//!
//! See `README.md` for the workflow and `docs/` for the formats.

pub mod bench;
pub mod exact;
pub mod experiment;
pub mod generated;
pub mod mjcf;
pub mod model_file;
pub mod numeric;
pub mod output;
pub mod params;
pub mod plant;
pub mod precision;
pub mod problems;
pub mod regen;
pub mod replay;
pub mod report;
pub mod scenario;
pub mod study;
pub mod suite;
pub mod sweep;
pub mod tde;
pub mod text;
pub mod workspace;

pub use numeric::NumericModel;
pub use params::ModelParams;
pub use rsp_runtime;
pub use rsp_sim;
