//! What the simulator asks of the controllers' models: the per-tick bundle
//! ([`rsp_runtime::Terms`]) of every run of a group at once, so that the models can be
//! evaluated in one batch.

use rsp_runtime::{ModelError, Terms, Vec3};

/// The controllers' models of a group's runs (lane `i` run `i`), evaluated together once
/// per tick. For each run it holds a model of, it computes what that run's own model's
/// [`rsp_runtime::Model::terms`] returns, bit for bit: a run's numbers must not depend on
/// whether its model was evaluated here or alone, nor on the other runs.
pub trait Bundles {
    /// Whether it evaluates run `lane`'s model (the others evaluate their own).
    fn holds(&self, lane: usize) -> bool;

    /// Asks for run `lane`'s bundle at the measured `x` [rad], `xdot` [rad/s] at the next
    /// [`Bundles::evaluate`].
    fn ask(&mut self, lane: usize, x: &Vec3, xdot: &Vec3);

    /// Evaluates the runs asked since the last call, `answers[lane]` each (the others left
    /// as they were), and asks none. Allocates nothing.
    fn evaluate(&mut self, answers: &mut [Result<Terms, ModelError>]);
}
