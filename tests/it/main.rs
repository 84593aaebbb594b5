//! The model layer's tests against independent truths: the numeric reference, finite
//! differences, energy and power balance, the ARAS robot's ADAMS torques, the contract
//! between the graphs and the emitted code, the batch lanes and the model files.

mod aras_adams;
mod base_parameters;
mod baselines;
mod batch;
mod bench_inputs;
mod contract;
mod dynamics;
mod exact_length;
mod forward_dynamics;
mod generated;
mod geometry_change;
mod kinematics;
mod mjcf;
mod model_file;
mod regressor;
mod workspace_box;
