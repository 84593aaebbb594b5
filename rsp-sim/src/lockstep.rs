//! Several closed loops stepped together, a control period at a time and within it an RK4
//! stage at a time, so that the plant answers every run's stage in one call ([`Plant`]): a
//! batch of forward dynamics instead of one evaluation per run.
//!
//! Each tick, every run measures on its own ([`Run`]); the controllers' models a
//! [`Bundles`] holds are evaluated together ([`Lockstep::with_bundles`]; the others by
//! their runs), and every run controls on its own; then the period is integrated for the
//! whole group at once, lane `i` run `i`: the states and the RK4 slopes
//! are held in columns of one value per run, and each stage (the stage's state, its
//! inputs to the plant, the slope fed back, the sub-step's end) is one pass over the
//! columns. Only what belongs to one run is per run: a disturbance's torques, the moment
//! of an ankle, a spasm or the outside and the ankle's hysteresis, for the runs that have
//! them.
//!
//! Each run's arithmetic is its own: stepped alone or beside others, a run computes the
//! same numbers (the passes are the same operations in the same order, lane by lane), as
//! long as the plant's answer for a run does not depend on the other runs of the stage
//! (true of [`crate::plant::Shared`], and of a batch whose lanes are independent). Runs
//! may differ in everything, their settings and durations included; one that ends (its
//! duration reached, or an instability) drops out of the calls.

use nalgebra::SVector;
use rsp_runtime::control::Controller;
use rsp_runtime::{Model, ModelError, Terms, Vec3};

use crate::bundles::Bundles;
use crate::plant::{Answers, Plant, Stage};
use crate::simulation::{Instability, Measured, Outcome, Run, Sample, Tick};

/// The entries of the state `[x, xdot, z]`.
const STATE: usize = 7;

/// Runs stepped in lockstep on one [`Plant`].
pub struct Lockstep<'a, P, M: ?Sized, C: ?Sized> {
    plant: P,
    runs: Vec<Run<'a, M, C>>,
    /// How each run ended, once it has.
    ended: Vec<Option<Outcome>>,
    /// Each run's tick in progress.
    ticks: Vec<Option<Tick>>,
    /// Why a run failed during the current tick.
    failed: Vec<Option<Instability>>,
    integration: Integration,
    stage: Stage,
    answers: Answers,
    /// The controllers' models evaluated together, if given ([`Lockstep::with_bundles`]).
    bundles: Option<Box<dyn Bundles + 'a>>,
    /// Each run's tick before its control, and its bundle from `bundles`.
    measured: Vec<Option<Measured>>,
    terms: Vec<Result<Terms, ModelError>>,
    /// Whether each run's bundle was asked of `bundles` this tick.
    asked: Vec<bool>,
}

/// The RK4 integration of a group's period, in columns of one value per run.
struct Integration {
    lanes: usize,
    /// Each run's per-run facts for the tick: it takes part, its stage count, whether a
    /// disturbance or a moment must be evaluated at its stages.
    members: Vec<Member>,
    /// The state at the current sub-step's start, [`STATE`] columns.
    y: Vec<f64>,
    /// The slopes `k1`, `k2`, `k3` fed so far, [`STATE`] columns each.
    k: [Vec<f64>; 3],
    /// The state of the stage asked last, [`STATE`] columns.
    at: Vec<f64>,
    /// The slope fed at the current stage, [`STATE`] columns.
    slope: Vec<f64>,
    /// The held torques (three columns).
    tau: Vec<f64>,
    /// Each run's sub-step, half of it and a sixth of it [s].
    dt: Vec<f64>,
    half: Vec<f64>,
    sixth: Vec<f64>,
    /// Whether each run's stage was answered (asked, and not refused).
    live: Vec<bool>,
}

/// What the integration needs of one run for a tick.
#[derive(Debug, Clone, Copy, Default)]
struct Member {
    /// Stepped this tick (not ended, and its tick began).
    stepping: bool,
    stages: usize,
    disturbed: bool,
    resisted: bool,
}

