//! Robustness sweeps: thousands of perturbed runs of the standard scenarios, on every
//! core or as the shards of a batch job array (`docs/sweep-file.md`).
//!
//! A sweep file names base scenarios, controllers, a number of samples and a distribution
//! for every perturbed quantity ([`quantity`]); sample `k` depends only on the seed and
//! `k` ([`sample`]). [`run_to`] writes a shard's rows (Parquet, [`rows`]) and its manifest
//! ([`manifest`], which records the rows file's SHA-256); the whole sweep also gets
//! `summary.json`, `report.md` and figures, computed from the rows file alone, so
//! [`merge`] of the shards writes the same bytes. A sweep above [`estimate`]'s bounds is
//! refused unless allowed.

pub mod estimate;
pub mod figures;
pub mod manifest;
pub mod quantity;
pub mod report;
pub mod rows;
pub mod sample;
pub mod shard;
pub mod spec;
pub mod summary;

use std::path::{Path, PathBuf};

use crate::{Context, Error};

pub use estimate::Estimate;
pub use manifest::Manifest;
pub use quantity::Quantity;
pub use shard::Shard;
pub use spec::{Sweep, SweepError};

use rows::{Row, RowWriter};
use rsp_experiment::output::{Inputs, Staged};

/// The rows file of an output folder.
pub const ROWS: &str = "rows.parquet";

/// What a finished sweep or merge wrote.
#[derive(Debug)]
pub struct Written {
    /// Rows written.
    pub rows: u64,
    /// The summary, for a whole sweep.
    pub summary: Option<summary::Summary>,
}

/// Runs `shard` of the sweep read from `spec_path` on `threads` threads (all cores if
/// `None`, never more than [`shard::cores`]) into `out`, all or nothing: `rows.parquet` and
/// `sweep.json`, and for the whole sweep `summary.json`, `report.md` and figures/.
/// Refuses, before any run, a sweep whose whole [`Estimate`] is above its bounds unless
/// `allow_large`. `progress` hears of every finished run.
pub fn run_to(
    sweep: &Sweep,
    spec_path: &Path,
    shard: Shard,
    threads: Option<usize>,
    allow_large: bool,
    out: &Path,
    progress: impl Fn(u64) + Sync,
) -> Result<Written, Error> {
    Estimate::whole(sweep).check(allow_large)?;
    let mut staged = Staged::new(out, &inputs(sweep, spec_path))?;
    let quantities: Vec<Quantity> = sweep.parameters.iter().map(|(q, _)| *q).collect();
    let rows_path = staged.file(ROWS)?;
    let mut writer = RowWriter::create(&rows_path, &quantities)?;
    shard::run(
        sweep,
        shard.range(sweep.samples),
        threads,
        |rows| rows.into_iter().try_for_each(|r| writer.push(r)),
        progress,
    )?;
    let count = writer.finish()?;
    let manifest = Manifest::new(sweep, spec_path, shard, count, rows::sha256(&rows_path)?);
    finish(staged, sweep, &manifest, &rows_path, shard == Shard::WHOLE)
}

/// The files a sweep read from `spec_path` reads: the sweep file, its bases and their
/// plant and controller models.
fn inputs(sweep: &Sweep, spec_path: &Path) -> Inputs {
    let dir = spec_path.parent().unwrap_or(Path::new("."));
    sweep
        .bases
        .iter()
        .fold(Inputs::of([spec_path]), |inputs, b| {
            let models = [
                b.file.plant_model.as_ref(),
                b.file.controller_model.model.as_ref(),
            ];
            models
                .into_iter()
                .flatten()
                .fold(inputs.and(dir.join(&b.origin)), |inputs, model| {
                    inputs.and(b.dir.join(model))
                })
        })
}

