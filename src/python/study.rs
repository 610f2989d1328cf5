//! Trajectories and the tracking-error study.

use super::InvalidInputError;
use nalgebra::Vector3;
use numpy::PyArray1;
use pyo3::prelude::*;

use super::convert::{batch, slice, vector, Floats};
use super::robot::{parse_model, PyRobot};
use super::study_results::{TrackingResult, Trajectory};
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

/// Samples of `path` under the Bézier time law: (time, positions, velocities, accelerations).
#[allow(clippy::type_complexity)]
pub(crate) fn sampled(
    path: &Path,
    duration: f64,
    rate: f64,
) -> PyResult<(Vec<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>, Vec<Vector3<f64>>)> {
    let n = trajectory::sample_count(duration, rate).map_err(|e| to_py_err(e.into()))?;
    let mut time = try_filled(0.0, n)?;
    let (mut pos, mut vel, mut acc) = (
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
    );
    trajectory::sample(path, duration, rate, &mut time, &mut pos, &mut vel, &mut acc)
        .map_err(|e| to_py_err(e.into()))?;
    Ok((time, pos, vel, acc))
}

/// The inputs of a tracking call along a trajectory: the controller's cable model, home (dof,),
/// the desired poses (N, dof, the trajectory's) and the reference path.
pub(crate) struct TrackingInput<'py> {
    pub controller: CableModel,
    pub home: Floats<'py>,
    pub desired: Floats<'py>,
    pub path: Option<Path>,
}

impl<'py> TrackingInput<'py> {
    pub(crate) fn parse(
        py: Python<'py>,
        robot: &Robot,
        trajectory: &Trajectory,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
    ) -> PyResult<Self> {
        let controller = parse_model(controller_model)?;
        let dof = robot.dof();
        let home = vector("home", home, dof)?;
        let desired = batch("desired", trajectory.poses.bind(py), dof)?;
        let path = Some(trajectory.path(py)?);
        Ok(TrackingInput {
            controller,
            home,
            desired,
            path,
        })
    }
}

#[pymethods]
impl PyRobot {
    /// Tracking-error study along `trajectory` (its poses are the desired ones, its path the
    /// reference): the result and the per-sample convergence of FK (`cdpr.tracking_error`
    /// raises when a sample did not converge). FK is the least-squares fit of the real robot,
    /// so any residual is accepted (and reported).
    #[pyo3(signature = (trajectory, home, controller_model, tol, max_iterations))]
    fn _track<'py>(
        &self,
        py: Python<'py>,
        trajectory: &Bound<'py, Trajectory>,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
        tol: f64,
        max_iterations: super::convert::Int,
    ) -> PyResult<(TrackingResult, Bound<'py, PyArray1<bool>>)> {
        let trajectory = trajectory.get();
        let input = TrackingInput::parse(py, &self.robot, trajectory, home, controller_model)?;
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
        trajectory.tracking_result(py, tracking)
    }
}
