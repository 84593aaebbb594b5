//! The rows of a sweep, one per run, in a Parquet file (`rows.parquet`) that pandas,
//! polars and DuckDB open directly. Rows are written as they come, one row group per
//! [`GROUP_SAMPLES`] samples counted from index 0, so a sweep's file is the same bytes
//! whether it was written at once or merged from shards.
//!
//! Columns: `index` (int64), `scenario`, `controller` (strings), one double per sampled
//! quantity (its name), `stable` (boolean), `unstable_at_s` (double, null if stable or
//! invalid), `failure` (string, null if stable; [`INVALID`] and why for a sample whose
//! scenario is invalid, which was not run), `ticks` (int64), and the figures `max_err_deg`,
//! `mean_err_deg`, `max_err_at_s`, `peak_tau_nm`, `roughness_nm` (doubles, null if not
//! one tick completed). Degrees only in the columns so named.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use crate::{Context, Error};
use parquet::basic::{ConvertedType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::record::Field;
use parquet::schema::types::Type;
use rsp_sim::Metrics;
use sha2::{Digest, Sha256};

use super::quantity::Quantity;
use rsp_experiment::scenario::ControllerKind;

/// Samples per row group.
pub const GROUP_SAMPLES: u64 = 256;

/// How the `failure` of a sample that was not run begins: its scenario did not validate
/// (the reason follows). Such a run is invalid, not unstable.
pub const INVALID: &str = "invalid: ";

/// One run of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The sample's index.
    pub index: u64,
    /// The base scenario's name.
    pub scenario: String,
    /// The controller.
    pub controller: ControllerKind,
    /// The sampled values, in the sweep's parameter order.
    pub values: Vec<f64>,
    /// When it went unstable [s]; `None` if it completed or was not run (invalid).
    pub unstable_at_s: Option<f64>,
    /// Why it did not complete; `None` if it did.
    pub failure: Option<String>,
    /// Its figures; `None` if not one tick completed.
    pub metrics: Option<Metrics>,
}

impl Row {
    /// Whether the run reached its end.
    pub fn stable(&self) -> bool {
        self.failure.is_none()
    }

    /// Whether the sample was not run, its scenario being invalid ([`INVALID`]).
    pub fn invalid(&self) -> bool {
        self.failure
            .as_deref()
            .is_some_and(|f| f.starts_with(INVALID))
    }
}

const FIGURES: [&str; 5] = [
    "max_err_deg",
    "mean_err_deg",
    "max_err_at_s",
    "peak_tau_nm",
    "roughness_nm",
];

fn figures(m: &Metrics) -> [f64; 5] {
    [
        m.max_err_deg,
        m.mean_err_deg,
        m.max_err_at_s,
        m.peak_tau_nm,
        m.roughness_nm,
    ]
}

/// The file's schema for these sampled quantities.
fn schema(quantities: &[Quantity]) -> Result<Arc<Type>, Error> {
    let field = |name: &str, physical, repetition, string: bool| {
        let builder = Type::primitive_type_builder(name, physical).with_repetition(repetition);
        let builder = if string {
            builder.with_converted_type(ConvertedType::UTF8)
        } else {
            builder
        };
        builder.build().map(Arc::new)
    };
    let mut fields = vec![
        field("index", Physical::INT64, Repetition::REQUIRED, false)?,
        field("scenario", Physical::BYTE_ARRAY, Repetition::REQUIRED, true)?,
        field(
            "controller",
            Physical::BYTE_ARRAY,
            Repetition::REQUIRED,
            true,
        )?,
    ];
    for q in quantities {
        fields.push(field(
            q.name(),
            Physical::DOUBLE,
            Repetition::REQUIRED,
            false,
        )?);
    }
    fields.push(field(
        "stable",
        Physical::BOOLEAN,
        Repetition::REQUIRED,
        false,
    )?);
    fields.push(field(
        "unstable_at_s",
        Physical::DOUBLE,
        Repetition::OPTIONAL,
        false,
    )?);
    fields.push(field(
        "failure",
        Physical::BYTE_ARRAY,
        Repetition::OPTIONAL,
        true,
    )?);
    fields.push(field(
        "ticks",
        Physical::INT64,
        Repetition::REQUIRED,
        false,
    )?);
    for name in FIGURES {
        fields.push(field(name, Physical::DOUBLE, Repetition::OPTIONAL, false)?);
    }
    Ok(Arc::new(
        Type::group_type_builder("sweep_row")
            .with_fields(fields)
            .build()?,
    ))
}

