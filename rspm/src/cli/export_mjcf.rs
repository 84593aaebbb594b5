//! `rspm export-mjcf`: the robot of a model file as a MuJoCo model.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use rsp_experiment::output::{self, Inputs};
use rsp_model::mjcf::{SolverSettings, mjcf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file (TOML, docs/model-file.md); default: the built-in models/ankle-3rcc.toml.
    #[arg(value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Write the MJCF to FILE instead of standard output.
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
}

impl Args {
    /// Whether the MJCF goes to standard output.
    pub fn to_stdout(&self) -> bool {
        self.out.is_none()
    }
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let params = super::ModelArgs {
        model: args.model.clone(),
    }
    .load()?;
    let text = mjcf(&params, &SolverSettings::default())
        .context("the model cannot be assembled at home")?;
    match &args.out {
        Some(path) => output::write_file(path, text.as_bytes(), &Inputs::of(&args.model))?,
        None => write!(super::stdio::stdout()?, "{text}")?,
    }
    Ok(ExitCode::SUCCESS)
}
