//! What a sweep costs before it runs: its runs, their simulated time and control ticks,
//! the size of its rows file; and the bounds above which a sweep is refused unless the
//! caller allows a large one (`rspm sweep --allow-large`).

use std::fmt;
use std::ops::Range;

use super::spec::Sweep;
use crate::Error;
use rsp_experiment::output::size_text;

/// The largest rows file a sweep writes without being allowed a large one [bytes].
pub const MAX_ROWS_BYTES: u64 = rsp_experiment::output::MAX_BYTES;

/// The most runs (samples × controllers) a sweep makes without being allowed a large one:
/// 25 times the paper's box (40,000 runs); a million 10 s runs take about 5 hours on two
/// cores (`sweeps/scaling.toml`: 128 runs in 4.5 s on one, `docs/benchmarks.md`), and the
/// summary keeps 40 bytes of each stable run in memory (40 MB).
pub const MAX_RUNS: u64 = 1_000_000;

/// Bytes per row of `rows.parquet` besides the sampled quantities' columns. Measured: a
/// sweep of 4,096 samples × 4 controllers (3 quantities, one a 2-point grid; 50 ms runs,
/// all stable) wrote 795,230 bytes for 16,384 rows, 48.5 bytes a row; this estimate gives
/// 56 there. A failed run adds its failure's text (about 100 bytes).
pub const ROW_BYTES: u64 = 32;

/// Bytes per row per sampled quantity (one double, plainly encoded).
pub const ROW_BYTES_PER_QUANTITY: u64 = 8;

/// What some samples of a sweep cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Samples.
    pub samples: u64,
    /// Runs: samples × controllers.
    pub runs: u64,
    /// Their simulated time, summed [s].
    pub simulated_s: f64,
    /// Their control ticks, summed.
    pub ticks: f64,
    /// The rows file's size [bytes], about ([`ROW_BYTES`], [`ROW_BYTES_PER_QUANTITY`]).
    pub rows_bytes: u64,
}

impl Estimate {
    /// Of the samples `range` of `sweep`.
    pub fn of(sweep: &Sweep, range: Range<u64>) -> Self {
        let samples = range.end.saturating_sub(range.start);
        let controllers = sweep.controllers.len() as u64;
        let bases = sweep.bases.len().max(1) as u64;
        let (mut simulated_s, mut ticks) = (0.0, 0.0);
        for (i, base) in (0u64..).zip(&sweep.bases) {
            // Sample k perturbs base k mod bases: those of the range.
            let of_base = |end: u64| end / bases + u64::from(end % bases > i);
            let n = (of_base(range.end) - of_base(range.start)) as f64 * controllers as f64;
            let file = sweep.prepare(base);
            simulated_s += n * file.duration_s;
            ticks += n * (file.duration_s * file.control_rate_hz).round();
        }
        let runs = samples.saturating_mul(controllers);
        let per_row = ROW_BYTES + ROW_BYTES_PER_QUANTITY * sweep.parameters.len() as u64;
        Self {
            samples,
            runs,
            simulated_s,
            ticks,
            rows_bytes: runs.saturating_mul(per_row),
        }
    }

    /// Of the whole sweep.
    pub fn whole(sweep: &Sweep) -> Self {
        Self::of(sweep, 0..sweep.samples)
    }

    /// Refuses an estimate above [`MAX_ROWS_BYTES`] or [`MAX_RUNS`] unless `allow_large`,
    /// saying so and how to allow it.
    pub fn check(&self, allow_large: bool) -> Result<(), Error> {
        let mut over = Vec::new();
        if self.rows_bytes > MAX_ROWS_BYTES {
            over.push(format!(
                "its rows file would be about {} (the bound is {})",
                size_text(self.rows_bytes),
                size_text(MAX_ROWS_BYTES)
            ));
        }
        if self.runs > MAX_RUNS {
            over.push(format!("{} runs (the bound is {MAX_RUNS})", self.runs));
        }
        if over.is_empty() || allow_large {
            return Ok(());
        }
        Err(Error::Invalid(format!(
            "a large sweep: {}; {self}. Refused before any run: pass --allow-large to run \
             it anyway, or take fewer samples",
            over.join(", ")
        )))
    }
}

impl fmt::Display for Estimate {
    /// `96 runs (24 samples × 4 controllers), 96 s simulated (96000 control ticks), rows
    /// about 9.2 kB`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let controllers = self.runs.checked_div(self.samples).unwrap_or(0);
        write!(
            f,
            "{} runs ({} samples × {controllers} controllers), {} s simulated ({:.0} control \
             ticks), rows about {}",
            self.runs,
            self.samples,
            self.simulated_s,
            self.ticks,
            size_text(self.rows_bytes)
        )
    }
}