/// Writes rows to a Parquet file as they come, one row group per [`GROUP_SAMPLES`]
/// samples; rows must come in index order.
pub struct RowWriter {
    writer: SerializedFileWriter<File>,
    quantities: Vec<Quantity>,
    pending: Vec<Row>,
    written: u64,
}

impl RowWriter {
    /// Creates the file at `path` for rows with these sampled quantities.
    pub fn create(path: &Path, quantities: &[Quantity]) -> Result<Self, Error> {
        let file =
            File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let props = WriterProperties::builder()
            .set_created_by("rspm sweep".into())
            .build();
        let writer = SerializedFileWriter::new(file, schema(quantities)?, Arc::new(props))
            .with_context(|| format!("cannot start the Parquet file {}", path.display()))?;
        Ok(Self {
            writer,
            quantities: quantities.to_vec(),
            pending: Vec::new(),
            written: 0,
        })
    }

    /// Adds a row; a row group is written when a row of the next group arrives.
    pub fn push(&mut self, row: Row) -> Result<(), Error> {
        if row.values.len() != self.quantities.len() {
            return Err(Error::Invalid(format!(
                "row {} has {} sampled values, the file {}",
                row.index,
                row.values.len(),
                self.quantities.len()
            )));
        }
        if let Some(last) = self.pending.last() {
            if row.index < last.index {
                return Err(Error::Invalid(format!(
                    "row {} came after row {}",
                    row.index, last.index
                )));
            }
            if row.index / GROUP_SAMPLES != last.index / GROUP_SAMPLES {
                self.flush()?;
            }
        }
        self.pending.push(row);
        Ok(())
    }

    /// Writes the pending rows as one row group.
    fn flush(&mut self) -> Result<(), Error> {
        if self.pending.is_empty() {
            return Ok(());
        }
        let rows = std::mem::take(&mut self.pending);
        let mut group = self.writer.next_row_group()?;
        let mut column = 0;
        while let Some(mut writer) = group.next_column()? {
            let name = column_name(&self.quantities, column);
            match name {
                "index" => {
                    let v: Vec<i64> = rows.iter().map(|r| r.index as i64).collect();
                    writer.typed::<Int64Type>().write_batch(&v, None, None)?;
                }
                "scenario" | "controller" => {
                    let v: Vec<ByteArray> = rows
                        .iter()
                        .map(|r| {
                            let s = if name == "scenario" {
                                r.scenario.as_str()
                            } else {
                                r.controller.name()
                            };
                            ByteArray::from(s)
                        })
                        .collect();
                    writer
                        .typed::<ByteArrayType>()
                        .write_batch(&v, None, None)?;
                }
                "stable" => {
                    let v: Vec<bool> = rows.iter().map(Row::stable).collect();
                    writer.typed::<BoolType>().write_batch(&v, None, None)?;
                }
                "unstable_at_s" => {
                    let (v, def) = optional(rows.iter().map(|r| r.unstable_at_s));
                    writer
                        .typed::<DoubleType>()
                        .write_batch(&v, Some(&def), None)?;
                }
                "failure" => {
                    let (v, def) = optional(
                        rows.iter()
                            .map(|r| r.failure.as_deref().map(ByteArray::from)),
                    );
                    writer
                        .typed::<ByteArrayType>()
                        .write_batch(&v, Some(&def), None)?;
                }
                "ticks" => {
                    let v: Vec<i64> = rows
                        .iter()
                        .map(|r| r.metrics.map_or(0, |m| m.ticks as i64))
                        .collect();
                    writer.typed::<Int64Type>().write_batch(&v, None, None)?;
                }
                _ => {
                    if let Some(i) = self.quantities.iter().position(|q| q.name() == name) {
                        let v: Vec<f64> = rows
                            .iter()
                            .map(|r| r.values.get(i).copied().unwrap_or(f64::NAN))
                            .collect();
                        writer.typed::<DoubleType>().write_batch(&v, None, None)?;
                    } else if let Some(i) = FIGURES.iter().position(|f| *f == name) {
                        let (v, def) = optional(
                            rows.iter()
                                .map(|r| r.metrics.as_ref().map(|m| figures(m)[i])),
                        );
                        writer
                            .typed::<DoubleType>()
                            .write_batch(&v, Some(&def), None)?;
                    } else {
                        return Err(Error::Invalid(format!("no data for column `{name}`")));
                    }
                }
            }
            writer.close()?;
            column += 1;
        }
        group.close()?;
        self.written += rows.len() as u64;
        Ok(())
    }

