//! The shipped generated model: one module per `generated/*.json`, emitted by `build.rs`.
//!
//! `ankle_3rcc` is the default robot with its parameters baked in;
//! `ankle_3rcc_parametric` takes the parameter vector (`ModelParams::to_vector`) as input,
//! so that one compiled function serves perturbed models. Each has the free functions of
//! its graph (`ik`, `jacobians`, `dynamics`, `terms`, `terms_direct`, `forward_dynamics`;
//! the parametric one also `forward_dynamics_prelude` and `forward_dynamics_hoisted`) and
//! `model()`, an `rsp_runtime::Model`.
//!
//! The models' methods (`Functions<f64>` and `Functions<f32>`) are compiled here, once
//! (`rsp_codegen::Emitter::instantiated`), and so are the batch kernels the simulator runs,
//! the plant's ([`forward_dynamics_hoisted_batch`]) and the controllers' models'
//! ([`terms_batch`]): the crates above call them rather than compile their own copies. The
//! generic free functions and kernels stay generic, for code that wants them inlined.

include!(concat!(env!("OUT_DIR"), "/generated_models.rs"));

use rsp_runtime::batch::{self, DispatchError, Width};

use crate::params::ModelParams;

/// The generated parametric model evaluated with the parameters of `params`.
pub fn parametric(params: &ModelParams) -> ankle_3rcc_parametric::Model {
    ankle_3rcc_parametric::model(params.to_vector(), params.limits)
}

/// The parametric `forward_dynamics` with its parameter-only part (`pre`) read per state.
pub type HoistedKernel = ankle_3rcc_parametric::ForwardDynamicsHoistedKernel;
/// [`HoistedKernel`]'s flattened inputs: `x`, `xdot`, `tau`, `moment` (3 each), then `pre`.
pub const HOISTED_INPUTS: usize = 110;
/// [`HoistedKernel`]'s flattened outputs: `xddot` (3), `j_a` (9), then the diagnostics.
pub const HOISTED_OUTPUTS: usize = 27;

/// [`HoistedKernel`] over a batch of `len` states at `width`
/// (`rsp_runtime::batch::run_at`, whose buffer layout it takes).
///
/// # Errors
/// Buffers that do not hold `len` states, or a width the running CPU cannot execute.
pub fn forward_dynamics_hoisted_batch(
    width: Width,
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), DispatchError> {
    batch::run_at::<HoistedKernel, HOISTED_INPUTS, HOISTED_OUTPUTS>(width, len, input, output)
}

/// The parametric `terms` (the controllers' per-tick bundle), the parameter vector read per
/// state.
pub type TermsKernel = ankle_3rcc_parametric::TermsKernel;
/// [`TermsKernel`]'s flattened inputs: `x`, `xdot` (3 each), then `p`.
pub const TERMS_INPUTS: usize = 6 + crate::params::PARAMETER_COUNT;
/// [`TermsKernel`]'s flattened outputs: `h` (9), `c_xdot`, `g`, `hdot_xdot` (3 each),
/// `j_sigma`, `j_a` (9 each), then the diagnostics.
pub const TERMS_OUTPUTS: usize = 51;

/// [`TermsKernel`] over a batch of `len` states at `width` (as
/// [`forward_dynamics_hoisted_batch`]).
///
/// # Errors
/// Buffers that do not hold `len` states, or a width the running CPU cannot execute.
pub fn terms_batch(
    width: Width,
    len: usize,
    input: &[f64],
    output: &mut [f64],
) -> Result<(), DispatchError> {
    batch::run_at::<TermsKernel, TERMS_INPUTS, TERMS_OUTPUTS>(width, len, input, output)
}

/// The parametric dynamics regressor `Y` (`regressor`), the parameter vector read per
/// state: what `rspm bench` times as a batch.
pub type RegressorKernel = ankle_3rcc_parametric::RegressorKernel;
/// [`RegressorKernel`]'s flattened inputs: `x`, `xdot`, `xddot` (3 each), then `p`.
pub const REGRESSOR_INPUTS: usize = 9 + crate::params::PARAMETER_COUNT;
/// [`RegressorKernel`]'s flattened outputs: `y` (3×36), then the diagnostics.
pub const REGRESSOR_OUTPUTS: usize = 3 * rsp_runtime::regressor::STANDARD_PARAMETER_COUNT + 15;
