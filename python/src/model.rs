//! `Model`: the robot's kinematics and dynamics, vectorised over states.

use std::path::PathBuf;

use numpy::{AllowTypeChange, PyArray1, PyArrayLikeDyn, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rsp_model::shipped::{ankle_3rcc as baked, ankle_3rcc_parametric as parametric};
use rsp_model::{ModelParams, NumericModel, model_file, shipped};
use rsp_runtime::batch::{Kernel, Width};
use rsp_runtime::bounds::{self, ACCELERATION, POSE, RATE, TORQUE};
use rsp_runtime::{Dynamics, Kinematics, Mat3, ModelError as Refused, Terms, Vec3};

use crate::arrays::{Column, States, same_shape, states};
use crate::batch::{self, Columns, OnError, Port, Refusal};
use crate::control;
use crate::errors::{ModelError, file_error};

/// What evaluates a [`Model`] one state at a time (the controllers' and the observer's).
pub type Boxed = Box<dyn rsp_runtime::Model + Send + Sync>;

/// The fewest states whose evaluation releases the GIL.
const DETACH_FROM: usize = 16;

/// The generated graph whose batch kernels evaluate a [`Model`] over many states.
enum Graph {
    /// The built-in robot's, its parameters baked in.
    Baked,
    /// The parametric graph at this parameter vector.
    Parametric(Vec<f64>),
}

/// The robot's model: `implementation` `"generated"` (the closed-form code, baked for the
/// built-in robot, parametric for any other model file; many states at once on its batch
/// kernels) or `"numeric"` (the nalgebra reference, state by state).
#[pyclass(module = "rspm", frozen)]
pub struct Model {
    pub inner: Boxed,
    pub params: ModelParams,
    /// `None` for the numeric reference.
    graph: Option<Graph>,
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
                graph: None,
            }
        } else {
            Self {
                inner: Box::new(shipped::parametric(&params)),
                graph: Some(Graph::Parametric(params.to_vector().to_vec())),
                params,
            }
        }
    }

    /// The batch kernel `B` (baked) or `P` (parametric) of this model's graph at the `len`
    /// states of `ports`, without the GIL; `accept` as [`batch::evaluate`]'s. `None` for
    /// the numeric reference.
    fn batch<B, P, const IB: usize, const IP: usize, const O: usize>(
        &self,
        py: Python<'_>,
        ports: &[Port<'_>],
        len: usize,
        on_error: OnError,
        accept: impl FnMut(usize, &Columns) -> Result<(), Refused> + Send,
    ) -> Option<Result<(Columns, Vec<usize>), Refusal>>
    where
        B: Kernel<IB, O>,
        P: Kernel<IP, O>,
    {
        let graph = self.graph.as_ref()?;
        let limits = self.params.limits;
        let evaluate = || match graph {
            Graph::Baked => batch::evaluate::<B, IB, O>(&limits, ports, &[], len, on_error, accept),
            Graph::Parametric(p) => {
                batch::evaluate::<P, IP, O>(&limits, ports, p, len, on_error, accept)
            }
        };
        // Releasing and taking back the GIL costs more than a few states' evaluation.
        Some(if len < DETACH_FROM {
            evaluate()
        } else {
            py.detach(evaluate)
        })
    }
}