/// Column `c` of `columns`, `lanes` values each (empty past the last).
fn column(columns: &[f64], lanes: usize, c: usize) -> &[f64] {
    columns.get(c * lanes..(c + 1) * lanes).unwrap_or_default()
}

/// Column `c` of `columns`, mutable.
fn column_mut(columns: &mut [f64], lanes: usize, c: usize) -> &mut [f64] {
    columns
        .get_mut(c * lanes..(c + 1) * lanes)
        .unwrap_or_default()
}

/// Copies `from` into `to`, as far as both go.
fn copy(to: &mut [f64], from: &[f64]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = *f;
    }
}

/// Run `lane`'s entries of the `N` columns of `columns` from column `from`.
fn gather<const N: usize>(columns: &[f64], lanes: usize, from: usize, lane: usize) -> [f64; N] {
    core::array::from_fn(|c| {
        columns
            .get((from + c) * lanes + lane)
            .copied()
            .unwrap_or(f64::NAN)
    })
}

/// Writes `values` into run `lane`'s entries of the columns from column `from`.
fn scatter(columns: &mut [f64], lanes: usize, from: usize, lane: usize, values: &[f64]) {
    for (c, v) in (from..).zip(values) {
        if let Some(slot) = columns.get_mut(c * lanes + lane) {
            *slot = *v;
        }
    }
}

impl Integration {
    fn new(lanes: usize) -> Self {
        let columns = |n: usize| vec![0.0; n * lanes];
        Self {
            lanes,
            members: vec![Member::default(); lanes],
            y: columns(STATE),
            k: [columns(STATE), columns(STATE), columns(STATE)],
            at: columns(STATE),
            slope: columns(STATE),
            tau: columns(3),
            dt: columns(1),
            half: columns(1),
            sixth: columns(1),
            live: vec![false; lanes],
        }
    }

    /// Takes run `lane` into the tick: its state, held torques and sub-step.
    fn load<M: Model + ?Sized, C: Controller + ?Sized>(
        &mut self,
        lane: usize,
        run: &Run<'_, M, C>,
        tick: &Tick,
    ) {
        let n = self.lanes;
        scatter(&mut self.y, n, 0, lane, run.state().as_slice());
        scatter(&mut self.tau, n, 0, lane, tick.tau.as_slice());
        let dt = run.dt();
        for (column, value) in [
            (&mut self.dt, dt),
            (&mut self.half, 0.5 * dt),
            (&mut self.sixth, dt / 6.0),
        ] {
            if let Some(slot) = column.get_mut(lane) {
                *slot = value;
            }
        }
        if let Some(m) = self.members.get_mut(lane) {
            *m = Member {
                stepping: true,
                stages: run.stages(),
                disturbed: run.disturbed(),
                resisted: run.resisted(),
            };
        }
    }

    /// Run `lane`'s state at the sub-step's start.
    fn state(&self, lane: usize) -> SVector<f64, STATE> {
        SVector::from(gather::<STATE>(&self.y, self.lanes, 0, lane))
    }

    /// The state of stage `fed` (0 to 3) of the current sub-step, every lane:
    /// `y`, `y + k1·dt/2`, `y + k2·dt/2`, `y + k3·dt` (the classical tableau,
    /// `rsp_runtime::integrate::Rk4Step`'s arithmetic).
    fn stage_state(&mut self, fed: usize) {
        let n = self.lanes;
        let (k, step) = match fed {
            0 => {
                copy(&mut self.at, &self.y);
                return;
            }
            1 => (&self.k[0], &self.half),
            2 => (&self.k[1], &self.half),
            _ => (&self.k[2], &self.dt),
        };
        for c in 0..STATE {
            let (at, y, k) = (
                column_mut(&mut self.at, n, c),
                column(&self.y, n, c),
                column(k, n, c),
            );
            for (((a, y), k), h) in at.iter_mut().zip(y).zip(k).zip(step) {
                *a = y + k * h;
            }
        }
    }

