//! `Model`: the robot's kinematics and dynamics, vectorised over states.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArrayLikeDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rsp_model::{ModelParams, NumericModel, model_file, shipped};
use rsp_runtime::Vec3;

use crate::arrays::{Column, States, same_shape, states};
use crate::control;
use crate::errors::{ModelError, file_error};

/// What evaluates a [`Model`].
pub type Boxed = Box<dyn rsp_runtime::Model + Send + Sync>;

/// The robot's model: `implementation` `"generated"` (the closed-form code, baked for the
/// built-in robot, parametric for any other model file) or `"numeric"` (the nalgebra
/// reference).
#[pyclass(module = "rspm", frozen)]
pub struct Model {
    pub inner: Boxed,
    pub params: ModelParams,
    implementation: &'static str,
}

/// The built-in default robot's parameters.
pub fn default_params() -> PyResult<ModelParams> {
    model_file::load_default().map_err(|e| file_error(&e))
}

/// The parameters of `model_file`, or the built-in robot's.
pub fn load_params(model_file: Option<&PathBuf>) -> PyResult<ModelParams> {
    match model_file {
        Some(path) => model_file::load(path).map_err(|e| file_error(&e)),
        None => default_params(),
    }
}

impl Model {
    /// The generated parametric model of `params` (how the simulator evaluates scenario
    /// models), or its numeric reference.
    pub fn of(params: ModelParams, numeric: bool) -> Self {
        if numeric {
            Self {
                inner: Box::new(NumericModel::new(params.clone())),
                params,
                implementation: "numeric",
            }
        } else {
            Self {
                inner: Box::new(shipped::parametric(&params)),
                params,
                implementation: "generated",
            }
        }
    }
}

/// `ModelError` naming the row (for a batch) and the state.
fn at_row(e: rsp_runtime::ModelError, row: usize, batch: &States, x: &Vec3) -> PyErr {
    let x = [x.x, x.y, x.z];
    if batch.single {
        ModelError::new_err(format!("at x = {x:?} rad: {e}"))
    } else {
        ModelError::new_err(format!("row {row} (x = {x:?} rad): {e}"))
    }
}

fn put<'py>(d: &Bound<'py, PyDict>, name: &str, c: Column, single: bool) -> PyResult<()> {
    d.set_item(name, c.into_array(d.py(), single)?)
}

#[pymethods]
impl Model {
    #[new]
    #[pyo3(signature = (model_file=None, implementation="generated"))]
    fn new(model_file: Option<PathBuf>, implementation: &str) -> PyResult<Self> {
        let params = load_params(model_file.as_ref())?;
        match implementation {
            "numeric" => Ok(Self::of(params, true)),
            "generated" if model_file.is_none() => Ok(Self {
                inner: Box::new(shipped::ankle_3rcc::model()),
                params,
                implementation: "generated",
            }),
            "generated" => Ok(Self::of(params, false)),
            other => Err(PyValueError::new_err(format!(
                "`implementation` must be \"generated\" or \"numeric\", not {other:?}"
            ))),
        }
    }

    /// The robot's name (from its model file).
    #[getter]
    fn name(&self) -> &str {
        &self.params.name
    }

