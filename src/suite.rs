//! The experiment suite: the jobs of a plan run on every core, and what `rspm reproduce`
//! makes of them (the figures, results.json, summary.csv, the replays and report.md),
//! written all or nothing into an output folder. The `rspm` command only adds the
//! progress bar and what it prints.

use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use anyhow::Context;

use crate::experiment::{self, Precision, RunResult};
use crate::output::Staged;
use crate::report::{self, CsvWriter, figures, markdown, paper};
use crate::scenario::{ControllerKind, Scenario};
use crate::study::{Plan, TABLE4, TABLE5};
use rsp_sim::{MeasurementModel, Sample};

/// How many runs [`run_jobs`] makes at a time for `jobs` jobs: one per core.
pub fn workers(jobs: usize) -> usize {
    std::thread::available_parallelism()
        .map_or(2, |n| n.get())
        .min(jobs)
}

/// The runs of a lockstep group [`run_jobs_in`] makes of `jobs` jobs: enough groups for
/// every core, up to a whole AVX-512 vector of runs each.
fn group_size(jobs: usize) -> usize {
    jobs.div_ceil(workers(jobs).max(1))
        .clamp(1, experiment::LOCKSTEP_RUNS)
}

/// How many threads [`run_jobs_in`] runs `jobs` jobs on: one per group, at most one per
/// core.
pub fn threads(jobs: usize) -> usize {
    workers(jobs.div_ceil(group_size(jobs)))
}

/// Every `(scenario, controller)` job of a plan, in the plan's order.
pub fn jobs(plan: &Plan) -> Vec<(&Scenario, ControllerKind)> {
    plan.jobs
        .iter()
        .flat_map(|(s, kinds)| kinds.iter().map(move |k| (s, *k)))
        .collect()
}

/// The jobs [`reproduce`] runs again with every controller's model in single precision:
/// the Table IV scenarios with their controllers, in the plan's order.
pub fn f32_jobs(plan: &Plan) -> Vec<(&Scenario, ControllerKind)> {
    jobs(plan)
        .into_iter()
        .filter(|(s, _)| TABLE4.contains(&s.name.as_str()))
        .collect()
}

/// How many runs [`reproduce`] makes of `plan`: its jobs and the [`f32_jobs`].
pub fn reproduce_runs(plan: &Plan) -> usize {
    plan.runs() + f32_jobs(plan).len()
}

pub use crate::experiment::Job;

/// Runs every `(scenario, controller)` job with the controller's model in `f64`, as many
/// at a time as the machine has cores, and returns the results in the order given; with
/// `csv_dir`, each run's samples stream to `<csv_dir>/<scenario>-<controller>.csv`.
/// `progress` is told each finished job's scenario name.
pub fn run_jobs(
    jobs: &[(&Scenario, ControllerKind)],
    csv_dir: Option<&Path>,
    progress: impl Fn(&str) + Sync,
) -> anyhow::Result<Vec<RunResult>> {
    let jobs: Vec<Job> = jobs.iter().map(|(s, k)| (*s, *k, Precision::F64)).collect();
    run_jobs_in(&jobs, csv_dir, progress)
}

