//! `rspm faults`: the safety supervisor's fault study (`rsp_studies::faults`).

use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{Inputs, Staged};
use rsp_experiment::scenario::ControllerKind;
use rsp_studies::faults;

use super::stdio::note;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for faults.json, report.md and figures/.
    #[arg(long, default_value = "out/faults")]
    out: PathBuf,
}

/// The figure's path in the output folder.
const FIGURE: &str = "figures/faults-theta.png";

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let mut staged = Staged::new(&args.out, &Inputs::none())?;
    let cases = faults::catalogue();
    let started = std::time::Instant::now();
    let runs = faults::study(&cases, &ControllerKind::EVERY)?;
    let (_, profile) = faults::base()?;
    let rows: Vec<&faults::Row> = runs.iter().map(|(r, _)| r).collect();
    staged.write("faults.json", &serde_json::to_string_pretty(&rows)?)?;
    faults::figure(&staged.file(FIGURE)?, &runs, &cases, &profile)?;
    let owned: Vec<faults::Row> = rows.into_iter().cloned().collect();
    let report = faults::markdown(&owned, &cases, &profile, FIGURE);
    staged.write("report.md", &report)?;
    staged.commit()?;
    // The goals' lines of the report, on standard output.
    let mut out = super::stdio::stdout()?;
    for line in report.lines().filter(|l| l.starts_with("- **")) {
        std::io::Write::write_all(&mut out, format!("{line}\n").as_bytes())?;
    }
    note!(
        "{} runs in {:.1} s; wrote {}",
        owned.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
