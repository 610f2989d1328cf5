//! `FixedPulleys` and `SwivelPulleys`: the pulley descriptions a user passes to `Robot`.
//! They hold what was given (one value for all cables, or one per cable) as the robot file's
//! pulley table does; `Robot` builds them through the file schema, and reads them back from
//! the core.

use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use pyo3::BoundObject;

use super::args::{floats, shape_text, slice};
use super::InvalidInputError;
use crate::description::{PerCable, PulleyKind, PulleyTable, Vectors};
use crate::model::Sense;
use crate::{FramePulleys, PlatformPulleys};

fn to_object<T: Clone + for<'py> IntoPyObject<'py>>(value: &PerCable<T>, py: Python<'_>) -> PyResult<Py<PyAny>> {
    Ok(match value {
        PerCable::All(v) => v.clone().into_pyobject(py).map_err(Into::into)?.into_any().unbind(),
        PerCable::Each(v) => PyTuple::new(py, v.iter().cloned())?.into_any().unbind(),
    })
}

fn repr_per_cable<T: std::fmt::Debug>(value: &PerCable<T>) -> String {
    match value {
        PerCable::All(v) => format!("{v:?}"),
        PerCable::Each(v) => format!(
            "({})",
            v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ")
        ),
    }
}

fn numbers(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<PerCable<f64>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok(PerCable::All(slice(&array)[0])),
        [_] => Ok(PerCable::Each(slice(&array).to_vec())),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar or shape (n,), got shape {}",
            shape_text(shape)
        ))),
    }
}

fn senses(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<PerCable<String>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(PerCable::All(s.to_cow()?.into_owned()));
    }
    obj.extract::<Vec<String>>()
        .map(PerCable::Each)
        .map_err(|_| InvalidInputError::new_err(format!("{argument}: expected 'cw', 'ccw' or a sequence of them")))
}

fn axes(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<PerCable<[f64; 3]>> {
    let array = floats(argument, obj)?;
    let flat = slice(&array);
    match array.shape() {
        [3] => Ok(PerCable::All([flat[0], flat[1], flat[2]])),
        [_, 3] => Ok(PerCable::Each(flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape (3,) or (n, 3), got {}",
            shape_text(shape)
        ))),
    }
}

/// The sense named `sense` ("cw" or "ccw"), or a ValueError in Python's words.
pub(crate) fn parse_sense(argument: &str, sense: &str) -> PyResult<Sense> {
    Sense::from_name(sense)
        .ok_or_else(|| InvalidInputError::new_err(format!("{argument}: expected 'cw' or 'ccw', got '{sense}'")))
}

/// Planar pulleys.
#[pyclass(module = "cdpr", frozen, eq, from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPulleys {
    pub(crate) radius: PerCable<f64>,
    pub(crate) sense: PerCable<String>,
    pub(crate) end_angle: PerCable<f64>,
}

