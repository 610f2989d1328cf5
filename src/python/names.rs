//! The core's tables, exposed once so that Python reads them instead of restating them: the
//! motion patterns, the tension methods, the workspace outcomes, the presets and the defaults.

use nalgebra::Vector3;
use numpy::{PyArray2, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use super::InvalidInputError;
use crate::calibration::{CalibrationOptions, Loss};
use crate::pose::rotation_matrix;
use crate::presets::{Design, PRESETS};
use crate::tensions::Method;
use crate::workspace::Feasibility;
use crate::{CableKind, CableModel, FkOptions, Motion, RobotSpec};

/// Names of the pose coordinates (x, y, z, φx, φy, φz) as the command line and the figures
/// write them; a planar motion's one angle is `phi`.
const COORDINATE_NAMES: [&str; 6] = ["x", "y", "z", "phix", "phiy", "phiz"];

/// Magnitude below which a printed number is rounding noise and shows as 0.
const ROUNDING: f64 = 5e-13;

/// The cable models, in the order of their names.
const MODELS: [CableModel; 2] = [CableModel::Point, CableModel::Pulley];

/// The cable mechanics, in the order of their names.
const CABLES: [CableKind; 3] = [CableKind::Rigid, CableKind::Elastic, CableKind::Sagging];

/// The calibration losses, in the order of their names.
const LOSSES: [Loss; 3] = [Loss::Linear, Loss::Huber, Loss::SoftL1];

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

/// A motion pattern.
#[pyclass(module = "cdpr", name = "Motion", frozen, eq, hash)]
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct PyMotion(pub(crate) Motion);

#[pymethods]
impl PyMotion {
    /// The motion of a given name.
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        parse_motion(name).map(PyMotion)
    }

    /// Every motion pattern.
    #[staticmethod]
    fn all() -> Vec<PyMotion> {
        Motion::ALL.into_iter().map(PyMotion).collect()
    }

    /// The motion's name.
    #[getter]
    fn name(&self) -> &'static str {
        self.0.name()
    }

    /// Degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        self.0.dof()
    }

    /// Indices of the pose coordinates.
    #[getter]
    fn coordinates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(py, self.0.coordinates())
    }

    /// Whether the motion is planar.
    #[getter]
    fn is_planar(&self) -> bool {
        self.0.is_planar()
    }

    /// Number of position coordinates.
    #[getter]
    fn position_dim(&self) -> usize {
        self.0.position_dim()
    }

    /// Names of the pose coordinates.
    #[getter]
    fn coordinate_names<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let planar = self.0.is_planar();
        let names = self
            .0
            .coordinates()
            .iter()
            .map(|&k| if planar && k >= 3 { "phi" } else { COORDINATE_NAMES[k] });
        PyTuple::new(py, names)
    }

    /// The platform's rotation matrix at a pose.
    fn rotation<'py>(&self, py: Python<'py>, pose: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let pose = pose.as_slice()?;
        if pose.len() != self.0.dof() {
            return Err(InvalidInputError::new_err(format!(
                "pose: {} needs {} numbers, got {}",
                self.0.name(),
                self.0.dof(),
                pose.len()
            )));
        }
        let mut angles = Vector3::zeros();
        for (&k, &v) in self.0.coordinates().iter().zip(pose) {
            if k >= 3 {
                angles[k - 3] = v;
            }
        }
        let r = rotation_matrix(&angles);
        let d = self.0.position_dim();
        let rows: Vec<Vec<f64>> = (0..d).map(|i| (0..d).map(|j| r[(i, j)]).collect()).collect();
        PyArray2::from_vec2(py, &rows).map_err(|e| InvalidInputError::new_err(e.to_string()))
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
    let feasibility = PyDict::new(py);
    for f in Feasibility::ALL {
        feasibility.set_item(f.name(), f.code())?;
    }
    m.add("FEASIBILITY", feasibility)?;
    m.add("PRESETS", PyTuple::new(py, PRESETS)?)?;
    let designs: Vec<&str> = Design::ALL.iter().map(|d| d.name()).collect();
    m.add("DESIGNS", PyTuple::new(py, designs)?)?;
    m.add("GRAVITY", RobotSpec::GRAVITY)?;
    m.add("ROUNDING", ROUNDING)?;
    m.add("MODELS", PyTuple::new(py, MODELS.map(|c| c.name()))?)?;
    m.add("CABLES", PyTuple::new(py, CABLES.map(|c| c.name()))?)?;
    m.add("LOSSES", PyTuple::new(py, LOSSES.map(|l| l.name()))?)?;
    let fk = FkOptions::default();
    let defaults = PyDict::new(py);
    defaults.set_item("tol", fk.tolerance)?;
    defaults.set_item("max_iterations", fk.max_iterations)?;
    defaults.set_item("max_residual", fk.max_residual)?;
    m.add("FK_DEFAULTS", defaults)?;
    let cal = CalibrationOptions::default();
    let free = [
        ("frame_anchors", cal.free.frame_anchors),
        ("platform_anchors", cal.free.platform_anchors),
        ("offsets", cal.free.offsets),
        ("gains", cal.free.gains),
        ("pulley_radii", cal.free.pulley_radii),
    ];
    let defaults = PyDict::new(py);
    defaults.set_item("model", cal.model.name())?;
    defaults.set_item(
        "free",
        PyTuple::new(
            py,
            free.iter()
                .filter(|(_, on)| *on)
                .map(|(name, _)| *name)
                .collect::<Vec<_>>(),
        )?,
    )?;
    defaults.set_item("loss", cal.loss.name())?;
    defaults.set_item("loss_scale", cal.loss_scale)?;
    defaults.set_item("max_iterations", cal.max_iterations)?;
    defaults.set_item("tol", cal.tol)?;
    m.add("CALIBRATION_DEFAULTS", defaults)?;
    m.add("CALIBRATION_GROUPS", PyTuple::new(py, free.map(|(name, _)| name))?)?;
    Ok(())
}
