//! `FixedPulleys` and `SwivelPulleys`: the pulley descriptions a user passes to `Robot`.
//! They hold what was given (one value for all cables, or one per cable); `Robot` spreads
//! and validates them, and reads them back from the core.

use nalgebra::Vector3;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};
use pyo3::BoundObject;

use super::convert::{floats, shape_text, slice};
use crate::model::Sense;
use crate::{FramePulleys, PlatformPulleys};

/// One value for every cable, or one per cable.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Spread<T> {
    One(T),
    Each(Vec<T>),
}

impl<T: Clone> Spread<T> {
    pub(crate) fn spread(&self, argument: &str, n: usize) -> PyResult<Vec<T>> {
        match self {
            Spread::One(v) => Ok(vec![v.clone(); n]),
            Spread::Each(v) if v.len() == n => Ok(v.clone()),
            Spread::Each(v) => Err(PyValueError::new_err(format!(
                "{argument}: expected one value or {n} (one per cable), got {}",
                v.len()
            ))),
        }
    }
}

impl<T: Clone + for<'py> IntoPyObject<'py>> Spread<T> {
    fn to_object(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        Ok(match self {
            Spread::One(v) => v.clone().into_pyobject(py).map_err(Into::into)?.into_any().unbind(),
            Spread::Each(v) => PyTuple::new(py, v.iter().cloned())?.into_any().unbind(),
        })
    }
}

fn repr_spread<T: std::fmt::Debug>(value: &Spread<T>) -> String {
    match value {
        Spread::One(v) => format!("{v:?}"),
        Spread::Each(v) => format!(
            "({})",
            v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(", ")
        ),
    }
}

fn numbers(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Spread<f64>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok(Spread::One(slice(&array)[0])),
        [_] => Ok(Spread::Each(slice(&array).to_vec())),
        shape => Err(PyValueError::new_err(format!(
            "{argument}: expected a scalar or shape (n,), got shape {}",
            shape_text(shape)
        ))),
    }
}

fn senses(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Spread<String>> {
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Spread::One(s.to_cow()?.into_owned()));
    }
    obj.extract::<Vec<String>>()
        .map(Spread::Each)
        .map_err(|_| PyValueError::new_err(format!("{argument}: expected 'cw', 'ccw' or a sequence of them")))
}

fn axes(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Spread<[f64; 3]>> {
    let array = floats(argument, obj)?;
    let flat = slice(&array);
    match array.shape() {
        [3] => Ok(Spread::One([flat[0], flat[1], flat[2]])),
        [_, 3] => Ok(Spread::Each(flat.chunks(3).map(|c| [c[0], c[1], c[2]]).collect())),
        shape => Err(PyValueError::new_err(format!(
            "{argument}: expected shape (3,) or (n, 3), got {}",
            shape_text(shape)
        ))),
    }
}

pub(crate) fn parse_sense(argument: &str, sense: &str) -> PyResult<Sense> {
    match sense {
        "cw" => Ok(Sense::Cw),
        "ccw" => Ok(Sense::Ccw),
        other => Err(PyValueError::new_err(format!(
            "{argument}: expected 'cw' or 'ccw', got '{other}'"
        ))),
    }
}

pub(crate) fn sense_name(sense: Sense) -> String {
    match sense {
        Sense::Cw => "cw".into(),
        Sense::Ccw => "ccw".into(),
    }
}

/// Planar pulleys (x–y plane).
///
/// On the frame they are centred at the frame anchors; on the platform, at the platform
/// anchors. `sense[i]` is "cw" or "ccw" (seen from +z): the direction in which cable i
/// travels round the pulley on its way from the winch to the platform. `radius` and `sense`
/// are per cable, or one value for all. `end_angle` (platform pulleys only) is the
/// platform-frame angle of the point where the cable ends on the pulley.
#[pyclass(module = "cdpr", frozen, eq, from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPulleys {
    pub(crate) radius: Spread<f64>,
    pub(crate) sense: Spread<String>,
    pub(crate) end_angle: Spread<f64>,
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
                None => Spread::One(-std::f64::consts::FRAC_PI_2),
            },
        })
    }
    #[getter]
    fn radius(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.radius.to_object(py)
    }
    #[getter]
    fn sense(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.sense.to_object(py)
    }
    #[getter]
    fn end_angle(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.end_angle.to_object(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "FixedPulleys(radius={}, sense={}, end_angle={})",
            repr_spread(&self.radius),
            repr_spread(&self.sense).replace('"', "'"),
            repr_spread(&self.end_angle)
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
///
/// On the frame, the frame anchor lies on the swivel axis and `axis` is the direction in
/// which the incoming cable travels along it as it reaches the anchor ((0, 0, 1): the cable
/// comes up from below). On the platform, `axis` is given in the platform frame: the
/// direction in which the cable travels along the platform pulley's swivel axis at its end,
/// the platform anchor. `axis` has shape (3,) for all cables or (n, 3).
#[pyclass(module = "cdpr", frozen, eq, from_py_object)]
#[derive(Clone, Debug, PartialEq)]
pub struct SwivelPulleys {
    pub(crate) radius: Spread<f64>,
    pub(crate) axis: Spread<[f64; 3]>,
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
                None => Spread::One([0.0, 0.0, 1.0]),
            },
        })
    }
    #[getter]
    fn radius(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.radius.to_object(py)
    }
    #[getter]
    fn axis(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        self.axis.to_object(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "SwivelPulleys(radius={}, axis={})",
            repr_spread(&self.radius),
            repr_spread(&self.axis).replace('[', "(").replace(']', ")")
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(py, [me.radius(py)?, me.axis(py)?])?;
        Ok((slf.get_type().into_any(), args))
    }
}

