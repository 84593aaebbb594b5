//! The generated model over many states at once.
//!
//! A call fills the inputs of one generated batch kernel (`rsp_runtime::batch`) column by
//! column, evaluates every state at the widest lane width the CPU runs, checks each row
//! as the scalar model checks its one state (the same errors, in the same order), and
//! hands the kernel's own output buffer to numpy: each returned array is a view of it, so
//! nothing is copied on the way out. The caller releases the GIL around [`evaluate`]
//! (but for a few states, where taking it back would cost more than the evaluation).
//!
//! A lane's value depends on its own inputs only, and fewer states than a vector holds run
//! one lane at a time with the same bits, so a row's numbers are the same in any batch and
//! alone, and a refused row changes no other.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PySlice};
use rsp_runtime::batch::{self, Kernel};
use rsp_runtime::bounds;
use rsp_runtime::checks::{Screen, mark_non_finite};
use rsp_runtime::generated::{Diagnostics, check_inputs, check_outputs};
use rsp_runtime::{Limits, ModelError, Vec3};

/// The diagnostics' ports, the last of every kernel's outputs (the contract's order).
const DIAGNOSTICS: [&str; 3] = ["reach_excess", "j_theta", "j_x"];

/// What becomes of a row the model refuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnError {
    /// The call raises `ModelError` naming the first refused row.
    Raise,
    /// The row's outputs are NaN; the other rows are as they would be.
    Nan,
}

impl OnError {
    /// From the keyword argument `errors`.
    pub fn parse(text: &str) -> PyResult<Self> {
        match text {
            "raise" => Ok(Self::Raise),
            "nan" => Ok(Self::Nan),
            other => Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`errors` must be \"raise\" or \"nan\", not {other:?}"
            ))),
        }
    }
}

/// One input of a call: its name, its bound and its states. A port the kernel takes
/// (`x`, `xdot`, `tau`, `moment`) feeds it; one it does not (`xddot`, which the caller
/// uses) is only bounded, with the others and before any other check.
pub struct Port<'a> {
    /// The input's name: the kernel's port name where it takes it.
    pub name: &'static str,
    /// The bound of its components (`rsp_runtime::bounds`).
    pub bound: &'static bounds::Bound,
    /// One 3-vector per state.
    pub values: &'a [[f64; 3]],
}

impl Port<'_> {
    /// Its value at `row` (NaN past the end).
    pub fn point(&self, row: usize) -> [f64; 3] {
        self.values.get(row).copied().unwrap_or([f64::NAN; 3])
    }

    /// `Err(OutOfRange)` where its value at `row` lies beyond its bound.
    ///
    /// # Errors
    /// [`ModelError::OutOfRange`].
    pub fn check_bound(&self, row: usize) -> Result<(), ModelError> {
        self.bound.check(self.name, &self.point(row))
    }
}

/// A refused row: its index and the model's error, or a kernel that does not take the
/// ports given (a bug of these bindings).
pub enum Refusal {
    /// Row `row` (with its pose) failed `error`.
    Row {
        /// The 0-based row.
        row: usize,
        /// Its pose `x` [rad].
        x: [f64; 3],
        /// Why.
        error: ModelError,
    },
    /// The kernel's ports and those given differ.
    Ports(String),
}

impl Refusal {
    /// Row `row`, whose pose is `x`'s value there, refused for `error`.
    pub fn row(row: usize, x: &Port<'_>, error: ModelError) -> Self {
        Self::Row {
            row,
            x: x.point(row),
            error,
        }
    }

    /// The Python exception: `ModelError` naming the row (of a batch) and the pose.
    pub fn into_err(self, single: bool) -> PyErr {
        match self {
            Self::Row { x, error, .. } if single => {
                crate::errors::ModelError::new_err(format!("at x = {x:?} rad: {error}"))
            }
            Self::Row { row, x, error } => {
                crate::errors::ModelError::new_err(format!("row {row} (x = {x:?} rad): {error}"))
            }
            Self::Ports(what) => PyRuntimeError::new_err(what),
        }
    }
}

