//! The package's exceptions: each names what failed and where.

use pyo3::PyErr;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

create_exception!(
    rspm,
    ModelError,
    PyValueError,
    "The model cannot be evaluated at a state: unreachable, singular, or a non-finite input or output. The message names the row and the check."
);
create_exception!(
    rspm,
    FileError,
    PyValueError,
    "A model or scenario file is unreadable or invalid; the message names the file and the field."
);
create_exception!(
    rspm,
    RegenError,
    PyRuntimeError,
    "Regeneration failed: no CasADi environment, or the generation step failed."
);

pub use rsp_experiment::error::chain;

/// A model or scenario file's error as [`FileError`].
pub fn file_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    FileError::new_err(chain(e))
}