/// The numeric reference state by state, as the batch path checks and answers: each row's
/// inputs within their bounds, then `eval`. A refused row raises, or is `None`, as
/// `on_error` says.
fn row_by_row<T>(
    ports: &[Port<'_>],
    len: usize,
    on_error: OnError,
    mut eval: impl FnMut(usize) -> Result<T, Refused>,
) -> Result<Vec<Option<T>>, Refusal> {
    let Some(x) = ports.first() else {
        return Err(Refusal::Ports("no `x`".to_owned()));
    };
    (0..len)
        .map(|row| {
            let answer = ports
                .iter()
                .try_for_each(|p| p.check_bound(row))
                .and_then(|()| eval(row));
            match (answer, on_error) {
                (Ok(value), _) => Ok(Some(value)),
                (Err(_), OnError::Nan) => Ok(None),
                (Err(error), OnError::Raise) => Err(Refusal::row(row, x, error)),
            }
        })
        .collect()
}

/// Row `row` of `states` (NaN past the end).
fn at(states: &States, row: usize) -> Vec3 {
    Vec3::from(states.points.get(row).copied().unwrap_or([f64::NAN; 3]))
}

/// One output of the numeric path: its name and where a row's value holds it.
enum Field<T> {
    Vector(&'static str, fn(&T) -> &Vec3),
    Matrix(&'static str, fn(&T) -> &Mat3),
}

/// The numeric path's `rows` (`None` for a refused row: NaN throughout) as the arrays of
/// `fields`, in `dict` and in their order.
fn put_rows<T>(
    dict: &Bound<'_, PyDict>,
    rows: &[Option<T>],
    fields: &[Field<T>],
    single: bool,
) -> PyResult<()> {
    let (nan, nan3) = (Vec3::repeat(f64::NAN), Mat3::repeat(f64::NAN));
    for field in fields {
        let (name, column) = match field {
            Field::Vector(name, get) => {
                let mut column = Column::vectors(rows.len());
                for r in rows {
                    column.push_vector(r.as_ref().map_or(&nan, |r| get(r)));
                }
                (name, column)
            }
            Field::Matrix(name, get) => {
                let mut column = Column::matrices(rows.len());
                for r in rows {
                    column.push_matrix(r.as_ref().map_or(&nan3, |r| get(r)));
                }
                (name, column)
            }
        };
        dict.set_item(name, column.into_array(dict.py(), single)?)?;
    }
    Ok(())
}

/// `name` of `states` under `bound`, as a batch's port.
fn port<'a>(name: &'static str, bound: &'static bounds::Bound, states: &'a States) -> Port<'a> {
    Port {
        name,
        bound,
        values: &states.points,
    }
}

/// Vectors derived per row (`c_xdot`, `tau`, …) as a numpy array of shape `(N, 3)`, or
/// `(3,)` for a single state; the rows in `refused` NaN.
fn derived<'py>(
    py: Python<'py>,
    mut rows: Vec<[f64; 3]>,
    refused: &[usize],
    single: bool,
) -> PyResult<Bound<'py, PyAny>> {
    for row in refused {
        if let Some(r) = rows.get_mut(*row) {
            *r = [f64::NAN; 3];
        }
    }
    let n = rows.len();
    let array = PyArray1::from_vec(py, rows.into_flattened());
    if single {
        Ok(array.into_any())
    } else {
        Ok(array.reshape([n, 3])?.into_any())
    }
}

