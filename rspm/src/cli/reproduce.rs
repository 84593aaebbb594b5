//! `rspm reproduce`: Tables IV and V beside the paper's, the claims checked, the
//! sensitivity study and the gain curves, with a report (the study is
//! [`rsp_studies::reproduce`]; this adds the progress bar and the printed summary).

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};
use rsp_studies::reproduce::plan::{self, TABLE4, TABLE5};
use rsp_studies::reproduce::{self, paper, tables};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Directory for report.md, results.json, summary.csv and figures/.
    #[arg(long, default_value = "out/reproduce")]
    out: PathBuf,
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    let plan = plan::plan()?;
    let bar = ProgressBar::new(reproduce::run_count(&plan) as u64);
    bar.set_style(
        ProgressStyle::with_template("{msg:>40} [{bar:40}] {pos}/{len} runs, {elapsed}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    let done = reproduce::run(&plan, &args.out, |name| {
        bar.set_message(name.to_owned());
        bar.inc(1);
    });
    bar.finish_and_clear();
    let done = done?;
    let runs = &done.runs;

    let mut stdout = super::stdio::stdout()?;
    writeln!(
        stdout,
        "Table IV beside the paper's (max / mean |e_x| [deg]):\n\n{}",
        tables::table_iv_vs_paper(runs, &TABLE4)
    )?;
    writeln!(
        stdout,
        "Table IV with every controller's model in f32 (plant in f64):\n\n{}",
        tables::table_iv_f32(runs, &done.f32_runs, &TABLE4)
    )?;
    let mut claims = paper::table_iv_claims(runs);
    claims.extend(paper::table_v(runs, &TABLE5));
    writeln!(
        stdout,
        "The paper's claims:\n{}",
        paper::verdicts_text(&claims)
    )?;
    let unstable = runs
        .iter()
        .chain(&done.f32_runs)
        .filter(|r| !r.stable())
        .count();
    writeln!(
        stdout,
        "{} runs in {:.1} s, {unstable} unstable (variants and f32 runs included); wrote {}",
        runs.len() + done.f32_runs.len(),
        done.wall_s,
        done.report.display()
    )?;
    Ok(ExitCode::SUCCESS)
}
