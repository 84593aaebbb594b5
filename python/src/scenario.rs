//! Scenario files from Python: their runs on rspm's own simulator (`simulate`), and what a
//! loop written in Python needs to run one on another plant (`Scenario`, `Sensor`).

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use rsp_experiment::results::SupervisorColumns;
use rsp_experiment::run::{self, Job, RunResult};
use rsp_experiment::scenario::{self, ControllerKind};
use rsp_runtime::Vec3;
use rsp_sim::{MeasurementModel, Sample};

use crate::arrays::{Column, array, vec3};
use crate::control::Controller;
use crate::errors::file_error;
use crate::files::{SolverArgs, mjcf_text};
use crate::model::Model;
use crate::safety::{Faults, Supervisor};

/// A controller's kind from its name.
fn kind(name: &str) -> PyResult<ControllerKind> {
    ControllerKind::EVERY
        .into_iter()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "no controller {name:?}: one of {:?}",
                ControllerKind::EVERY.map(|k| k.name())
            ))
        })
}

/// A validated scenario file (docs/scenario-file.md): `Scenario(path)`.
#[pyclass(module = "rspm", frozen)]
pub struct Scenario {
    inner: scenario::Scenario,
}

#[pymethods]
impl Scenario {
    #[new]
    fn new(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: scenario::load(&path).map_err(|e| file_error(&e))?,
        })
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.inner.name
    }

    /// Control period [s].
    #[getter]
    fn period(&self) -> f64 {
        self.inner.settings.period
    }

    /// Run length [s].
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.settings.duration
    }

    /// Control ticks in a run.
    #[getter]
    fn ticks(&self) -> usize {
        self.inner.ticks()
    }

    /// RK4 steps of rspm's plant per control period.
    #[getter]
    fn substeps(&self) -> usize {
        self.inner.settings.substeps
    }

    /// The controllers the file lists.
    #[getter]
    fn controllers(&self) -> Vec<&'static str> {
        self.inner.controllers.iter().map(|k| k.name()).collect()
    }

    /// `"pose-and-rate"` or `"pose-only"`: what the controller measures.
    #[getter]
    fn measurement(&self) -> &'static str {
        match self.inner.settings.measurement {
            MeasurementModel::PoseAndRate => "pose-and-rate",
            MeasurementModel::PoseOnly => "pose-only",
        }
    }

    /// Actuator torque limits [N·m], shape (3,), or `None`.
    #[getter]
    fn torque_limit<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyAny>> {
        self.inner.settings.torque_limit.map(|l| array(py, &l))
    }

    /// Half-widths of the workspace box [rad], shape (3,): leaving it ends a run.
    #[getter]
    fn workspace<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        array(py, &self.inner.settings.workspace)
    }

    /// Whether an ankle is strapped to the plant (Table V's scenarios).
    #[getter]
    fn has_ankle(&self) -> bool {
        self.inner.ankle.is_some()
    }

    /// The desired motion at `t` [s]: `(x_d [rad], xdot_d [rad/s], xddot_d [rad/s²])`.
    fn reference<'py>(
        &self,
        py: Python<'py>,
        t: f64,
    ) -> (Bound<'py, PyAny>, Bound<'py, PyAny>, Bound<'py, PyAny>) {
        let r = self.inner.trajectory.at(t);
        (array(py, &r.x), array(py, &r.xdot), array(py, &r.xddot))
    }

    /// The disturbance torques [N·m] added to the actuators' at `t` [s].
    fn disturbance<'py>(&self, py: Python<'py>, t: f64) -> Bound<'py, PyAny> {
        array(py, &self.inner.disturbance.at(t))
    }

    /// The plant's (true) model, generated, or its numeric reference.
    #[pyo3(signature = (implementation="generated"))]
    fn plant_model(&self, implementation: &str) -> PyResult<Model> {
        Ok(Model::of(
            self.inner.plant.clone(),
            numeric(implementation)?,
        ))
    }

    /// The controllers' model (perturbed in the uncertainty scenarios).
    #[pyo3(signature = (implementation="generated"))]
    fn controller_model(&self, implementation: &str) -> PyResult<Model> {
        Ok(Model::of(
            self.inner.controller_model.clone(),
            numeric(implementation)?,
        ))
    }

    /// The controller `name` as this scenario's runs build it (its gains, its model).
    fn controller(&self, py: Python<'_>, name: &str) -> PyResult<Controller> {
        let inner = run::boxed_controller(&self.inner, kind(name)?)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let model = Py::new(py, Model::of(self.inner.controller_model.clone(), false))?;
        Ok(Controller {
            inner,
            model,
            terms: rsp_runtime::Terms::default(),
        })
    }

    /// The safety supervisor of this scenario's runs (its `[safety]` profile, the default
    /// settings at its control period), or `None` where it has none.
    fn supervisor(&self) -> Option<Supervisor> {
        self.inner.supervisor().map(|inner| Supervisor { inner })
    }

    /// The faults of this scenario's runs (its `[[faults]]`), from the start.
    fn faults(&self) -> Faults {
        Faults {
            inner: rsp_sim::faults::Faults::new(self.inner.faults.clone()),
        }
    }

    /// The same scenario with its `[noise]` replaced: uniform noise of `relative` of each
    /// signal's peak from `seed`, the measured pose quantised to `quantum_deg` [deg] (0
    /// for none); validated as the file would be.
    #[pyo3(signature = (relative, seed, quantum_deg=0.0))]
    fn with_noise(&self, relative: f64, seed: u64, quantum_deg: f64) -> PyResult<Self> {
        let inner = self
            .inner
            .variant(|f| {
                f.noise.relative_amplitude = relative;
                f.noise.seed = seed;
                f.noise.quantum_deg = quantum_deg;
            })
            .map_err(|e| file_error(&e))?;
        Ok(Self { inner })
    }

    /// What the controller measures in this scenario's runs, from the start: the same
    /// seeded noise as rspm's simulator, and the backward-difference rate if `pose-only`.
    fn sensor(&self) -> Sensor {
        let s = &self.inner.settings;
        Sensor(rsp_sim::Sensor::new(
            run::noise(&self.inner),
            s.measurement,
            s.period,
        ))
    }

    /// The plant's MJCF (as `export_mjcf`), with MuJoCo settings overridden where given.
    #[pyo3(signature = (timestep=None, integrator=None, solref=None, solimp=None))]
    fn plant_mjcf(
        &self,
        timestep: Option<f64>,
        integrator: Option<String>,
        solref: Option<[f64; 2]>,
        solimp: Option<[f64; 5]>,
    ) -> PyResult<String> {
        let solver = SolverArgs {
            timestep,
            integrator,
            solref,
            solimp,
        };
        mjcf_text(&self.inner.plant, solver)
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.name)
    }
}

