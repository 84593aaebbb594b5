//! Running scenarios. A [`Job`] is one controller of a scenario: the controller on the
//! generated parametric model of the scenario's controller model (in double precision, or
//! in single precision as on a microcontroller without a fast double-precision unit:
//! [`Precision`]), against the plant on the generated parametric model of the true robot
//! (always in double precision), its forward dynamics evaluated on the batch path
//! ([`crate::batch_plant`]). [`run`] makes a job alone, [`run_together`] many in lockstep,
//! their plants in one batch per RK4 stage; a run's numbers are the same alone or together.
//!
//! A run keeps its figures as running sums and a bounded trace for the figures, never the
//! whole record, so memory does not grow with the duration; a caller that wants every
//! sample (the CSV) receives them one at a time.

use rsp_runtime::control::{Controller, Ctc, Smc, SmcTde, Stbc, StbcIntegral};
use rsp_runtime::resistance::{Compensated, Lpm, MomentumObserver};
use rsp_runtime::{Model, ThroughTerms, Vec3};
use rsp_sim::faults::Faults;
use rsp_sim::{Lockstep, Metrics, MetricsAccumulator, Noise, Outcome, Plant, Run, Sample, Shared};

use rsp_model::params::ModelParams;
use rsp_model::shipped::{self, ankle_3rcc_parametric as parametric};

use crate::batch_plant::BatchPlant;
use crate::batch_terms::{BatchTerms, LaneModel};
use crate::scenario::{ControllerKind, Gains, Scenario};

/// The most samples a run keeps for its figures; longer runs keep every k-th.
pub const MAX_TRACE: usize = 20_000;

/// When the observer's tracking starts to count [s]: after its start-up transient.
pub const OBSERVER_SETTLE_S: f64 = 1.0;

/// One controller's run of one scenario.
#[derive(Debug, Clone)]
pub struct RunResult {
    /// The scenario's name.
    pub scenario: String,
    /// The controller.
    pub controller: ControllerKind,
    /// The precision the controller's model was evaluated in.
    pub precision: Precision,
    /// The figures of the run (up to its end or its instability); `None` if not one tick
    /// completed.
    pub metrics: Option<Metrics>,
    /// How well the observer tracked, for the controllers that have one.
    pub observer: Option<ObserverTracking>,
    /// How it ended.
    pub outcome: Outcome,
    /// Every `trace_stride`-th sample, at most [`MAX_TRACE`] (every sample of a 10 s run).
    pub trace: Vec<Sample>,
    /// The stride of `trace` [ticks].
    pub trace_stride: usize,
    /// Wall-clock time the run took (not part of the results: it varies run to run): its
    /// lockstep group's ([`run_together`]; a run made alone is a group of one).
    pub elapsed: std::time::Duration,
}

impl RunResult {
    /// Whether the run reached its end.
    pub fn stable(&self) -> bool {
        matches!(self.outcome, Outcome::Completed)
    }

    /// When it went unstable [s], if it did.
    pub fn unstable_at(&self) -> Option<f64> {
        match self.outcome {
            Outcome::Completed => None,
            Outcome::Unstable { t, .. } => Some(t),
        }
    }

    /// The metrics of a stable run.
    pub fn stable_metrics(&self) -> Option<&Metrics> {
        self.metrics.as_ref().filter(|_| self.stable())
    }
}

/// How well an observer tracked the residual the LPM leaves, after
/// [`OBSERVER_SETTLE_S`]: `rms` the RMS over those ticks of `|estimate − tau_ext|`, `peak`
/// the largest `|tau_ext − predicted|` there [N·m].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObserverTracking {
    /// RMS tracking error [N·m].
    pub rms_nm: f64,
    /// Peak of the residual it should track [N·m].
    pub peak_residual_nm: f64,
}

#[derive(Debug, Default)]
struct TrackingAccumulator {
    sum_sq: f64,
    count: usize,
    peak: f64,
}

impl TrackingAccumulator {
    fn add(&mut self, s: &Sample) {
        if let Some(e) = s.estimate.filter(|_| s.t >= OBSERVER_SETTLE_S) {
            self.sum_sq += (e.total() - s.external).norm_squared();
            self.count += 1;
            self.peak = self.peak.max((s.external - e.predicted).norm());
        }
    }

    fn finish(&self) -> Option<ObserverTracking> {
        (self.count > 0).then(|| ObserverTracking {
            rms_nm: (self.sum_sq / self.count as f64).sqrt(),
            peak_residual_nm: self.peak,
        })
    }
}

