//! Several closed loops stepped together, a control period at a time and within it an RK4
//! stage at a time, so that the plant answers every run's stage in one call ([`Plant`]): a
//! batch of forward dynamics instead of one evaluation per run.
//!
//! Each run's arithmetic is its own: stepped alone or beside others, a run computes the
//! same numbers, as long as the plant's answer to a query does not depend on the other
//! queries of the call (true of [`crate::plant::Shared`], and of a batch whose lanes are
//! independent). Runs may differ in everything, their settings and durations included; one
//! that ends (its duration reached, or an instability) drops out of the calls.

use rsp_runtime::control::Controller;
use rsp_runtime::{Acceleration, Model, ModelError};

use crate::plant::{Plant, Query};
use crate::simulation::{Instability, Outcome, Run, Sample, Tick};

/// Runs stepped in lockstep on one [`Plant`].
pub struct Lockstep<'a, P, M: ?Sized, C: ?Sized> {
    plant: P,
    runs: Vec<Run<'a, M, C>>,
    /// How each run ended, once it has.
    ended: Vec<Option<Outcome>>,
    /// Where each run is in the current tick.
    progress: Vec<Progress>,
    queries: Vec<Query>,
    answers: Vec<Result<Acceleration, ModelError>>,
}

/// Where a run is in the current tick.
// Boxing the tick would allocate every tick; the vector of these is made once.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy)]
enum Progress {
    /// Not stepped (it had ended).
    Idle,
    /// Integrating its period.
    Stepping(Tick),
    /// Ended during this tick.
    Failed(Instability),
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
            progress: vec![Progress::Idle; n],
            queries: Vec::with_capacity(n),
            answers: vec![Ok(Acceleration::default()); n],
        }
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
        for ((run, ended), progress) in self
            .runs
            .iter_mut()
            .zip(&self.ended)
            .zip(&mut self.progress)
        {
            *progress = match ended {
                Some(_) => Progress::Idle,
                None => match run.begin() {
                    Ok(tick) => Progress::Stepping(tick),
                    Err(reason) => Progress::Failed(reason),
                },
            };
        }
        loop {
            // One RK4 stage of every run still integrating its period.
            self.queries.clear();
            for (i, (run, progress)) in self.runs.iter().zip(&mut self.progress).enumerate() {
                if let Progress::Stepping(tick) = progress
                    && let Some(q) = run.query(tick, i)
                {
                    self.queries.push(q);
                }
            }
            let n = self.queries.len();
            let Some(answers) = self.answers.get_mut(..n).filter(|_| n > 0) else {
                break;
            };
            self.plant.forward_dynamics(&self.queries, answers);
            for (q, answer) in self.queries.iter().zip(answers.iter()) {
                let slot = self.runs.get_mut(q.run).zip(self.progress.get_mut(q.run));
                if let Some((run, progress)) = slot
                    && let Progress::Stepping(tick) = progress
                    && let Err(reason) = run.answer(tick, *answer)
                {
                    *progress = Progress::Failed(reason);
                }
            }
        }
        let mut going = 0;
        let each = self
            .runs
            .iter_mut()
            .zip(&mut self.ended)
            .zip(&self.progress);
        for (i, ((run, ended), progress)) in each.enumerate() {
            let result = match progress {
                Progress::Idle => continue,
                Progress::Stepping(tick) => run.end(tick),
                Progress::Failed(reason) => Err(*reason),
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
