//! Sweep files: many perturbed runs of one or more base scenarios as data
//! (`docs/sweep-file.md`). [`read`] parses and validates a file from disk; [`parse`]
//! does the same from text, with the base scenarios supplied (what `sweep case` and
//! `sweep merge` do from a manifest).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use sha2::{Digest, Sha256};

use super::quantity::Quantity;
use rsp_experiment::scenario::schema::ScenarioFile;
use rsp_experiment::scenario::{self, ControllerKind, ScenarioError};
use rsp_model::bounded_read::{TextError, read_bounded};
use rsp_model::model_file::Problem;
use rsp_model::problems::Problems;

/// The version of the sweep-file format this build reads.
pub const SCHEMA_VERSION: u32 = 1;

/// The most samples one sweep may have.
pub const MAX_SAMPLES: u64 = 10_000_000;

/// The most cells of a robustness map's side.
pub const MAX_BINS: usize = 100;

/// The largest sweep file read [bytes].
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// A sweep file as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// Format version ([`SCHEMA_VERSION`]).
    pub schema: u32,
    /// Name (the scenario name rule).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Base scenario files, relative to the sweep file; sample `k` perturbs base
    /// `k mod len`.
    pub base: Vec<String>,
    /// Controllers run on every sample.
    pub controllers: Vec<ControllerKind>,
    /// Number of samples.
    pub samples: u64,
    /// Seed: sample `k`'s values depend only on `(seed, k)`.
    pub seed: u64,
    /// Run length of every base [s]; each base's own if absent.
    #[serde(default)]
    pub duration_s: Option<f64>,
    /// The perturbed quantities, by name, each with its distribution.
    pub parameters: BTreeMap<String, Distribution>,
    /// The robustness map's axes.
    #[serde(default)]
    pub map: Option<MapSpec>,
}

/// How a quantity is sampled.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(tag = "distribution", rename_all = "lowercase", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on `[low, high)`.
    Uniform {
        /// Lower end.
        low: f64,
        /// Upper end.
        high: f64,
    },
    /// `points` evenly spaced values from `low` to `high` inclusive; the grid quantities'
    /// values form a full factorial that the samples cycle through.
    Grid {
        /// First value.
        low: f64,
        /// Last value.
        high: f64,
        /// Number of values (1: `low` only).
        points: u32,
    },
}

impl Distribution {
    /// The range the values lie in.
    pub fn range(&self) -> (f64, f64) {
        match *self {
            Self::Uniform { low, high } | Self::Grid { low, high, .. } => (low, high),
        }
    }

    /// In words, for reports.
    pub fn describe(&self) -> String {
        match *self {
            Self::Uniform { low, high } => format!("uniform on [{low}, {high})"),
            Self::Grid { low, high, points } => format!("grid of {points} from {low} to {high}"),
        }
    }
}

/// The robustness map: two sampled quantities and the number of cells per side.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    /// Horizontal axis.
    pub x: String,
    /// Vertical axis.
    pub y: String,
    /// Cells per side.
    #[serde(default = "default_bins")]
    pub bins: usize,
}

fn default_bins() -> usize {
    10
}

/// A base scenario of a sweep.
#[derive(Debug, Clone)]
pub struct Base {
    /// Its file name, as the sweep file gives it.
    pub origin: String,
    /// Its text.
    pub text: String,
    /// The typed file.
    pub file: ScenarioFile,
    /// The folder its `plant_model` is relative to.
    pub dir: PathBuf,
}

/// The robustness map, resolved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Map {
    /// Horizontal axis and its range.
    pub x: (Quantity, (f64, f64)),
    /// Vertical axis and its range.
    pub y: (Quantity, (f64, f64)),
    /// Cells per side.
    pub bins: usize,
}