/// The precision a controller's model is evaluated in; the plant is always `f64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// Double precision: the generated parametric model (what [`run`] uses).
    #[default]
    F64,
    /// Single precision: its `model_f32` (the measurement rounded to `f32`, the model and
    /// its parameters evaluated in `f32`, the terms widened back to `f64` for the control
    /// law).
    F32,
}

impl Precision {
    /// `f64` or `f32`.
    pub fn name(self) -> &'static str {
        match self {
            Self::F64 => "f64",
            Self::F32 => "f32",
        }
    }
}

/// The run of `controller` in `scenario`.
pub fn find<'a>(
    runs: &'a [RunResult],
    scenario: &str,
    controller: ControllerKind,
) -> Option<&'a RunResult> {
    runs.iter()
        .find(|r| r.scenario == scenario && r.controller == controller)
}

/// Why a run could not start.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// A compensating controller on a scenario without an `[lpm]` table (validation
    /// refuses such a scenario; this guards a hand-built one).
    #[error("scenario `{scenario}`: controller `{controller}` needs an [lpm] table")]
    MissingLpm {
        /// The scenario.
        scenario: String,
        /// The controller.
        controller: &'static str,
    },
}

/// What a run keeps of its samples besides its figures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Record {
    /// A trace of at most [`MAX_TRACE`] samples, for figures and replays.
    #[default]
    Trace,
    /// The figures only (what a sweep keeps of a run).
    FiguresOnly,
}

/// One run: a scenario, one of its controllers, the precision of the controller's model and
/// what the run keeps. Every controller of a scenario sees the same noise.
#[derive(Debug, Clone, Copy)]
pub struct Job<'a> {
    /// The scenario.
    pub scenario: &'a Scenario,
    /// The controller.
    pub controller: ControllerKind,
    /// The precision of the controller's model (the plant's is always `f64`).
    pub precision: Precision,
    /// What the run keeps.
    pub record: Record,
}

impl<'a> Job<'a> {
    /// `controller`'s run of `scenario`, its model in `f64`, traced.
    pub fn new(scenario: &'a Scenario, controller: ControllerKind) -> Self {
        Self {
            scenario,
            controller,
            precision: Precision::F64,
            record: Record::Trace,
        }
    }

    /// This run with the controller's model evaluated in `precision`.
    #[must_use]
    pub fn in_precision(self, precision: Precision) -> Self {
        Self { precision, ..self }
    }

    /// This run keeping its figures only.
    #[must_use]
    pub fn figures_only(self) -> Self {
        Self {
            record: Record::FiguresOnly,
            ..self
        }
    }
}

/// What is handed every sample of a run as it is made (a CSV writer, a test's record).
pub type Observer<'o> = Box<dyn FnMut(&Sample) + 'o>;

/// The observer of a job whose samples nobody reads.
pub fn unobserved() -> Observer<'static> {
    Box::new(|_| {})
}

/// Makes `job` alone, its plant on the batch path.
pub fn run(job: Job) -> Result<RunResult, RunError> {
    run_on(PlantPath::Batch, job, unobserved())
}

/// [`run`], handing every sample to `observe` as it is made.
pub fn run_observed(job: Job, observe: impl FnMut(&Sample)) -> Result<RunResult, RunError> {
    run_on(PlantPath::Batch, job, Box::new(observe))
}

/// The most runs stepped together. A stage's passes over the group's columns and the
/// plant's batch cost less per run the wider the group, up to about this many runs
/// (`rspm bench`'s `lockstep_ms_per_run`, docs/benchmarks.md); a run's numbers do not
/// depend on its group.
pub const LOCKSTEP_RUNS: usize = 64;

/// How the plant's forward dynamics is evaluated at each RK4 stage.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PlantPath {
    /// The generated `forward_dynamics` on the batch path ([`BatchPlant`]; what [`run`]
    /// uses): the same numbers alone as beside other runs.
    #[default]
    Batch,
    /// The generated `forward_dynamics` graph, one scalar call per stage.
    Graph,
    /// The reference formulation: the full `terms` bundle and LU solves
    /// ([`ThroughTerms`]); for checks and benchmarks.
    ThroughTerms,
}

/// The `jobs`, each with the observer of its samples, stepped in lockstep: the plants'
/// forward dynamics of every run still going evaluated in one batch per RK4 stage. Each
/// result is what the job computes alone ([`run`]), bit for bit; its `elapsed` is the
/// group's. The results are in the jobs' order.
pub fn run_together<'s, 'o>(
    jobs: impl IntoIterator<Item = (Job<'s>, Observer<'o>)>,
) -> Vec<Result<RunResult, RunError>> {
    let members = jobs
        .into_iter()
        .map(|(job, observe)| (job, Recorder::of(job, observe)));
    run_batch(members.collect())
}

