//! Robustness sweeps: thousands of perturbed runs of the standard scenarios, on every
//! core or as the shards of a batch job array (`docs/sweep-file.md`).
//!
//! A sweep file names base scenarios, controllers, a number of samples and a distribution
//! for every perturbed quantity ([`quantity`]); sample `k` depends only on the seed and
//! `k` ([`sample`]). [`run_to`] writes a shard's rows (Parquet, [`rows`]) and its manifest
//! ([`manifest`]); the whole sweep also gets `summary.json`, `report.md` and figures,
//! computed from the rows file alone, so [`merge`] of the shards writes the same bytes.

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
/// `None`) into `out`, all or nothing: `rows.parquet` and `sweep.json`, and for the whole
/// sweep `summary.json`, `report.md` and `figures/`. `progress` hears of every finished
/// run.
pub fn run_to(
    sweep: &Sweep,
    spec_path: &Path,
    shard: Shard,
    threads: Option<usize>,
    out: &Path,
    progress: impl Fn(u64) + Sync,
) -> Result<Written, Error> {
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
    let manifest = Manifest::new(sweep, spec_path, shard, count);
    finish(staged, sweep, &manifest, &rows_path, shard == Shard::WHOLE)
}

/// The files a sweep read from `spec_path` reads: the sweep file, its bases and their
/// plant models.
fn inputs(sweep: &Sweep, spec_path: &Path) -> Inputs {
    let dir = spec_path.parent().unwrap_or(Path::new("."));
    sweep
        .bases
        .iter()
        .fold(Inputs::of([spec_path]), |inputs, b| {
            let inputs = inputs.and(dir.join(&b.origin));
            match &b.file.plant_model {
                Some(model) => inputs.and(b.dir.join(model)),
                None => inputs,
            }
        })
}

/// Merges the shard folders `dirs` into `out`: refuses shards of different sweeps and
/// missing or duplicated indices (naming them), checks every row's index, and writes what
/// the unsharded sweep writes.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Written, Error> {
    let mut shards = dirs
        .iter()
        .map(|d| Ok((d.clone(), Manifest::read(d)?)))
        .collect::<Result<Vec<_>, Error>>()?;
    let Some((first_dir, first)) = shards.first().cloned() else {
        return Err(Error::Invalid("name at least one shard folder".into()));
    };
    for (dir, m) in &shards {
        if !m.same_sweep(&first) {
            return Err(Error::Invalid(format!(
                "{} holds another sweep than {} (its sweep file, bases, samples, controllers or quantities differ)",
                dir.display(),
                first_dir.display()
            )));
        }
    }
    shards.sort_by_key(|(_, m)| m.indices);
    let mut problems = Vec::new();
    let mut next = 0;
    for (dir, m) in &shards {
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
    if next < first.samples {
        problems.push(format!("samples {next}..{} are in no shard", first.samples));
    }
    if !problems.is_empty() {
        return Err(Error::Invalid(format!(
            "cannot merge these shards:\n  - {}",
            problems.join("\n  - ")
        )));
    }
    let sweep = first
        .sweep()
        .context("the shards' sweep file no longer validates")?;
    let quantities: Vec<Quantity> = sweep.parameters.iter().map(|(q, _)| *q).collect();
    let mut staged = Staged::new(out, &Inputs::of(dirs))?;
    let rows_path = staged.file(ROWS)?;
    let mut writer = RowWriter::create(&rows_path, &quantities)?;
    for (dir, m) in &shards {
        let mut check = RowCheck::new(m, sweep.controllers.len());
        for row in rows::read(&dir.join(ROWS), &quantities)? {
            let row = row?;
            check
                .next(&row)
                .with_context(|| format!("{}", dir.join(ROWS).display()))?;
            writer.push(row)?;
        }
        check
            .end()
            .with_context(|| format!("{}", dir.join(ROWS).display()))?;
    }
    let count = writer.finish()?;
    let mut manifest = first.clone();
    manifest.shard = [0, 1];
    manifest.indices = [0, first.samples];
    manifest.rows = count;
    finish(staged, &sweep, &manifest, &rows_path, true)
}

/// Checks a shard's rows: every index of its range, each once per controller, in order.
struct RowCheck {
    range: [u64; 2],
    per_sample: usize,
    current: Option<u64>,
    seen: usize,
}

impl RowCheck {
    fn new(m: &Manifest, per_sample: usize) -> Self {
        Self {
            range: m.indices,
            per_sample,
            current: None,
            seen: 0,
        }
    }

    fn next(&mut self, row: &Row) -> Result<(), Error> {
        let expected = match self.current {
            Some(c) if self.seen < self.per_sample => c,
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
        self.seen += 1;
        Ok(())
    }

    fn end(&self) -> Result<(), Error> {
        let [start, end] = self.range;
        let done = match self.current {
            None => start == end,
            Some(c) => c + 1 == end && self.seen == self.per_sample,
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
/// `rspm simulate` runs to the same figures as the sweep's row.
pub fn case(dir: &Path, k: u64) -> Result<String, Error> {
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
    let Some(mut file) = sweep.scenario_file(&sample) else {
        return Err(Error::Invalid(format!("sample {k} has no base")));
    };
    let base = sweep
        .bases
        .get(sample.base)
        .map(|b| b.origin.clone())
        .unwrap_or_default();
    let values = sample
        .values
        .iter()
        .map(|(q, v)| format!("{} = {v}", q.name()))
        .collect::<Vec<_>>()
        .join(", ");
    file.description = format!(
        "Sample {k} of the sweep `{}` (sweep file sha256 {}): base {base}, {values}.",
        sweep.name, sweep.sha256
    );
    if let (Some(rel), Some(b)) = (&file.plant_model, sweep.bases.get(sample.base)) {
        file.plant_model = Some(b.dir.join(rel).display().to_string());
    }
    let text = toml::to_string(&file).context("cannot write the scenario as TOML")?;
    Ok(format!(
        "# Written by `rspm sweep case {} {k}`.\n{text}",
        dir.display()
    ))
}
