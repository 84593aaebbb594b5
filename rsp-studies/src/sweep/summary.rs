//! What a sweep's rows say, per controller: how often it stayed stable, how its error,
//! roughness and peak torque are distributed, its worst runs, and the robustness map.
//! Computed in one pass over the rows (keeping a few numbers per run for the quantiles).

use serde::Serialize;

use super::quantity::Quantity;
use super::rows::Row;
use super::spec::{Map, Sweep};
use crate::Error;

/// Runs listed as a controller's worst.
pub const WORST: usize = 5;

/// Order statistics of a set of values (linear interpolation between order statistics,
/// numpy's and pandas' default); all `None` for an empty set.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantiles {
    /// Number of values.
    pub n: usize,
    /// Smallest.
    pub min: Option<f64>,
    /// Median.
    pub p50: Option<f64>,
    /// 90th percentile.
    pub p90: Option<f64>,
    /// 99th percentile.
    pub p99: Option<f64>,
    /// Largest.
    pub max: Option<f64>,
    /// Mean.
    pub mean: Option<f64>,
}

impl Quantiles {
    /// Of `values` (sorted here).
    pub fn of(values: &mut [f64]) -> Self {
        values.sort_by(f64::total_cmp);
        let n = values.len();
        let at = |q: f64| quantile_sorted(values, q);
        Self {
            n,
            min: values.first().copied(),
            p50: at(0.5),
            p90: at(0.9),
            p99: at(0.99),
            max: values.last().copied(),
            mean: (n > 0).then(|| values.iter().sum::<f64>() / n as f64),
        }
    }
}

/// The `q`-quantile of sorted `values`, interpolating linearly between order statistics.
pub fn quantile_sorted(values: &[f64], q: f64) -> Option<f64> {
    let last = values.len().checked_sub(1)?;
    let position = q.clamp(0.0, 1.0) * last as f64;
    let below = position.floor() as usize;
    let above = (below + 1).min(last);
    let (a, b) = (*values.get(below)?, *values.get(above)?);
    Some(a + (b - a) * (position - below as f64))
}

/// One of a controller's worst runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Worst {
    /// The sample.
    pub index: u64,
    /// Its base scenario.
    pub scenario: String,
    /// Why it failed, if it did.
    pub failure: Option<String>,
    /// When [s], if it did.
    pub unstable_at_s: Option<f64>,
    /// Its max |e_x| [deg] (up to the failure), if a tick completed.
    pub max_err_deg: Option<f64>,
    /// The sampled values, by quantity name.
    pub values: Vec<(String, f64)>,
}

impl Worst {
    /// Larger is worse: a failure is worse than any completed run, an earlier failure worse
    /// than a later one; among completed runs the larger max |e_x|.
    fn badness(&self) -> (bool, f64) {
        match self.unstable_at_s {
            Some(t) => (true, -t),
            None => (false, self.max_err_deg.unwrap_or(f64::INFINITY)),
        }
    }
}

/// One controller's figures over the sweep.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ControllerSummary {
    /// The controller.
    pub controller: &'static str,
    /// Runs.
    pub runs: u64,
    /// Runs that reached their end.
    pub stable: u64,
    /// Runs that went unstable (or could not start).
    pub unstable: u64,
    /// Samples not run: their scenario was invalid ([`super::rows::INVALID`]); neither
    /// stable nor unstable.
    pub invalid: u64,
    /// `stable / (runs - invalid)`: of the runs made, those that reached their end (0 if
    /// none was made).
    pub stability_rate: f64,
    /// Max |e_x| of the stable runs [deg].
    pub max_err_deg: Quantiles,
    /// Mean |e_x| of the stable runs [deg].
    pub mean_err_deg: Quantiles,
    /// Torque roughness of the stable runs [N·m].
    pub roughness_nm: Quantiles,
    /// Peak |tau| of the stable runs [N·m].
    pub peak_tau_nm: Quantiles,
    /// When the unstable runs failed [s].
    pub unstable_at_s: Quantiles,
    /// The worst runs, worst first.
    pub worst: Vec<Worst>,
    /// The stable runs' max |e_x| [deg], sorted (the CDF's points; not written).
    #[serde(skip)]
    pub sorted_max_err_deg: Vec<f64>,
}

/// One cell of the robustness map for one controller.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Cell {
    /// Runs in the cell.
    pub runs: u64,
    /// Of which unstable.
    pub unstable: u64,
    /// Of which not run, their scenario being invalid.
    pub invalid: u64,
    /// Mean max |e_x| of its stable runs [deg].
    pub mean_max_err_deg: Option<f64>,
}

/// The robustness map: per controller, `bins × bins` cells over two sampled quantities,
/// `cells[iy][ix]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// Horizontal quantity.
    pub x: &'static str,
    /// Its range.
    pub x_range: (f64, f64),
    /// Vertical quantity.
    pub y: &'static str,
    /// Its range.
    pub y_range: (f64, f64),
    /// Cells per side.
    pub bins: usize,
    /// Per controller, in the sweep's order.
    pub cells: Vec<(&'static str, Vec<Vec<Cell>>)>,
}

