//! The contract between the generation step, the emitter and the runtime:
//! `codegen/contract.json`, compiled in and parsed once.
//!
//! It lists the graph ops (name and arity), the model interface (each function's inputs,
//! outputs and the runtime value type it fills, with shapes and units), the diagnostics
//! every interface function also returns, and the parameter vector of the parametric form
//! (names in order, units). The Python generation step reads the same file; the emitter
//! checks graphs against it and emits the runtime's value types from it; tests check the
//! IR's op table, `docs/graph-format.md` and the runtime against it.

use std::sync::LazyLock;

use serde::Deserialize;

/// The contract's text, as committed.
pub const TEXT: &str = include_str!("../contract.json");

/// The contract's format version.
pub const VERSION: u32 = 1;

/// `codegen/contract.json`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Contract {
    /// Format version, [`VERSION`].
    pub contract: u32,
    /// What the file is.
    pub doc: String,
    /// Every op a graph instruction may use.
    pub ops: Vec<OpDef>,
    /// The functions that make a graph an `rsp_runtime::Model`, in order.
    pub interface: Vec<InterfaceFn>,
    /// The parametric form's last input (a column of [`Contract::parameters`]'s length).
    pub parameter_input: Named,
    /// Outputs every interface function also has, checked before any other.
    pub diagnostics: Vec<PortSpec>,
    /// The parameter vector `p` of the parametric form, in order.
    pub parameters: Vec<Named>,
    /// The dynamics regressor, a function of the parametric form.
    pub regressor: RegressorFn,
}

/// The dynamics regressor `Y(x, xdot, xddot)`: `tau = Y·pi` in the standard parameters
/// `pi`, one column each.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegressorFn {
    /// The graph function's name.
    pub name: String,
    /// What it computes.
    pub doc: String,
    /// Its inputs, in order (then `p`).
    pub inputs: Vec<PortSpec>,
    /// Its outputs besides [`Contract::diagnostics`].
    pub outputs: Vec<PortSpec>,
    /// The standard parameters `pi`, in the order of the regressor's columns.
    pub parameters: Vec<Named>,
}

/// One op.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OpDef {
    /// As in a graph instruction (CasADi's `OP_` name, lower-cased).
    pub name: String,
    /// Operand count, 1 or 2.
    pub arity: usize,
    /// Its meaning over `a` (and `b`).
    pub doc: String,
}

/// One function of the model interface.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InterfaceFn {
    /// The graph function's name.
    pub name: String,
    /// The `rsp_runtime` type its outputs fill (`Kinematics`, ...), one field per output.
    #[serde(rename = "type")]
    pub ty: String,
    /// What it computes.
    pub doc: String,
    /// Its inputs, in order (then `p` in the parametric form).
    pub inputs: Vec<PortSpec>,
    /// Its outputs besides [`Contract::diagnostics`].
    pub outputs: Vec<PortSpec>,
}

/// A port: name, shape, units, meaning.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PortSpec {
    /// A Rust identifier.
    pub name: String,
    /// Rows.
    pub rows: usize,
    /// Columns (entries column-major).
    pub cols: usize,
    /// Units, as the graphs write them.
    pub units: String,
    /// What it is.
    pub doc: String,
}

impl PortSpec {
    /// `rows · cols`.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Whether the port has no entries (never, in the committed contract).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A named entry without a shape: a parameter, or the parameter input.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Named {
    /// Its name.
    pub name: String,
    /// Units.
    pub units: String,
    /// What it is.
    pub doc: String,
}

static CONTRACT: LazyLock<Result<Contract, String>> = LazyLock::new(|| {
    let c: Contract = serde_json::from_str(TEXT).map_err(|e| e.to_string())?;
    if c.contract != VERSION {
        return Err(format!("version {}, expected {VERSION}", c.contract));
    }
    Ok(c)
});

/// The contract, parsed on first use.
///
/// # Errors
/// The parse error, if the committed file does not parse (`tests` keep it from happening).
pub fn get() -> Result<&'static Contract, String> {
    CONTRACT
        .as_ref()
        .map_err(|e| format!("codegen/contract.json: {e}"))
}

impl Contract {
    /// The interface function `name`.
    pub fn function(&self, name: &str) -> Option<&InterfaceFn> {
        self.interface.iter().find(|f| f.name == name)
    }

    /// The op `name`.
    pub fn op(&self, name: &str) -> Option<&OpDef> {
        self.ops.iter().find(|o| o.name == name)
    }

    /// The parameter names, in order.
    pub fn parameter_names(&self) -> impl Iterator<Item = &str> {
        self.parameters.iter().map(|p| p.name.as_str())
    }
}

/// Rust source declaring the contract's parameter names, for a crate's `build.rs` to
/// write into `OUT_DIR` and `include!`: `pub const PARAMETERS: [&str; PARAMETER_COUNT]`,
/// and the regressor's standard parameters as
/// `pub const STANDARD_PARAMETERS: [&str; STANDARD_PARAMETER_COUNT]`, with the units of
/// each in `STANDARD_PARAMETER_UNITS`.
///
/// # Errors
/// As [`get`].
pub fn parameters_source() -> Result<String, String> {
    let c = get()?;
    Ok(format!(
        "// @generated by rsp-codegen from codegen/contract.json. Do not edit.\n{}{}",
        names_source("PARAMETER", "The parameter vector", &c.parameters, false),
        names_source(
            "STANDARD_PARAMETER",
            "The regressor's standard parameters (its columns)",
            &c.regressor.parameters,
            true
        ),
    ))
}

/// `pub const {prefix}_COUNT` and `pub const {prefix}S` (with `{prefix}_UNITS` if `units`).
fn names_source(prefix: &str, what: &str, entries: &[Named], units: bool) -> String {
    let quoted = |f: fn(&Named) -> &str| -> String {
        entries
            .iter()
            .map(|p| format!("{:?}", f(p)))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let docs: String = entries
        .iter()
        .map(|p| format!("/// - `{}` [{}]: {}\n", p.name, p.units, p.doc))
        .collect();
    let mut out = format!(
        "/// {what}: its length.\n\
         pub const {prefix}_COUNT: usize = {n};\n\
         /// {what}, in order (codegen/contract.json):\n///\n{docs}\
         pub const {prefix}S: [&str; {prefix}_COUNT] = [{list}];\n",
        n = entries.len(),
        list = quoted(|p| &p.name),
    );
    if units {
        out.push_str(&format!(
            "/// The units of [`{prefix}S`], entry by entry.\n\
             pub const {prefix}_UNITS: [&str; {prefix}_COUNT] = [{list}];\n",
            list = quoted(|p| &p.units),
        ));
    }
    out
}
