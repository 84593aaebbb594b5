//! `rspm validate-identification`: identification checked against a robot the fit never
//! sees, on rsp-sim and on any plant whose logs a manifest names, and the patient's ankle
//! from the momentum observer (`rsp_studies::identification`).

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use rsp_experiment::output::{Inputs, Staged};
use rsp_studies::identification::{self, Inputs as StudyInputs};

use super::stdio::note;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// The folder of the real robot (`robot.toml`), the excitation (`excite.toml`) and the
    /// held-out motion (`held-out.toml`).
    #[arg(long, default_value = "scenarios/identification", value_name = "DIR")]
    inputs: PathBuf,
    /// Another plant's logs: a manifest.json as examples/python/identification_mujoco.py
    /// writes for MuJoCo (repeatable).
    #[arg(long = "plant-logs", value_name = "MANIFEST.json")]
    manifests: Vec<PathBuf>,
    /// Directory for report.md, validation.json, models/ and figures/.
    #[arg(long, default_value = "out/validate-identification")]
    out: PathBuf,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let mut protected = vec![args.inputs.clone()];
    protected.extend(args.manifests.iter().cloned());
    let mut staged = Staged::new(&args.out, &Inputs::of(&protected))?;
    let started = std::time::Instant::now();
    let inputs = StudyInputs {
        dir: args.inputs.clone(),
        manifests: args.manifests.clone(),
    };
    let (validation, report) = identification::write(&mut staged, &inputs)?;
    staged.commit()?;
    let mut out = super::stdio::stdout()?;
    writeln!(out, "{report}")?;
    note!(
        "{} identifications and {} tracking runs in {:.1} s; wrote {}",
        validation.cases.len(),
        validation.tracking.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