/// [`run_together`]'s group, on the batch plant (one function for every caller: the
/// lockstep is compiled here, not in each crate that makes runs).
fn run_batch<'s>(members: Vec<(Job<'s>, Recorder<'_>)>) -> Vec<Result<RunResult, RunError>> {
    run_group(BatchPlant::new, members)
}

/// `job` alone with its plant's forward dynamics evaluated by `path` (for checks and
/// benchmarks of the paths), every sample handed to `observe`.
pub fn run_on(path: PlantPath, job: Job, observe: Observer) -> Result<RunResult, RunError> {
    let member = vec![(job, Recorder::of(job, observe))];
    let mut results = match path {
        PlantPath::Batch => run_group(BatchPlant::new, member),
        PlantPath::Graph => {
            let plant = shipped::parametric(&job.scenario.plant);
            run_group(|_| Shared(&plant), member)
        }
        PlantPath::ThroughTerms => {
            let plant = shipped::parametric(&job.scenario.plant);
            let reference = ThroughTerms::new(&plant, job.scenario.plant.friction);
            run_group(|_| Shared(&reference), member)
        }
    };
    results
        .pop()
        .unwrap_or_else(|| unreachable!("run_group returns one result per member"))
}

/// A controller's model in the precision of its run (made once per run): in `f64`, a
/// [`LaneModel`], whose bundle is what the group's [`BatchTerms`] computes for the run; in
/// `f32`, the generated single-precision model, evaluated by the run itself.
fn controller_model(params: &ModelParams, precision: Precision) -> Box<dyn Model> {
    match precision {
        Precision::F64 => Box::new(LaneModel::new(params)),
        Precision::F32 => Box::new(parametric::model_f32(params.to_vector(), params.limits)),
    }
}

/// The `members`' runs, each with its recorder, stepped in lockstep on what `plant` makes
/// of the robots of those whose controller could be built (run `i` on lane `i`); every
/// member's result, in order (`elapsed`: the group's).
fn run_group<'s, P: Plant>(
    plant: impl FnOnce(&[&'s ModelParams]) -> P,
    members: Vec<(Job<'s>, Recorder)>,
) -> Vec<Result<RunResult, RunError>> {
    let started = std::time::Instant::now();
    let (mut built, mut results) = (Vec::new(), Vec::new());
    for (i, (job, rec)) in members.into_iter().enumerate() {
        match boxed_controller(job.scenario, job.controller) {
            Ok(c) => built.push((i, job, c, rec)),
            Err(e) => results.push((i, Err(e))),
        }
    }
    let models: Vec<_> = built
        .iter()
        .map(|(_, job, ..)| controller_model(&job.scenario.controller_model, job.precision))
        .collect();
    let robots: Vec<_> = built
        .iter()
        .map(|(_, job, ..)| &job.scenario.plant)
        .collect();
    let held: Vec<_> = built
        .iter()
        .map(|(_, job, ..)| {
            (job.precision == Precision::F64).then_some(&job.scenario.controller_model)
        })
        .collect();
    let mut recorders = Vec::with_capacity(built.len());
    let mut runs = Vec::with_capacity(built.len());
    let mut done = Vec::with_capacity(built.len());
    for ((i, job, c, rec), model) in built.iter_mut().zip(&models) {
        runs.push(new_run(job.scenario, model.as_ref(), c.as_mut()));
        recorders.push(rec);
        done.push((*i, *job));
    }
    let lockstep = Lockstep::new(plant(&robots), runs).with_bundles(BatchTerms::new(&held));
    let outcomes = lockstep.run(|i, sample| {
        if let Some(r) = recorders.get_mut(i) {
            r.add(sample);
        }
    });
    let elapsed = started.elapsed();
    drop(recorders);
    for (((i, job), (.., rec)), outcome) in done.into_iter().zip(built).zip(outcomes) {
        results.push((i, Ok(rec.result(job, outcome, elapsed))));
    }
    results.sort_by_key(|(i, _)| *i);
    results.into_iter().map(|(_, r)| r).collect()
}

/// What a run keeps of its samples: running figures and a bounded trace; every sample
/// also goes to `observe`.
struct Recorder<'o> {
    metrics: MetricsAccumulator,
    tracking: TrackingAccumulator,
    trace: Vec<Sample>,
    keep_trace: bool,
    stride: usize,
    tick: usize,
    observe: Observer<'o>,
}

impl<'o> Recorder<'o> {
    /// The recorder of `job`'s samples.
    fn of(job: Job, observe: Observer<'o>) -> Self {
        let (ticks, keep_trace) = (job.scenario.ticks(), job.record == Record::Trace);
        let stride = ticks.div_ceil(MAX_TRACE).max(1);
        Self {
            metrics: MetricsAccumulator::default(),
            tracking: TrackingAccumulator::default(),
            trace: Vec::with_capacity(if keep_trace {
                ticks.div_ceil(stride)
            } else {
                0
            }),
            keep_trace,
            stride,
            tick: 0,
            observe,
        }
    }

    /// The result of `job` that this recorded.
    fn result(self, job: Job, outcome: Outcome, elapsed: std::time::Duration) -> RunResult {
        RunResult {
            scenario: job.scenario.name.clone(),
            controller: job.controller,
            precision: job.precision,
            metrics: self.metrics.metrics(),
            observer: self.tracking.finish(),
            outcome,
            trace: self.trace,
            trace_stride: self.stride,
            elapsed,
        }
    }

    fn add(&mut self, s: &Sample) {
        self.metrics.add(s);
        self.tracking.add(s);
        if self.keep_trace && self.tick.is_multiple_of(self.stride) {
            self.trace.push(*s);
        }
        self.tick += 1;
        (self.observe)(s);
    }
}

/// `scenario`'s run of `controller` on `model` (from rest at home).
fn new_run<'a, M: Model + ?Sized, C: Controller + ?Sized>(
    scenario: &'a Scenario,
    model: &'a M,
    controller: &'a mut C,
) -> Run<'a, M, C> {
    let mut run = Run::new(
        model,
        controller,
        (&scenario.trajectory, &scenario.disturbance),
        noise(scenario),
        scenario.settings,
        scenario.ankle,
    );
    if !scenario.faults.is_empty() {
        run = run.with_faults(Faults::new(scenario.faults.clone()));
    }
    match scenario.supervisor() {
        Some(supervisor) => run.supervised(supervisor),
        None => run,
    }
}

