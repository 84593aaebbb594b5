//! What the simulator asks of the plant: its forward dynamics at the RK4 stages of one or
//! many runs at once, so that a plant can answer them in one batch.

use rsp_runtime::{Acceleration, Model, ModelError, Vec3};

/// The plant's forward dynamics at one RK4 stage of one run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Query {
    /// The run's index in its [`crate::Lockstep`] (0 for a [`crate::Simulation`]): which
    /// robot, for a plant that holds one per run.
    pub run: usize,
    /// Pose [rad].
    pub x: Vec3,
    /// Rate [rad/s].
    pub xdot: Vec3,
    /// Net actuator torques [N·m]: the held command plus the disturbance at the stage.
    pub tau: Vec3,
    /// External moment on the platform [N·m] (about O, world frame).
    pub moment: Vec3,
}

/// The plant of one or many runs.
pub trait Plant {
    /// `answers[i]` is the forward dynamics of run `queries[i].run`'s plant at
    /// `queries[i]`, what [`Model::forward_dynamics`] computes (to within the plant's own
    /// rounding: a batch's lanes are not bit for bit the scalar function), with its
    /// errors; both slices have the same length. Called once per RK4 stage with every run
    /// still integrating; allocates nothing. An answer must not depend on the other
    /// queries of the call, or runs would depend on the runs beside them.
    fn forward_dynamics(
        &mut self,
        queries: &[Query],
        answers: &mut [Result<Acceleration, ModelError>],
    );
}

/// One [`Model`] as the plant of every run, a query at a time.
#[derive(Debug, Clone, Copy)]
pub struct Shared<'a, P>(pub &'a P);

impl<P: Model> Plant for Shared<'_, P> {
    fn forward_dynamics(
        &mut self,
        queries: &[Query],
        answers: &mut [Result<Acceleration, ModelError>],
    ) {
        for (q, a) in queries.iter().zip(answers) {
            *a = self.0.forward_dynamics(&q.x, &q.xdot, &q.tau, &q.moment);
        }
    }
}