/// [`run_jobs`] with each job's precision (a CSV of an `f32` run is named
/// `<scenario>-<controller>-f32.csv`). The jobs run in lockstep groups
/// (`experiment::run_together`: their plants in one batch per RK4 stage), as many groups
/// at a time as the machine has cores, each run computing what it computes alone.
pub fn run_jobs_in(
    jobs: &[Job],
    csv_dir: Option<&Path>,
    progress: impl Fn(&str) + Sync,
) -> anyhow::Result<Vec<RunResult>> {
    let groups: Vec<&[Job]> = jobs.chunks(group_size(jobs.len())).collect();
    let group = |group: &[Job]| -> anyhow::Result<Vec<RunResult>> {
        let mut csvs = group
            .iter()
            .map(|&(scenario, kind, precision)| {
                let suffix = match precision {
                    Precision::F64 => String::new(),
                    p => format!("-{}", p.name()),
                };
                let name = format!("{}-{}{suffix}.csv", scenario.name, kind.name());
                csv_dir
                    .map(|dir| CsvWriter::create(&dir.join(name)))
                    .transpose()
            })
            .collect::<anyhow::Result<Vec<_>>>()?;
        let observers = csvs.iter_mut().map(|csv| {
            move |s: &Sample| {
                if let Some(csv) = csv.as_mut() {
                    csv.write(s);
                }
            }
        });
        let runs = experiment::run_together(group.iter().copied().zip(observers));
        for csv in csvs.into_iter().flatten() {
            csv.finish()?;
        }
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        for (scenario, ..) in group {
            progress(&scenario.name);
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
    let mut runs = results
        .into_inner()
        .map_err(|_| anyhow::anyhow!("a simulation thread panicked"))?;
    runs.sort_by_key(|(index, _)| *index);
    let mut all = Vec::with_capacity(jobs.len());
    for (_, r) in runs {
        all.extend(r?);
    }
    Ok(all)
}

/// What [`reproduce`] ran and wrote.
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
    /// Where report.md now is.
    pub report: PathBuf,
}

/// Runs `plan`, and its Table IV jobs again with every controller's model in `f32`
/// ([`f32_jobs`]), and writes into `out`: `results.json` (every `f64` run, with the paper's
/// Table IV figures beside ours where it has them), `summary.csv`, `results-f32.json` and
/// `summary-f32.csv` (the `f32` runs, each with its `f64` run's figures beside it),
/// `figures/*.png`, the replays and `report.md`; all or nothing. `progress` is told each
/// finished run's scenario name.
pub fn reproduce(
    plan: &Plan,
    out: &Path,
    progress: impl Fn(&str) + Sync,
) -> anyhow::Result<Reproduced> {
    let mut out = Staged::new(out)?;
    let jobs = jobs(plan);
    let all: Vec<Job> = jobs
        .iter()
        .map(|(s, k)| (*s, *k, Precision::F64))
        .chain(
            f32_jobs(plan)
                .into_iter()
                .map(|(s, k)| (s, k, Precision::F32)),
        )
        .collect();
    let started = std::time::Instant::now();
    let mut runs = run_jobs_in(&all, None, progress)?;
    let wall_s = started.elapsed().as_secs_f64();
    let f32_runs = runs.split_off(jobs.len());
    let captions = draw_figures(&mut out, plan, &runs)?;

    let refs: Vec<&RunResult> = runs.iter().collect();
    let json = report::results_json(&refs, |r| {
        let mut extra = serde_json::Map::new();
        if let Some((max, mean)) = paper::table_iv(&r.scenario, r.controller) {
            extra.insert("paper_max_err_deg".into(), max.into());
            extra.insert("paper_mean_err_deg".into(), mean.into());
        }
        extra
    });
    out.write("results.json", &json)?;
    out.write("summary.csv", &report::summary_csv(&refs))?;
    let f32_refs: Vec<&RunResult> = f32_runs.iter().collect();
    let json = report::results_json(&f32_refs, |r| {
        let mut extra = serde_json::Map::new();
        extra.insert(
            "controller_model_precision".into(),
            r.precision.name().into(),
        );
        let theirs = experiment::find(&runs, &r.scenario, r.controller);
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
    out.write("summary-f32.csv", &report::summary_csv(&f32_refs))?;
    let mut md = markdown::report(
        &runs,
        &f32_runs,
        plan,
        &captions,
        (wall_s, threads(all.len())),
    );
    md.push_str(&crate::replay::write_reproduce(&mut out, plan, &runs)?);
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

/// Collects the figures: each drawn into the staged output and listed with its caption.
struct Figures<'a> {
    out: &'a mut Staged,
    captions: Vec<(String, String)>,
}

impl Figures<'_> {
    fn draw(
        &mut self,
        file: String,
        caption: String,
        panels: Vec<figures::Panel>,
    ) -> anyhow::Result<()> {
        let path = self.out.file(format!("figures/{file}"))?;
        figures::draw(&path, &caption, &panels)
            .map_err(|e| anyhow::anyhow!("drawing {}: {e}", path.display()))?;
        self.captions.push((file, caption));
        Ok(())
    }

    /// A scenario's error-norm and torque figures.
    fn runs(&mut self, name: &str, torques: &str, set: &[&RunResult]) -> anyhow::Result<()> {
        self.draw(
            format!("{name}-error-norm.png"),
            format!("{name}: error norm"),
            vec![figures::error_norms(set)],
        )?;
        self.draw(
            format!("{name}-torques.png"),
            format!("{name}: {torques}"),
            figures::torques(set),
        )
    }
}

fn of<'a>(runs: &'a [RunResult], scenario: &str) -> Vec<&'a RunResult> {
    runs.iter().filter(|r| r.scenario == scenario).collect()
}