fn numeric(implementation: &str) -> PyResult<bool> {
    match implementation {
        "generated" => Ok(false),
        "numeric" => Ok(true),
        other => Err(PyValueError::new_err(format!(
            "`implementation` must be \"generated\" or \"numeric\", not {other:?}"
        ))),
    }
}

/// The measurement of a scenario's runs (`Scenario.sensor()`): seeded noise on the true
/// state, and for `pose-only` the rate as the backward difference of measured poses.
#[pyclass(module = "rspm")]
pub struct Sensor(rsp_sim::Sensor);

#[pymethods]
impl Sensor {
    /// The measured `(x [rad], xdot [rad/s])` of the true state `x`, `xdot`; call once
    /// per tick, in order (the noise is a seeded sequence).
    fn measure<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xdot: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let m = self.0.measure(0.0, &vec3(x, "x")?, &vec3(xdot, "xdot")?);
        Ok((array(py, &m.x), array(py, &m.xdot)))
    }
}

/// A run's series and figures as a dict of arrays.
fn run_dict<'py>(py: Python<'py>, run: &RunResult) -> PyResult<Bound<'py, PyDict>> {
    let n = run.trace.len();
    let d = PyDict::new(py);
    let t: Vec<f64> = run.trace.iter().map(|s| s.t).collect();
    d.set_item("t", numpy::PyArray1::from_vec(py, t))?;
    type Field = fn(&Sample) -> Vec3;
    let fields: [(&str, Field); 7] = [
        ("x_d", |s| s.x_d),
        ("x", |s| s.x),
        ("e", |s| s.e),
        ("xdot", |s| s.xdot),
        ("tau", |s| s.tau),
        ("disturbance", |s| s.disturbance),
        ("external", |s| s.external),
    ];
    for (name, field) in fields {
        let mut c = Column::vectors(n);
        for s in &run.trace {
            c.push_vector(&field(s));
        }
        d.set_item(name, c.into_array(py, false)?)?;
    }
    // A supervised run's state after each tick and the fault found there (`None`).
    let (mut states, mut faults) = (None, None);
    if run.trace.iter().any(|s| s.supervised.is_some()) {
        let mut columns = SupervisorColumns::default();
        let (names, found): (Vec<&str>, Vec<Option<&str>>) = run
            .trace
            .iter()
            .map(|s| {
                let (state, fault) = columns.next(s);
                (state.name(), (!fault.is_empty()).then_some(fault))
            })
            .unzip();
        (states, faults) = (Some(names), Some(found));
    }
    d.set_item("supervisor_state", states)?;
    d.set_item("supervisor_fault", faults)?;
    let resistance: Vec<f64> = run.trace.iter().map(|s| s.resistance).collect();
    d.set_item("resistance", numpy::PyArray1::from_vec(py, resistance))?;
    d.set_item("stride", run.trace_stride)?;
    d.set_item("stable", run.stable())?;
    d.set_item("unstable_at", run.unstable_at())?;
    d.set_item(
        "instability",
        rsp_experiment::results::instability(&run.outcome),
    )?;
    let metrics = match &run.metrics {
        None => None,
        Some(m) => {
            let md = PyDict::new(py);
            md.set_item("ticks", m.ticks)?;
            md.set_item("max_err_deg", m.max_err_deg)?;
            md.set_item("max_err_at_s", m.max_err_at_s)?;
            md.set_item("mean_err_deg", m.mean_err_deg)?;
            md.set_item("peak_tau_nm", m.peak_tau_nm)?;
            md.set_item("roughness_nm", m.roughness_nm)?;
            Some(md)
        }
    };
    d.set_item("metrics", metrics)?;
    Ok(d)
}

