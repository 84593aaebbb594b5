//! The closed-loop runs as a sweep makes them: one at a time on the scalar graph plant,
//! and in lockstep groups of [`GROUPS`] runs on the batch plant, ms per run.

use std::hint::black_box;
use std::io::Write;
use std::time::Instant;

use rsp_experiment::run::{self, Job, PlantPath};
use rsp_experiment::scenario::Scenario;
use serde_json::json;

use super::{RUN_SCENARIO, median, minimum, ratio};

/// The group sizes timed: a run alone (`rspm simulate` of one controller), one AVX-512
/// vector of runs, and the widest group a sweep makes ([`run::LOCKSTEP_RUNS`]).
const GROUPS: [usize; 3] = [1, 8, run::LOCKSTEP_RUNS];
/// The runs of each round: [`RUN_SCENARIO`]'s controllers in turn.
const RUNS: usize = run::LOCKSTEP_RUNS;
/// The runs timed one at a time on the scalar graph plant each round (the reference).
const ALONE_GRAPH: usize = 8;

/// Wall-clock times [ms per run], one entry per round.
pub(super) struct LockstepTimes {
    /// Each run's length [s]: 10, or 1 with `--quick`.
    seconds: f64,
    alone_graph: Vec<f64>,
    /// Per group size of [`GROUPS`].
    groups: [Vec<f64>; 3],
}

/// [`LockstepTimes`] over 3 rounds of 10 s runs (1 round of 1 s runs if `quick`), the
/// ways taking turns within each round.
pub(super) fn times(quick: bool) -> anyhow::Result<LockstepTimes> {
    let (rounds, seconds) = if quick { (1, 1.0) } else { (3, 10.0) };
    let mut scenario: Scenario = rsp_studies::reproduce::plan::shipped(RUN_SCENARIO)?;
    scenario.settings.duration = seconds;
    let kinds = scenario.controllers.iter().copied().cycle();
    let jobs: Vec<_> = kinds
        .take(RUNS)
        .map(|k| Job::new(&scenario, k).figures_only())
        .collect();
    let mut t = LockstepTimes {
        seconds,
        alone_graph: Vec::with_capacity(rounds),
        groups: GROUPS.map(|_| Vec::with_capacity(rounds)),
    };
    for _ in 0..rounds {
        let started = Instant::now();
        for job in jobs.iter().take(ALONE_GRAPH) {
            black_box(run::run_on(PlantPath::Graph, *job, run::unobserved())?);
        }
        t.alone_graph.push(per_run(started, ALONE_GRAPH));
        for (size, times) in GROUPS.into_iter().zip(&mut t.groups) {
            let started = Instant::now();
            for group in jobs.chunks(size) {
                let unobserved = group.iter().map(|job| (*job, run::unobserved()));
                for r in run::run_together(unobserved) {
                    black_box(r?);
                }
            }
            times.push(per_run(started, jobs.len()));
        }
    }
    Ok(t)
}

/// Milliseconds per run of `runs` runs made since `started`.
fn per_run(started: Instant, runs: usize) -> f64 {
    started.elapsed().as_secs_f64() * 1e3 / runs as f64
}

impl LockstepTimes {
    /// The JSON object of `rspm bench --json`'s `lockstep_ms_per_run`.
    pub(super) fn json(&self) -> serde_json::Value {
        let stats = |v: &[f64]| json!({"min": minimum(v), "median": median(v.to_vec())});
        let mut groups = serde_json::Map::new();
        let mut over = serde_json::Map::new();
        for (size, times) in GROUPS.iter().zip(&self.groups) {
            groups.insert(size.to_string(), stats(times));
            over.insert(size.to_string(), json!(ratio(&self.alone_graph, times)));
        }
        json!({
            "runs": RUNS,
            "run_seconds": self.seconds,
            "alone_graph": stats(&self.alone_graph),
            "groups": groups,
            "alone_graph_over_group": over,
        })
    }

    pub(super) fn print(&self, out: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            out,
            "\n{RUNS} runs of {} s of {RUN_SCENARIO} (its controllers in turn, figures only), ms \
             per run, median of {} rounds; {ALONE_GRAPH} of them one at a time on the scalar \
             graph plant {:.1}; on the batch plant:",
            self.seconds,
            self.alone_graph.len(),
            median(self.alone_graph.clone()),
        )?;
        for (size, times) in GROUPS.iter().zip(&self.groups) {
            writeln!(
                out,
                "  in lockstep groups of {size:>2}: {:>6.1} ({:.2}x faster than alone on the graph)",
                median(times.clone()),
                ratio(&self.alone_graph, times),
            )?;
        }
        Ok(())
    }
}
