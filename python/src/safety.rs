//! The safety supervisor (docs/safety.md) and the simulator's fault injection, for loops
//! written in Python: a `Supervisor` between a controller and the plant, each tick one
//! allocation-free step of `rsp_runtime::safety::Supervisor`; a scenario's `Faults`, the
//! same transforms of the measurement, the torques and the reference that rspm's own runs
//! apply.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rsp_experiment::scenario::{SAFETY_RATE_HZ, profile};

use rsp_runtime::safety::{self, Settings};

use crate::arrays::{array, measurement, reference, vec3};
use crate::control::Controller;
use crate::errors::FileError;
use crate::model::Model;

/// The safety supervisor enforcing a patient profile (docs/safety.md):
/// `Supervisor(profile_file, period, workspace=None)`, the profile validated for the
/// workspace box `workspace` (half-widths [rad], default the built-in robot's
/// 30°, 40°, 20°), with the default settings at control period `period` [s] (500 Hz to
/// 10 kHz); or `Scenario.supervisor()`, as a scenario's runs build it.
#[pyclass(module = "rspm")]
pub struct Supervisor {
    pub inner: safety::Supervisor,
}

/// The supervisor's answer at one tick: `tau` [N·m] to send, shape (3,); `state`
/// (`running`, `limiting`, `stopping`, `holding`, `compliant`); `fault` (`jump`,
/// `late_tick`, … or `None`) and `message`, what it found in words.
#[pyclass(module = "rspm", frozen)]
pub struct Decision {
    inner: safety::Decision,
}

#[pymethods]
impl Decision {
    /// The torques to send to the motors [N·m], shape (3,).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.tau)
    }
    /// The state after the tick.
    #[getter]
    fn state(&self) -> &'static str {
        self.inner.state.name()
    }
    /// The fault detected at the tick, by name, or `None`.
    #[getter]
    fn fault(&self) -> Option<&'static str> {
        self.inner.fault.as_ref().map(safety::Fault::name)
    }
    /// The fault in words, with its numbers [SI units], or `None`.
    #[getter]
    fn message(&self) -> Option<String> {
        self.inner.fault.as_ref().map(ToString::to_string)
    }
    fn __repr__(&self) -> String {
        let tau = self.inner.tau;
        let fault = self.fault().map_or("None".into(), |f| format!("'{f}'"));
        format!(
            "Decision(state='{}', fault={fault}, tau=[{}, {}, {}])",
            self.state(),
            tau.x,
            tau.y,
            tau.z
        )
    }
}

#[pymethods]
impl Supervisor {
    #[new]
    #[pyo3(signature = (profile_file, period, workspace=None))]
    fn new(
        profile_file: PathBuf,
        period: f64,
        workspace: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let rate = 1.0 / period;
        if !(period.is_finite() && SAFETY_RATE_HZ.contains(&rate)) {
            return Err(PyValueError::new_err(format!(
                "`period` must give a control rate of {} to {} Hz, the rates the supervisor's \
                 settings hold for, not {period} s",
                SAFETY_RATE_HZ.start(),
                SAFETY_RATE_HZ.end()
            )));
        }
        let workspace = match workspace {
            Some(w) => vec3(w, "workspace")?,
            None => rsp_model::workspace_box::half_widths(),
        };
        let name = profile_file.display().to_string();
        let profile = profile::load(&profile_file, &name, &workspace)
            .map_err(|p| FileError::new_err(p.reason))?;
        Ok(Self {
            inner: safety::Supervisor::new(profile, Settings::at_period(period)),
        })
    }

    /// One tick of `controller` behind the supervisor: its model evaluated at the
    /// measurement at time `t` [s] (`x` [rad], `xdot` [rad/s]; non-finite values are the
    /// supervisor's to find, not an error), the controller stepped toward the reference
    /// (`x_d` [rad], `xdot_d` [rad/s], `xddot_d` [rad/s²]) while the state passes its
    /// torques on; a `Decision`. A pose the model refuses is a fault, not an exception.
    #[pyo3(signature = (controller, t, x, xdot, x_d, xdot_d, xddot_d))]
    #[allow(clippy::too_many_arguments)]
    fn tick(
        &mut self,
        controller: &mut Controller,
        t: f64,
        x: &Bound<'_, PyAny>,
        xdot: &Bound<'_, PyAny>,
        x_d: &Bound<'_, PyAny>,
        xdot_d: &Bound<'_, PyAny>,
        xddot_d: &Bound<'_, PyAny>,
    ) -> PyResult<Decision> {
        let measured = measurement(t, x, xdot)?;
        let reference = reference(x_d, xdot_d, xddot_d)?;
        let model = controller.model.get();
        let inner = self
            .inner
            .tick(&*model.inner, &mut *controller.inner, &measured, &reference);
        Ok(Decision { inner })
    }