    /// Takes the slope of stage `fed` (in `slope`): stores it, or after the fourth moves
    /// every live lane's state to the sub-step's end,
    /// `y + (k1 + (k2 + k3)·2 + k4)·dt/6`.
    fn feed(&mut self, fed: usize) {
        let n = self.lanes;
        if let Some(k) = self.k.get_mut(fed) {
            core::mem::swap(k, &mut self.slope);
            return;
        }
        let [k1, k2, k3] = &self.k;
        for c in 0..STATE {
            let y = column_mut(&mut self.y, n, c);
            let slopes = column(k1, n, c)
                .iter()
                .zip(column(k2, n, c))
                .zip(column(k3, n, c))
                .zip(column(&self.slope, n, c));
            let each = y.iter_mut().zip(slopes).zip(&self.sixth).zip(&self.live);
            for (((y, (((k1, k2), k3), k4)), sixth), live) in each {
                let next = *y + (k1 + (k2 + k3) * 2.0 + k4) * sixth;
                *y = if *live { next } else { *y };
            }
        }
    }
}

impl<'a, P: Plant, M: Model + ?Sized, C: Controller + ?Sized> Lockstep<'a, P, M, C> {
    /// `runs` on `plant`, each from its start; a run with no ticks has completed.
    pub fn new(plant: P, runs: Vec<Run<'a, M, C>>) -> Self {
        let n = runs.len();
        let ended = runs
            .iter()
            .map(|r| (r.ticks() == 0).then_some(Outcome::Completed))
            .collect();
        Self {
            plant,
            runs,
            ended,
            ticks: vec![None; n],
            failed: vec![None; n],
            integration: Integration::new(n),
            stage: Stage::new(n),
            answers: Answers::new(n),
            bundles: None,
            measured: vec![None; n],
            terms: vec![Ok(Terms::default()); n],
            asked: vec![false; n],
        }
    }

    /// The lockstep with `bundles` evaluating the runs' controllers' models it holds, all
    /// together once a tick (the others evaluate their own).
    #[must_use]
    pub fn with_bundles(mut self, bundles: impl Bundles + 'a) -> Self {
        self.bundles = Some(Box::new(bundles));
        self
    }

    /// The runs.
    pub fn runs(&self) -> &[Run<'a, M, C>] {
        &self.runs
    }

    /// The runs, to change what acts on them between ticks ([`Run::set_external_moment`]).
    pub fn runs_mut(&mut self) -> &mut [Run<'a, M, C>] {
        &mut self.runs
    }

    /// One control period of every run that has not ended. `record(i, result)` hears of
    /// each run `i` stepped, in index order: its sample, or the instability that ended it
    /// during this tick (the tick not recorded). Returns how many runs go on. Allocates
    /// nothing.
    pub fn step(&mut self, mut record: impl FnMut(usize, Result<&Sample, Instability>)) -> usize {
        self.begin();
        self.integrate();
        let mut going = 0;
        let each = self
            .runs
            .iter_mut()
            .zip(&mut self.ended)
            .zip(self.ticks.iter_mut().zip(&mut self.failed));
        for (i, ((run, ended), (tick, failed))) in each.enumerate() {
            let result = match (tick.take(), failed.take()) {
                // A run that failed during its period keeps the state of its last
                // sub-step completed.
                (Some(_), Some(reason)) => {
                    run.set_state(self.integration.state(i));
                    Err(reason)
                }
                (None, Some(reason)) => Err(reason),
                (Some(tick), None) => {
                    run.set_state(self.integration.state(i));
                    run.end(&tick)
                }
                (None, None) => continue,
            };
            match result {
                Ok(sample) => {
                    record(i, Ok(&sample));
                    if run.tick() >= run.ticks() {
                        *ended = Some(Outcome::Completed);
                    } else {
                        going += 1;
                    }
                }
                Err(reason) => {
                    *ended = Some(unstable(run, reason));
                    record(i, Err(reason));
                }
            }
        }
        going
    }