/// Merges the shard folders `dirs` into `out`: refuses shards of different sweeps (saying
/// what differs), missing or duplicated indices (naming them) and a rows file whose
/// SHA-256 is not its manifest's; checks every row (its index, controller, base and sampled
/// values are the sample's), and writes what the unsharded sweep writes.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Written, Error> {
    // First, so that an --out that is or holds a shard is refused as such.
    let mut staged = Staged::new(out, &Inputs::of(dirs))?;
    let mut shards = dirs
        .iter()
        .map(|d| Ok((d.clone(), Manifest::read(d)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let Some((first_dir, first)) = shards.first().cloned() else {
        return Err(Error::Invalid("name at least one shard folder".into()));
    };
    for (dir, m) in &shards {
        let differences = first.differences(m);
        if !differences.is_empty() {
            return Err(Error::Invalid(format!(
                "{} holds another sweep than {} ({} vs {}):\n  - {}",
                dir.display(),
                first_dir.display(),
                first_dir.display(),
                dir.display(),
                differences.join("\n  - ")
            )));
        }
    }
    shards.sort_by_key(|(_, m)| m.indices);
    check_tiling(&shards, first.samples)?;
    for (dir, m) in &shards {
        m.verify_rows(dir)?;
    }
    let sweep = first
        .sweep()
        .context("the shards' sweep file no longer validates")?;
    let quantities: Vec<Quantity> = sweep.parameters.iter().map(|(q, _)| *q).collect();
    let rows_path = staged.file(ROWS)?;
    let mut writer = RowWriter::create(&rows_path, &quantities)?;
    for (dir, m) in &shards {
        let path = dir.join(ROWS);
        let mut check = RowCheck::new(&sweep, m);
        for row in rows::read(&path, &quantities)? {
            let row = row?;
            check
                .next(&row)
                .with_context(|| format!("{}", path.display()))?;
            writer.push(row)?;
        }
        check.end().with_context(|| format!("{}", path.display()))?;
    }
    let count = writer.finish()?;
    let mut manifest = first.clone();
    manifest.shard = [0, 1];
    manifest.indices = [0, first.samples];
    manifest.rows = count;
    manifest.rows_sha256 = rows::sha256(&rows_path)?;
    finish(staged, &sweep, &manifest, &rows_path, true)
}

/// Refuses shards (sorted by their indices) that leave samples of `0..samples` out or hold
/// some twice, naming them.
fn check_tiling(shards: &[(PathBuf, Manifest)], samples: u64) -> Result<(), Error> {
    let mut problems = Vec::new();
    let mut next = 0;
    for (dir, m) in shards {
        let [start, end] = m.indices;
        if start > next {
            problems.push(format!("samples {next}..{start} are in no shard"));
        } else if start < next {
            problems.push(format!(
                "samples {start}..{} are in more than one shard (again in {})",
                end.min(next),
                dir.display()
            ));
        }
        next = next.max(end);
    }
    if next < samples {
        problems.push(format!("samples {next}..{samples} are in no shard"));
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(Error::Invalid(format!(
            "cannot merge these shards:\n  - {}",
            problems.join("\n  - ")
        )))
    }
}

/// Checks a shard's rows: every index of its range, each once per controller in the
/// sweep's order, with the sample's base and sampled values.
struct RowCheck<'s> {
    sweep: &'s Sweep,
    range: [u64; 2],
    current: Option<u64>,
    seen: usize,
}

impl<'s> RowCheck<'s> {
    fn new(sweep: &'s Sweep, m: &Manifest) -> Self {
        Self {
            sweep,
            range: m.indices,
            current: None,
            seen: 0,
        }
    }

    fn next(&mut self, row: &Row) -> Result<(), Error> {
        let per_sample = self.sweep.controllers.len();
        let expected = match self.current {
            Some(c) if self.seen < per_sample => c,
            Some(c) => c + 1,
            None => self.range[0],
        };
        if row.index != expected {
            return Err(Error::Invalid(format!(
                "row for sample {} where sample {expected} was due (missing or duplicated rows)",
                row.index
            )));
        }
        if row.index >= self.range[1] {
            return Err(Error::Invalid(format!(
                "sample {} is outside the shard's range {:?}",
                row.index, self.range
            )));
        }
        if self.current != Some(row.index) {
            self.current = Some(row.index);
            self.seen = 0;
        }
        self.check_sample(row)?;
        self.seen += 1;
        Ok(())
    }

    /// The row's controller, base and values are those of its sample.
    fn check_sample(&self, row: &Row) -> Result<(), Error> {
        let sample = self.sweep.sample(row.index);
        let controller = self.sweep.controllers.get(self.seen);
        let base = self.sweep.bases.get(sample.base).map(|b| &b.file.name);
        let values: Vec<f64> = sample.values.iter().map(|(_, v)| *v).collect();
        let same_values = values.len() == row.values.len()
            && values
                .iter()
                .zip(&row.values)
                .all(|(a, b)| a.to_bits() == b.to_bits());
        if controller != Some(&row.controller) || base != Some(&row.scenario) || !same_values {
            return Err(Error::Invalid(format!(
                "row for sample {} is not that sample's: {} on {} with {:?}, where the sweep \
                 has {} on {} with {values:?}",
                row.index,
                row.controller.name(),
                row.scenario,
                row.values,
                controller.map_or("?", |c| c.name()),
                base.map_or("?", |b| b.as_str()),
            )));
        }
        Ok(())
    }

    fn end(&self) -> Result<(), Error> {
        let [start, end] = self.range;
        let done = match self.current {
            None => start == end,
            Some(c) => c + 1 == end && self.seen == self.sweep.controllers.len(),
        };
        if !done {
            return Err(Error::Invalid(format!(
                "the rows stop at sample {:?} of the shard's {start}..{end}",
                self.current
            )));
        }
        Ok(())
    }
}

/// Writes the manifest and, for a whole sweep, the summary, the report and the figures
/// (from the rows file), then moves everything into place.
fn finish(
    mut staged: Staged,
    sweep: &Sweep,
    manifest: &Manifest,
    rows_path: &Path,
    whole: bool,
) -> Result<Written, Error> {
    let quantities: Vec<Quantity> = sweep.parameters.iter().map(|(q, _)| *q).collect();
    let path = staged.file(manifest::FILE)?;
    write(&path, &(serde_json::to_string_pretty(manifest)? + "\n"))?;
    let summary = if whole {
        let summary = summary::summarise(sweep, rows::read(rows_path, &quantities)?)?;
        let path = staged.file("summary.json")?;
        write(&path, &(serde_json::to_string_pretty(&summary)? + "\n"))?;
        let names = figures::draw_all(&mut staged, sweep, &summary)?;
        let path = staged.file("report.md")?;
        write(&path, &report::markdown(sweep, manifest, &summary, &names))?;
        Some(summary)
    } else {
        None
    };
    staged.commit()?;
    Ok(Written {
        rows: manifest.rows,
        summary,
    })
}

fn write(path: &Path, text: &str) -> Result<(), Error> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// Run `k` of the sweep recorded in the output folder `dir`, as a scenario file that
/// `rspm simulate` runs to the same figures as the sweep's row. Refuses a folder whose
/// rows file is not its manifest's, and a sample whose scenario is invalid (saying why:
/// the sweep did not run it either); the text written is checked to parse and validate.
pub fn case(dir: &Path, k: u64) -> Result<String, Error> {
    // The manifest alone: a folder copied without its rows (docs/sweeps/paper-box) still
    // gives its cases.
    let manifest = Manifest::read(dir)?;
    let sweep = manifest.sweep()?;
    if k >= sweep.samples {
        return Err(Error::Invalid(format!(
            "sample {k} does not exist: the sweep `{}` has samples 0 to {}",
            sweep.name,
            sweep.samples - 1
        )));
    }
    let sample = sweep.sample(k);
    let (Some(mut file), Some(base)) = (sweep.scenario_file(&sample), sweep.bases.get(sample.base))
    else {
        return Err(Error::Invalid(format!("sample {k} has no base")));
    };
    file.description = format!(
        "{} of the sweep `{}` (sweep file sha256 {}).",
        sweep.describe_sample(&sample),
        sweep.name,
        sweep.sha256
    );
    if let Some(rel) = &file.plant_model {
        file.plant_model = Some(base.dir.join(rel).display().to_string());
    }
    if let Some(rel) = &file.controller_model.model {
        file.controller_model.model = Some(base.dir.join(rel).display().to_string());
    }
    let text = toml::to_string(&file).context("cannot write the scenario as TOML")?;
    let origin = format!("sample {k} of {}", dir.display());
    rsp_experiment::scenario::parse(&text, &origin, Path::new(".")).with_context(|| {
        format!(
            "{} of the sweep `{}` is not a valid scenario (the sweep did not run it)",
            sweep.describe_sample(&sample),
            sweep.name
        )
    })?;
    Ok(format!(
        "# Written by `rspm sweep case {} {k}`.\n{text}",
        dir.display()
    ))
}
