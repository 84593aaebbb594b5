//! The controllers and the momentum observer as objects with `step`, for loops written in
//! Python: each step converts its inputs, runs the runtime's allocation-free step and
//! returns the torques.

use pyo3::prelude::*;
use pyo3::types::PyDict;
use rsp_runtime::Vec3;

use crate::arrays::{array, matrix, measurement, reference, vec3};
use crate::errors::ModelError;
use crate::model::Model;

/// What a controller and the observer need at one tick (`Model.evaluate_terms`): `h`
/// [N·m·s²/rad], `c_xdot` [N·m], `g` [N·m], `hdot_xdot` [N·m/s], `j_sigma`, `j_a`.
#[pyclass(module = "rspm")]
pub struct Terms {
    pub inner: rsp_runtime::Terms,
}

#[pymethods]
impl Terms {
    /// `H(x)`, shape (3, 3).
    #[getter]
    fn h<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.inner.h)
    }
    /// `C(x, xdot)·xdot`, shape (3,).
    #[getter]
    fn c_xdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.c_xdot)
    }
    /// `G(x)`, shape (3,).
    #[getter]
    fn g<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.g)
    }
    /// `Hdot(x, xdot)·xdot`, shape (3,).
    #[getter]
    fn hdot_xdot<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.hdot_xdot)
    }
    /// `J_sigma(x)`, shape (3, 3).
    #[getter]
    fn j_sigma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.inner.j_sigma)
    }
    /// `J_a(x)`, shape (3, 3).
    #[getter]
    fn j_a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.inner.j_a)
    }
}

/// A controller of a scenario (`Scenario.controller(name)`), on the scenario's
/// controller model with the scenario's gains.
#[pyclass(module = "rspm")]
pub struct Controller {
    pub inner: Box<dyn rsp_runtime::control::Controller + Send + Sync>,
    /// The controller's model, evaluated at each measurement unless terms are given.
    pub model: Py<Model>,
    /// The terms of the latest step.
    pub terms: rsp_runtime::Terms,
}

#[pymethods]
impl Controller {
    /// The controller's name (`stbc`, `ctc`, `smc`, `smc-tde`, …).
    #[getter]
    fn name(&self) -> &'static str {
        self.inner.name()
    }

    /// The controller's model.
    #[getter]
    fn model(&self, py: Python<'_>) -> Py<Model> {
        self.model.clone_ref(py)
    }

    /// Forgets all internal state (adaptation, delayed samples).
    fn reset(&mut self) {
        self.inner.reset();
    }

    /// One tick: the torques [N·m], shape (3,), to hold until the next tick, from the
    /// measurement at time `t` [s] (`x` [rad], `xdot` [rad/s]) and the reference
    /// (`x_d` [rad], `xdot_d` [rad/s], `xddot_d` [rad/s²]). The controller's model is
    /// evaluated at the measurement, unless `terms` (a `Terms`) is given.
    #[pyo3(signature = (t, x, xdot, x_d, xdot_d, xddot_d, terms=None))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        xdot: &Bound<'py, PyAny>,
        x_d: &Bound<'py, PyAny>,
        xdot_d: &Bound<'py, PyAny>,
        xddot_d: &Bound<'py, PyAny>,
        terms: Option<PyRef<'py, Terms>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let measured = measurement(t, x, xdot)?;
        let reference = reference(x_d, xdot_d, xddot_d)?;
        let fail = |e: rsp_runtime::ModelError| {
            ModelError::new_err(format!("{} at t = {t} s: {e}", self.inner.name()))
        };
        match terms {
            Some(given) => self.terms = given.inner,
            None => {
                self.terms = self
                    .model
                    .get()
                    .inner
                    .terms(&measured.x, &measured.xdot)
                    .map_err(fail)?;
            }
        }
        let tau = self
            .inner
            .step(&measured, &reference, &self.terms)
            .map_err(|e| ModelError::new_err(format!("{} at t = {t} s: {e}", self.inner.name())))?;
        Ok(array(py, &tau))
    }

    /// The estimate of the external joint torques at the last step, for the compensating
    /// controllers: `{"predicted", "observed", "total"}` [N·m]; `None` for the others.
    fn external_torque_estimate<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        match self.inner.external_torque_estimate() {
            None => Ok(None),
            Some(e) => {
                let d = PyDict::new(py);
                d.set_item("predicted", array(py, &e.predicted))?;
                d.set_item("observed", array(py, &e.observed))?;
                d.set_item("total", array(py, &e.total()))?;
                Ok(Some(d))
            }
        }
    }

    fn __repr__(&self) -> String {
        format!("Controller({:?})", self.inner.name())
    }
}

/// The momentum observer of Eq. (60): `MomentumObserver(gain, period)`, `gain` [1/s] a
/// number or 3 numbers (`K = diag(gain)`), `period` the control tick [s].
#[pyclass(module = "rspm")]
pub struct MomentumObserver {
    inner: rsp_runtime::resistance::MomentumObserver,
}

#[pymethods]
impl MomentumObserver {
    #[new]
    fn new(gain: &Bound<'_, PyAny>, period: f64) -> PyResult<Self> {
        let gain = match gain.extract::<f64>() {
            Ok(k) => Vec3::repeat(k),
            Err(_) => vec3(gain, "gain")?,
        };
        if !(period.is_finite() && period > 0.0)
            || gain.iter().any(|k| !(k.is_finite() && *k > 0.0))
        {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "`gain` must be positive [1/s] and `period` a positive number of seconds, not {:?} and {period}",
                [gain.x, gain.y, gain.z]
            )));
        }
        Ok(Self {
            inner: rsp_runtime::resistance::MomentumObserver::new(gain, period),
        })
    }

    /// The estimate `r(k)` [N·m], shape (3,), of the torques the model does not explain,
    /// from the model's `terms` at the measurement and the measured rate `xdot` [rad/s].
    fn estimate<'py>(
        &mut self,
        py: Python<'py>,
        terms: PyRef<'py, Terms>,
        xdot: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let r = self.inner.estimate(&terms.inner, &vec3(xdot, "xdot")?);
        Ok(array(py, &r))
    }

    /// Closes the tick: `tau_known` [N·m] is what acts on the plant besides the unknown
    /// torque (the actuators' torques, and any modelled external torque).
    fn advance(&mut self, terms: PyRef<'_, Terms>, tau_known: &Bound<'_, PyAny>) -> PyResult<()> {
        self.inner
            .advance(&terms.inner, &vec3(tau_known, "tau_known")?);
        Ok(())
    }

    /// The latest estimate [N·m], shape (3,).
    #[getter]
    fn last<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.last())
    }

    /// Forgets everything.
    fn reset(&mut self) {
        self.inner.reset();
    }
}
