//! Python bindings (`cdpr._core`): thin wrappers over the pure-Rust core.

mod convert;
mod dynamics;
mod robot;
mod statics;
mod study;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::error::CdprError;

create_exception!(
    _core,
    GeometryError,
    PyValueError,
    "The cable geometry is undefined at this pose (a cable through its anchor or inside its pulley)."
);
create_exception!(
    _core,
    ConvergenceError,
    PyRuntimeError,
    "An iterative solver did not converge."
);
create_exception!(
    _core,
    InfeasibleError,
    PyValueError,
    "No cable tensions within the limits produce the wrench."
);

/// Maps the core's error enum onto Python exceptions with the core's message.
pub(crate) fn to_py_err(error: CdprError) -> PyErr {
    let message = error.to_string();
    match error {
        CdprError::ZeroLengthCable { .. } | CdprError::Pulley { .. } => GeometryError::new_err(message),
        CdprError::FkNoStart => ConvergenceError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GeometryError", m.py().get_type::<GeometryError>())?;
    m.add("ConvergenceError", m.py().get_type::<ConvergenceError>())?;
    m.add("InfeasibleError", m.py().get_type::<InfeasibleError>())?;
    m.add_class::<robot::RobotCore>()?;
    m.add_function(wrap_pyfunction!(statics::distribute_tensions, m)?)?;
    m.add_function(wrap_pyfunction!(study::sample_path, m)?)?;
    m.add_function(wrap_pyfunction!(study::path_distance, m)?)?;
    Ok(())
}