    /// One tick for a controller of your own: `tau` [N·m] its torques (non-finite if it
    /// failed), `model` the model it controls with (a `Model`), evaluated here at the
    /// measurement (`t` [s], `x` [rad], `xdot` [rad/s]); a `Decision`.
    fn step(
        &mut self,
        model: PyRef<'_, Model>,
        t: f64,
        x: &Bound<'_, PyAny>,
        xdot: &Bound<'_, PyAny>,
        tau: &Bound<'_, PyAny>,
    ) -> PyResult<Decision> {
        let measured = measurement(t, x, xdot)?;
        let command = vec3(tau, "tau")?;
        let terms = model.inner.terms(&measured.x, &measured.xdot);
        let inner = self
            .inner
            .step(&measured, terms.as_ref().map_err(|e| *e), Ok(command));
        Ok(Decision { inner })
    }

    /// Resumes running after a stop (an operator's explicit reset) at the measurement
    /// (`t` [s], `x` [rad], `xdot` [rad/s]), which must be valid, inside the hard range and
    /// at rest; reset the controller too. Raises `ValueError` saying why it refuses, the
    /// state unchanged.
    fn reset(&mut self, t: f64, x: &Bound<'_, PyAny>, xdot: &Bound<'_, PyAny>) -> PyResult<()> {
        let measured = measurement(t, x, xdot)?;
        self.inner
            .reset(&measured)
            .map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The state after the last tick.
    #[getter]
    fn state(&self) -> &'static str {
        self.inner.state().name()
    }

    /// The first fault since the last reset: `(t [s], name, message)`, or `None`.
    #[getter]
    fn cause(&self) -> Option<(f64, &'static str, String)> {
        self.inner
            .cause()
            .map(|(t, fault)| (t, fault.name(), fault.to_string()))
    }

    /// The supervisor's own interaction estimate [N·m] per actuator, shape (3,), or `None`
    /// before its first.
    #[getter]
    fn interaction<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.inner.interaction().map(|v| array(py, &v))
    }

    /// The profile it enforces, in radians and SI units: `soft_lower`, `soft_upper`,
    /// `hard_lower`, `hard_upper` [rad], `max_speed` [rad/s], `max_acceleration`
    /// [rad/s²], `max_torque` [N·m], `max_torque_rate` [N·m/s], `max_interaction` [N·m]
    /// (each shape (3,)), `spasm_magnitude` [N·m] and `spasm_rate` [N·m/s].
    #[getter]
    fn profile<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.profile();
        let d = PyDict::new(py);
        for (name, v) in [
            ("soft_lower", &p.soft.lower),
            ("soft_upper", &p.soft.upper),
            ("hard_lower", &p.hard.lower),
            ("hard_upper", &p.hard.upper),
            ("max_speed", &p.max_speed),
            ("max_acceleration", &p.max_acceleration),
            ("max_torque", &p.max_torque),
            ("max_torque_rate", &p.max_torque_rate),
            ("max_interaction", &p.max_interaction),
        ] {
            d.set_item(name, array(py, v))?;
        }
        d.set_item("spasm_magnitude", p.spasm.magnitude)?;
        d.set_item("spasm_rate", p.spasm.rate)?;
        Ok(d)
    }

    fn __repr__(&self) -> String {
        format!("Supervisor(state='{}')", self.state())
    }
}

/// A scenario's faults (`Scenario.faults()`, its `[[faults]]`), applied as rspm's own runs
/// apply them: call each method once per control tick, in order (a freeze and a stuck
/// actuator hold what they saw first).
#[pyclass(module = "rspm")]
pub struct Faults {
    pub inner: rsp_sim::faults::Faults,
}

#[pymethods]
impl Faults {
    /// Whether the control loop misses the tick at `t` [s] (a `late` fault): the torques
    /// of the last tick are then held, and neither the controller nor the supervisor runs.
    fn late(&self, t: f64) -> bool {
        self.inner.late(t)
    }

    /// What the faulty sensor reports at `t` [s] of the measurement `x` [rad], `xdot`
    /// [rad/s]: `(x, xdot)`.
    fn sense<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        xdot: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let seen = self.inner.sense(measurement(t, x, xdot)?);
        Ok((array(py, &seen.x), array(py, &seen.xdot)))
    }

    /// The torques [N·m] the faulty actuators give at `t` [s] when sent `tau`.
    fn actuate<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        Ok(array(py, &self.inner.actuate(t, vec3(tau, "tau")?)))
    }

    /// The reference at `t` [s] moved by the reference faults: `(x_d, xdot_d, xddot_d)`.
    fn refer<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x_d: &Bound<'py, PyAny>,
        xdot_d: &Bound<'py, PyAny>,
        xddot_d: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let r = self.inner.refer(t, reference(x_d, xdot_d, xddot_d)?);
        Ok((array(py, &r.x), array(py, &r.xdot), array(py, &r.xddot)))
    }

    /// The spasms' sagittal resistance at `t` [s] [N·m], beside the ankle's.
    fn resistance(&self, t: f64) -> f64 {
        self.inner.resistance(t)
    }
}
