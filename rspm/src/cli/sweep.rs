//! `rspm sweep`: many perturbed runs on every core or as shards of a job array; `merge`
//! of the shards; `case` to rerun one run as a scenario file.

use std::io::{IsTerminal as _, Write as _};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use rsp_experiment::output::{self, Inputs};
use rsp_studies::sweep::{self, Shard, Written};

#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    action: Option<Action>,
    /// The sweep file (TOML, docs/sweep-file.md).
    #[arg(required = true, value_name = "SPEC")]
    spec: Option<PathBuf>,
    /// Output folder: rows.parquet and sweep.json, and for a whole sweep summary.json,
    /// report.md and figures/.
    #[arg(long, required = true, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Run only shard I of N (0-based): a contiguous block of the samples, for a job array;
    /// `rspm sweep merge` combines the shards.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
}

#[derive(Debug, clap::Subcommand)]
enum Action {
    /// Combine shard folders into what the unsharded sweep writes (refusing missing or
    /// duplicated samples, naming them).
    Merge {
        /// The shards' output folders.
        #[arg(required = true, value_name = "SHARD_DIR")]
        dirs: Vec<PathBuf>,
        /// Output folder.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
    /// Write run K of a sweep output folder as a scenario file that `rspm simulate` reruns
    /// to the same figures.
    Case {
        /// A sweep (or shard) output folder.
        dir: PathBuf,
        /// The sample's index.
        k: u64,
        /// Write to this file instead of standard output.
        #[arg(long, value_name = "FILE")]
        out: Option<PathBuf>,
    },
}

impl Args {
    /// Whether the command prints on standard output (all but `case --out`).
    pub fn to_stdout(&self) -> bool {
        !matches!(self.action, Some(Action::Case { out: Some(_), .. }))
    }
}

pub fn run(args: &Args) -> anyhow::Result<ExitCode> {
    match &args.action {
        Some(Action::Merge { dirs, out }) => {
            let started = Instant::now();
            let written = sweep::merge(dirs, out)?;
            report(&written, out, started)?;
        }
        Some(Action::Case { dir, k, out }) => {
            let text = sweep::case(dir, *k)?;
            match out {
                Some(path) => {
                    let read = Inputs::of([dir.join(sweep::manifest::FILE), dir.join(sweep::ROWS)]);
                    output::write_file(path, text.as_bytes(), &read)?;
                }
                None => super::stdio::stdout()?.write_all(text.as_bytes())?,
            }
        }
        None => {
            let (Some(spec), Some(out)) = (&args.spec, &args.out) else {
                anyhow::bail!("name a sweep file and --out DIR");
            };
            let sweep = sweep::spec::read(spec)?;
            let shard = args.shard.unwrap_or(Shard::WHOLE);
            let range = shard.range(sweep.samples);
            let total = (range.end - range.start) * sweep.controllers.len() as u64;
            let progress = Progress::new(total, shard);
            let started = Instant::now();
            let written =
                sweep::run_to(&sweep, spec, shard, args.jobs.map(usize::from), out, |n| {
                    progress.add(n)
                })?;
            progress.finish();
            report(&written, out, started)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs done, rate and time left: a bar on a terminal, a line every 10 % in a log (a
/// batch job's output file).
struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicU64,
    total: u64,
    started: Instant,
    shard: Shard,
}

impl Progress {
    fn new(total: u64, shard: Shard) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total);
            bar.set_style(
                ProgressStyle::with_template(
                    "[{bar:40}] {pos}/{len} runs, {per_sec}, {eta} left ({elapsed})",
                )
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
            );
            bar
        });
        Self {
            bar,
            done: AtomicU64::new(0),
            total,
            started: Instant::now(),
            shard,
        }
    }

    fn add(&self, n: u64) {
        let before = self.done.fetch_add(n, Ordering::Relaxed);
        let done = before + n;
        match &self.bar {
            Some(bar) => bar.inc(n),
            None => {
                let tenth = |v: u64| v * 10 / self.total.max(1);
                if tenth(done) > tenth(before) {
                    let s = self.started.elapsed().as_secs_f64();
                    let rate = done as f64 / s.max(1e-9);
                    let left = (self.total - done.min(self.total)) as f64 / rate.max(1e-9);
                    super::stdio::note!(
                        "sweep shard {}: {done}/{} runs, {rate:.1} runs/s, {left:.0} s left",
                        self.shard,
                        self.total
                    );
                }
            }
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// What was written, and the headline per controller; a closed standard output is an
/// error (exit 2), not a panic.
fn report(written: &Written, out: &std::path::Path, started: Instant) -> anyhow::Result<()> {
    let mut stdout = super::stdio::stdout()?;
    writeln!(
        stdout,
        "{} runs in {:.1} s -> {}",
        written.rows,
        started.elapsed().as_secs_f64(),
        out.display()
    )?;
    if let Some(s) = &written.summary {
        writeln!(
            stdout,
            "controller  stable    max |e_x| p50 / p90 [deg]  roughness p50 [N·m]"
        )?;
        for c in &s.controllers {
            let show = |v: Option<f64>| v.map_or_else(|| "–".into(), |v| format!("{v:.3}"));
            writeln!(
                stdout,
                "{:<10}  {:>6.1} %  {:>8} / {:<8}            {}",
                c.controller,
                100.0 * c.stability_rate,
                show(c.max_err_deg.p50),
                show(c.max_err_deg.p90),
                show(c.roughness_nm.p50)
            )?;
        }
    }
    Ok(())
}