/// Draws every figure of the report into `out/figures/` and returns their captions.
fn draw_figures(
    out: &mut Staged,
    plan: &Plan,
    runs: &[RunResult],
) -> anyhow::Result<Vec<(String, String)>> {
    let mut figs = Figures {
        out,
        captions: Vec::new(),
    };
    for name in TABLE4 {
        let mut set = of(runs, name);
        set.retain(|r| ControllerKind::ALL.contains(&r.controller));
        figs.runs(name, "actuator torques", &set)?;
        figs.draw(
            format!("{name}-axis-errors.png"),
            format!("{name}: per-axis errors"),
            figures::axis_errors(&set),
        )?;
        let pose_only = of(runs, &format!("{name}.pose-only"));
        figs.draw(
            format!("{name}-pose-only-torques.png"),
            format!("{name}, only x measured: actuator torques"),
            figures::torques(&pose_only),
        )?;
        if let Some(first) = set.first().filter(|_| name == "table4-disturbance") {
            figs.draw(
                format!("{name}-profile.png"),
                format!("{name}: the disturbance"),
                vec![figures::disturbance(first)],
            )?;
        }
    }
    figs.draw(
        "sensitivity.png".into(),
        "the sensitivity study: max |e_x| per setting".into(),
        figures::sensitivity(runs, &plan.sensitivity),
    )?;
    for c in &plan.curves {
        let pose_only = c.measurement == MeasurementModel::PoseOnly;
        let file = format!(
            "curve-{}-{}{}.png",
            c.controller.name(),
            c.gain.rsplit('.').next().unwrap_or(c.gain),
            if pose_only { "-pose-only" } else { "" }
        );
        figs.draw(
            file,
            format!(
                "{} of {}: max |e_x| and roughness per Table IV scenario{}",
                c.gain,
                c.controller.name(),
                if pose_only { ", only x measured" } else { "" }
            ),
            figures::curve(runs, c, &TABLE4),
        )?;
    }
    let lpms: Vec<(String, rsp_runtime::resistance::Lpm)> = TABLE5
        .iter()
        .filter_map(|n| plan.scenario(n))
        .filter_map(|s| s.lpm.map(|(l, _)| (format!("LPM {}", s.name), l)))
        .collect();
    for name in TABLE5 {
        let set = of(runs, name);
        if let Some(rlpm) = set
            .iter()
            .find(|r| r.controller == ControllerKind::StbcRlpm)
        {
            if name == TABLE5[0] {
                figs.draw(
                    "ankle-loop.png".into(),
                    "the actual ankle against the four linear models".into(),
                    vec![figures::ankle_loop(rlpm, &lpms)],
                )?;
            }
            figs.draw(
                format!("{name}-external.png"),
                format!("{name}: actual and estimated external torque"),
                figures::external_torques(rlpm),
            )?;
        }
        figs.runs(name, "control efforts", &set)?;
    }
    Ok(figs.captions)
}
