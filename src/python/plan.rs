//! `cdpr.plan`: time-optimal re-timing of a path within the tension limits (core: `crate::plan`).
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::sync::Arc;

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use super::args::{float, floats, int, parse_model, shape_text, slice, try_filled};
use super::names::parse_method;
use super::robot::PyRobot;
use super::study_results::Trajectory;
use super::{to_py_err, ConvergenceError, InfeasibleError, InvalidInputError};
use crate::model::Robot;
use crate::plan::{self as core, PlanError, PlanOptions, SplinePath};

fn plan_err(e: PlanError) -> PyErr {
    let message = e.to_string();
    match e {
        PlanError::Core(c) => to_py_err(c),
        PlanError::Infeasible { .. } | PlanError::Speed { .. } => InfeasibleError::new_err(message),
        PlanError::Unbounded { .. } => InvalidInputError::new_err(message),
        PlanError::NotConverged { .. } => ConvergenceError::new_err(message),
    }
}

/// Limits from None, a scalar (every entry) or a (len,) array.
fn limits(argument: &str, obj: Option<&Bound<'_, PyAny>>, len: usize) -> PyResult<Option<Vec<f64>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let array = floats(argument, obj)?;
    let values = match array.shape() {
        [] => vec![slice(&array)[0]; len],
        [m] if *m == len => slice(&array).to_vec(),
        shape => {
            return Err(InvalidInputError::new_err(format!(
                "{argument}: expected a scalar or shape ({len},), got shape {}",
                shape_text(shape)
            )))
        }
    };
    if let Some(i) = values.iter().position(|v| !(*v > 0.0)) {
        return Err(InvalidInputError::new_err(format!(
            "{argument}[{i}]: limits must be > 0, got {}",
            values[i]
        )));
    }
    Ok(Some(values))
}

/// The geometric path of a plan.
#[pyclass(module = "cdpr._core", name = "PlanPath", frozen)]
pub struct PyPlanPath {
    pub(crate) path: SplinePath,
}

#[pymethods]
impl PyPlanPath {
    /// The path and its derivatives at s.
    fn evaluate<'py>(&self, py: Python<'py>, s: &Bound<'py, PyAny>) -> PyResult<(Py<PyAny>, Py<PyAny>, Py<PyAny>)> {
        let array = floats("s", s)?;
        let values = slice(&array);
        if let Some(k) = values.iter().position(|v| !v.is_finite()) {
            return Err(InvalidInputError::new_err(format!(
                "s[{k}]: must be finite, got {}",
                values[k]
            )));
        }
        let dof = self.path.dof();
        let count = values.len();
        let size = count.saturating_mul(dof);
        let (mut q, mut dq, mut ddq) = (try_filled(0.0, size)?, try_filled(0.0, size)?, try_filled(0.0, size)?);
        for (k, &sk) in values.iter().enumerate() {
            let span = k * dof..(k + 1) * dof;
            self.path
                .evaluate(sk, &mut q[span.clone()], &mut dq[span.clone()], &mut ddq[span]);
        }
        let shape = match array.ndim() {
            0 => None,
            1 => Some(count),
            _ => {
                return Err(InvalidInputError::new_err(format!(
                    "s: expected a scalar or shape (N,), got shape {}",
                    shape_text(array.shape())
                )))
            }
        };
        let wrap = |v: Vec<f64>| -> PyResult<Py<PyAny>> {
            Ok(match shape {
                None => PyArray1::from_vec(py, v).into_any().unbind(),
                Some(n) => Array2::from_shape_vec((n, dof), v)
                    .map_err(|e| InvalidInputError::new_err(e.to_string()))?
                    .into_pyarray(py)
                    .into_any()
                    .unbind(),
            })
        };
        Ok((wrap(q)?, wrap(dq)?, wrap(ddq)?))
    }

    /// The knots, one per waypoint.
    #[getter]
    fn knots<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.path.knots())
    }

    /// The waypoints.
    #[getter]
    fn waypoints<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let dof = self.path.dof();
        let rows = self.path.waypoints().len() / dof;
        Ok(Array2::from_shape_vec((rows, dof), self.path.waypoints().to_vec())
            .map_err(|e| InvalidInputError::new_err(e.to_string()))?
            .into_pyarray(py)
            .into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "PlanPath(waypoints={}, dof={})",
            self.path.knots().len(),
            self.path.dof()
        )
    }
}

/// A time-optimal plan.
#[pyclass(module = "cdpr._core", name = "Plan", frozen)]
pub struct PyPlan {
    robot: Arc<Robot>,
    plan: core::Plan,
    /// The Trajectory it re-times, if any (its shape, size, centre and plane go to the output).
    source: Option<Py<Trajectory>>,
}

