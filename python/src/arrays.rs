//! Arrays in and out: states of shape `(3,)` or `(N, 3)`, results of shape `(3,)`/`(N, 3)`
//! and `(3, 3)`/`(N, 3, 3)` (matrices row-major, row `i` limb `i` where rows are per limb).

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{AllowTypeChange, IntoPyArray, PyArrayLikeDyn, PyReadonlyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rsp_runtime::control::{Measurement, Reference};
use rsp_runtime::{Mat3, Vec3};

/// A batch of states from Python: one state or `N`.
pub struct States {
    /// The states, one 3-vector each.
    pub points: Vec<[f64; 3]>,
    /// Whether the input was one state of shape `(3,)` (results drop the leading axis).
    pub single: bool,
}

/// `array` (anything numpy converts to float64) as states; `name` for errors.
pub fn states(array: PyArrayLikeDyn<'_, f64, AllowTypeChange>, name: &str) -> PyResult<States> {
    let view = array.as_array();
    let single = match view.shape() {
        [3] => true,
        [_, 3] => false,
        shape => {
            return Err(PyValueError::new_err(format!(
                "`{name}` must have shape (3,) or (N, 3), not {shape:?}"
            )));
        }
    };
    let points = match view.as_slice() {
        // C-contiguous, as numpy makes arrays: three numbers at a time.
        Some(flat) => flat
            .chunks_exact(3)
            .map(|c| core::array::from_fn(|k| c.get(k).copied().unwrap_or(f64::NAN)))
            .collect(),
        None => {
            let mut values = view.iter();
            (0..view.len() / 3)
                .map(|_| core::array::from_fn(|_| values.next().copied().unwrap_or(f64::NAN)))
                .collect()
        }
    };
    Ok(States { points, single })
}

/// Checks that `other` has as many states as `first`, and the same shape.
pub fn same_shape(first: &States, other: &States, names: (&str, &str)) -> PyResult<()> {
    if first.single == other.single && first.points.len() == other.points.len() {
        Ok(())
    } else {
        Err(PyValueError::new_err(format!(
            "`{}` and `{}` must have the same shape ({} and {} states)",
            names.0,
            names.1,
            first.points.len(),
            other.points.len()
        )))
    }
}

/// One output's values, filled row by row.
pub struct Column {
    values: Vec<f64>,
    matrix: bool,
}

impl Column {
    /// Room for `n` 3-vectors.
    pub fn vectors(n: usize) -> Self {
        Self {
            values: Vec::with_capacity(3 * n),
            matrix: false,
        }
    }

    /// Room for `n` 3×3 matrices.
    pub fn matrices(n: usize) -> Self {
        Self {
            values: Vec::with_capacity(9 * n),
            matrix: true,
        }
    }

    /// Appends a vector.
    pub fn push_vector(&mut self, v: &Vec3) {
        self.values.extend_from_slice(v.as_slice());
    }

    /// Appends a matrix, row by row.
    pub fn push_matrix(&mut self, m: &Mat3) {
        // nalgebra is column-major: the transpose's columns are `m`'s rows.
        self.values.extend_from_slice(m.transpose().as_slice());
    }

    /// The numpy array: `(n, 3)`/`(n, 3, 3)`, or `(3,)`/`(3, 3)` for a single state.
    pub fn into_array<'py>(self, py: Python<'py>, single: bool) -> PyResult<Bound<'py, PyAny>> {
        let per = if self.matrix { 9 } else { 3 };
        let n = self.values.len() / per;
        let mut shape = if single { vec![] } else { vec![n] };
        shape.extend(if self.matrix { &[3, 3][..] } else { &[3][..] });
        let a = ArrayD::from_shape_vec(IxDyn(&shape), self.values)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py).into_any())
    }
}

/// A 3-vector from a numpy array or any sequence of 3 numbers.
pub fn vec3(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec3> {
    if let Ok(a) = value.extract::<PyReadonlyArray1<'_, f64>>()
        && let [x, y, z] = a.as_array().as_slice().unwrap_or(&[])
    {
        return Ok(Vec3::new(*x, *y, *z));
    }
    value
        .extract::<[f64; 3]>()
        .map(Vec3::from)
        .map_err(|_| PyValueError::new_err(format!("`{name}` must be 3 numbers")))
}

/// The measurement at time `t` [s] of the pose `x` [rad] and rate `xdot` [rad/s], each 3
/// numbers (non-finite values are kept: they are the supervisor's to find).
pub fn measurement(t: f64, x: &Bound<'_, PyAny>, xdot: &Bound<'_, PyAny>) -> PyResult<Measurement> {
    Ok(Measurement {
        t,
        x: vec3(x, "x")?,
        xdot: vec3(xdot, "xdot")?,
    })
}

/// The reference pose `x_d` [rad], rate `xdot_d` [rad/s] and acceleration `xddot_d`
/// [rad/s²], each 3 numbers.
pub fn reference(
    x_d: &Bound<'_, PyAny>,
    xdot_d: &Bound<'_, PyAny>,
    xddot_d: &Bound<'_, PyAny>,
) -> PyResult<Reference> {
    Ok(Reference {
        x: vec3(x_d, "x_d")?,
        xdot: vec3(xdot_d, "xdot_d")?,
        xddot: vec3(xddot_d, "xddot_d")?,
    })
}

/// A 3-vector as a numpy array of shape `(3,)`.
pub fn array<'py>(py: Python<'py>, v: &Vec3) -> Bound<'py, PyAny> {
    numpy::PyArray1::from_slice(py, v.as_slice()).into_any()
}

/// A 3×3 matrix as a numpy array of shape `(3, 3)`, row-major.
pub fn matrix<'py>(py: Python<'py>, m: &Mat3) -> PyResult<Bound<'py, PyAny>> {
    let mut c = Column::matrices(1);
    c.push_matrix(m);
    c.into_array(py, true)
}