    /// `"generated"` or `"numeric"`.
    #[getter]
    fn implementation(&self) -> &'static str {
        self.implementation
    }

    /// Gravitational acceleration in the world frame [m/s²], shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        crate::arrays::array(py, &self.params.gravity)
    }

    /// Inverse kinematics at poses `x` [rad], shape (3,) or (N, 3).
    fn ik<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let xs = states(x, "x")?;
        let n = xs.rows.len();
        let (mut theta, mut beta) = (Column::vectors(n), Column::vectors(n));
        let [mut j_sigma, mut j_p, mut j_a, mut e] = [(); 4].map(|_| Column::matrices(n));
        for (i, x) in xs.rows.iter().enumerate() {
            let k = self.inner.kinematics(x).map_err(|e| at_row(e, i, &xs, x))?;
            theta.push_vector(&k.theta);
            beta.push_vector(&k.beta);
            j_sigma.push_matrix(&k.j_sigma);
            j_p.push_matrix(&k.j_p);
            j_a.push_matrix(&k.j_a);
            e.push_matrix(&k.e);
        }
        let d = PyDict::new(py);
        let s = xs.single;
        put(&d, "theta", theta, s)?;
        put(&d, "beta", beta, s)?;
        put(&d, "j_sigma", j_sigma, s)?;
        put(&d, "j_p", j_p, s)?;
        put(&d, "j_a", j_a, s)?;
        put(&d, "e", e, s)?;
        Ok(d)
    }

    /// Forward kinematics: the poses `x` [rad] at which the actuated joints stand at
    /// `theta` [rad], shape (3,) or (N, 3), by Newton's method (of the numeric reference,
    /// whatever the implementation) from `guess` [rad] (default: home).
    #[pyo3(signature = (theta, guess=None))]
    fn fk<'py>(
        &self,
        py: Python<'py>,
        theta: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        guess: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let thetas = states(theta, "theta")?;
        let guesses = match guess {
            Some(g) => {
                let g = states(g, "guess")?;
                same_shape(&thetas, &g, ("theta", "guess"))?;
                g.rows
            }
            None => vec![Vec3::zeros(); thetas.rows.len()],
        };
        let reference = NumericModel::new(self.params.clone());
        let mut x = Column::vectors(thetas.rows.len());
        for (i, (theta, guess)) in thetas.rows.iter().zip(&guesses).enumerate() {
            let pose = reference.forward_kinematics(theta, guess).map_err(|e| {
                let t = [theta.x, theta.y, theta.z];
                let at = if thetas.single {
                    String::new()
                } else {
                    format!("row {i} ")
                };
                ModelError::new_err(format!("{at}(theta = {t:?} rad): {e}"))
            })?;
            x.push_vector(&pose);
        }
        x.into_array(py, thetas.single)
    }

    /// The per-tick terms at states `x` [rad], `xdot` [rad/s].
    fn terms<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (xs, vs) = (states(x, "x")?, states(xdot, "xdot")?);
        same_shape(&xs, &vs, ("x", "xdot"))?;
        let n = xs.rows.len();
        let [mut c_xdot, mut g, mut hdot_xdot] = [(); 3].map(|_| Column::vectors(n));
        let [mut h, mut j_sigma, mut j_a] = [(); 3].map(|_| Column::matrices(n));
        for (i, (x, xdot)) in xs.rows.iter().zip(&vs.rows).enumerate() {
            let t = self
                .inner
                .terms(x, xdot)
                .map_err(|e| at_row(e, i, &xs, x))?;
            h.push_matrix(&t.h);
            c_xdot.push_vector(&t.c_xdot);
            g.push_vector(&t.g);
            hdot_xdot.push_vector(&t.hdot_xdot);
            j_sigma.push_matrix(&t.j_sigma);
            j_a.push_matrix(&t.j_a);
        }
        let d = PyDict::new(py);
        let s = xs.single;
        put(&d, "h", h, s)?;
        put(&d, "c_xdot", c_xdot, s)?;
        put(&d, "g", g, s)?;
        put(&d, "hdot_xdot", hdot_xdot, s)?;
        put(&d, "j_sigma", j_sigma, s)?;
        put(&d, "j_a", j_a, s)?;
        Ok(d)
    }

    /// The dynamics matrices at `x` [rad], `xdot` [rad/s]; with `xddot` [rad/s²] also the
    /// inverse dynamics `tau = H xddot + C xdot + G` [N·m].
    #[pyo3(signature = (x, xdot, xddot=None))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xddot: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let (xs, vs) = (states(x, "x")?, states(xdot, "xdot")?);
        same_shape(&xs, &vs, ("x", "xdot"))?;
        let accelerations = match xddot {
            Some(a) => {
                let a = states(a, "xddot")?;
                same_shape(&xs, &a, ("x", "xddot"))?;
                Some(a)
            }
            None => None,
        };
        let n = xs.rows.len();
        let [mut h, mut c, mut hdot] = [(); 3].map(|_| Column::matrices(n));
        let [mut g, mut c_xdot, mut hdot_xdot, mut tau] = [(); 4].map(|_| Column::vectors(n));
        for (i, (x, xdot)) in xs.rows.iter().zip(&vs.rows).enumerate() {
            let d = self
                .inner
                .dynamics(x, xdot)
                .map_err(|e| at_row(e, i, &xs, x))?;
            let cx = d.c * xdot;
            h.push_matrix(&d.h);
            c.push_matrix(&d.c);
            g.push_vector(&d.g);
            hdot.push_matrix(&d.hdot);
            c_xdot.push_vector(&cx);
            hdot_xdot.push_vector(&(d.hdot * xdot));
            if let Some(a) = accelerations.as_ref().and_then(|a| a.rows.get(i)) {
                let t = d.h * a + cx + d.g;
                if t.iter().any(|v| !v.is_finite()) {
                    return Err(at_row(
                        rsp_runtime::ModelError::NonFiniteOutput { output: "tau" },
                        i,
                        &xs,
                        x,
                    ));
                }
                tau.push_vector(&t);
            }
        }
        let out = PyDict::new(py);
        let s = xs.single;
        put(&out, "h", h, s)?;
        put(&out, "c", c, s)?;
        put(&out, "g", g, s)?;
        put(&out, "hdot", hdot, s)?;
        put(&out, "c_xdot", c_xdot, s)?;
        put(&out, "hdot_xdot", hdot_xdot, s)?;
        if accelerations.is_some() {
            put(&out, "tau", tau, s)?;
        }
        Ok(out)
    }

    /// Forward dynamics `xddot = H⁻¹ (tau − C xdot − G)` [rad/s²] at `x` [rad],
    /// `xdot` [rad/s] under actuator torques `tau` [N·m]; the shape of `x`.
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        tau: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (xs, vs, ts) = (states(x, "x")?, states(xdot, "xdot")?, states(tau, "tau")?);
        same_shape(&xs, &vs, ("x", "xdot"))?;
        same_shape(&xs, &ts, ("x", "tau"))?;
        let mut xddot = Column::vectors(xs.rows.len());
        let no_moment = Vec3::zeros();
        for (i, ((x, xdot), tau)) in xs.rows.iter().zip(&vs.rows).zip(&ts.rows).enumerate() {
            let a = self
                .inner
                .forward_dynamics(x, xdot, tau, &no_moment)
                .map_err(|e| at_row(e, i, &xs, x))?;
            xddot.push_vector(&a.xddot);
        }
        xddot.into_array(py, xs.single)
    }

    /// The terms at one state as a `Terms` object (for `Controller.step` and the
    /// observer); fills `out` in place when given, allocating nothing.
    #[pyo3(signature = (x, xdot, out=None))]
    fn evaluate_terms(
        &self,
        py: Python<'_>,
        x: &Bound<'_, PyAny>,
        xdot: &Bound<'_, PyAny>,
        out: Option<Py<control::Terms>>,
    ) -> PyResult<Py<control::Terms>> {
        let (x, xdot) = (
            crate::arrays::vec3(x, "x")?,
            crate::arrays::vec3(xdot, "xdot")?,
        );
        let t = self
            .inner
            .terms(&x, &xdot)
            .map_err(|e| ModelError::new_err(format!("at x = {:?} rad: {e}", [x.x, x.y, x.z])))?;
        match out {
            Some(out) => {
                out.borrow_mut(py).inner = t;
                Ok(out)
            }
            None => Py::new(py, control::Terms { inner: t }),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(name={:?}, implementation={:?})",
            self.params.name, self.implementation
        )
    }
}
