//! `rspm reproduce`: the paper's Tables IV and V and what it leaves open. The plan
//! ([`plan`]: the shipped scenarios, the sensitivity rows and the gain curves) runs on every
//! core, and [`run()`] writes what it makes of them (the figures, results.json,
//! summary.csv, the replays ([`replays`]) and report.md) all or nothing into an output
//! folder. The `rspm` command only adds the progress bar and what it prints.

pub mod figures;
pub mod paper;
pub mod plan;
mod replays;
pub mod report;
pub mod tables;

use std::path::{Path, PathBuf};

use rsp_experiment::output::{Inputs, Staged};
use rsp_experiment::parallel;
use rsp_experiment::results;
use rsp_experiment::run::{self, Job, Precision, RunResult};

use crate::{Context, Error};
use plan::{Plan, TABLE4};

pub use replays::{RUNS as REPLAYED, write as write_replays};

/// Every job of a plan, traced, the controllers' models in `f64`, in the plan's order.
pub fn jobs(plan: &Plan) -> Vec<Job<'_>> {
    plan.jobs
        .iter()
        .flat_map(|(s, kinds)| kinds.iter().map(move |k| Job::new(s, *k)))
        .collect()
}

/// The jobs [`run()`] runs again with every controller's model in single precision:
/// the Table IV scenarios with their controllers, in the plan's order.
pub fn f32_jobs(plan: &Plan) -> Vec<Job<'_>> {
    jobs(plan)
        .into_iter()
        .filter(|job| TABLE4.contains(&job.scenario.name.as_str()))
        .map(|job| job.in_precision(Precision::F32))
        .collect()
}

/// How many runs [`run()`] makes of `plan`: its jobs and the [`f32_jobs`].
pub fn run_count(plan: &Plan) -> usize {
    plan.runs() + f32_jobs(plan).len()
}

/// What [`run()`] ran and wrote.
#[derive(Debug)]
pub struct Reproduced {
    /// Every run, in the plan's order.
    pub runs: Vec<RunResult>,
    /// The [`f32_jobs`]' runs, with every controller's model in single precision.
    pub f32_runs: Vec<RunResult>,
    /// The figures written, each `(file under figures/, caption)`.
    pub figures: Vec<(String, String)>,
    /// Wall time of the runs [s].
    pub wall_s: f64,
    /// Where report.md is.
    pub report: PathBuf,
}

/// Runs the fault study into `faults/` and returns the report's section linking it, with
/// its goals' verdicts.
fn faults_section(out: &mut Staged, study: &crate::faults::Study) -> Result<String, Error> {
    let (rows, report) = crate::faults::write(out, "faults", study)?;
    let mut md = format!(
        "\n## Faults and the safety supervisor\n\n[`faults/report.md`](faults/report.md): every \
         fault of the catalogue for every controller, with and without the supervisor ({} runs, \
         `rspm faults`, docs/safety.md).\n\n",
        rows.len()
    );
    for line in crate::faults::goals(&report) {
        md.push_str(line);
        md.push('\n');
    }
    Ok(md)
}

/// Runs `plan`, and its Table IV jobs again with every controller's model in `f32`
/// ([`f32_jobs`]), and writes into `out`: `results.json` (every `f64` run, with the paper's
/// Table IV figures beside ours where it has them), `summary.csv`, `results-f32.json` and
/// `summary-f32.csv` (the `f32` runs, each with its `f64` run's figures beside it),
/// `figures/*.png`, the replays and `report.md`; all or nothing. `progress` is told each
/// finished run's scenario name.
pub fn run(plan: &Plan, out: &Path, progress: impl Fn(&str) + Sync) -> Result<Reproduced, Error> {
    // The scenarios are built in: there is no input file to protect.
    let mut out = Staged::new(out, &Inputs::none())?;
    let jobs = jobs(plan);
    let all: Vec<Job> = jobs.iter().copied().chain(f32_jobs(plan)).collect();
    let started = std::time::Instant::now();
    let mut runs = parallel::run(&all, None, progress)?;
    let wall_s = started.elapsed().as_secs_f64();
    let f32_runs = runs.split_off(jobs.len());
    let captions = figures::draw_all(&mut out, plan, &runs)?;

    let refs: Vec<&RunResult> = runs.iter().collect();
    let json = results::results_json(&refs, |r| {
        let mut extra = serde_json::Map::new();
        if let Some((max, mean)) = paper::table_iv(&r.scenario, r.controller) {
            extra.insert("paper_max_err_deg".into(), max.into());
            extra.insert("paper_mean_err_deg".into(), mean.into());
        }
        extra
    });
    out.write("results.json", &json)?;
    out.write("summary.csv", &results::summary_csv(&refs))?;
    let f32_refs: Vec<&RunResult> = f32_runs.iter().collect();
    let json = results::results_json(&f32_refs, |r| {
        let mut extra = serde_json::Map::new();
        extra.insert(
            "controller_model_precision".into(),
            r.precision.name().into(),
        );
        let theirs = run::find(&runs, &r.scenario, r.controller);
        if let (Some(a), Some(b)) = (r.metrics.as_ref(), theirs.and_then(|t| t.metrics.as_ref())) {
            extra.insert("f64_max_err_deg".into(), b.max_err_deg.into());
            extra.insert("f64_roughness_nm".into(), b.roughness_nm.into());
            extra.insert(
                "max_err_rel_diff".into(),
                (a.max_err_deg / b.max_err_deg - 1.0).into(),
            );
            extra.insert(
                "roughness_rel_diff".into(),
                (a.roughness_nm / b.roughness_nm - 1.0).into(),
            );
        }
        extra
    });
    out.write("results-f32.json", &json)?;
    out.write("summary-f32.csv", &results::summary_csv(&f32_refs))?;
    let mut md = report::report(
        &runs,
        &f32_runs,
        plan,
        &captions,
        (wall_s, parallel::threads(all.len())),
    );
    md.push_str(&replays::write(&mut out, plan, &runs)?);
    md.push_str(&faults_section(&mut out, &plan.faults)?);
    out.write("report.md", &md)?;
    let report = out.destination("report.md");
    out.commit().context("writing the report")?;
    Ok(Reproduced {
        runs,
        f32_runs,
        figures: captions,
        wall_s,
        report,
    })
}
