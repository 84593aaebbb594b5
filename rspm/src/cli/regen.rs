//! `rspm regen`: regenerate the expression graphs after a model change.

use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Model file to generate from.
    #[arg(default_value = rsp_model::model_file::DEFAULT_PATH)]
    model: PathBuf,
    /// Directory for the graphs.
    #[arg(long, default_value = "generated")]
    out: PathBuf,
    /// Do not write CasADi's own C beside the graphs (only the benchmarks use it).
    #[arg(long)]
    no_casadi_c: bool,
    /// Do not write the baked graph's emitted Rust beside it (for the shipped model, the
    /// committed copy of the module `build.rs` compiles).
    #[arg(long)]
    no_rust: bool,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let report =
        rsp_model::regen::regenerate(&args.model, &args.out, !args.no_casadi_c, !args.no_rust)?;
    super::stdio::note!("{}", report.trim_end());
    super::stdio::note!(
        "wrote the graphs of {} into {}",
        args.model.display(),
        args.out.display()
    );
    Ok(ExitCode::SUCCESS)
}