    /// Writes what is pending and the file's footer; returns the number of rows.
    pub fn finish(mut self) -> Result<u64, Error> {
        self.flush()?;
        self.writer.close()?;
        Ok(self.written)
    }
}

/// The name of column `column` of a file with these sampled quantities.
fn column_name(quantities: &[Quantity], column: usize) -> &'static str {
    let q = quantities.len();
    match column {
        0 => "index",
        1 => "scenario",
        2 => "controller",
        c if c < 3 + q => quantities.get(c - 3).map_or("?", |q| q.name()),
        c => [
            "stable",
            "unstable_at_s",
            "failure",
            "ticks",
            FIGURES[0],
            FIGURES[1],
            FIGURES[2],
            FIGURES[3],
            FIGURES[4],
        ]
        .get(c - 3 - q)
        .copied()
        .unwrap_or("?"),
    }
}

/// The present values of `items` and their definition levels (1 present, 0 null).
fn optional<T>(items: impl Iterator<Item = Option<T>>) -> (Vec<T>, Vec<i16>) {
    let mut values = Vec::new();
    let mut levels = Vec::new();
    for item in items {
        levels.push(i16::from(item.is_some()));
        values.extend(item);
    }
    (values, levels)
}

/// Reads the rows of a sweep's Parquet file, one at a time, checking each against the
/// sweep's sampled quantities. A panic inside the Parquet library (it has panicked on
/// corrupt files) becomes an error naming the file, and ends the rows.
pub fn read(
    path: &Path,
    quantities: &[Quantity],
) -> Result<impl Iterator<Item = Result<Row, Error>>, Error> {
    let shown = path.display().to_string();
    let file = File::open(path).with_context(|| format!("cannot open {shown}"))?;
    let reader = guarded(&shown, || SerializedFileReader::new(file))?
        .with_context(|| format!("{shown}: not a Parquet file"))?;
    let expected = schema(quantities)?;
    let found = reader.metadata().file_metadata().schema();
    if found.get_fields().len() != expected.get_fields().len()
        || found
            .get_fields()
            .iter()
            .zip(expected.get_fields())
            .any(|(a, b)| a.name() != b.name())
    {
        return Err(Error::Invalid(format!(
            "{shown}: its columns are not this sweep's ({})",
            expected
                .get_fields()
                .iter()
                .map(|f| f.name())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let quantities = quantities.to_vec();
    let mut records = guarded(&shown, || reader.into_iter())?;
    let mut ended = false;
    Ok(std::iter::from_fn(move || {
        if ended {
            return None;
        }
        let record = match guarded(&shown, || records.next()) {
            Ok(record) => record?,
            Err(e) => {
                ended = true;
                return Some(Err(e));
            }
        };
        Some(
            record
                .with_context(|| format!("{shown}: unreadable row"))
                .and_then(|r| {
                    from_record(&r, &quantities).with_context(|| format!("{shown}: bad row"))
                }),
        )
    }))
}

/// `f()`, or an error naming the file `shown` if it panics (the Parquet library's reader
/// panics on some corrupt files; its state is dropped with the error, never reused).
fn guarded<T>(shown: &str, f: impl FnOnce() -> T) -> Result<T, Error> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).map_err(|payload| {
        let why = payload
            .downcast_ref::<&str>()
            .map(|s| (*s).to_owned())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "no message".into());
        Error::Invalid(format!(
            "{shown}: a corrupt Parquet file (its reader failed: {why})"
        ))
    })
}

/// The SHA-256 of the file at `path`, lower-case hex (what a manifest records of its rows).
pub fn sha256(path: &Path) -> Result<String, Error> {
    let mut file = File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    let mut hasher = Sha256::new();
    std::io::copy(&mut file, &mut hasher)
        .with_context(|| format!("cannot read {}", path.display()))?;
    Ok(super::spec::hex(&hasher.finalize()))
}

fn from_record(record: &parquet::record::Row, quantities: &[Quantity]) -> Result<Row, Error> {
    let fields: Vec<(&String, &Field)> = record.get_column_iter().collect();
    let get = |name: &str| {
        fields
            .iter()
            .find(|(n, _)| n.as_str() == name)
            .map(|(_, f)| *f)
            .ok_or_else(|| Error::Invalid(format!("no column `{name}`")))
    };
    let double = |name: &str| -> Result<Option<f64>, Error> {
        match get(name)? {
            Field::Double(v) => Ok(Some(*v)),
            Field::Null => Ok(None),
            other => Err(Error::Invalid(format!(
                "`{name}` is {other:?}, not a double"
            ))),
        }
    };
    let string = |name: &str| -> Result<Option<String>, Error> {
        match get(name)? {
            Field::Str(s) => Ok(Some(s.clone())),
            Field::Null => Ok(None),
            other => Err(Error::Invalid(format!(
                "`{name}` is {other:?}, not a string"
            ))),
        }
    };
    let long = |name: &str| -> Result<i64, Error> {
        match get(name)? {
            Field::Long(v) => Ok(*v),
            other => Err(Error::Invalid(format!(
                "`{name}` is {other:?}, not an int64"
            ))),
        }
    };
    let index = u64::try_from(long("index")?).context("negative `index`")?;
    let controller_name = string("controller")?.unwrap_or_default();
    let controller = ControllerKind::from_name(&controller_name).ok_or_else(|| {
        Error::Invalid(format!(
            "row {index}: unknown controller `{controller_name}`"
        ))
    })?;
    let mut values = Vec::with_capacity(quantities.len());
    for q in quantities {
        values.push(
            double(q.name())?
                .ok_or_else(|| Error::Invalid(format!("row {index}: `{}` is null", q.name())))?,
        );
    }
    let failure = string("failure")?;
    match get("stable")? {
        Field::Bool(stable) if *stable == failure.is_none() => {}
        Field::Bool(_) => {
            return Err(Error::Invalid(format!(
                "row {index}: `stable` contradicts `failure`"
            )));
        }
        other => {
            return Err(Error::Invalid(format!(
                "`stable` is {other:?}, not a boolean"
            )));
        }
    }
    let ticks = usize::try_from(long("ticks")?).context("negative `ticks`")?;
    let f: Vec<Option<f64>> = FIGURES
        .iter()
        .map(|n| double(n))
        .collect::<Result<_, Error>>()?;
    let metrics = match f.as_slice() {
        [Some(max), Some(mean), Some(at), Some(peak), Some(rough)] => Some(Metrics {
            ticks,
            max_err_deg: *max,
            max_err_at_s: *at,
            mean_err_deg: *mean,
            peak_tau_nm: *peak,
            roughness_nm: *rough,
        }),
        _ => None,
    };
    Ok(Row {
        index,
        scenario: string("scenario")?.unwrap_or_default(),
        controller,
        values,
        unstable_at_s: double("unstable_at_s")?,
        failure,
        metrics,
    })
}