/// Samples of a plan.
#[pyclass(module = "cdpr._core", frozen, get_all)]
pub struct PlannedTrajectory {
    pub time: Py<PyAny>,
    pub poses: Py<PyAny>,
    pub velocities: Py<PyAny>,
    pub accelerations: Py<PyAny>,
    pub tensions: Py<PyAny>,
    pub lengths: Py<PyAny>,
    pub cable_speeds: Py<PyAny>,
    /// The path parameter at each sample.
    pub s: Py<PyAny>,
    pub speed: Py<PyAny>,
    pub path_acceleration: Py<PyAny>,
    pub duration: f64,
    /// Tightening rounds of the verification.
    pub refinements: usize,
    pub method: String,
    pub trajectory: Py<Trajectory>,
    /// The plan these samples come from.
    pub plan: Py<PyPlan>,
}

#[pymethods]
impl PlannedTrajectory {
    fn __repr__(&self) -> String {
        format!(
            "PlannedTrajectory(duration={}, method='{}', refinements={})",
            self.duration, self.method, self.refinements
        )
    }
}

#[pymethods]
impl PyPlan {
    #[getter]
    fn duration(&self) -> f64 {
        self.plan.duration()
    }

    /// The grid s_i.
    #[getter]
    fn grid<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plan.grid)
    }

    /// The path speed at each grid point.
    #[getter]
    fn speed<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plan.speed)
    }

    /// The path acceleration on each interval.
    #[getter]
    fn path_acceleration<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plan.acceleration)
    }

    /// The time at each grid point.
    #[getter]
    fn times<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plan.times)
    }

    /// The controllable sets of the path speed.
    #[getter]
    fn controllable<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let flat: Vec<f64> = self
            .plan
            .controllable
            .iter()
            .flat_map(|&(lo, hi)| [lo.max(0.0).sqrt(), hi.max(0.0).sqrt()])
            .collect();
        Ok(Array2::from_shape_vec((self.plan.grid.len(), 2), flat)
            .map_err(|e| InvalidInputError::new_err(e.to_string()))?
            .into_pyarray(py)
            .into_any())
    }

    /// The velocity limit curve.
    #[getter]
    fn speed_limit<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.plan.speed_limit)
    }

    #[getter]
    fn path(&self) -> PyPlanPath {
        PyPlanPath {
            path: self.plan.path.clone(),
        }
    }

    #[getter]
    fn model(&self) -> &'static str {
        self.plan.options.model.name()
    }

    /// Samples the plan.
    #[pyo3(signature = (rate=None, *, method="exact"))]
    fn sample(&self, py: Python<'_>, rate: Option<&Bound<'_, PyAny>>, method: &str) -> PyResult<PlannedTrajectory> {
        let rate = rate.map_or(Ok(1000.0), |r| float("rate", r))?;
        let method_kind = parse_method(method)?;
        let robot = Arc::clone(&self.robot);
        let plan = &self.plan;
        let (sampled, out) = py.detach(|| plan.sample(&robot, rate, method_kind)).map_err(plan_err)?;
        let (dof, n) = (robot.dof(), robot.n_cables());
        let count = out.time.len();
        let rows = |v: Vec<f64>, w: usize| -> PyResult<Py<PyAny>> {
            Ok(Array2::from_shape_vec((count, w), v)
                .map_err(|e| InvalidInputError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any()
                .unbind())
        };
        let vector = |v: Vec<f64>| PyArray1::from_vec(py, v).into_any().unbind();
        let poses = rows(out.poses, dof)?;
        let velocities = rows(out.velocities, dof)?;
        let accelerations = rows(out.accelerations, dof)?;
        let time = vector(out.time);
        let (shape, size, centre, plane) = match &self.source {
            Some(t) => {
                let t = t.get();
                (t.shape.clone(), t.size, t.centre.clone_ref(py), t.plane.clone())
            }
            None => {
                let first = plan.path.waypoints()[..dof].to_vec();
                ("path".to_string(), 0.0, vector(first), "xy".to_string())
            }
        };
        let trajectory = Py::new(
            py,
            Trajectory {
                time: time.clone_ref(py),
                poses: poses.clone_ref(py),
                velocities: velocities.clone_ref(py),
                accelerations: accelerations.clone_ref(py),
                shape,
                size,
                centre,
                plane,
                motion: robot.motion().name().to_string(),
            },
        )?;
        Ok(PlannedTrajectory {
            time,
            poses,
            velocities,
            accelerations,
            tensions: rows(out.tensions, n)?,
            lengths: rows(out.lengths, n)?,
            cable_speeds: rows(out.cable_speeds, n)?,
            s: vector(out.s),
            speed: vector(out.speed),
            path_acceleration: vector(out.path_acceleration),
            duration: sampled.duration(),
            refinements: out.refinements,
            method: method.to_string(),
            trajectory,
            plan: Py::new(
                py,
                PyPlan {
                    robot: Arc::clone(&robot),
                    plan: sampled,
                    source: self.source.as_ref().map(|t| t.clone_ref(py)),
                },
            )?,
        })
    }

    fn __repr__(&self) -> String {
        format!(
            "Plan(duration={}, grid={}, model='{}')",
            self.plan.duration(),
            self.plan.grid.len(),
            self.plan.options.model.name()
        )
    }
}

