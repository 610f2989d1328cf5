//! Python bindings (`cdpr._core`): thin wrappers over the pure-Rust core. The Rust objects are
//! the Python objects: `cdpr.Robot` is the core robot, results are frozen pyclasses.
//!
//! Layers (each file imports only from the layers below it, and from this module's exceptions):
//!
//! ```text
//!   construction  robot_io                       Robot(...), presets, files, dicts
//!        |            |
//!   kinematics statics dynamics interference     #[pymethods] of Robot, one concern each,
//!   control -> cables -> study -> study_results  and their result classes
//!   bench  calibration
//!        |
//!   robot (the PyRobot struct, its workspaces and attributes)   results   pulleys
//!        |
//!   args (argument parsing and conversion)   names (the core's enum names)
//! ```

mod args;
mod bench;
mod cables;
mod calibration;
mod closed_loop;
mod construction;
mod control;
mod controllers;
mod dynamics;
mod interference;
mod kinematics;
mod names;
mod plan;
mod plant;
mod pulleys;
mod results;
mod robot;
mod robot_io;
mod signals;
mod statics;
mod study;
mod study_results;

use pyo3::prelude::*;

use crate::error::{CdprError, ErrorKind};

// The exception classes are Python's (`cdpr/errors.py`: `CdprError` and its subclasses, some also
// `ValueError`s, which one class statement says best); the core raises them by kind.
pyo3::import_exception!(cdpr.errors, InvalidInputError);
pyo3::import_exception!(cdpr.errors, GeometryError);
pyo3::import_exception!(cdpr.errors, ConvergenceError);
pyo3::import_exception!(cdpr.errors, InfeasibleError);

/// Maps the core's error onto the Python exception of its kind ([`CdprError::kind`]), with the
/// core's message.
pub(crate) fn to_py_err(error: CdprError) -> PyErr {
    let message = error.to_string();
    match error.kind() {
        ErrorKind::Geometry => GeometryError::new_err(message),
        ErrorKind::Convergence => ConvergenceError::new_err(message),
        ErrorKind::InvalidInput => InvalidInputError::new_err(message),
        ErrorKind::Memory => pyo3::exceptions::PyMemoryError::new_err(message),
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_CABLES", crate::model::MAX_CABLES)?;
    m.add("_BENCH_MAX_SAMPLES", bench::MAX_SAMPLES)?;
    m.add(
        "_EXAMPLE_6DOF_BOUNDS_ACTIVE",
        crate::presets::EXAMPLE_6DOF_BOUNDS_ACTIVE.to_vec(),
    )?;
    names::add(m)?;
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
    m.add_class::<signals::PyCommand>()?;
    m.add_class::<signals::PyMeasurement>()?;
    m.add_class::<signals::PyReference>()?;
    m.add_class::<plant::PyWinches>()?;
    m.add_class::<plant::PyEncoders>()?;
    m.add_class::<plant::PyTensionSensors>()?;
    m.add_class::<plant::PyPlantState>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<closed_loop::ClosedLoopResult>()?;
    m.add_function(wrap_pyfunction!(closed_loop::simulate_loop, m)?)?;
    m.add_class::<controllers::PyComputedTorque>()?;
    m.add_class::<controllers::PyJointPid>()?;
    m.add_class::<controllers::PyImpedance>()?;
    m.add_class::<controllers::WrenchProjection>()?;
    m.add_function(wrap_pyfunction!(controllers::project_wrench, m)?)?;
    m.add_function(wrap_pyfunction!(controllers::_time_controller_step, m)?)?;
    m.add_function(wrap_pyfunction!(statics::distribute_tensions, m)?)?;
    m.add_function(wrap_pyfunction!(bench::_time_rust, m)?)?;
    m.add_function(wrap_pyfunction!(construction::_preset, m)?)?;
    m.add_class::<study_results::Trajectory>()?;
    m.add_class::<study_results::TrackingResult>()?;
    m.add_class::<study_results::ErrorMap>()?;
    m.add_class::<study_results::WorkspaceGrid>()?;
    m.add_class::<interference::PyBox>()?;
    m.add_class::<interference::PySphere>()?;
    m.add_class::<interference::PyCylinder>()?;
    m.add_class::<interference::PyMesh>()?;
    m.add_class::<interference::PyConvexHull>()?;
    m.add_class::<interference::InterferenceResult>()?;
    m.add_class::<interference::PathInterference>()?;
    m.add_function(wrap_pyfunction!(interference::read_obstacles, m)?)?;
    m.add_function(wrap_pyfunction!(interference::_planar_hull, m)?)?;
    m.add_function(wrap_pyfunction!(calibration::_calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(calibration::_calibration_information, m)?)?;
    m.add_function(wrap_pyfunction!(plan::plan, m)?)?;
    m.add_class::<plan::PyPlan>()?;
    m.add_class::<plan::PyPlanPath>()?;
    m.add_class::<plan::PlannedTrajectory>()?;
    Ok(())
}