/// The whole summary (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The sweep's name.
    pub name: String,
    /// Samples.
    pub samples: u64,
    /// Rows (samples × controllers).
    pub runs: u64,
    /// Per controller, in the sweep's order.
    pub controllers: Vec<ControllerSummary>,
    /// The controller with the highest stability rate (ties: the lower p90 max |e_x|).
    pub most_robust: Option<&'static str>,
    /// The robustness map, if two quantities were sampled.
    pub map: Option<MapSummary>,
}

#[derive(Default)]
struct Gather {
    runs: u64,
    invalid: u64,
    max_err: Vec<f64>,
    mean_err: Vec<f64>,
    roughness: Vec<f64>,
    peak: Vec<f64>,
    unstable_at: Vec<f64>,
    worst: Vec<Worst>,
    cells: Vec<Vec<Tally>>,
}

/// A map cell's runs, unstable runs, invalid samples and sum of the stable runs' max
/// |e_x| [deg].
#[derive(Clone, Copy, Default)]
struct Tally {
    runs: u64,
    unstable: u64,
    invalid: u64,
    sum_max_err_deg: f64,
}

/// What a row is: a stable run with its figures, an unstable one, or an invalid sample.
enum Kind {
    Stable(rsp_sim::Metrics),
    Unstable,
    Invalid,
}

impl Kind {
    fn of(row: &Row) -> Self {
        match (&row.failure, row.metrics) {
            _ if row.invalid() => Self::Invalid,
            (None, Some(m)) => Self::Stable(m),
            _ => Self::Unstable,
        }
    }
}

/// Summarises `rows` (each row once, any order) of `sweep`.
pub fn summarise(
    sweep: &Sweep,
    rows: impl Iterator<Item = Result<Row, Error>>,
) -> Result<Summary, Error> {
    let bins = sweep.map.map_or(0, |m| m.bins);
    let mut gathered: Vec<Gather> = sweep
        .controllers
        .iter()
        .map(|_| Gather {
            cells: vec![vec![Tally::default(); bins]; bins],
            ..Gather::default()
        })
        .collect();
    let quantities: Vec<Quantity> = sweep.parameters.iter().map(|(q, _)| *q).collect();
    let mut runs = 0;
    for row in rows {
        let row = row?;
        runs += 1;
        let Some(g) = sweep
            .controllers
            .iter()
            .position(|c| *c == row.controller)
            .and_then(|i| gathered.get_mut(i))
        else {
            return Err(Error::Invalid(format!(
                "row {}: controller `{}` is not the sweep's",
                row.index,
                row.controller.name()
            )));
        };
        g.runs += 1;
        let kind = Kind::of(&row);
        match kind {
            Kind::Stable(m) => {
                g.max_err.push(m.max_err_deg);
                g.mean_err.push(m.mean_err_deg);
                g.roughness.push(m.roughness_nm);
                g.peak.push(m.peak_tau_nm);
            }
            Kind::Unstable => g.unstable_at.push(row.unstable_at_s.unwrap_or(0.0)),
            Kind::Invalid => g.invalid += 1,
        }
        if let Some(map) = &sweep.map
            && let Some((ix, iy)) = cell_of(map, &quantities, &row.values)
            && let Some(cell) = g.cells.get_mut(iy).and_then(|r| r.get_mut(ix))
        {
            cell.runs += 1;
            match kind {
                Kind::Stable(m) => cell.sum_max_err_deg += m.max_err_deg,
                Kind::Unstable => cell.unstable += 1,
                Kind::Invalid => cell.invalid += 1,
            }
        }
        // An invalid sample is no run of the controller's: not among its worst.
        if matches!(kind, Kind::Invalid) {
            continue;
        }
        let candidate = Worst {
            index: row.index,
            scenario: row.scenario.clone(),
            failure: row.failure.clone(),
            unstable_at_s: row.unstable_at_s,
            max_err_deg: row.metrics.map(|m| m.max_err_deg),
            values: quantities
                .iter()
                .zip(&row.values)
                .map(|(q, v)| (q.name().to_owned(), *v))
                .collect(),
        };
        keep_worst(&mut g.worst, candidate);
    }
    let controllers: Vec<ControllerSummary> = sweep
        .controllers
        .iter()
        .zip(&mut gathered)
        .map(|(kind, g)| {
            let stable = g.max_err.len() as u64;
            let made = g.runs - g.invalid;
            let max_err = Quantiles::of(&mut g.max_err);
            ControllerSummary {
                controller: kind.name(),
                runs: g.runs,
                stable,
                unstable: made - stable,
                invalid: g.invalid,
                stability_rate: if made == 0 {
                    0.0
                } else {
                    stable as f64 / made as f64
                },
                max_err_deg: max_err,
                mean_err_deg: Quantiles::of(&mut g.mean_err),
                roughness_nm: Quantiles::of(&mut g.roughness),
                peak_tau_nm: Quantiles::of(&mut g.peak),
                unstable_at_s: Quantiles::of(&mut g.unstable_at),
                worst: std::mem::take(&mut g.worst),
                sorted_max_err_deg: std::mem::take(&mut g.max_err),
            }
        })
        .collect();
    let most_robust = controllers
        .iter()
        .max_by(|a, b| {
            a.stability_rate.total_cmp(&b.stability_rate).then_with(|| {
                let p90 = |c: &ControllerSummary| c.max_err_deg.p90.unwrap_or(f64::INFINITY);
                p90(b).total_cmp(&p90(a))
            })
        })
        .map(|c| c.controller);
    let map = sweep.map.map(|m| MapSummary {
        x: m.x.0.name(),
        x_range: m.x.1,
        y: m.y.0.name(),
        y_range: m.y.1,
        bins: m.bins,
        cells: sweep
            .controllers
            .iter()
            .zip(&gathered)
            .map(|(kind, g)| {
                let cells = g
                    .cells
                    .iter()
                    .map(|row| {
                        row.iter()
                            .map(|t| {
                                let stable = t.runs - t.unstable - t.invalid;
                                Cell {
                                    runs: t.runs,
                                    unstable: t.unstable,
                                    invalid: t.invalid,
                                    mean_max_err_deg: (stable > 0)
                                        .then(|| t.sum_max_err_deg / stable as f64),
                                }
                            })
                            .collect()
                    })
                    .collect();
                (kind.name(), cells)
            })
            .collect(),
    });
    Ok(Summary {
        name: sweep.name.clone(),
        samples: sweep.samples,
        runs,
        controllers,
        most_robust,
        map,
    })
}