/// Plans a time-optimal trajectory.
#[pyfunction]
#[pyo3(signature = (robot, path, *, model="point", grid=None, velocity_limits=None, acceleration_limits=None, cable_speed_limits=None, tension_rate_limits=None, wrench=None, start_speed=None, end_speed=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn plan(
    py: Python<'_>,
    robot: &Bound<'_, PyRobot>,
    path: &Bound<'_, PyAny>,
    model: &str,
    grid: Option<&Bound<'_, PyAny>>,
    velocity_limits: Option<&Bound<'_, PyAny>>,
    acceleration_limits: Option<&Bound<'_, PyAny>>,
    cable_speed_limits: Option<&Bound<'_, PyAny>>,
    tension_rate_limits: Option<&Bound<'_, PyAny>>,
    wrench: Option<&Bound<'_, PyAny>>,
    start_speed: Option<&Bound<'_, PyAny>>,
    end_speed: Option<&Bound<'_, PyAny>>,
) -> PyResult<PyPlan> {
    let grid = match grid {
        Some(g) => int("grid", g)?,
        None => 1000,
    };
    let speed = |name: &str, v: Option<&Bound<'_, PyAny>>| v.map_or(Ok(0.0), |v| float(name, v));
    let (start_speed, end_speed) = (speed("start_speed", start_speed)?, speed("end_speed", end_speed)?);
    let robot = Arc::clone(&robot.get().robot);
    let (dof, n) = (robot.dof(), robot.n_cables());
    let grid = usize::try_from(grid)
        .ok()
        .filter(|g| (2..=core::MAX_GRID).contains(g))
        .ok_or_else(|| {
            InvalidInputError::new_err(format!("grid: must be 2 ..= {} points, got {grid}", core::MAX_GRID))
        })?;
    let (waypoints, source) = match path.cast::<Trajectory>() {
        Ok(t) => {
            let me = t.get();
            if me.motion != robot.motion().name() {
                return Err(InvalidInputError::new_err(format!(
                    "path: a Trajectory of motion {} for a robot of motion {}",
                    me.motion,
                    robot.motion().name()
                )));
            }
            let time = floats("path.time", me.time.bind(py))?;
            if let Some(k) = slice(&time).windows(2).position(|w| !(w[1] > w[0])) {
                return Err(InvalidInputError::new_err(format!(
                    "path: the Trajectory's time is not increasing at sample {}",
                    k + 1
                )));
            }
            (floats("path.poses", me.poses.bind(py))?, Some(t.clone().unbind()))
        }
        Err(_) => (floats("path", path)?, None),
    };
    match waypoints.shape() {
        [_, w] if *w == dof => {}
        shape => {
            return Err(InvalidInputError::new_err(format!(
                "path: expected (K, {dof}) waypoints for motion {}, got shape {}",
                robot.motion().name(),
                shape_text(shape)
            )))
        }
    }
    let external = match wrench.filter(|w| !w.is_none()) {
        Some(w) => {
            let array = super::args::vector("wrench", w, dof)?;
            Some(slice(&array).to_vec())
        }
        None => None,
    };
    let options = PlanOptions {
        model: parse_model(model)?,
        grid,
        velocity_limits: limits("velocity_limits", velocity_limits, dof)?,
        acceleration_limits: limits("acceleration_limits", acceleration_limits, dof)?,
        cable_speed_limits: limits("cable_speed_limits", cable_speed_limits, n)?,
        tension_rate_limits: limits("tension_rate_limits", tension_rate_limits, n)?,
        external,
        start_speed,
        end_speed,
    };
    let spline = SplinePath::new(robot.motion(), slice(&waypoints)).map_err(to_py_err)?;
    let plan = py.detach(|| core::plan(&robot, spline, &options)).map_err(plan_err)?;
    Ok(PyPlan { robot, plan, source })
}
