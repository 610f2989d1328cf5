//! The core's tables, exposed once so that Python reads them instead of restating them: the
//! motion patterns, the tension methods, the workspace outcomes, the presets and the defaults.

use pyo3::prelude::*;
use pyo3::types::PyTuple;

use super::InvalidInputError;
use crate::presets::{Design, PRESETS};
use crate::tensions::Method;
use crate::workspace::Feasibility;
use crate::{Motion, RobotSpec};

/// `'a', 'b' or 'c'` (the names quoted, the last after `or`), for error messages.
pub(crate) fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("'{n}'")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

/// The motion named `motion`, or a ValueError that lists the names.
pub(crate) fn parse_motion(motion: &str) -> PyResult<Motion> {
    Motion::from_name(motion).ok_or_else(|| {
        let names: Vec<&str> = Motion::ALL.iter().map(|m| m.name()).collect();
        InvalidInputError::new_err(format!(
            "motion: expected one of {}, got '{motion}'",
            names.iter().map(|n| format!("'{n}'")).collect::<Vec<_>>().join(", ")
        ))
    })
}

/// The tension method named `method`, or a ValueError that lists the names.
pub(crate) fn parse_method(method: &str) -> PyResult<Method> {
    Method::from_name(method).ok_or_else(|| {
        let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
        InvalidInputError::new_err(format!("method: expected {}, got '{method}'", one_of(&names)))
    })
}

/// The design named `design`, or a ValueError that lists the names.
pub(crate) fn parse_design(design: &str) -> PyResult<Design> {
    Design::from_name(design).ok_or_else(|| {
        let names: Vec<&str> = Design::ALL.iter().map(|d| d.name()).collect();
        InvalidInputError::new_err(format!("design: expected {}, got '{design}'", one_of(&names)))
    })
}

/// A motion pattern: which of (x, y, z, φx, φy, φz) the pose vector holds.
#[pyclass(module = "cdpr", name = "Motion", frozen, eq, hash)]
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct PyMotion(pub(crate) Motion);

#[pymethods]
impl PyMotion {
    /// The motion named `name` ("2T", "1R2T", "3T", "1R3T" or "3R3T").
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        parse_motion(name).map(PyMotion)
    }

    /// Every motion pattern, in the order 2T, 1R2T, 3T, 1R3T, 3R3T.
    #[staticmethod]
    fn all() -> Vec<PyMotion> {
        Motion::ALL.into_iter().map(PyMotion).collect()
    }

    /// Its name, e.g. "1R3T".
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }

    /// Degrees of freedom: the length of a pose vector.
    #[getter]
    fn dof(&self) -> usize {
        self.0.dof()
    }

    /// Indices into (x, y, z, φx, φy, φz) of the pose coordinates; the same indices select the
    /// wrench rows (fx, fy, fz, τx, τy, τz) of the structure matrix.
    #[getter]
    fn coordinates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.0.coordinates())
    }

    /// Whether the motion is planar (2T, 1R2T: positions in the x-y plane, y up).
    #[getter]
    fn is_planar(&self) -> bool {
        self.0.is_planar()
    }

    /// Number of position coordinates: 2 planar, 3 spatial.
    #[getter]
    fn position_dim(&self) -> usize {
        self.0.position_dim()
    }

    fn __repr__(&self) -> String {
        format!("Motion('{}')", self.0.name())
    }

    fn __str__(&self) -> &'static str {
        self.0.name()
    }
}

/// Adds the tables to the module.
pub(crate) fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyMotion>()?;
    let motions: Vec<&str> = Motion::ALL.iter().map(|m| m.name()).collect();
    m.add("MOTIONS", PyTuple::new(py, motions)?)?;
    let methods: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    m.add("METHODS", PyTuple::new(py, methods)?)?;
    let feasibility = pyo3::types::PyDict::new(py);
    for f in Feasibility::ALL {
        feasibility.set_item(f.name(), f.code())?;
    }
    m.add("FEASIBILITY", feasibility)?;
    m.add("PRESETS", PyTuple::new(py, PRESETS)?)?;
    let designs: Vec<&str> = Design::ALL.iter().map(|d| d.name()).collect();
    m.add("DESIGNS", PyTuple::new(py, designs)?)?;
    m.add("GRAVITY", RobotSpec::GRAVITY)?;
    Ok(())
}
