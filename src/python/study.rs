//! Trajectories and the tracking-error study.

use super::InvalidInputError;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::convert::{batch, matrix, slice, vector, Floats};
use super::robot::{parse_model, PyRobot};
use super::to_py_err;
use crate::study::Tracking;
use crate::trajectory::{self, Path, Plane, Shape};
use crate::{CableModel, Robot};

/// A path from its Python description: (shape, size, centre, plane).
pub(crate) fn make_path(shape: &str, size: f64, centre: [f64; 3], plane: &str) -> PyResult<Path> {
    let plane = Plane::from_name(plane)
        .ok_or_else(|| InvalidInputError::new_err(format!("plane: expected 'xy', 'xz' or 'yz', got '{plane}'")))?;
    let shape = match shape {
        "circle" => Shape::Circle { diameter: size },
        "rhombus" => Shape::Rhombus { side: size },
        other => {
            return Err(InvalidInputError::new_err(format!(
                "shape: expected 'circle' or 'rhombus', got '{other}'"
            )))
        }
    };
    Path::new(Vector3::from(centre), plane, shape).map_err(|e| to_py_err(e.into()))
}

/// `vec![value; n]`, or a `MemoryError` instead of aborting when the memory is not there.
pub(crate) fn try_filled<T: Clone>(value: T, n: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|e| pyo3::exceptions::PyMemoryError::new_err(format!("{n} samples: {e}")))?;
    v.resize(n, value);
    Ok(v)
}

fn points_to_array<'py>(py: Python<'py>, points: &[Vector3<f64>]) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((points.len(), 3), |(i, k)| points[i][k]).into_pyarray(py)
}

/// Samples a path under the Bézier time law: (time, positions, velocities, accelerations).
#[pyfunction]
#[allow(clippy::type_complexity)]
pub(crate) fn sample_path<'py>(
    py: Python<'py>,
    shape: &str,
    size: f64,
    centre: [f64; 3],
    plane: &str,
    duration: f64,
    rate: f64,
) -> PyResult<(
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
)> {
    let path = make_path(shape, size, centre, plane)?;
    let n = trajectory::sample_count(duration, rate).map_err(|e| to_py_err(e.into()))?;
    let mut time = try_filled(0.0, n)?;
    let (mut pos, mut vel, mut acc) = (
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
    );
    trajectory::sample(&path, duration, rate, &mut time, &mut pos, &mut vel, &mut acc)
        .map_err(|e| to_py_err(e.into()))?;
    Ok((
        PyArray1::from_vec(py, time),
        points_to_array(py, &pos),
        points_to_array(py, &vel),
        points_to_array(py, &acc),
    ))
}

/// Distance of each point (N, 3) to the path.
#[pyfunction]
pub(crate) fn path_distance<'py>(
    py: Python<'py>,
    shape: &str,
    size: f64,
    centre: [f64; 3],
    plane: &str,
    points: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let path = make_path(shape, size, centre, plane)?;
    let points = batch("points", points, 3)?;
    let out: Vec<f64> = slice(&points)
        .chunks_exact(3)
        .map(|p| path.distance(&Vector3::new(p[0], p[1], p[2])))
        .collect();
    Ok(PyArray1::from_vec(py, out))
}

/// The Python description of a path: (shape, size, centre, plane).
pub(crate) type PathArgument = Option<(String, f64, [f64; 3], String)>;

/// The inputs of a tracking call: the controller's cable model, home (dof,), the desired poses
/// (N, dof) and the reference path.
pub(crate) struct TrackingInput<'py> {
    pub controller: CableModel,
    pub home: Floats<'py>,
    pub desired: Floats<'py>,
    pub path: Option<Path>,
}

impl<'py> TrackingInput<'py> {
    pub(crate) fn parse(
        robot: &Robot,
        desired: &Bound<'py, PyAny>,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
        path: &PathArgument,
    ) -> PyResult<Self> {
        let controller = parse_model(controller_model)?;
        let dof = robot.dof();
        let home = vector("home", home, dof)?;
        let desired = batch("desired", desired, dof)?;
        let path = match path {
            Some((shape, size, centre, plane)) => Some(make_path(shape, *size, *centre, plane)?),
            None => None,
        };
        Ok(TrackingInput {
            controller,
            home,
            desired,
            path,
        })
    }
}

/// A tracking result as a dict of arrays: `actual` (N, dof), `error`, `path_error`,
/// `converged`, `residual` (N) and, with `iterations`, the iterations (N).
pub(crate) fn tracking_dict<'py>(
    py: Python<'py>,
    dof: usize,
    tracking: Tracking,
    iterations: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let samples = tracking.error.len();
    let result = PyDict::new(py);
    result.set_item("actual", matrix(py, samples, dof, tracking.actual)?)?;
    result.set_item("error", PyArray1::from_vec(py, tracking.error))?;
    result.set_item("path_error", PyArray1::from_vec(py, tracking.path_error))?;
    result.set_item("converged", PyArray1::from_vec(py, tracking.converged))?;
    result.set_item("residual", PyArray1::from_vec(py, tracking.residual))?;
    if iterations {
        result.set_item("iterations", PyArray1::from_vec(py, tracking.iterations))?;
    }
    Ok(result)
}

#[pymethods]
impl PyRobot {
    /// Tracking-error study on desired poses (N, dof). `path` = (shape, size, centre, plane).
    /// FK is the least-squares fit of the real robot, so any residual is accepted (and reported).
    #[pyo3(signature = (desired, home, controller_model, path, tol, max_iterations))]
    #[allow(clippy::too_many_arguments)]
    fn _track<'py>(
        &self,
        py: Python<'py>,
        desired: &Bound<'py, PyAny>,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
        path: PathArgument,
        tol: f64,
        max_iterations: super::convert::Int,
    ) -> PyResult<Bound<'py, PyDict>> {
        let input = TrackingInput::parse(&self.robot, desired, home, controller_model, &path)?;
        let (controller, path, dof) = (input.controller, input.path, self.robot.dof());
        let (home, flat) = (slice(&input.home), slice(&input.desired));
        let mut options = super::robot::fk_options(Some(tol), Some(max_iterations.0), None)?;
        options.max_residual = f64::INFINITY;
        let samples = flat.len() / dof;
        let robot = &*self.robot;
        let tracking = py
            .detach(|| {
                let mut data = robot.data();
                let mut out = Tracking::with_capacity(samples, dof);
                robot
                    .track_mut(flat, home, controller, path.as_ref(), &options, &mut data, &mut out)
                    .map(|_| out)
            })
            .map_err(to_py_err)?;
        tracking_dict(py, dof, tracking, false)
    }
}
