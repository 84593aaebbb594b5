//! Many runs on every core: jobs stepped in lockstep groups ([`crate::run::run_together`]:
//! their plants in one batch per RK4 stage), as many groups at a time as the machine has
//! cores, each run computing what it computes alone; each run's samples optionally
//! streamed to a CSV file.

use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rsp_sim::Sample;

use crate::error::Error;
use crate::results::CsvWriter;
use crate::run::{self, Job, Observer, Precision, RunResult};

/// How many runs [`run()`] makes at a time for `jobs` jobs: one per core.
pub fn workers(jobs: usize) -> usize {
    std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(jobs)
}

/// The runs of a lockstep group [`run()`] makes of `jobs` jobs: [`group_size_for`] the
/// machine's cores.
fn group_size(jobs: usize) -> usize {
    group_size_for(jobs, workers(jobs))
}

/// The size of the lockstep groups that `jobs` jobs on `threads` threads are cut into: at
/// most [`run::LOCKSTEP_RUNS`] runs, and small enough for at least one group per thread,
/// the count of groups aimed at a multiple of the threads so that they share them evenly
/// (rounding the size up may leave fewer). A run's numbers do not depend on its group.
pub fn group_size_for(jobs: usize, threads: usize) -> usize {
    let groups = jobs.div_ceil(run::LOCKSTEP_RUNS);
    let groups = groups.next_multiple_of(threads.max(1));
    jobs.div_ceil(groups.max(1)).max(1)
}

/// How many threads [`run()`] runs `jobs` jobs on: one per group, at most one per
/// core.
pub fn threads(jobs: usize) -> usize {
    workers(jobs.div_ceil(group_size(jobs)))
}

/// Makes every job, in lockstep groups ([`run::run_together`]: their plants in one batch
/// per RK4 stage), as many groups at a time as the machine has cores, each run computing
/// what it computes alone, and returns the results in the order given. With `csv_dir`,
/// each run's samples stream to `<csv_dir>/<scenario>-<controller>.csv` (`…-f32.csv` for
/// a run whose controller's model is in single precision). `progress` is told each
/// finished job's scenario name.
pub fn run(
    jobs: &[Job],
    csv_dir: Option<&Path>,
    progress: impl Fn(&str) + Sync,
) -> Result<Vec<RunResult>, Error> {
    let groups: Vec<&[Job]> = jobs.chunks(group_size(jobs.len())).collect();
    let group = |group: &[Job]| -> Result<Vec<RunResult>, Error> {
        let mut csvs = group
            .iter()
            .map(|job| {
                let suffix = match job.precision {
                    Precision::F64 => String::new(),
                    p => format!("-{}", p.name()),
                };
                let name = format!(
                    "{}-{}{suffix}.csv",
                    job.scenario.name,
                    job.controller.name()
                );
                csv_dir
                    .map(|dir| CsvWriter::create(&dir.join(name), job.scenario.safety.is_some()))
                    .transpose()
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let observers = csvs.iter_mut().map(|csv| -> Observer {
            Box::new(move |s: &Sample| {
                if let Some(csv) = csv.as_mut() {
                    csv.write(s);
                }
            })
        });
        let runs = run::run_together(group.iter().copied().zip(observers));
        for csv in csvs.into_iter().flatten() {
            csv.finish()?;
        }
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        for job in group {
            progress(&job.scenario.name);
        }
        Ok(runs)
    };
    let next = AtomicUsize::new(0);
    let results = Mutex::new(Vec::new());
    std::thread::scope(|s| {
        for _ in 0..threads(jobs.len()) {
            s.spawn(|| {
                loop {
                    let index = next.fetch_add(1, Ordering::Relaxed);
                    let Some(jobs) = groups.get(index) else {
                        break;
                    };
                    let r = group(jobs);
                    if let Ok(mut v) = results.lock() {
                        v.push((index, r));
                    }
                }
            });
        }
    });
    let mut runs = results.into_inner().map_err(|_| Error::ThreadPanicked)?;
    runs.sort_by_key(|(index, _)| *index);
    let mut all = Vec::with_capacity(jobs.len());
    for (_, r) in runs {
        all.extend(r?);
    }
    Ok(all)
}