/// The map cell `(ix, iy)` of a row's values; the upper end of a range falls in the last
/// cell.
fn cell_of(map: &Map, quantities: &[Quantity], values: &[f64]) -> Option<(usize, usize)> {
    let bin = |(q, (low, high)): (Quantity, (f64, f64))| {
        let v = *values.get(quantities.iter().position(|p| *p == q)?)?;
        let width = high - low;
        let i = if width > 0.0 {
            ((v - low) / width * map.bins as f64).floor()
        } else {
            0.0
        };
        Some((i.max(0.0) as usize).min(map.bins.saturating_sub(1)))
    };
    Some((bin(map.x)?, bin(map.y)?))
}

/// Keeps the [`WORST`] worst of `worst` and `candidate`, worst first (ties: the lower
/// index first, so the list does not depend on the rows' order).
fn keep_worst(worst: &mut Vec<Worst>, candidate: Worst) {
    worst.push(candidate);
    worst.sort_by(|a, b| {
        let (fa, va) = a.badness();
        let (fb, vb) = b.badness();
        fb.cmp(&fa)
            .then(vb.total_cmp(&va))
            .then(a.index.cmp(&b.index))
    });
    worst.truncate(WORST);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_interpolate_like_numpy() {
        // numpy.quantile([1, 2, 3, 4], [0.5, 0.9, 0.99]) = 2.5, 3.7, 3.97
        let q = Quantiles::of(&mut [4.0, 1.0, 3.0, 2.0]);
        assert_eq!((q.min, q.max, q.mean), (Some(1.0), Some(4.0), Some(2.5)));
        assert_eq!(q.p50, Some(2.5));
        assert!((q.p90.unwrap() - 3.7).abs() < 1e-12);
        assert!((q.p99.unwrap() - 3.97).abs() < 1e-12);
        let one = Quantiles::of(&mut [5.0]);
        assert_eq!((one.p50, one.p99), (Some(5.0), Some(5.0)));
        let none = Quantiles::of(&mut []);
        assert_eq!((none.n, none.p50, none.mean), (0, None, None));
    }

    fn worst(index: u64, at: Option<f64>, err: f64) -> Worst {
        Worst {
            index,
            scenario: "s".into(),
            failure: at.map(|_| "left".into()),
            unstable_at_s: at,
            max_err_deg: Some(err),
            values: vec![],
        }
    }

    #[test]
    fn failures_rank_before_errors_and_earlier_failures_first() {
        let mut w = Vec::new();
        for c in [
            worst(0, None, 1.0),
            worst(1, Some(5.0), 9.0),
            worst(2, None, 3.0),
            worst(3, Some(1.0), 0.1),
            worst(4, None, 2.0),
            worst(5, None, 0.5),
            worst(6, None, 3.0),
        ] {
            keep_worst(&mut w, c);
        }
        let order: Vec<u64> = w.iter().map(|w| w.index).collect();
        assert_eq!(order, [3, 1, 2, 6, 4]);
    }
}
