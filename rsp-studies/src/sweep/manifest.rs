//! `sweep.json`: what a sweep output folder holds (the sweep file and its bases as text,
//! the shard and its index range, the rows file's SHA-256), enough to merge shards, to
//! rebuild any run without the original files and to tell a rows file that changed after
//! it was written.

use std::path::{Path, PathBuf};

use crate::{Context, Error};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::shard::Shard;
use super::spec::{self, Base, Sweep};
use rsp_experiment::scenario;

/// The version of `sweep.json` this build writes and reads (2: with the rows file's
/// SHA-256).
pub const FORMAT: u32 = 2;

/// The file name of the manifest in an output folder.
pub const FILE: &str = "sweep.json";

/// `sweep.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// [`FORMAT`].
    pub format: u32,
    /// The sweep's name.
    pub name: String,
    /// The sweep file.
    pub spec: FileRecord,
    /// Its base scenarios.
    pub bases: Vec<FileRecord>,
    /// Samples of the whole sweep.
    pub samples: u64,
    /// Controllers, by name.
    pub controllers: Vec<String>,
    /// Sampled quantities, by name (the rows' value columns).
    pub quantities: Vec<String>,
    /// Which shard this folder holds (`0/1`: the whole sweep).
    pub shard: [u64; 2],
    /// Its sample indices, `[start, end)`.
    pub indices: [u64; 2],
    /// Rows in `rows.parquet`.
    pub rows: u64,
    /// SHA-256 of `rows.parquet`, hex: `merge` and `case` refuse a rows file that does not
    /// match it.
    pub rows_sha256: String,
}

/// A file recorded by its name and content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileRecord {
    /// Its name as the sweep gave it.
    pub origin: String,
    /// SHA-256 of the text, hex.
    pub sha256: String,
    /// The text.
    pub text: String,
    /// The folder a base's `plant_model` and `controller_model.model` are relative to
    /// (only for a base that names one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dir: Option<PathBuf>,
}

impl Manifest {
    /// The manifest of `shard` of `sweep`, read from the file at `spec_path`, with `rows`
    /// rows in a file of SHA-256 `rows_sha256`.
    pub fn new(
        sweep: &Sweep,
        spec_path: &Path,
        shard: Shard,
        rows: u64,
        rows_sha256: String,
    ) -> Self {
        let range = shard.range(sweep.samples);
        let record = |origin: String, text: &str, dir: Option<PathBuf>| FileRecord {
            origin,
            sha256: spec::hex(&Sha256::digest(text.as_bytes())),
            text: text.to_owned(),
            dir,
        };
        let spec_name = spec_path.file_name().map_or_else(
            || spec_path.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        );
        Self {
            format: FORMAT,
            name: sweep.name.clone(),
            spec: record(spec_name, &sweep.text, None),
            bases: sweep
                .bases
                .iter()
                .map(|b| {
                    // The folder its model files are relative to, if it names any.
                    let names_a_model =
                        b.file.plant_model.is_some() || b.file.controller_model.model.is_some();
                    let dir = names_a_model
                        .then(|| std::fs::canonicalize(&b.dir).unwrap_or_else(|_| b.dir.clone()));
                    record(b.origin.clone(), &b.text, dir)
                })
                .collect(),
            samples: sweep.samples,
            controllers: sweep
                .controllers
                .iter()
                .map(|c| c.name().to_owned())
                .collect(),
            quantities: sweep
                .parameters
                .iter()
                .map(|(q, _)| q.name().to_owned())
                .collect(),
            shard: [shard.index, shard.count],
            indices: [range.start, range.end],
            rows,
            rows_sha256,
        }
    }

    /// Reads `dir/sweep.json`; a manifest of another format is refused saying to rerun
    /// (its fields are not this build's).
    pub fn read(dir: &Path) -> Result<Self, Error> {
        let path = dir.join(FILE);
        let text = rsp_model::bounded_read::read_bounded(&path, 64 << 20).with_context(|| {
            format!("cannot read {}: not a sweep output folder?", path.display())
        })?;
        #[derive(Deserialize)]
        struct Version {
            format: u32,
        }
        let version: Version = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a sweep manifest", path.display()))?;
        if version.format != FORMAT {
            return Err(Error::Invalid(format!(
                "{}: manifest format {} (this build reads {FORMAT}, which records the rows \
                 file's SHA-256): rerun the sweep or shard with this build",
                path.display(),
                version.format
            )));
        }
        serde_json::from_str(&text)
            .with_context(|| format!("{}: not a sweep manifest", path.display()))
    }

    /// Checks that `dir/rows.parquet` is the file this manifest recorded (its SHA-256),
    /// before anything reads it.
    pub fn verify_rows(&self, dir: &Path) -> Result<(), Error> {
        let path = dir.join(super::ROWS);
        let found = super::rows::sha256(&path)?;
        if found != self.rows_sha256 {
            return Err(Error::Invalid(format!(
                "{}: the rows file's SHA-256 does not match its manifest ({}): sha256 {found}, \
                 the manifest records {} (changed or damaged since it was written: rerun \
                 this shard)",
                dir.display(),
                FILE,
                self.rows_sha256
            )));
        }
        Ok(())
    }

    /// The sweep it records, rebuilt from the recorded texts (no other file is read, but a
    /// base's plant model).
    pub fn sweep(&self) -> Result<Sweep, Error> {
        let origin = &self.spec.origin;
        let file = spec::parse_file(&self.spec.text, origin)?;
        let bases = self
            .bases
            .iter()
            .map(|b| {
                Ok(Base {
                    origin: b.origin.clone(),
                    text: b.text.clone(),
                    file: scenario::parse_file(&b.text, &b.origin)?,
                    dir: b.dir.clone().unwrap_or_else(|| PathBuf::from(".")),
                })
            })
            .collect::<Result<Vec<_>, Error>>()?;
        Ok(spec::validate(file, origin, self.spec.text.clone(), bases)?)
    }

    /// How `other` records another sweep than this one, item by item with both values
    /// (this one's first); empty if it records the same sweep (the same sweep file and
    /// bases by content, samples, controllers, quantities).
    pub fn differences(&self, other: &Self) -> Vec<String> {
        let file = |f: &FileRecord| format!("{} (sha256 {})", f.origin, f.sha256);
        let files = |m: &Self| m.bases.iter().map(file).collect::<Vec<_>>().join(", ");
        let mut found = Vec::new();
        let mut differ = |what: &str, same: bool, a: String, b: String| {
            if !same {
                found.push(format!("{what}: {a} vs {b}"));
            }
        };
        differ(
            "sweep file",
            self.spec.sha256 == other.spec.sha256,
            file(&self.spec),
            file(&other.spec),
        );
        let hashes = |m: &Self| m.bases.iter().map(|b| b.sha256.clone()).collect::<Vec<_>>();
        differ(
            "bases",
            hashes(self) == hashes(other),
            files(self),
            files(other),
        );
        differ(
            "samples",
            self.samples == other.samples,
            self.samples.to_string(),
            other.samples.to_string(),
        );
        differ(
            "controllers",
            self.controllers == other.controllers,
            self.controllers.join(", "),
            other.controllers.join(", "),
        );
        differ(
            "quantities",
            self.quantities == other.quantities,
            self.quantities.join(", "),
            other.quantities.join(", "),
        );
        found
    }
}