/// A validated sweep.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// Name.
    pub name: String,
    /// Description.
    pub description: String,
    /// Base scenarios.
    pub bases: Vec<Base>,
    /// Controllers.
    pub controllers: Vec<ControllerKind>,
    /// Number of samples.
    pub samples: u64,
    /// Seed.
    pub seed: u64,
    /// Run length override [s].
    pub duration_s: Option<f64>,
    /// The sampled quantities in [`Quantity::ALL`]'s order.
    pub parameters: Vec<(Quantity, Distribution)>,
    /// The robustness map, if two quantities are sampled.
    pub map: Option<Map>,
    /// The sweep file's text.
    pub text: String,
    /// Its SHA-256, hex.
    pub sha256: String,
}

/// Why a sweep could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// Unreadable file.
    #[error("{origin}: cannot read the sweep file")]
    Io {
        /// The file.
        origin: String,
        /// The error.
        #[source]
        source: TextError,
    },
    /// Not TOML of the schema.
    #[error("{origin}: {message}")]
    Parse {
        /// The file.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// Parsed, but invalid.
    #[error("{origin}: invalid sweep:{}", problems.iter().map(|p| format!("\n  - {p}")).collect::<String>())]
    Invalid {
        /// The file.
        origin: String,
        /// Every problem.
        problems: Vec<Problem>,
    },
    /// A base scenario, or a sample of it, is not a valid scenario.
    #[error("{origin}: `{field}`: {reason}")]
    Base {
        /// The sweep file.
        origin: String,
        /// Which base (and which corner of the box or which sample, if a perturbed one
        /// failed).
        field: String,
        /// The scenario's error (boxed: it is large and rare); in the message, not as a
        /// source, so that an error chain does not say it twice.
        reason: Box<ScenarioError>,
    },
}

/// Reads and validates the sweep file at `path` and its base scenarios.
pub fn read(path: &Path) -> Result<Sweep, SweepError> {
    let origin = path.display().to_string();
    let text = read_bounded(path, MAX_FILE_BYTES).map_err(|source| SweepError::Io {
        origin: origin.clone(),
        source,
    })?;
    let file = parse_file(&text, &origin)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut bases = Vec::new();
    for (i, rel) in file.base.iter().enumerate() {
        let at = dir.join(rel);
        let base_error = |reason| SweepError::Base {
            origin: origin.clone(),
            field: format!("base[{i}]"),
            reason: Box::new(reason),
        };
        let base_text = scenario::read_text(&at).map_err(base_error)?;
        let base_file =
            scenario::parse_file(&base_text, &at.display().to_string()).map_err(base_error)?;
        bases.push(Base {
            origin: rel.clone(),
            text: base_text,
            file: base_file,
            dir: at.parent().unwrap_or(Path::new(".")).to_path_buf(),
        });
    }
    validate(file, &origin, text, bases)
}

/// Parses sweep text into its typed file.
pub fn parse_file(text: &str, origin: &str) -> Result<SweepFile, SweepError> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    toml::from_str(text).map_err(|e| SweepError::Parse {
        origin: origin.to_owned(),
        message: rsp_model::bounded_read::toml_error(text, &e),
    })
}

