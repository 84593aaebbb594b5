//! What a scenario's runs will cost before they start: the bytes of their CSV series and
//! their computing time, from figures measured on the shipped scenarios.

use super::{MAX_TICKS, ScenarioFile, bounds};
use crate::results::CSV_HEADER;

/// Mean bytes of one CSV row (one control tick: 25 numbers in Rust's shortest form,
/// `results::CsvWriter`): 472, the mean measured on the shipped `table4-disturbance`
/// (465 to 478 per controller; `table4-upper` and `table5-case1` have 416 to 442).
pub const CSV_BYTES_PER_ROW: u64 = 472;

/// Computing time of one plant RK4 step with its share of the control tick and of the CSV
/// row, on one core [s]: measured with the release build on `table4-upper` run for 100 s
/// (10⁵ ticks × 4 substeps in 1.8 s for each of `ctc`, `stbc`, `smc-tde`).
pub const SECONDS_PER_PLANT_STEP: f64 = 4.5e-6;

/// The estimated cost of running every controller of a scenario.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Control ticks of each run (a CSV row each).
    pub ticks: u64,
    /// Bytes of all the CSV series (one file per controller, a row per tick).
    pub csv_bytes: u64,
    /// Computing time summed over the runs, on one core [s].
    pub core_seconds: f64,
}

impl ScenarioFile {
    /// The estimated cost of its runs, each to its end (one that ends early costs less):
    /// cheap, so a caller can refuse a run before [`super::validate`]'s checks, whose
    /// workspace check alone visits every tick. `None` if the duration, rate or substeps
    /// are out of their ranges or the run beyond its limits, which `validate` refuses.
    pub fn estimate(&self) -> Option<Estimate> {
        let period = 1.0 / self.control_rate_hz;
        let ticks = (self.duration_s / period).round();
        let sane = bounds::DURATION_S.contains(self.duration_s)
            && bounds::CONTROL_RATE_HZ.contains(self.control_rate_hz)
            && (1..=100).contains(&self.substeps)
            && (1.0..=MAX_TICKS).contains(&ticks);
        if !sane {
            return None;
        }
        let ticks = ticks as u64;
        let runs = self.controllers.len() as u64;
        let per_file = CSV_HEADER.len() as u64 + 1 + ticks * CSV_BYTES_PER_ROW;
        let steps = ticks * self.substeps as u64 * runs;
        Some(Estimate {
            ticks,
            csv_bytes: per_file * runs,
            core_seconds: steps as f64 * SECONDS_PER_PLANT_STEP,
        })
    }
}