/// Runs the scenario file on rspm's own simulator (RK4 plant), for its controllers or for
/// `controllers` (names); returns `{name: run}`, each run a dict of its series (`t` (K,),
/// `x_d`, `x`, `e`, `xdot`, `tau`, `disturbance`, `external` (K, 3), `resistance` (K,);
/// with `[safety]`, `supervisor_state` and `supervisor_fault` (K lists of names, the fault
/// `None` where none, or found at a tick between samples; `None` without `[safety]`);
/// every `stride`-th tick, every tick up to 20,000)
/// and its figures (`metrics`, `stable`, `unstable_at`, `instability`).
#[pyfunction]
#[pyo3(signature = (scenario_file, controllers=None))]
pub fn simulate<'py>(
    py: Python<'py>,
    scenario_file: PathBuf,
    controllers: Option<Vec<String>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (mut file, origin, base) = scenario::read(&scenario_file).map_err(|e| file_error(&e))?;
    if let Some(names) = controllers {
        file.controllers = names.iter().map(|n| kind(n)).collect::<PyResult<_>>()?;
    }
    let s = scenario::validate(file, &origin, &base).map_err(|e| file_error(&e))?;
    let runs = py.detach(|| {
        s.controllers
            .iter()
            .map(|k| run::run(Job::new(&s, *k)))
            .collect::<Result<Vec<_>, _>>()
    });
    let runs = runs.map_err(|e| PyValueError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for run in &runs {
        out.set_item(run.controller.name(), run_dict(py, run)?)?;
    }
    Ok(out)
}