fn vectors(axis: &[[f64; 3]]) -> Vec<Vector3<f64>> {
    axis.iter().map(|a| Vector3::from(*a)).collect()
}

fn arrays(axis: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    axis.iter().map(|a| [a.x, a.y, a.z]).collect()
}

/// A pulley argument as the core's frame pulleys, spread over `n` cables.
pub(crate) fn frame_pulleys(obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<FramePulleys>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(p) = obj.cast::<FixedPulleys>() {
        let p = p.get();
        let sense = p.sense.spread("frame_pulleys.sense", n)?;
        return Ok(Some(FramePulleys::Fixed {
            radius: p.radius.spread("frame_pulleys.radius", n)?,
            sense: sense
                .iter()
                .map(|s| parse_sense("frame_pulleys.sense", s))
                .collect::<PyResult<_>>()?,
        }));
    }
    if let Ok(p) = obj.cast::<SwivelPulleys>() {
        let p = p.get();
        return Ok(Some(FramePulleys::Swivel {
            radius: p.radius.spread("frame_pulleys.radius", n)?,
            axis: vectors(&p.axis.spread("frame_pulleys.axis", n)?),
        }));
    }
    Err(wrong_pulley_type("frame_pulleys", obj))
}

/// A pulley argument as the core's platform pulleys, spread over `n` cables.
pub(crate) fn platform_pulleys(obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<PlatformPulleys>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(p) = obj.cast::<FixedPulleys>() {
        let p = p.get();
        let sense = p.sense.spread("platform_pulleys.sense", n)?;
        return Ok(Some(PlatformPulleys::Fixed {
            radius: p.radius.spread("platform_pulleys.radius", n)?,
            sense: sense
                .iter()
                .map(|s| parse_sense("platform_pulleys.sense", s))
                .collect::<PyResult<_>>()?,
            end_angle: p.end_angle.spread("platform_pulleys.end_angle", n)?,
        }));
    }
    if let Ok(p) = obj.cast::<SwivelPulleys>() {
        let p = p.get();
        return Ok(Some(PlatformPulleys::Swivel {
            radius: p.radius.spread("platform_pulleys.radius", n)?,
            axis: vectors(&p.axis.spread("platform_pulleys.axis", n)?),
        }));
    }
    Err(wrong_pulley_type("platform_pulleys", obj))
}

fn wrong_pulley_type(argument: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    let name = obj.get_type().name().map(|n| n.to_string()).unwrap_or_default();
    PyValueError::new_err(format!(
        "{argument}: expected FixedPulleys, SwivelPulleys or None, got {name}"
    ))
}

/// The core's frame pulleys as a Python object (per-cable values).
pub(crate) fn frame_pulleys_object(py: Python<'_>, pulleys: Option<&FramePulleys>) -> PyResult<Py<PyAny>> {
    Ok(match pulleys {
        None => py.None(),
        Some(FramePulleys::Fixed { radius, sense }) => Py::new(
            py,
            FixedPulleys {
                radius: Spread::Each(radius.clone()),
                sense: Spread::Each(sense.iter().map(|s| sense_name(*s)).collect()),
                end_angle: Spread::One(-std::f64::consts::FRAC_PI_2),
            },
        )?
        .into_any(),
        Some(FramePulleys::Swivel { radius, axis }) => Py::new(
            py,
            SwivelPulleys {
                radius: Spread::Each(radius.clone()),
                axis: Spread::Each(arrays(axis)),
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
                radius: Spread::Each(radius.clone()),
                sense: Spread::Each(sense.iter().map(|s| sense_name(*s)).collect()),
                end_angle: Spread::Each(end_angle.clone()),
            },
        )?
        .into_any(),
        Some(PlatformPulleys::Swivel { radius, axis }) => Py::new(
            py,
            SwivelPulleys {
                radius: Spread::Each(radius.clone()),
                axis: Spread::Each(arrays(axis)),
            },
        )?
        .into_any(),
    })
}
