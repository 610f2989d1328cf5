//! Python bindings (`cdpr._core`): thin wrappers over the pure-Rust core. The Rust objects are
//! the Python objects: `cdpr.Robot` is the core robot, results are frozen pyclasses.

mod bench;
mod cables;
mod calibration;
mod control;
mod convert;
mod dynamics;
mod pulleys;
mod results;
mod robot;
mod statics;
mod study;

use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

use crate::error::CdprError;

create_exception!(
    cdpr,
    GeometryError,
    PyValueError,
    "The cable geometry is undefined at this pose (a cable through its anchor or inside its pulley)."
);
create_exception!(
    cdpr,
    ConvergenceError,
    PyRuntimeError,
    "An iterative solver did not converge."
);
create_exception!(
    cdpr,
    InfeasibleError,
    PyValueError,
    "No cable tensions within the limits produce the wrench."
);

/// The Python exception class of a core error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ErrorKind {
    Geometry,
    Convergence,
    Value,
}

/// Which Python exception a core error becomes: a cable geometry that does not exist is a
/// `GeometryError`; a solver that did not converge (FK without a start, the pulley model's
/// Newton iteration) is a `ConvergenceError`; everything else is a `ValueError`.
pub(crate) fn error_kind(error: &CdprError) -> ErrorKind {
    use crate::kinematics::pulley::PulleyError;
    match error {
        CdprError::Pulley {
            source: PulleyError::NotConverged { .. },
            ..
        }
        | CdprError::FkNoStart => ErrorKind::Convergence,
        CdprError::ZeroLengthCable { .. } | CdprError::Pulley { .. } | CdprError::NonFiniteGeometry { .. } => {
            ErrorKind::Geometry
        }
        _ => ErrorKind::Value,
    }
}

/// Maps the core's error enum onto Python exceptions with the core's message.
pub(crate) fn to_py_err(error: CdprError) -> PyErr {
    let message = error.to_string();
    match error_kind(&error) {
        ErrorKind::Geometry => GeometryError::new_err(message),
        ErrorKind::Convergence => ConvergenceError::new_err(message),
        ErrorKind::Value => PyValueError::new_err(message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::pulley::PulleyError;

    #[test]
    fn pulley_non_convergence_is_a_convergence_error() {
        let not_converged = CdprError::Pulley {
            cable: 2,
            source: PulleyError::NotConverged {
                iterations: 50,
                residual: 1e-3,
            },
        };
        assert_eq!(error_kind(&not_converged), ErrorKind::Convergence);
        let inside = CdprError::Pulley {
            cable: 0,
            source: PulleyError::InsidePulley {
                distance: 0.01,
                radius: 0.03,
            },
        };
        assert_eq!(error_kind(&inside), ErrorKind::Geometry);
        assert_eq!(
            error_kind(&CdprError::NonFiniteGeometry { cable: 1 }),
            ErrorKind::Geometry
        );
        assert_eq!(
            error_kind(&CdprError::ZeroLengthCable { cable: 1 }),
            ErrorKind::Geometry
        );
        assert_eq!(error_kind(&CdprError::FkNoStart), ErrorKind::Convergence);
        assert_eq!(error_kind(&CdprError::NonFinite { argument: "pose" }), ErrorKind::Value);
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GeometryError", m.py().get_type::<GeometryError>())?;
    m.add("ConvergenceError", m.py().get_type::<ConvergenceError>())?;
    m.add("InfeasibleError", m.py().get_type::<InfeasibleError>())?;
    m.add_class::<robot::PyRobot>()?;
    m.add_class::<pulleys::FixedPulleys>()?;
    m.add_class::<pulleys::SwivelPulleys>()?;
    m.add_class::<results::IKResult>()?;
    m.add_class::<cables::PyCables>()?;
    m.add_class::<cables::UnstrainedResult>()?;
    m.add_class::<cables::EquilibriumResult>()?;
    m.add_class::<results::FKResult>()?;
    m.add_class::<results::TensionResult>()?;
    m.add_class::<results::SimulationResult>()?;
    m.add_class::<control::ControlLoop>()?;
    m.add_class::<control::LoopState>()?;
    m.add_function(wrap_pyfunction!(statics::distribute_tensions, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_time_rust, m)?)?;
    m.add_function(wrap_pyfunction!(robot::_preset, m)?)?;
    m.add_function(wrap_pyfunction!(study::sample_path, m)?)?;
    m.add_function(wrap_pyfunction!(study::path_distance, m)?)?;
    m.add_function(wrap_pyfunction!(calibration::_calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(calibration::_calibration_information, m)?)?;
    Ok(())
}
