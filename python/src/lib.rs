//! `rspm._rspm`: the Python bindings of rspm (the package `rspm` re-exports them).
//!
//! Arrays in and out, SI units and radians, errors as Python exceptions naming the
//! problem: [`errors`]. The model, vectorised over states: [`model`], on the generated
//! batch kernels: [`batch`]. The controllers and
//! the observer, one allocation-free step per call: [`control`]. Scenario files, their
//! runs and the sensor of their runs: [`scenario`]. The safety supervisor and the
//! simulator's fault injection: [`safety`]. The MJCF and regeneration: [`files`].

mod arrays;
mod batch;
mod control;
mod errors;
mod files;
mod model;
mod safety;
mod scenario;

use pyo3::prelude::*;

#[pymodule]
fn _rspm(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("FileError", py.get_type::<errors::FileError>())?;
    m.add("RegenError", py.get_type::<errors::RegenError>())?;
    m.add_class::<model::Model>()?;
    m.add_class::<control::Terms>()?;
    m.add_class::<control::Controller>()?;
    m.add_class::<control::MomentumObserver>()?;
    m.add_class::<scenario::Scenario>()?;
    m.add_class::<scenario::Sensor>()?;
    m.add_class::<safety::Supervisor>()?;
    m.add_class::<safety::Decision>()?;
    m.add_class::<safety::Faults>()?;
    m.add_function(wrap_pyfunction!(scenario::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(files::export_mjcf, m)?)?;
    m.add_function(wrap_pyfunction!(files::regen, m)?)?;
    m.add(
        "CONTROLLERS",
        rsp_experiment::scenario::ControllerKind::EVERY
            .map(|k| k.name())
            .to_vec(),
    )?;
    Ok(())
}