/// A kernel's outputs over a batch: `ports` (name, entry count) in order, each entry a
/// column of `len` values (`rsp_runtime::batch`'s layout).
pub struct Columns {
    len: usize,
    values: Vec<f64>,
    ports: &'static [(&'static str, usize)],
}

impl Columns {
    /// The first column of `port` and its entry count.
    fn find(&self, port: &str) -> Option<(usize, usize)> {
        let mut first = 0;
        for (name, count) in self.ports {
            if *name == port {
                return Some((first, *count));
            }
            first += count;
        }
        None
    }

    /// Entry `entry` of `port` at `row` (NaN where there is none).
    fn at(&self, (first, _): (usize, usize), entry: usize, row: usize) -> f64 {
        self.values
            .get((first + entry) * self.len + row)
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// Entry `entry`'s column: its value at every row (empty past the last entry).
    fn column(&self, entry: usize) -> &[f64] {
        let start = entry.saturating_mul(self.len);
        self.values
            .get(start..start.saturating_add(self.len))
            .unwrap_or(&[])
    }

    /// The 3-vector `port` at `row`.
    pub fn vector(&self, port: (usize, usize), row: usize) -> Vec3 {
        Vec3::from(core::array::from_fn::<f64, 3, _>(|k| self.at(port, k, row)))
    }

    /// The 3×3 matrix `port` at `row` (its entries column-major).
    pub fn matrix(&self, port: (usize, usize), row: usize) -> rsp_runtime::Mat3 {
        rsp_runtime::generated::matrix3(core::array::from_fn(|k| self.at(port, k, row)))
    }

    /// The first column and count of `port`.
    ///
    /// # Errors
    /// A port the kernel does not have.
    pub fn port(&self, port: &str) -> Result<(usize, usize), Refusal> {
        self.find(port)
            .ok_or_else(|| Refusal::Ports(format!("the batch kernel has no output `{port}`")))
    }

    fn diagnostics(&self, at: &[(usize, usize); 3], row: usize) -> Diagnostics {
        let [reach, j_theta, j_x] = *at;
        Diagnostics {
            reach_excess: core::array::from_fn(|k| self.at(reach, k, row)),
            j_theta: core::array::from_fn(|k| self.at(j_theta, k, row)),
            j_x: core::array::from_fn(|k| self.at(j_x, k, row)),
        }
    }

    /// Sets every output of `row` to NaN.
    fn refuse(&mut self, row: usize) {
        for column in self.values.chunks_exact_mut(self.len.max(1)) {
            if let Some(v) = column.get_mut(row) {
                *v = f64::NAN;
            }
        }
    }

    /// `names` as numpy arrays in `dict`: views of one array holding every column, each
    /// of shape `(N, 3)` or `(N, 3, 3)` (row-major matrices, as the scalar path returns
    /// them); for a single state, arrays of their own of shape `(3,)` and `(3, 3)` (a
    /// few values copied cost less than making views).
    pub fn into_dict<'py>(
        self,
        py: Python<'py>,
        names: &[&'static str],
        single: bool,
        dict: &Bound<'py, PyDict>,
    ) -> PyResult<()> {
        let port = |name| self.port(name).map_err(|r| r.into_err(single));
        if single {
            for name in names {
                let port = port(name)?;
                let value = if port.1 == 9 {
                    crate::arrays::matrix(py, &self.matrix(port, 0))?
                } else {
                    crate::arrays::array(py, &self.vector(port, 0))
                };
                dict.set_item(name, value)?;
            }
            return Ok(());
        }
        let at = names
            .iter()
            .map(|name| port(name))
            .collect::<PyResult<Vec<_>>>()?;
        let rows: usize = self.ports.iter().map(|(_, count)| count).sum();
        let len = self.len;
        let base = PyArray1::from_vec(py, self.values).reshape([rows, len])?;
        for (name, (first, count)) in names.iter().zip(at) {
            let slice = PySlice::new(py, first as isize, (first + count) as isize, 1);
            // (count, N) -> (N, count); a matrix's entries are column-major, so
            // (N, col, row) -> (N, row, col).
            let mut view = base.get_item(slice)?.getattr("T")?;
            if count == 9 {
                view = view
                    .call_method1("reshape", ((len, 3, 3),))?
                    .call_method1("transpose", ((0, 2, 1),))?;
            }
            dict.set_item(name, view)?;
        }
        Ok(())
    }

    /// `name` alone: of shape `(N, 3)`, or `(3,)` when `single` ([`Columns::into_dict`]).
    pub fn into_array<'py>(
        self,
        py: Python<'py>,
        name: &'static str,
        single: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let port = self.port(name).map_err(|r| r.into_err(single))?;
        if single {
            return Ok(crate::arrays::array(py, &self.vector(port, 0)));
        }
        let dict = PyDict::new(py);
        self.into_dict(py, &[name], single, &dict)?;
        dict.get_item(name)?
            .ok_or_else(|| PyRuntimeError::new_err(format!("no output `{name}`")))
    }
}

