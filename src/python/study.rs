//! Trajectories and the tracking-error study.

use numpy::PyArray1;
use pyo3::prelude::*;

use super::args::parse_model;
use super::args::{batch, slice, vector, Floats};
use super::robot::PyRobot;
use super::study_results::{TrackingResult, Trajectory};
use super::to_py_err;
use crate::study::Tracking;
use crate::trajectory::Path;
use crate::{CableModel, Robot};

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
    /// Tracking-error study along a trajectory (backs `cdpr.tracking_error`).
    #[pyo3(signature = (trajectory, home, controller_model, tol, max_iterations))]
    fn _track<'py>(
        &self,
        py: Python<'py>,
        trajectory: &Bound<'py, Trajectory>,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
        #[pyo3(from_py_with = super::args::float_arg::tol)] tol: f64,
        #[pyo3(from_py_with = super::args::int_arg::max_iterations)] max_iterations: i64,
    ) -> PyResult<(TrackingResult, Bound<'py, PyArray1<bool>>)> {
        let trajectory = trajectory.get();
        let input = TrackingInput::parse(py, &self.robot, trajectory, home, controller_model)?;
        let (controller, path, dof) = (input.controller, input.path, self.robot.dof());
        let (home, flat) = (slice(&input.home), slice(&input.desired));
        let mut options = super::args::fk_options(&self.robot, Some(tol), Some(max_iterations), None)?;
        options.max_residual = f64::INFINITY;
        let samples = flat.len() / dof;
        let robot = &*self.robot;
        let tracking = py
            .detach(|| {
                let mut data = robot.data();
                let mut out = Tracking::try_with_capacity(samples, dof)?;
                robot
                    .track_mut(flat, home, controller, path.as_ref(), &options, &mut data, &mut out)
                    .map(|_| out)
            })
            .map_err(to_py_err)?;
        trajectory.tracking_result(py, tracking)
    }
}
