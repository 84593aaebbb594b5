//! `rspm simulate`: one scenario, some or all of its controllers.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{Inputs, MAX_BYTES, Staged, size_text};
use rsp_experiment::parallel;
use rsp_experiment::results;
use rsp_experiment::run::Job;
use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::{self, CSV_BYTES_PER_ROW, ControllerKind, ScenarioFile};

use super::stdio::{self, note};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Scenario file (TOML, docs/scenario-file.md).
    #[arg(long, value_name = "FILE")]
    scenario: PathBuf,
    /// Run only these controllers (in place of the scenario's list, validated as it is).
    #[arg(long = "controller", value_name = "NAME", value_parser = super::controller_kind())]
    controllers: Vec<ControllerKind>,
    /// Directory for the CSV series, summary.csv and results.json.
    #[arg(long, default_value = "out/simulate")]
    out: PathBuf,
    /// Run even if the CSV series would exceed 1 GB (the estimate is printed first).
    #[arg(long)]
    allow_large: bool,
}

/// The estimated computing time [s, wall] beyond which the estimate is printed first, the
/// run printing nothing until it ends.
pub const LONG_RUN_SECONDS: f64 = 10.0;

/// `list` in place of the file's controllers: a problem of the list is the option's.
fn override_controllers(
    file: &mut ScenarioFile,
    origin: &str,
    list: &[ControllerKind],
) -> anyhow::Result<()> {
    for (i, k) in list.iter().enumerate() {
        if list[..i].contains(k) {
            anyhow::bail!("--controller {} is given twice", k.name());
        }
        if k.needs_lpm() && file.lpm.is_none() {
            anyhow::bail!(
                "--controller {} needs the scenario's [lpm] table, which {origin} has not",
                k.name()
            );
        }
    }
    file.controllers = list.to_vec();
    Ok(())
}

/// Refuses a run whose CSV series would exceed [`MAX_BYTES`] unless `allow_large`, and
/// prints the estimate of a large or long one (stderr) before it starts.
/// A file whose size cannot be estimated is left to validation, which refuses it.
fn check_size(file: &ScenarioFile, allow_large: bool) -> anyhow::Result<()> {
    let Some(estimate) = file.estimate() else {
        return Ok(());
    };
    let size = format!(
        "{} of CSV ({} controller(s) × {} rows of about {CSV_BYTES_PER_ROW} bytes)",
        size_text(estimate.csv_bytes),
        file.controllers.len(),
        estimate.ticks
    );
    if estimate.csv_bytes > MAX_BYTES {
        if !allow_large {
            anyhow::bail!(
                "this run would write about {size}, more than {}: shorten `duration_s`, \
                 lower `control_rate_hz`, run fewer controllers, or pass --allow-large",
                size_text(MAX_BYTES)
            );
        }
        note!("note: this run will write about {size}");
    }
    let threads = std::thread::available_parallelism()
        .map_or(1, usize::from)
        .clamp(1, file.controllers.len().max(1));
    let seconds = estimate.core_seconds / threads as f64;
    if seconds > LONG_RUN_SECONDS {
        note!(
            "note: this run is about {seconds:.0} s of computing on {threads} thread(s) \
             ({} ticks × {} substeps per controller); nothing is printed until it ends",
            estimate.ticks,
            file.substeps
        );
    }
    Ok(())
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (mut file, origin, base) = scenario::read(&args.scenario)?;
    if !args.controllers.is_empty() {
        override_controllers(&mut file, &origin, &args.controllers)?;
    }
    check_size(&file, args.allow_large)?;
    let scenario = scenario::validate(file, &origin, &base)?;
    let source = &scenario.source;
    let models = [
        source.file.plant_model.as_ref(),
        source.file.controller_model.model.as_ref(),
    ];
    let models = models.into_iter().flatten().map(|m| source.base.join(m));
    let inputs = Inputs::of(std::iter::once(args.scenario.clone()).chain(models));
    let mut out = Staged::new(&args.out, &inputs)?;
    for kind in &scenario.controllers {
        out.file(format!("{}-{}.csv", scenario.name, kind.name()))?;
    }
    let started = std::time::Instant::now();
    let jobs: Vec<Job> = scenario
        .controllers
        .iter()
        .map(|k| Job::new(&scenario, *k))
        .collect();
    let runs = parallel::run(&jobs, Some(out.dir()), |_| {})?;
    let elapsed = started.elapsed();
    let refs: Vec<&RunResult> = runs.iter().collect();
    out.write(
        "results.json",
        &results::results_json(&refs, |_| Default::default()),
    )?;
    out.write("summary.csv", &results::summary_csv(&refs))?;
    out.commit()?;
    write!(stdio::stdout()?, "{}", results::table(&refs))?;
    note!(
        "{} runs in {:.2} s; wrote {}",
        runs.len(),
        elapsed.as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