/// Evaluates `K` at each of `len` states: `ports` feed its inputs of those names (the first
/// `x`), its parameter port `p` (of a parametric graph) takes `params` at every state.
/// Each row is then checked in the scalar model's order: every port within its bound, the
/// kernel's inputs finite,
/// the Euler-rate map, each limb's reach, the conditioning, every output finite, and
/// last `accept(row, columns)` (what the caller derives from the row). A refused row
/// raises or becomes NaN as `on_error` says; the rows refused under [`OnError::Nan`] are
/// returned beside the outputs.
///
/// # Errors
/// The first refused row under [`OnError::Raise`]; ports that do not match the kernel's.
pub fn evaluate<K: Kernel<I, O>, const I: usize, const O: usize>(
    limits: &Limits,
    ports: &[Port<'_>],
    params: &[f64],
    len: usize,
    on_error: OnError,
    mut accept: impl FnMut(usize, &Columns) -> Result<(), ModelError>,
) -> Result<(Columns, Vec<usize>), Refusal> {
    let input = fill::<K, I, O>(ports, params, len)?;
    let (values, _) =
        batch::collect::<K, I, O>(len, &input).map_err(|e| Refusal::Ports(e.to_string()))?;
    let mut columns = Columns {
        len,
        values,
        ports: K::OUTPUTS,
    };
    let [reach, j_theta, j_x] = DIAGNOSTICS;
    let diagnostics = [
        columns.port(reach)?,
        columns.port(j_theta)?,
        columns.port(j_x)?,
    ];
    let (x, further) = match (ports.split_first(), K::INPUTS.first()) {
        (Some((x, further)), Some(("x", 3))) if x.name == "x" => (x, further),
        _ => return Err(Refusal::Ports("the first port must be `x`".to_owned())),
    };
    let poison = clear_rows(&Screen::new(limits), ports, &input, &columns, &diagnostics);
    let mut refused = Vec::new();
    for (row, poison) in poison.iter().enumerate() {
        // Most rows clearly pass: the checks one after another only for the others.
        let checked = if *poison == 0.0 {
            Ok(())
        } else {
            let d = columns.diagnostics(&diagnostics, row);
            check_row(limits, K::INPUTS, (x, further), row, &columns, &d)
        };
        let checked = checked.and_then(|()| accept(row, &columns));
        if let Err(error) = checked {
            match on_error {
                OnError::Raise => return Err(Refusal::row(row, x, error)),
                OnError::Nan => {
                    columns.refuse(row);
                    refused.push(row);
                }
            }
        }
    }
    Ok((columns, refused))
}

/// The kernel's input columns: each port's components, then the parameters.
fn fill<K: Kernel<I, O>, const I: usize, const O: usize>(
    ports: &[Port<'_>],
    params: &[f64],
    len: usize,
) -> Result<Vec<f64>, Refusal> {
    let mut input = vec![0.0; I * len];
    let mut columns = input.chunks_exact_mut(len.max(1));
    for (name, count) in K::INPUTS {
        if *name == "p" {
            if params.len() != *count {
                return Err(Refusal::Ports(format!(
                    "{} takes {count} parameters, not {}",
                    K::NAME,
                    params.len()
                )));
            }
            for (column, p) in columns.by_ref().zip(params) {
                column.fill(*p);
            }
            continue;
        }
        let port = ports
            .iter()
            .find(|p| p.name == *name && *count == 3 && p.values.len() == len)
            .ok_or_else(|| Refusal::Ports(format!("{}: no {len} states for `{name}`", K::NAME)))?;
        for (k, column) in columns.by_ref().take(3).enumerate() {
            for (slot, value) in column.iter_mut().zip(port.values) {
                *slot = value.get(k).copied().unwrap_or(f64::NAN);
            }
        }
    }
    Ok(input)
}

/// Zero for each row that clearly passes every check, NaN for the others, by passes down
/// the batch's columns that compile to vector code: each value output (the diagnostics
/// aside) finite, each input within its bound, and the pose checks' [`Screen`]. A row
/// marked zero passes [`check_row`]; one marked NaN may fail it.
fn clear_rows(
    screen: &Screen,
    ports: &[Port<'_>],
    input: &[f64],
    columns: &Columns,
    [reach, j_theta, j_x]: &[(usize, usize); 3],
) -> Vec<f64> {
    let len = columns.len;
    // Zero where the row is clear, NaN where it is not: `v · 0` is zero for a finite `v`.
    let mut poison = vec![0.0; len];
    let mut first = 0;
    let mut values = Vec::new();
    for (name, count) in columns.ports {
        if !DIAGNOSTICS.contains(name) {
            values.extend((first..first + count).map(|entry| columns.column(entry)));
        }
        first += count;
    }
    mark_non_finite(values, &mut poison);
    for port in ports {
        for (p, v) in poison.iter_mut().zip(port.values) {
            if !v.iter().all(|c| c.abs() <= port.bound.max_abs) {
                *p = f64::NAN;
            }
        }
    }
    // The pitch: the second of the kernel's input columns (`x`'s, first).
    let theta = input.get(len..2 * len).unwrap_or(&[]);
    let entries = |at: usize| core::array::from_fn::<&[f64], 3, _>(|k| columns.column(at + k));
    let j_x = core::array::from_fn::<&[f64], 9, _>(|k| columns.column(j_x.0 + k));
    screen.mark(
        theta,
        entries(reach.0),
        entries(j_theta.0),
        j_x,
        &mut poison,
    );
    poison
}

/// The checks of one row, as the scalar model makes them for its one state: every port's
/// bound, then the kernel's `inputs` finite, then the outputs'.
fn check_row(
    limits: &Limits,
    inputs: &[(&'static str, usize)],
    (x, further): (&Port<'_>, &[Port<'_>]),
    row: usize,
    columns: &Columns,
    diagnostics: &Diagnostics,
) -> Result<(), ModelError> {
    for port in core::iter::once(x).chain(further) {
        port.check_bound(row)?;
    }
    let taken = further.iter().filter(|p| inputs.contains(&(p.name, 3)));
    let further = taken.map(|p| (p.name, Vec3::from(p.point(row))));
    check_inputs(limits, &Vec3::from(x.point(row)), further)?;
    let non_finite = first_non_finite(columns, row);
    check_outputs(limits, diagnostics, non_finite)
}

/// The first value output with a non-finite entry at `row`, in the kernel's order.
fn first_non_finite(columns: &Columns, row: usize) -> Option<&'static str> {
    let mut first = 0;
    for (name, count) in columns.ports {
        let port = (first, *count);
        first += count;
        if DIAGNOSTICS.contains(name) {
            continue;
        }
        if (0..*count).any(|k| !columns.at(port, k, row).is_finite()) {
            return Some(name);
        }
    }
    None
}
