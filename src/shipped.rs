//! The shipped generated model: one module per `generated/*.json`, emitted by `build.rs`.
//!
//! `ankle_3rcc` is the default robot with its parameters baked in;
//! `ankle_3rcc_parametric` takes the parameter vector (`ModelParams::to_vector`) as input,
//! so that one compiled function serves perturbed models. Each has the free functions of
//! its graph (`ik`, `jacobians`, `dynamics`, `terms`, `terms_direct`, `forward_dynamics`;
//! the parametric one also `forward_dynamics_prelude` and `forward_dynamics_hoisted`) and
//! `model()`, an `rsp_runtime::Model`.

include!(concat!(env!("OUT_DIR"), "/generated_models.rs"));

use crate::params::ModelParams;

/// The generated parametric model evaluated with the parameters of `params`.
pub fn parametric(params: &ModelParams) -> ankle_3rcc_parametric::Model {
    ankle_3rcc_parametric::model(params.to_vector(), params.limits)
}
