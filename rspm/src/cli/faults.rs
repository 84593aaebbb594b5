//! `rspm faults`: the safety supervisor's fault study (`rsp_studies::faults`).

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{Inputs, Staged};
use rsp_experiment::scenario::ControllerKind;
use rsp_studies::faults;

use super::stdio::note;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Run only these controllers (default: every controller).
    #[arg(long = "controller", value_name = "NAME", value_parser = super::controller_kind())]
    controllers: Vec<ControllerKind>,
    /// Directory for faults.json, report.md and figures/.
    #[arg(long, default_value = "out/faults")]
    out: PathBuf,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    // The study is built in: there is no input file to protect.
    let mut staged = Staged::new(&args.out, &Inputs::none())?;
    let mut study = faults::Study::full();
    if !args.controllers.is_empty() {
        study.controllers.clone_from(&args.controllers);
    }
    let started = std::time::Instant::now();
    let (rows, report) = faults::write(&mut staged, "", &study)?;
    staged.commit()?;
    let mut out = super::stdio::stdout()?;
    for line in faults::goals(&report) {
        writeln!(out, "{line}")?;
    }
    note!(
        "{} runs in {:.1} s; wrote {}",
        rows.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
