//! `rspm sweep`: many perturbed runs on every core or as shards of a job array; `merge`
//! of the shards; `case` to rerun one run as a scenario file.

use std::io::{IsTerminal as _, Write as _};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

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
    /// Worker threads (default: every core; more than the machine's cores run on its
    /// cores, with a note).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..))]
    jobs: Option<u16>,
    /// Run a sweep above the bounds (a rows file over 1 GB, or over 10^6 runs) that is
    /// otherwise refused before any run (docs/sweep-file.md, "Size").
    #[arg(long)]
    allow_large: bool,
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
            let estimate = sweep::Estimate::of(&sweep, shard.range(sweep.samples));
            let threads = threads(args.jobs);
            let plural = if threads == 1 { "" } else { "s" };
            super::stdio::note!(
                "sweep `{}` shard {shard}: {estimate}, on {threads} thread{plural}",
                sweep.name
            );
            let progress = Progress::new(estimate.runs, shard);
            let started = Instant::now();
            let written = std::thread::scope(|scope| {
                let ticker = progress.tick_in(scope);
                let written = sweep::run_to(
                    &sweep,
                    spec,
                    shard,
                    Some(threads),
                    args.allow_large,
                    out,
                    |n| progress.add(n),
                );
                progress.finish();
                if let Some(ticker) = ticker {
                    // A ticker that panicked only lost progress lines.
                    let _ = ticker.join();
                }
                written
            })?;
            report(&written, out, started)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The worker threads for `--jobs` (every core if absent): never more than the machine's
/// cores, saying so when `--jobs` asked for more.
fn threads(jobs: Option<u16>) -> usize {
    let cores = sweep::shard::cores();
    match jobs.map(usize::from) {
        Some(j) if j > cores => {
            super::stdio::note!(
                "--jobs {j}: this machine has {cores} cores; running {cores} threads"
            );
            cores
        }
        Some(j) => j,
        None => cores,
    }
}

/// The first progress line of a log, after this long.
const FIRST_LINE: Duration = Duration::from_secs(2);

/// The longest a log goes without a progress line.
const LINE_EVERY: Duration = Duration::from_secs(10);

/// Runs done, rate and time left: a bar on a terminal; in a log (a batch job's output
/// file) a line after [`FIRST_LINE`], then at least every [`LINE_EVERY`] and at every
/// 10 %.
struct Progress {
    bar: Option<ProgressBar>,
    done: AtomicU64,
    total: u64,
    started: Instant,
    shard: Shard,
    /// When the log's last line was written (`None`: none yet).
    last_line: Mutex<Option<Instant>>,
    /// Set when the runs are over: the ticker stops.
    over: (Mutex<bool>, Condvar),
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
            last_line: Mutex::new(None),
            over: (Mutex::new(false), Condvar::new()),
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
                    self.line(done);
                }
            }
        }
    }

    /// In a log, a thread that writes a line when one is due by time ([`FIRST_LINE`],
    /// [`LINE_EVERY`]) until [`Progress::finish`].
    fn tick_in<'scope>(
        &'scope self,
        scope: &'scope std::thread::Scope<'scope, '_>,
    ) -> Option<std::thread::ScopedJoinHandle<'scope, ()>> {
        self.bar.is_none().then(|| scope.spawn(|| self.tick()))
    }

    fn tick(&self) {
        let (over, wake) = &self.over;
        let mut done = over.lock().unwrap_or_else(PoisonError::into_inner);
        while !*done {
            let last = *self
                .last_line
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            let due = last.map_or(self.started + FIRST_LINE, |t| t + LINE_EVERY);
            let now = Instant::now();
            if now >= due {
                self.line(self.done.load(Ordering::Relaxed));
                continue;
            }
            done = wake
                .wait_timeout(done, due - now)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
    }

    /// `sweep shard 0/1: 40/96 runs, 190.2 runs/s, 0 s left`.
    fn line(&self, done: u64) {
        *self
            .last_line
            .lock()
            .unwrap_or_else(PoisonError::into_inner) = Some(Instant::now());
        let s = self.started.elapsed().as_secs_f64();
        if done == 0 {
            super::stdio::note!(
                "sweep shard {}: 0/{} runs after {s:.0} s (no run finished yet)",
                self.shard,
                self.total
            );
            return;
        }
        let rate = done as f64 / s.max(1e-9);
        let left = (self.total - done.min(self.total)) as f64 / rate;
        super::stdio::note!(
            "sweep shard {}: {done}/{} runs, {rate:.1} runs/s, {left:.0} s left",
            self.shard,
            self.total
        );
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
        let (over, wake) = &self.over;
        *over.lock().unwrap_or_else(PoisonError::into_inner) = true;
        wake.notify_all();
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
            "controller  stable    invalid  max |e_x| p50 / p90 [deg]  roughness p50 [N·m]"
        )?;
        for c in &s.controllers {
            let show = |v: Option<f64>| v.map_or_else(|| "–".into(), |v| format!("{v:.3}"));
            writeln!(
                stdout,
                "{:<10}  {:>6.1} %  {:>7}  {:>8} / {:<8}            {}",
                c.controller,
                100.0 * c.stability_rate,
                c.invalid,
                show(c.max_err_deg.p50),
                show(c.max_err_deg.p90),
                show(c.roughness_nm.p50)
            )?;
        }
    }
    Ok(())
}