    /// The start of the tick of every run that has not ended: measure, the controllers'
    /// models held by the bundles evaluated together, control, and the run taken into the
    /// integration.
    fn begin(&mut self) {
        let each = self.runs.iter_mut().zip(&self.ended);
        let each = each.zip(self.measured.iter_mut().zip(&mut self.asked));
        for (i, ((run, ended), (measured, asked))) in each.enumerate() {
            *asked = false;
            if ended.is_some() {
                *measured = None;
                continue;
            }
            let m = run.measure_tick();
            if let Some(bundles) = self.bundles.as_mut().filter(|b| b.holds(i))
                && let Some(seen) = run.terms_wanted(&m)
            {
                bundles.ask(i, &seen.x, &seen.xdot);
                *asked = true;
            }
            *measured = Some(m);
        }
        if let Some(bundles) = self.bundles.as_mut()
            && self.asked.iter().any(|a| *a)
        {
            bundles.evaluate(&mut self.terms);
        }
        let each = self.runs.iter_mut().zip(&mut self.measured);
        let each = each.zip(self.terms.iter().zip(&self.asked));
        let each = each.zip(self.ticks.iter_mut().zip(&mut self.failed));
        for (i, (((run, measured), (terms, asked)), (tick, failed))) in each.enumerate() {
            if let Some(m) = self.integration.members.get_mut(i) {
                m.stepping = false;
            }
            let Some(m) = measured.take() else {
                continue;
            };
            match run.begin(m, asked.then_some(*terms)) {
                Ok(t) => {
                    self.integration.load(i, run, &t);
                    *tick = Some(t);
                }
                Err(reason) => *failed = Some(reason),
            }
        }
    }

    /// The period of every run whose tick began, a stage at a time.
    fn integrate(&mut self) {
        let stages = self.integration.members.iter();
        let stages = stages.filter(|m| m.stepping).map(|m| m.stages).max();
        for j in 0..stages.unwrap_or(0) {
            let (substep, fed) = (j / 4, j % 4);
            if !self.ask(j, fed) {
                break;
            }
            self.inputs(substep, fed);
            self.plant.forward_dynamics(&self.stage, &mut self.answers);
            self.slopes(j);
            self.integration.feed(fed);
        }
    }

    /// Marks the runs asked at stage `j` (stage `fed` of its sub-step) and makes their
    /// states; whether any is.
    fn ask(&mut self, j: usize, fed: usize) -> bool {
        let (asked, _) = self.stage.parts_mut();
        let mut any = false;
        let members = self.integration.members.iter().zip(&self.failed);
        for (a, (m, failed)) in asked.iter_mut().zip(members) {
            *a = m.stepping && failed.is_none() && j < m.stages;
            any |= *a;
        }
        if any {
            self.integration.stage_state(fed);
        }
        any
    }