/// Validates a typed sweep file with its base scenarios (read by the caller): every field,
/// then every base, alone, at the low and high corners of the box and at the samples of
/// [`checked_samples`].
pub fn validate(
    file: SweepFile,
    origin: &str,
    text: String,
    bases: Vec<Base>,
) -> Result<Sweep, SweepError> {
    let mut p = Problems::default();
    p.check(
        file.schema == SCHEMA_VERSION,
        "schema",
        format!(
            "unsupported sweep version {} (this build reads {SCHEMA_VERSION})",
            file.schema
        ),
    );
    p.file_name(&file.name);
    p.check(
        !file.base.is_empty(),
        "base",
        "name at least one scenario file".into(),
    );
    p.check(
        !file.controllers.is_empty(),
        "controllers",
        "name at least one controller".into(),
    );
    for (i, c) in file.controllers.iter().enumerate() {
        p.check(
            !file.controllers[..i].contains(c),
            &format!("controllers[{i}]"),
            format!("`{}` is listed twice", c.name()),
        );
    }
    p.check(
        (1..=MAX_SAMPLES).contains(&file.samples),
        "samples",
        format!("must be 1 to {MAX_SAMPLES}, got {}", file.samples),
    );
    if let Some(d) = file.duration_s {
        p.positive("duration_s", d);
    }
    let mut parameters = Vec::new();
    for (name, distribution) in &file.parameters {
        let field = format!("parameters.{name}");
        let Some(q) = Quantity::from_name(name) else {
            let known: Vec<_> = Quantity::ALL.iter().map(|q| q.name()).collect();
            p.push(
                field,
                format!("unknown quantity; known: {}", known.join(", ")),
            );
            continue;
        };
        check_distribution(&mut p, &field, q, distribution);
        parameters.push((q, *distribution));
    }
    parameters.sort_by_key(|(q, _)| *q);
    p.check(
        !parameters.is_empty(),
        "parameters",
        "sample at least one quantity".into(),
    );
    let cells: u64 = parameters
        .iter()
        .map(|(_, d)| match d {
            Distribution::Grid { points, .. } => u64::from(*points),
            Distribution::Uniform { .. } => 1,
        })
        .product();
    p.check(
        cells == 0 || file.samples.is_multiple_of(cells),
        "samples",
        format!(
            "{} is not a multiple of the grid's {cells} cells, so its cells would not be sampled equally",
            file.samples
        ),
    );
    let map = resolve_map(&mut p, file.map.as_ref(), &parameters);
    if let Err(problems) = p.into_result() {
        return Err(SweepError::Invalid {
            origin: origin.to_owned(),
            problems,
        });
    }
    let sweep = Sweep {
        name: file.name,
        description: file.description,
        bases,
        controllers: file.controllers,
        samples: file.samples,
        seed: file.seed,
        duration_s: file.duration_s,
        parameters,
        map,
        sha256: hex(&Sha256::digest(text.as_bytes())),
        text,
    };
    check_box(&sweep, origin)?;
    Ok(sweep)
}

fn check_distribution(p: &mut Problems, field: &str, q: Quantity, d: &Distribution) {
    let (low, high) = d.range();
    let finite = low.is_finite() && high.is_finite();
    p.check(
        finite && low <= high,
        field,
        format!("needs finite low <= high, got low = {low}, high = {high}"),
    );
    if q.is_scale() {
        p.check(
            !finite || low > 0.0,
            field,
            format!("a scale must stay positive, got low = {low}"),
        );
    } else {
        p.check(
            !finite || low >= 0.0,
            field,
            format!("an amplitude must be >= 0, got low = {low}"),
        );
    }
    if let Distribution::Grid { points, .. } = d {
        p.check(
            (1..=10_000).contains(points),
            field,
            format!("points must be 1 to 10000, got {points}"),
        );
        p.check(
            *points != 1 || low == high,
            field,
            "a one-point grid needs low = high".into(),
        );
    }
}

fn resolve_map(
    p: &mut Problems,
    spec: Option<&MapSpec>,
    parameters: &[(Quantity, Distribution)],
) -> Option<Map> {
    let axis = |p: &mut Problems, field: &str, name: &str| {
        let found = parameters
            .iter()
            .find(|(q, _)| q.name() == name)
            .map(|(q, d)| (*q, d.range()));
        if found.is_none() {
            p.push(
                field,
                format!("`{name}` is not a sampled quantity of [parameters]"),
            );
        }
        found
    };
    match spec {
        Some(m) => {
            let x = axis(p, "map.x", &m.x);
            let y = axis(p, "map.y", &m.y);
            p.check(m.x != m.y, "map.y", "must differ from map.x".into());
            p.check(
                (1..=MAX_BINS).contains(&m.bins),
                "map.bins",
                format!("must be 1 to {MAX_BINS}, got {}", m.bins),
            );
            Some(Map {
                x: x?,
                y: y?,
                bins: m.bins,
            })
        }
        None => match parameters {
            [(qx, dx), (qy, dy), ..] => Some(Map {
                x: (*qx, dx.range()),
                y: (*qy, dy.range()),
                bins: default_bins(),
            }),
            _ => None,
        },
    }
}

