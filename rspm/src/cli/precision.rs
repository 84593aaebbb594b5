//! `rspm precision`: the generated default model in single precision against the numeric
//! reference over the workspace, per output of `terms` and of the inverse kinematics
//! (`rsp_model::f32_error` says how the error is measured).

use std::io::Write;
use std::process::ExitCode;

use rsp_model::f32_error;

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Print the table as one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let table = f32_error::f32_table()?;
    let mut out = super::stdio::stdout()?;
    if args.json {
        writeln!(out, "{}", serde_json::to_string_pretty(&table)?)?;
    } else {
        writeln!(
            out,
            "The generated model in f32 against the numeric reference (f64): {} seeded states (seed {}), poses \
             uniform in the workspace box, rates uniform in ±{} rad/s, every component rounded to f32. Relative \
             error per state ‖f32 − reference‖∞ / max(‖reference‖∞, floor), the floor {} of the output's largest \
             ‖reference‖∞.\n\n{}",
            table.states,
            table.seed,
            table.rate_limit_rad_s,
            f32_error::FLOOR_FRACTION,
            table.markdown()
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
