//! A shard of a sweep, and its runs on every core: the runs of one row group at a time,
//! in lockstep groups of up to [`run::LOCKSTEP_RUNS`] (`parallel::group_size_for` the
//! pool's threads; [`run::run_together`]) spread over the cores, collected in index order and
//! streamed to the rows file. A run's numbers do not depend on the runs
//! beside it, so the result does not depend on the number of threads or on the grouping,
//! and memory does not grow with the number of samples.

use std::fmt;
use std::ops::Range;
use std::str::FromStr;

use rayon::prelude::*;

use super::rows::{GROUP_SAMPLES, INVALID, Row};
use super::spec::Sweep;
use rsp_experiment::run::{self, Job};
use rsp_experiment::scenario::{ControllerKind, Scenario};
use rsp_experiment::{parallel, results};
use rsp_sim::Metrics;

use crate::Error;

/// Shard `index` of `count`: a contiguous block of the sample indices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 0-based.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl Shard {
    /// The whole sweep.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// The sample indices of this shard of `samples`: `[i·n/N, (i+1)·n/N)`.
    pub fn range(&self, samples: u64) -> Range<u64> {
        let at = |i: u64| (u128::from(i) * u128::from(samples) / u128::from(self.count)) as u64;
        at(self.index)..at(self.index + 1)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `I/N` with `0 <= I < N`.
    fn from_str(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}` is not I/N (for example 0/4)"))?;
        let parse = |v: &str, what: &str| {
            v.trim()
                .parse::<u64>()
                .map_err(|e| format!("`{s}`: the {what} `{v}` is not a whole number: {e}"))
        };
        let (index, count) = (parse(i, "shard index")?, parse(n, "shard count")?);
        if count == 0 || index >= count {
            return Err(format!(
                "`{s}`: the shard index must be 0 to count - 1 (0-based), and the count at least 1"
            ));
        }
        Ok(Self { index, count })
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// One sample of a lockstep group: what its rows say of it, and its scenario (or why it
/// has none).
struct Drawn {
    index: u64,
    values: Vec<f64>,
    base_name: String,
    scenario: Result<Scenario, String>,
}

impl Drawn {
    fn new(sweep: &Sweep, index: u64) -> Self {
        let sample = sweep.sample(index);
        Self {
            index,
            values: sample.values.iter().map(|(_, v)| *v).collect(),
            base_name: sweep
                .bases
                .get(sample.base)
                .map(|b| b.file.name.clone())
                .unwrap_or_default(),
            scenario: sweep.scenario(&sample).map_err(|e| format!("{INVALID}{e}")),
        }
    }

    fn row(
        &self,
        controller: ControllerKind,
        unstable_at_s: Option<f64>,
        failure: Option<String>,
        metrics: Option<Metrics>,
    ) -> Row {
        Row {
            index: self.index,
            scenario: self.base_name.clone(),
            controller,
            values: self.values.clone(),
            unstable_at_s,
            failure,
            metrics,
        }
    }
}

/// The rows of the runs `jobs` (sample index, controller), in order, stepped in lockstep.
/// A sample whose scenario does not validate (samples inside the box were checked up
/// front, so this is rare) is not run: its rows' failure is [`INVALID`] and why, with no
/// time of instability (they are counted apart from the unstable runs).
pub fn run_jobs(sweep: &Sweep, jobs: &[(u64, ControllerKind)]) -> Vec<Row> {
    let mut drawn: Vec<Drawn> = Vec::new();
    for &(index, _) in jobs {
        if drawn.last().is_none_or(|d| d.index != index) {
            drawn.push(Drawn::new(sweep, index));
        }
    }
    let jobs: Vec<(&Drawn, ControllerKind)> = jobs
        .iter()
        .filter_map(|&(index, c)| Some((drawn.iter().find(|d| d.index == index)?, c)))
        .collect();
    let runnable = jobs.iter().filter_map(|(d, c)| {
        let job = Job::new(d.scenario.as_ref().ok()?, *c).figures_only();
        Some((job, run::unobserved()))
    });
    // One result per runnable job, in their order.
    let mut results = run::run_together(runnable).into_iter();
    jobs.iter()
        .map(|&(d, c)| {
            match (
                &d.scenario,
                d.scenario.is_ok().then(|| results.next()).flatten(),
            ) {
                (Err(why), _) => d.row(c, None, Some(why.clone()), None),
                (Ok(_), Some(Ok(run))) => d.row(
                    c,
                    run.unstable_at(),
                    results::instability(&run.outcome),
                    run.metrics,
                ),
                (Ok(_), Some(Err(e))) => d.row(c, Some(0.0), Some(e.to_string()), None),
                // Never: one result per runnable job.
                (Ok(_), None) => d.row(c, Some(0.0), Some("no result".into()), None),
            }
        })
        .collect()
}

/// The cores of this machine (1 if it cannot tell): the most worker threads a sweep uses.
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Runs the samples `range` on `threads` worker threads (all [`cores`] if `None`, and
/// never more), handing
/// the rows to `sink` in index order, one row group's worth at a time; `progress` is
/// called with the number of runs just finished, from the workers.
pub fn run(
    sweep: &Sweep,
    range: Range<u64>,
    threads: Option<usize>,
    mut sink: impl FnMut(Vec<Row>) -> Result<(), Error>,
    progress: impl Fn(u64) + Sync,
) -> Result<(), Error> {
    let cores = cores();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.map_or(cores, |n| n.clamp(1, cores)))
        .build()?;
    let mut start = range.start;
    while start < range.end {
        let end = ((start / GROUP_SAMPLES + 1) * GROUP_SAMPLES).min(range.end);
        let jobs: Vec<(u64, ControllerKind)> = (start..end)
            .flat_map(|k| sweep.controllers.iter().map(move |&c| (k, c)))
            .collect();
        let size = parallel::group_size_for(jobs.len(), pool.current_num_threads());
        let rows: Vec<Vec<Row>> = pool.install(|| {
            jobs.par_chunks(size)
                .map(|group| {
                    let rows = run_jobs(sweep, group);
                    progress(rows.len() as u64);
                    rows
                })
                .collect()
        });
        sink(rows.into_iter().flatten().collect())?;
        start = end;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_tile_the_indices_without_gaps_or_overlaps() {
        for samples in [0, 1, 7, 10, 1000, 10_001] {
            for count in 1..=9 {
                let mut next = 0;
                for index in 0..count {
                    let r = Shard { index, count }.range(samples);
                    assert_eq!(r.start, next, "{samples} samples, shard {index}/{count}");
                    next = r.end;
                }
                assert_eq!(next, samples);
            }
        }
    }

    #[test]
    fn shard_parsing_names_the_problem() {
        assert_eq!("2/4".parse(), Ok(Shard { index: 2, count: 4 }));
        for bad in ["4/4", "1/0", "1", "a/2", "-1/2"] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(bad), "{bad}: {e}");
        }
    }
}