    /// The stage's inputs to the plant: the state's `x` and `xdot`, the torques (held, or
    /// with a run's disturbance at the stage's time), the moment (zero, or a run's).
    fn inputs(&mut self, substep: usize, fed: usize) {
        let g = &self.integration;
        let n = g.lanes;
        let (asked, input) = self.stage.parts_mut();
        let Some((state, rest)) = input.split_at_mut_checked(6 * n) else {
            return;
        };
        copy(state, &g.at);
        let Some((tau, moment)) = rest.split_at_mut_checked(3 * n) else {
            return;
        };
        // The held torques plus no disturbance, as `Run::stage_torques` adds a zero one.
        for (t, held) in tau.iter_mut().zip(&g.tau) {
            *t = held + 0.0;
        }
        moment.fill(0.0);
        let each = self.runs.iter().zip(&self.ticks).zip(&g.members);
        for (lane, ((run, tick), m)) in each.enumerate() {
            let Some(tick) = tick.as_ref().filter(|_| asked.get(lane) == Some(&true)) else {
                continue;
            };
            if !(m.disturbed || m.resisted) {
                continue;
            }
            let dt = g.dt.get(lane).copied().unwrap_or(0.0);
            let start = match substep {
                0 => tick.t,
                s => tick.t + s as f64 * dt,
            };
            let time = match fed {
                0 => start,
                1 | 2 => start + 0.5 * dt,
                _ => start + dt,
            };
            if m.disturbed {
                scatter(tau, n, 0, lane, run.stage_torques(tick, time).as_slice());
            }
            if m.resisted {
                let [x0, x1, x2, v0, v1, v2, z] = gather::<STATE>(&g.at, n, 0, lane);
                let (x, xdot) = (Vec3::new(x0, x1, x2), Vec3::new(v0, v1, v2));
                let value = run.stage_moment(&x, &xdot, z, time);
                scatter(moment, n, 0, lane, value.as_slice());
            }
        }
    }

    /// The plant's answers at stage `j` taken: a refused run fails, the first stage gives
    /// a run's `J_a`, and the slope `[xdot, xddot, zdot]` of every live lane is made.
    fn slopes(&mut self, j: usize) {
        let g = &mut self.integration;
        let n = g.lanes;
        let asked = self.stage.asked();
        let each = self
            .runs
            .iter()
            .zip(self.ticks.iter_mut())
            .zip(&mut self.failed);
        for (lane, ((run, tick), failed)) in each.enumerate() {
            let (Some(live), Some(status)) =
                (g.live.get_mut(lane), self.answers.status().get(lane))
            else {
                continue;
            };
            *live = asked.get(lane) == Some(&true);
            if !*live {
                continue;
            }
            let result = match (status, tick.as_mut()) {
                (Err(e), _) => Err(Instability::Plant(*e)),
                (Ok(()), Some(tick)) if j == 0 => run.first_stage(tick, || self.answers.j_a(lane)),
                _ => Ok(()),
            };
            if let Err(reason) = result {
                *failed = Some(reason);
                *live = false;
            }
        }
        let (at, slope) = (&g.at, &mut g.slope);
        copy(
            slope.get_mut(..3 * n).unwrap_or_default(),
            at.get(3 * n..6 * n).unwrap_or_default(),
        );
        for c in 0..3 {
            copy(column_mut(slope, n, 3 + c), self.answers.column(c));
        }
        let z = column_mut(slope, n, 6);
        z.fill(0.0);
        for (lane, (run, m)) in self.runs.iter().zip(&g.members).enumerate() {
            if m.resisted && g.live.get(lane) == Some(&true) {
                let [theta_dot, z_now] = [4, 6].map(|c| gather::<1>(at, n, c, lane)[0]);
                if let Some(slot) = z.get_mut(lane) {
                    *slot = run.hysteresis_rate(theta_dot, z_now);
                }
            }
        }
    }

    /// Steps every run to its end, handing run `i`'s samples to `record(i, ·)` as they
    /// are made; how each ended, in order.
    pub fn run(mut self, mut record: impl FnMut(usize, &Sample)) -> Vec<Outcome> {
        let mut going = self.ended.iter().filter(|e| e.is_none()).count();
        while going > 0 {
            going = self.step(|i, tick| {
                if let Ok(sample) = tick {
                    record(i, sample);
                }
            });
        }
        self.ended
            .into_iter()
            .map(|e| e.unwrap_or(Outcome::Completed))
            .collect()
    }
}

/// How a run that failed during tick `run.tick()` ended.
fn unstable<M: Model + ?Sized, C: Controller + ?Sized>(
    run: &Run<'_, M, C>,
    reason: Instability,
) -> Outcome {
    Outcome::Unstable {
        tick: run.tick(),
        t: run.time(),
        reason,
    }
}
