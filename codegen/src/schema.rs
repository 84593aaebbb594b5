//! The graph file format, version 1, as serde types (the schema; `docs/graph-format.md`
//! is its prose). A file holds one robot's functions; instructions are raw JSON arrays
//! here and become typed in [`crate::ir`] after validation.

use serde::Deserialize;

/// The graph format version this crate reads.
pub const SCHEMA_VERSION: u32 = 1;

/// Only the version, read first so that a file of another version gets a clear error
/// instead of a field-by-field mismatch.
#[derive(Debug, Deserialize)]
pub struct Versioned {
    /// The format version.
    pub schema: u32,
}

/// A whole graph file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraphFile {
    /// Format version, [`SCHEMA_VERSION`].
    pub schema: u32,
    /// The robot's name (from its model file).
    pub model: String,
    /// `baked` (parameters folded in as constants) or `parametric` (input `p`).
    pub form: Form,
    /// Where the graph came from.
    pub provenance: Provenance,
    /// Names of the parameter vector `p`'s entries (parametric form), in order.
    pub parameters: Vec<String>,
    /// The model file's singularity thresholds.
    pub limits: Limits,
    /// The functions.
    pub functions: Vec<FunctionDef>,
}

/// How the model's parameters enter.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Form {
    /// Constants folded in.
    Baked,
    /// The last input of every function is the parameter vector `p`.
    Parametric,
}

/// Provenance of a graph.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// Generator name and version.
    pub generator: String,
    /// CasADi version used.
    pub casadi: String,
    /// The model file, as given to `rspm regen`.
    pub model_file: String,
    /// SHA-256 of the model file's bytes.
    pub model_sha256: String,
}

/// Singularity thresholds (see `rsp_runtime::Limits`).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Smallest accepted `min |J_theta,ii|`.
    pub min_abs_j_theta: f64,
    /// Largest accepted Frobenius condition number of `J_x`.
    pub max_cond_j_x: f64,
    /// Smallest accepted `|cos theta|`.
    pub min_abs_cos_theta: f64,
}

/// One function.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FunctionDef {
    /// A Rust identifier.
    pub name: String,
    /// One line saying what it computes.
    pub doc: String,
    /// Inputs, in call order.
    pub inputs: Vec<PortDef>,
    /// Outputs, each listing the values of its entries in column-major order.
    pub outputs: Vec<OutputDef>,
    /// The instruction list: instruction `k` defines value `k`. Each is a JSON array
    /// `[op, operands...]`: `["input", port, entry]`, `["const", "<decimal>"]`,
    /// `[unary, a]` or `[binary, a, b]` with `a, b < k`.
    pub instructions: Vec<Vec<serde_json::Value>>,
}

/// An input.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortDef {
    /// A Rust identifier.
    pub name: String,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Units, e.g. `rad/s`.
    pub units: String,
    /// What it is.
    pub doc: String,
}

/// An output.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputDef {
    /// A Rust identifier.
    pub name: String,
    /// Rows.
    pub rows: usize,
    /// Columns.
    pub cols: usize,
    /// Units.
    pub units: String,
    /// What it is.
    pub doc: String,
    /// The value of each entry, column-major: `rows · cols` value indices.
    pub values: Vec<usize>,
    /// What each column stands for, when the columns are named (a regressor's: its
    /// parameters); absent or `cols` distinct names.
    #[serde(default)]
    pub columns: Vec<String>,
}
