//! The model layer of rspm: the dynamics of a 3-RCC spherical parallel manipulator (an
//! ankle-rehabilitation robot) as model files, the numeric nalgebra reference, and the
//! shipped generated model that `build.rs` emits from `generated/*.json`; with the MuJoCo
//! export of a model file, its regeneration through the pinned CasADi, and the f32 error
//! table of the generated model.
//!
//! It depends on `rsp-runtime` (the model interface it implements) and `rsp-codegen` (the
//! emitter, at build time and for `regen`), nothing above. `docs/model.md` describes the
//! model; `docs/architecture.md` the crates.

pub mod base_parameters;
pub mod bench_inputs;
pub mod bounded_read;
pub mod exact_length;
pub mod f32_error;
pub mod mjcf;
pub mod model_file;
pub mod numeric;
pub mod params;
pub mod problems;
pub mod regen;
pub mod regressor;
pub mod shipped;
pub mod tde_stability;
pub mod workspace_box;

pub use numeric::NumericModel;
pub use params::ModelParams;
pub use rsp_runtime;