/// `m · v` as 3 numbers.
fn times(m: &Mat3, v: &Vec3) -> [f64; 3] {
    (m * v).into()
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
                graph: Some(Graph::Baked),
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
        if self.graph.is_some() {
            "generated"
        } else {
            "numeric"
        }
    }

    /// The lane width the generated model's batches run at on this CPU (`"avx512"`,
    /// `"avx2"`, `"sse2"`); `None` for the numeric reference.
    #[getter]
    fn batch_width(&self) -> Option<&'static str> {
        self.graph.as_ref().map(|_| Width::widest().name())
    }

    /// The model's parameter vector, laid out as `codegen/contract.json`'s `parameters`
    /// (the parametric graph's input `p`; SI units), shape (P,).
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        PyArray1::from_slice(py, &self.params.to_vector()).into_any()
    }

    /// Gravitational acceleration in the world frame [m/s²], shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        crate::arrays::array(py, &self.params.gravity)
    }

    /// Inverse kinematics at poses `x` [rad], shape (3,) or (N, 3). `errors="nan"`
    /// answers NaN for the rows the model refuses instead of raising.
    #[pyo3(signature = (x, *, errors="raise"))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let on_error = OnError::parse(errors)?;
        let xs = states(x, "x")?;
        let (n, s) = (xs.points.len(), xs.single);
        let ports = [port("x", &POSE, &xs)];
        let d = PyDict::new(py);
        let accept = |_, _: &Columns| Ok(());
        let batch = Self::batch::<baked::IkKernel, parametric::IkKernel, _, _, _>;
        if let Some(done) = batch(self, py, &ports, n, on_error, accept) {
            let (columns, _) = done.map_err(|r| r.into_err(s))?;
            columns.into_dict(py, &["theta", "beta", "j_sigma", "j_p", "j_a", "e"], s, &d)?;
            return Ok(d);
        }
        let rows = row_by_row(&ports, n, on_error, |i| self.inner.kinematics(&at(&xs, i)))
            .map_err(|r| r.into_err(s))?;
        let fields: [Field<Kinematics>; 6] = [
            Field::Vector("theta", |k| &k.theta),
            Field::Vector("beta", |k| &k.beta),
            Field::Matrix("j_sigma", |k| &k.j_sigma),
            Field::Matrix("j_p", |k| &k.j_p),
            Field::Matrix("j_a", |k| &k.j_a),
            Field::Matrix("e", |k| &k.e),
        ];
        put_rows(&d, &rows, &fields, s)?;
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
                g
            }
            None => States {
                points: vec![[0.0; 3]; thetas.points.len()],
                single: thetas.single,
            },
        };
        let reference = NumericModel::new(self.params.clone());
        let mut x = Column::vectors(thetas.points.len());
        for i in 0..thetas.points.len() {
            let (theta, guess) = (at(&thetas, i), at(&guesses, i));
            let pose = POSE
                .check("theta", theta.as_slice())
                .and_then(|()| POSE.check("guess", guess.as_slice()))
                .and_then(|()| reference.forward_kinematics(&theta, &guess))
                .map_err(|e| {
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

    /// The per-tick terms at states `x` [rad], `xdot` [rad/s]; `errors` as [`Model::ik`]'s.
    #[pyo3(signature = (x, xdot, *, errors="raise"))]
    fn terms<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let on_error = OnError::parse(errors)?;
        let (xs, vs) = (states(x, "x")?, states(xdot, "xdot")?);
        same_shape(&xs, &vs, ("x", "xdot"))?;
        let (n, s) = (xs.points.len(), xs.single);
        let ports = [port("x", &POSE, &xs), port("xdot", &RATE, &vs)];
        let d = PyDict::new(py);
        let accept = |_, _: &Columns| Ok(());
        let batch = Self::batch::<baked::TermsKernel, parametric::TermsKernel, _, _, _>;
        if let Some(done) = batch(self, py, &ports, n, on_error, accept) {
            let (columns, _) = done.map_err(|r| r.into_err(s))?;
            let names = ["h", "c_xdot", "g", "hdot_xdot", "j_sigma", "j_a"];
            columns.into_dict(py, &names, s, &d)?;
            return Ok(d);
        }
        let rows = row_by_row(&ports, n, on_error, |i| {
            self.inner.terms(&at(&xs, i), &at(&vs, i))
        })
        .map_err(|r| r.into_err(s))?;
        let fields: [Field<Terms>; 6] = [
            Field::Matrix("h", |t| &t.h),
            Field::Vector("c_xdot", |t| &t.c_xdot),
            Field::Vector("g", |t| &t.g),
            Field::Vector("hdot_xdot", |t| &t.hdot_xdot),
            Field::Matrix("j_sigma", |t| &t.j_sigma),
            Field::Matrix("j_a", |t| &t.j_a),
        ];
        put_rows(&d, &rows, &fields, s)?;
        Ok(d)
    }

    /// The dynamics matrices at `x` [rad], `xdot` [rad/s]; with `xddot` [rad/s²] also the
    /// inverse dynamics `tau = H xddot + C xdot + G` [N·m]; `errors` as [`Model::ik`]'s.
    #[pyo3(signature = (x, xdot, xddot=None, *, errors="raise"))]
    fn dynamics<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xddot: Option<PyArrayLikeDyn<'py, f64, AllowTypeChange>>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let on_error = OnError::parse(errors)?;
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
        let (n, s) = (xs.points.len(), xs.single);
        let mut ports = vec![port("x", &POSE, &xs), port("xdot", &RATE, &vs)];
        ports.extend(
            accelerations
                .as_ref()
                .map(|a| port("xddot", &ACCELERATION, a)),
        );
        // What the call derives from each row: `C xdot`, `Hdot xdot`, and `tau`.
        let mut c_xdot = vec![[f64::NAN; 3]; n];
        let mut hdot_xdot = vec![[f64::NAN; 3]; n];
        let mut tau = vec![[f64::NAN; 3]; if accelerations.is_some() { n } else { 0 }];
        let mut derive = |i: usize, (h, c, g, hdot): (Mat3, Mat3, Vec3, Mat3)| {
            let v = at(&vs, i);
            let cx = c * v;
            if let (Some(t), Some(a)) = (tau.get_mut(i), accelerations.as_ref()) {
                let t_i = h * at(a, i) + cx + g;
                if t_i.iter().any(|v| !v.is_finite()) {
                    return Err(Refused::NonFiniteOutput { output: "tau" });
                }
                *t = t_i.into();
            }
            if let (Some(c_row), Some(hd_row)) = (c_xdot.get_mut(i), hdot_xdot.get_mut(i)) {
                *c_row = cx.into();
                *hd_row = times(&hdot, &v);
            }
            Ok(())
        };
        let d = PyDict::new(py);
        let batch = Self::batch::<baked::DynamicsKernel, parametric::DynamicsKernel, _, _, _>;
        let refused = if let Some(done) =
            batch(self, py, &ports, n, on_error, |i, columns: &Columns| {
                let m = |name| columns.port(name).map(|p| columns.matrix(p, i));
                let v = |name| columns.port(name).map(|p| columns.vector(p, i));
                match (m("h"), m("c"), v("g"), m("hdot")) {
                    (Ok(h), Ok(c), Ok(g), Ok(hdot)) => derive(i, (h, c, g, hdot)),
                    _ => Err(Refused::NonFiniteOutput { output: "h" }),
                }
            }) {
            let (columns, refused) = done.map_err(|r| r.into_err(s))?;
            columns.into_dict(py, &["h", "c", "g", "hdot"], s, &d)?;
            refused
        } else {
            let rows = row_by_row(&ports, n, on_error, |i| {
                let dynamics = self.inner.dynamics(&at(&xs, i), &at(&vs, i))?;
                derive(i, (dynamics.h, dynamics.c, dynamics.g, dynamics.hdot))?;
                Ok(dynamics)
            })
            .map_err(|r| r.into_err(s))?;
            let fields: [Field<Dynamics>; 4] = [
                Field::Matrix("h", |d| &d.h),
                Field::Matrix("c", |d| &d.c),
                Field::Vector("g", |d| &d.g),
                Field::Matrix("hdot", |d| &d.hdot),
            ];
            put_rows(&d, &rows, &fields, s)?;
            let refused = rows.iter().enumerate().filter(|(_, r)| r.is_none());
            refused.map(|(i, _)| i).collect()
        };
        d.set_item("c_xdot", derived(py, c_xdot, &refused, s)?)?;
        d.set_item("hdot_xdot", derived(py, hdot_xdot, &refused, s)?)?;
        if accelerations.is_some() {
            d.set_item("tau", derived(py, tau, &refused, s)?)?;
        }
        Ok(d)
    }

    /// Forward dynamics `xddot = H⁻¹ (tau − F(thetadot) − C xdot − G)` [rad/s²] (`F` the
    /// model file's joint friction) at `x` [rad],
    /// `xdot` [rad/s] under actuator torques `tau` [N·m]; the shape of `x`; `errors` as
    /// [`Model::ik`]'s.
    #[pyo3(signature = (x, xdot, tau, *, errors="raise"))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        x: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        xdot: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        tau: PyArrayLikeDyn<'py, f64, AllowTypeChange>,
        errors: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let on_error = OnError::parse(errors)?;
        let (xs, vs, ts) = (states(x, "x")?, states(xdot, "xdot")?, states(tau, "tau")?);
        same_shape(&xs, &vs, ("x", "xdot"))?;
        same_shape(&xs, &ts, ("x", "tau"))?;
        let (n, s) = (xs.points.len(), xs.single);
        let no_moment = States {
            points: vec![[0.0; 3]; n],
            single: s,
        };
        let ports = [
            port("x", &POSE, &xs),
            port("xdot", &RATE, &vs),
            port("tau", &TORQUE, &ts),
            port("moment", &TORQUE, &no_moment),
        ];
        let accept = |_, _: &Columns| Ok(());
        let batch =
            Self::batch::<baked::ForwardDynamicsKernel, parametric::ForwardDynamicsKernel, _, _, _>;
        if let Some(done) = batch(self, py, &ports, n, on_error, accept) {
            let (columns, _) = done.map_err(|r| r.into_err(s))?;
            return columns.into_array(py, "xddot", s);
        }
        let rows = row_by_row(&ports, n, on_error, |i| {
            let (x, xdot, tau) = (at(&xs, i), at(&vs, i), at(&ts, i));
            self.inner.forward_dynamics(&x, &xdot, &tau, &Vec3::zeros())
        })
        .map_err(|r| r.into_err(s))?;
        let mut xddot = Column::vectors(n);
        let nan = Vec3::repeat(f64::NAN);
        for a in &rows {
            xddot.push_vector(a.as_ref().map_or(&nan, |a| &a.xddot));
        }
        xddot.into_array(py, s)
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
            self.params.name,
            self.implementation()
        )
    }
}
