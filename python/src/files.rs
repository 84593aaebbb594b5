//! Files from Python: the MJCF of a robot, and regeneration of its graphs.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rsp_model::ModelParams;
use rsp_model::mjcf::{SolverSettings, mjcf};

use crate::errors::{ModelError, RegenError, chain};
use crate::model::load_params;

/// MuJoCo settings given from Python; `None` keeps the measured default.
pub struct SolverArgs {
    pub timestep: Option<f64>,
    pub integrator: Option<String>,
    pub solref: Option<[f64; 2]>,
    pub solimp: Option<[f64; 5]>,
}

/// MuJoCo's integrators.
const INTEGRATORS: [&str; 4] = ["Euler", "RK4", "implicit", "implicitfast"];

/// The MJCF of `params` with `args` over the defaults.
pub fn mjcf_text(params: &ModelParams, args: SolverArgs) -> PyResult<String> {
    let d = SolverSettings::default();
    let integrator = match args.integrator.as_deref() {
        None => d.integrator,
        Some(name) => INTEGRATORS
            .into_iter()
            .find(|i| *i == name)
            .ok_or_else(|| {
                PyValueError::new_err(format!(
                    "`integrator` must be one of {INTEGRATORS:?}, not {name:?}"
                ))
            })?,
    };
    let timestep = args.timestep.unwrap_or(d.timestep);
    if !(timestep.is_finite() && timestep > 0.0) {
        return Err(PyValueError::new_err(format!(
            "`timestep` must be a positive number of seconds, not {timestep}"
        )));
    }
    let solver = SolverSettings {
        timestep,
        integrator,
        solref: args.solref.unwrap_or(d.solref),
        solimp: args.solimp.unwrap_or(d.solimp),
    };
    mjcf(params, &solver).map_err(|e| ModelError::new_err(format!("at home: {e}")))
}

/// The robot of `model_file` (default: the built-in robot) as MJCF text, as
/// `rspm export-mjcf` writes it; the MuJoCo settings can be overridden.
#[pyfunction]
#[pyo3(signature = (model_file=None, timestep=None, integrator=None, solref=None, solimp=None))]
pub fn export_mjcf(
    model_file: Option<PathBuf>,
    timestep: Option<f64>,
    integrator: Option<String>,
    solref: Option<[f64; 2]>,
    solimp: Option<[f64; 5]>,
) -> PyResult<String> {
    let params = load_params(model_file.as_ref())?;
    mjcf_text(
        &params,
        SolverArgs {
            timestep,
            integrator,
            solref,
            solimp,
        },
    )
}

/// Regenerates the JSON expression graphs of `model_file` into `out_dir` through the
/// pinned CasADi of the repository's `.venv` (or `$RSPM_PYTHON`), as `rspm regen --no-rust`
/// does (the emitted Rust is the repository's reviewed copy, not a binding's output);
/// returns the generation step's report (one line per function).
#[pyfunction]
#[pyo3(signature = (model_file, out_dir, casadi_c=false))]
pub fn regen(
    py: Python<'_>,
    model_file: PathBuf,
    out_dir: PathBuf,
    casadi_c: bool,
) -> PyResult<String> {
    py.detach(|| rsp_model::regen::regenerate(&model_file, &out_dir, casadi_c, false))
        .map_err(|e| RegenError::new_err(chain(&e)))
}