/// Samples validated before a sweep runs, spread evenly over its indices (with the
/// first [`MAX_CELLS_CHECKED`], every grid cell's).
pub const SAMPLES_CHECKED: u64 = 64;

/// The most grid cells validated before a sweep runs (sample `k` is in cell `k mod
/// cells`, so samples `0..cells` visit every cell once).
pub const MAX_CELLS_CHECKED: u64 = 4096;

/// Validates every base as the sweep runs it: unperturbed, and with every sampled
/// quantity at its low end, then at its high end (the box's corners that bound the checks
/// a scenario makes, such as the trajectory staying inside the workspace); then the
/// samples inside the box ([`checked_samples`]), since a scenario can be invalid inside
/// a box whose corners are valid (a kinematic scale that makes the model singular at
/// home). A refusal names the sample, its values and why.
fn check_box(sweep: &Sweep, origin: &str) -> Result<(), SweepError> {
    let fail = |field: String| {
        move |reason| SweepError::Base {
            origin: origin.to_owned(),
            field,
            reason: Box::new(reason),
        }
    };
    for (i, base) in sweep.bases.iter().enumerate() {
        let file = sweep.prepare(base);
        scenario::validate(file.clone(), &base.origin, &base.dir)
            .map_err(fail(format!("base[{i}] ({})", base.origin)))?;
        for (corner, high) in [("low", false), ("high", true)] {
            let mut f = file.clone();
            for (q, d) in &sweep.parameters {
                let (low_end, high_end) = d.range();
                q.apply(if high { high_end } else { low_end }, &mut f);
            }
            scenario::validate(f, &base.origin, &base.dir).map_err(fail(format!(
                "base[{i}] ({}) with every sampled quantity at its {corner} end",
                base.origin
            )))?;
        }
    }
    for k in checked_samples(sweep) {
        let sample = sweep.sample(k);
        sweep
            .scenario(&sample)
            .map_err(fail(sweep.describe_sample(&sample)))?;
    }
    Ok(())
}

/// The samples validated before a sweep runs: the first of every grid cell (up to
/// [`MAX_CELLS_CHECKED`]), and [`SAMPLES_CHECKED`] spread evenly over the indices.
pub fn checked_samples(sweep: &Sweep) -> Vec<u64> {
    let n = sweep.samples;
    let cells = sweep.grid_cells().min(MAX_CELLS_CHECKED).min(n);
    let spread = SAMPLES_CHECKED.min(n);
    let mut ks: Vec<u64> = (0..cells)
        .chain((0..spread).map(|i| (u128::from(i) * u128::from(n) / u128::from(spread)) as u64))
        .collect();
    ks.sort_unstable();
    ks.dedup();
    ks
}

impl Sweep {
    /// A base's file as every sample starts from it: the sweep's controllers and run
    /// length.
    pub fn prepare(&self, base: &Base) -> ScenarioFile {
        let mut file = base.file.clone();
        file.controllers = self.controllers.clone();
        if let Some(d) = self.duration_s {
            file.duration_s = d;
        }
        file
    }

    /// Sample `sample` in words: its index, base and values (`sample 2 (base b.toml,
    /// eta2_scale = 1.9755)`).
    pub fn describe_sample(&self, sample: &super::sample::Sample) -> String {
        let base = self
            .bases
            .get(sample.base)
            .map_or("?", |b| b.origin.as_str());
        let values: Vec<String> = sample
            .values
            .iter()
            .map(|(q, v)| format!("{} = {v}", q.name()))
            .collect();
        format!(
            "sample {} (base {base}, {})",
            sample.index,
            values.join(", ")
        )
    }

    /// The number of grid cells (1 if nothing is on a grid).
    pub fn grid_cells(&self) -> u64 {
        self.parameters
            .iter()
            .map(|(_, d)| match d {
                Distribution::Grid { points, .. } => u64::from(*points),
                Distribution::Uniform { .. } => 1,
            })
            .product()
    }
}

/// Lower-case hex of `bytes`.
pub(crate) fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}
