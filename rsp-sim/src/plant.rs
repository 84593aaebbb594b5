//! What the simulator asks of the plant: its forward dynamics at one RK4 stage of every run
//! of a group at once, in columns (lane `i` is run `i`), so that a plant can answer them in
//! one batch and check them column by column.

use rsp_runtime::{Acceleration, Mat3, Model, ModelError, Vec3};

/// The inputs of a stage: `x`, `xdot`, `tau`, `moment`, three columns each.
pub const STAGE_INPUTS: usize = 12;
/// The outputs of a stage: `xddot` (three columns), then `J_a` (nine, column-major).
pub const STAGE_OUTPUTS: usize = 12;

/// The plant's forward dynamics at one RK4 stage of one run: one lane of a [`Stage`].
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

/// One RK4 stage of a group of runs: [`STAGE_INPUTS`] columns of one value per run, and
/// which runs are asked (those still integrating their period).
#[derive(Debug, Clone, PartialEq)]
pub struct Stage {
    lanes: usize,
    asked: Vec<bool>,
    /// Column `k` is `input[k * lanes..(k + 1) * lanes]`: `x`, `xdot`, `tau`, `moment`.
    input: Vec<f64>,
}

impl Stage {
    /// A stage of `lanes` runs, none asked.
    pub fn new(lanes: usize) -> Self {
        Self {
            lanes,
            asked: vec![false; lanes],
            input: vec![0.0; STAGE_INPUTS * lanes],
        }
    }

    /// The number of runs (lanes).
    pub fn lanes(&self) -> usize {
        self.lanes
    }

    /// Whether each run is asked.
    pub fn asked(&self) -> &[bool] {
        &self.asked
    }

    /// The runs asked, in index order.
    pub fn asked_lanes(&self) -> impl Iterator<Item = usize> + '_ {
        self.asked
            .iter()
            .enumerate()
            .filter_map(|(i, a)| a.then_some(i))
    }

    /// Input column `k` (`0..STAGE_INPUTS`: `x`, `xdot`, `tau`, `moment`, three each);
    /// empty past the last.
    pub fn column(&self, k: usize) -> &[f64] {
        self.input
            .get(k * self.lanes..(k + 1) * self.lanes)
            .unwrap_or_default()
    }

    /// All the input columns, one after another.
    pub fn columns(&self) -> &[f64] {
        &self.input
    }

    /// Run `lane`'s query (zeros past the last lane).
    pub fn query(&self, lane: usize) -> Query {
        let at = |k: usize| {
            self.input
                .get(k * self.lanes + lane)
                .copied()
                .unwrap_or(0.0)
        };
        let v = |c: usize| Vec3::new(at(c), at(c + 1), at(c + 2));
        Query {
            run: lane,
            x: v(0),
            xdot: v(3),
            tau: v(6),
            moment: v(9),
        }
    }

    /// Asks `query` of run `query.run` (nothing past the last lane).
    pub fn ask(&mut self, query: &Query) {
        let lane = query.run;
        let Some(asked) = self.asked.get_mut(lane) else {
            return;
        };
        *asked = true;
        let values = [query.x, query.xdot, query.tau, query.moment];
        let values = values.iter().flat_map(|v| v.iter());
        for (column, v) in self.input.chunks_exact_mut(self.lanes).zip(values) {
            if let Some(slot) = column.get_mut(lane) {
                *slot = *v;
            }
        }
    }

    /// Asks no run.
    pub fn clear(&mut self) {
        self.asked.fill(false);
    }

    /// The asked flags and the input columns, to fill the stage.
    pub(crate) fn parts_mut(&mut self) -> (&mut [bool], &mut [f64]) {
        (&mut self.asked, &mut self.input)
    }
}

/// A plant's answers at a [`Stage`]: [`STAGE_OUTPUTS`] columns of one value per run (what
/// [`Model::forward_dynamics`] returns, `xddot` then `J_a`), and each asked run's status.
/// A run not asked, or refused, has no meaningful columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Answers {
    lanes: usize,
    output: Vec<f64>,
    status: Vec<Result<(), ModelError>>,
}

impl Answers {
    /// Room for `lanes` runs' answers.
    pub fn new(lanes: usize) -> Self {
        Self {
            lanes,
            output: vec![0.0; STAGE_OUTPUTS * lanes],
            status: vec![Ok(()); lanes],
        }
    }

    /// Output column `k` (`0..STAGE_OUTPUTS`); empty past the last.
    pub fn column(&self, k: usize) -> &[f64] {
        self.output
            .get(k * self.lanes..(k + 1) * self.lanes)
            .unwrap_or_default()
    }

    /// Each run's status: `Ok` where its columns hold its answer.
    pub fn status(&self) -> &[Result<(), ModelError>] {
        &self.status
    }

    /// The output columns and the statuses, for a plant that writes them column by column.
    pub fn parts_mut(&mut self) -> (&mut [f64], &mut [Result<(), ModelError>]) {
        (&mut self.output, &mut self.status)
    }

    /// Sets run `lane`'s answer (nothing past the last lane).
    pub fn set(&mut self, lane: usize, answer: Result<Acceleration, ModelError>) {
        let Some(status) = self.status.get_mut(lane) else {
            return;
        };
        *status = answer.map(|a| {
            let values = a.xddot.iter().chain(a.j_a.iter());
            for (column, v) in self.output.chunks_exact_mut(self.lanes).zip(values) {
                if let Some(slot) = column.get_mut(lane) {
                    *slot = *v;
                }
            }
        });
    }

    /// Run `lane`'s answer, as [`Model::forward_dynamics`] returns it (`None` past the
    /// last lane).
    pub fn get(&self, lane: usize) -> Option<Result<Acceleration, ModelError>> {
        let status = self.status.get(lane)?;
        let at = |k: usize| self.column(k).get(lane).copied().unwrap_or(f64::NAN);
        Some(status.map(|()| Acceleration {
            xddot: Vec3::new(at(0), at(1), at(2)),
            j_a: self.j_a(lane),
        }))
    }

    /// Run `lane`'s `J_a` (column-major in the columns).
    pub fn j_a(&self, lane: usize) -> Mat3 {
        let at = |k: usize| self.column(k).get(lane).copied().unwrap_or(f64::NAN);
        Mat3::from_fn(|r, c| at(3 + 3 * c + r))
    }
}

/// The plant of one or many runs.
pub trait Plant {
    /// Answers every run `stage` asks: what [`Model::forward_dynamics`] of that run's
    /// plant computes at its query (to within the plant's own rounding: a batch's lanes
    /// are not bit for bit the scalar function), with its errors. Called once per RK4
    /// stage with every run still integrating; allocates nothing. An answer must not
    /// depend on the other runs of the stage, or runs would depend on the runs beside
    /// them.
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers);
}

impl<P: Plant + ?Sized> Plant for &mut P {
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers) {
        (**self).forward_dynamics(stage, answers);
    }
}

/// One [`Model`] as the plant of every run, a query at a time.
#[derive(Debug, Clone, Copy)]
pub struct Shared<'a, P>(pub &'a P);

impl<P: Model> Plant for Shared<'_, P> {
    fn forward_dynamics(&mut self, stage: &Stage, answers: &mut Answers) {
        for lane in stage.asked_lanes() {
            let q = stage.query(lane);
            answers.set(
                lane,
                self.0.forward_dynamics(&q.x, &q.xdot, &q.tau, &q.moment),
            );
        }
    }
}