/// `controller` as the runs build it for `scenario` (its gains, its LPM and observer): what
/// every run steps, and an object for a loop written elsewhere (the Python bindings'
/// co-simulation).
pub fn boxed_controller(
    scenario: &Scenario,
    controller: ControllerKind,
) -> Result<Box<dyn Controller + Send + Sync>, RunError> {
    build_controller(
        controller,
        &scenario.gains,
        scenario.lpm,
        scenario.settings.period,
    )
    .ok_or_else(|| RunError::MissingLpm {
        scenario: scenario.name.clone(),
        controller: controller.name(),
    })
}

/// `controller` with `gains`, and for the ankle-compensating controllers the LPM and the
/// momentum observer's gain [1/s] `lpm` at control period `period` [s]; `None` for a
/// compensating controller without `lpm`.
pub fn build_controller(
    controller: ControllerKind,
    gains: &Gains,
    lpm: Option<(Lpm, f64)>,
    period: f64,
) -> Option<Box<dyn Controller + Send + Sync>> {
    let g = gains;
    let name = controller.name();
    let observer = |gain: f64| MomentumObserver::new(Vec3::repeat(gain), period);
    Some(match controller {
        ControllerKind::Stbc => Box::new(Stbc::new(g.stbc)),
        ControllerKind::StbcElementwise => Box::new(Stbc::elementwise(g.stbc)),
        ControllerKind::StbcIntegral => Box::new(StbcIntegral::new(g.stbc_integral)),
        ControllerKind::Ctc => Box::new(Ctc::new(g.ctc)),
        ControllerKind::Smc => Box::new(Smc::new(g.smc)),
        ControllerKind::SmcTde => Box::new(SmcTde::new(g.smc_tde)),
        ControllerKind::StbcLpm => Box::new(Compensated::lpm(Stbc::new(g.stbc), lpm?.0, name)),
        ControllerKind::StbcRlpm => {
            let (l, k) = lpm?;
            Box::new(Compensated::rlpm(Stbc::new(g.stbc), l, observer(k), name))
        }
        ControllerKind::CtcRlpm => {
            let (l, k) = lpm?;
            Box::new(Compensated::rlpm(Ctc::new(g.ctc), l, observer(k), name))
        }
    })
}

/// The measurement noise and quantisation of `scenario`'s runs, from its start (every
/// controller of a scenario sees the same).
pub fn noise(scenario: &Scenario) -> Noise {
    let s = &scenario.settings;
    let n = scenario.noise;
    let (peak_x, peak_xdot) = scenario.trajectory.peaks(s.duration, s.period);
    Noise::new(peak_x * n.relative, peak_xdot * n.relative, n.seed).quantised(n.quantum)
}
