//! `rspm simulate`: one scenario, some or all of its controllers.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{Inputs, Staged};
use rsp_experiment::parallel;
use rsp_experiment::results;
use rsp_experiment::run::Job;
use rsp_experiment::run::RunResult;
use rsp_experiment::scenario::{self, ControllerKind};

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
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let (mut file, origin, base) = scenario::read(&args.scenario)?;
    if !args.controllers.is_empty() {
        file.controllers = args.controllers.clone();
    }
    let scenario = scenario::validate(file, &origin, &base)?;
    let plant_model =
        (scenario.source.file.plant_model.as_ref()).map(|m| scenario.source.base.join(m));
    let inputs = Inputs::of(std::iter::once(args.scenario.clone()).chain(plant_model));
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