#[pymethods]
impl FixedPulleys {
    #[new]
    #[pyo3(signature = (radius, sense, end_angle=None))]
    fn new(
        radius: &Bound<'_, PyAny>,
        sense: &Bound<'_, PyAny>,
        end_angle: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        Ok(FixedPulleys {
            radius: numbers("radius", radius)?,
            sense: senses("sense", sense)?,
            end_angle: match end_angle {
                Some(a) => numbers("end_angle", a)?,
                None => PerCable::All(-std::f64::consts::FRAC_PI_2),
            },
        })
    }
    /// Pulley radius.
    #[getter]
    fn radius(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_object(&self.radius, py)
    }
    /// Winding sense.
    #[getter]
    fn sense(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_object(&self.sense, py)
    }
    /// Platform pulleys' end angle.
    #[getter]
    fn end_angle(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_object(&self.end_angle, py)
    }
    fn __repr__(&self) -> String {
        format!(
            "FixedPulleys(radius={}, sense={}, end_angle={})",
            repr_per_cable(&self.radius),
            repr_per_cable(&self.sense).replace('"', "'"),
            repr_per_cable(&self.end_angle)
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(py, [me.radius(py)?, me.sense(py)?, me.end_angle(py)?])?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// Swivel pulleys for spatial robots.
#[pyclass(module = "cdpr", frozen, eq, from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct SwivelPulleys {
    pub(crate) radius: PerCable<f64>,
    pub(crate) axis: PerCable<[f64; 3]>,
}

#[pymethods]
impl SwivelPulleys {
    #[new]
    #[pyo3(signature = (radius, axis=None))]
    fn new(radius: &Bound<'_, PyAny>, axis: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        Ok(SwivelPulleys {
            radius: numbers("radius", radius)?,
            axis: match axis {
                Some(a) => axes("axis", a)?,
                None => PerCable::All([0.0, 0.0, 1.0]),
            },
        })
    }
    /// Pulley radius.
    #[getter]
    fn radius(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_object(&self.radius, py)
    }
    /// Swivel axis.
    #[getter]
    fn axis(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        to_object(&self.axis, py)
    }
    fn __repr__(&self) -> String {
        format!(
            "SwivelPulleys(radius={}, axis={})",
            repr_per_cable(&self.radius),
            repr_per_cable(&self.axis).replace('[', "(").replace(']', ")")
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(py, [me.radius(py)?, me.axis(py)?])?;
        Ok((slf.get_type().into_any(), args))
    }
}

fn vectors(axis: &PerCable<[f64; 3]>) -> Vectors {
    match axis {
        PerCable::All(a) => Vectors::All(a.to_vec()),
        PerCable::Each(list) => Vectors::Each(list.iter().map(|a| a.to_vec()).collect()),
    }
}

fn arrays(axis: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    axis.iter().map(|a| [a.x, a.y, a.z]).collect()
}

/// A pulley argument (`frame_pulleys` or `platform_pulleys`) as the robot file's pulley table.
pub(crate) fn pulley_table(argument: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<PulleyTable>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let platform = argument == "platform_pulleys";
    if let Ok(p) = obj.cast::<FixedPulleys>() {
        // The senses are checked by the file schema, with the file path's messages.
        let p = p.get();
        return Ok(Some(PulleyTable {
            kind: PulleyKind::Fixed,
            radius: p.radius.clone(),
            sense: Some(p.sense.clone()),
            axis: None,
            end_angle: platform.then(|| p.end_angle.clone()),
        }));
    }
    if let Ok(p) = obj.cast::<SwivelPulleys>() {
        let p = p.get();
        return Ok(Some(PulleyTable {
            kind: PulleyKind::Swivel,
            radius: p.radius.clone(),
            sense: None,
            axis: Some(vectors(&p.axis)),
            end_angle: None,
        }));
    }
    let name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    Err(InvalidInputError::new_err(format!(
        "{argument}: expected FixedPulleys, SwivelPulleys or None, got {name}"
    )))
}

fn sense_names(sense: &[Sense]) -> PerCable<String> {
    PerCable::Each(sense.iter().map(|s| s.name().to_string()).collect())
}

/// The core's frame pulleys as a Python object (per-cable values).
pub(crate) fn frame_pulleys_object(py: Python<'_>, pulleys: Option<&FramePulleys>) -> PyResult<Py<PyAny>> {
    Ok(match pulleys {
        None => py.None(),
        Some(FramePulleys::Fixed { radius, sense }) => Py::new(
            py,
            FixedPulleys {
                radius: PerCable::Each(radius.clone()),
                sense: sense_names(sense),
                end_angle: PerCable::All(-std::f64::consts::FRAC_PI_2),
            },
        )?
        .into_any(),
        Some(FramePulleys::Swivel { radius, axis }) => Py::new(
            py,
            SwivelPulleys {
                radius: PerCable::Each(radius.clone()),
                axis: PerCable::Each(arrays(axis)),
            },
        )?
        .into_any(),
    })
}

/// The core's platform pulleys as a Python object (per-cable values).
pub(crate) fn platform_pulleys_object(py: Python<'_>, pulleys: Option<&PlatformPulleys>) -> PyResult<Py<PyAny>> {
    Ok(match pulleys {
        None => py.None(),
        Some(PlatformPulleys::Fixed {
            radius,
            sense,
            end_angle,
        }) => Py::new(
            py,
            FixedPulleys {
                radius: PerCable::Each(radius.clone()),
                sense: sense_names(sense),
                end_angle: PerCable::Each(end_angle.clone()),
            },
        )?
        .into_any(),
        Some(PlatformPulleys::Swivel { radius, axis }) => Py::new(
            py,
            SwivelPulleys {
                radius: PerCable::Each(radius.clone()),
                axis: PerCable::Each(arrays(axis)),
            },
        )?
        .into_any(),
    })
}
