//! `simulate_loop` and `ClosedLoopResult`: the closed loop from Python, one call into Rust.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;

use super::args::{floats, read_only, shape_text, slice, try_copied};
use super::plant::PyPlant;
use super::signals::{PyCommand, PyMeasurement, PyReference};
use super::{to_py_err, InvalidInputError};
use crate::closed_loop::{simulate_loop as core_loop, ClosedLoopRun, LoopOptions, ReferenceSamples};
use crate::error::{CdprError, Result};
use crate::signals::{Command, Controller, DriveMode, Measurement, Reference};

/// A controller written in Python: any object with `step(measurement, reference, dt)` returning
/// a `Command` (or an (n,) array in the plant's drive unit), and optionally `reset(pose)`. It
/// runs with the GIL taken for each step.
struct PythonController {
    object: Py<PyAny>,
    n: usize,
    dof: usize,
    mode: DriveMode,
}

impl PythonController {
    fn call(
        &mut self,
        measurement: &Measurement,
        reference: &Reference,
        dt: f64,
        command: &mut Command,
    ) -> PyResult<()> {
        Python::attach(|py| {
            let m = Py::new(py, PyMeasurement::from_core(measurement))?;
            let r = Py::new(py, PyReference::from_core(reference))?;
            let out = self.object.bind(py).call_method1("step", (m, r, dt))?;
            if let Ok(c) = out.cast::<PyCommand>() {
                let c = c.get().core();
                if c.n_cables() != self.n || c.mode != self.mode {
                    return Err(InvalidInputError::new_err(format!(
                        "controller.step: returned a '{}' command of {} cables, the plant takes '{}' for {}",
                        c.mode.name(),
                        c.n_cables(),
                        self.mode.name(),
                        self.n
                    )));
                }
                command.clone_from(c);
            } else {
                let values = super::args::vector("controller.step()", &out, self.n)?;
                command.values.copy_from_slice(slice(&values));
                command.mode = self.mode;
            }
            Ok(())
        })
    }
}

impl Controller for PythonController {
    fn n_cables(&self) -> usize {
        self.n
    }
    fn dof(&self) -> usize {
        self.dof
    }
    fn mode(&self) -> DriveMode {
        self.mode
    }
    fn step(&mut self, measurement: &Measurement, reference: &Reference, dt: f64, command: &mut Command) -> Result<()> {
        self.call(measurement, reference, dt, command)
            .map_err(|e| CdprError::invalid("controller", format!("the Python controller's step failed: {e}")))
    }
    fn reset(&mut self, pose: &[f64]) -> Result<()> {
        Python::attach(|py| {
            let object = self.object.bind(py);
            if object.hasattr("reset")? {
                object.call_method1("reset", (read_only(PyArray1::from_slice(py, pose)),))?;
            }
            Ok::<_, PyErr>(())
        })
        .map_err(|e| CdprError::invalid("controller", format!("the Python controller's reset failed: {e}")))
    }
}

/// Whether `obj` is one of `cdpr.controllers`' Rust controllers.
fn is_rust_controller(obj: &Bound<'_, PyAny>) -> bool {
    use super::controllers::{PyComputedTorque, PyImpedance, PyJointPid};
    obj.cast::<PyComputedTorque>().is_ok() || obj.cast::<PyJointPid>().is_ok() || obj.cast::<PyImpedance>().is_ok()
}

/// One (N, width) array attribute of the reference, as a flat vector.
fn reference_rows(reference: &Bound<'_, PyAny>, name: &str, width: usize) -> PyResult<Vec<f64>> {
    let attribute = reference.getattr(name).map_err(|_| {
        InvalidInputError::new_err(format!(
            "reference: expected a Trajectory (time, poses, velocities, accelerations), it has no '{name}'"
        ))
    })?;
    let argument = format!("reference.{name}");
    let array = floats(&argument, &attribute)?;
    let ok = match array.shape() {
        [_] => width == 1,
        [_, w] => *w == width,
        _ => false,
    };
    if !ok {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape (N, {width}) for the plant's motion, got {}",
            shape_text(array.shape())
        )));
    }
    try_copied(slice(&array))
}

/// The result of a closed-loop simulation.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct ClosedLoopResult {
    pub samples: usize,
    pub time: Py<PyAny>,
    pub poses: Py<PyAny>,
    pub estimates: Py<PyAny>,
    pub references: Py<PyAny>,
    pub tensions: Py<PyAny>,
    pub unstrained_lengths: Py<PyAny>,
    pub commands: Py<PyAny>,
    pub torques: Py<PyAny>,
    pub slack: Py<PyAny>,
    pub saturated: Py<PyAny>,
    pub fk_missed: Py<PyAny>,
    pub feasible: Py<PyAny>,
    pub safe_stop: Py<PyAny>,
    pub controller_time: Py<PyAny>,
    pub position_error: Py<PyAny>,
    pub orientation_error: Py<PyAny>,
    pub position_error_max: f64,
    pub position_error_rms: f64,
    pub orientation_error_max: f64,
    pub tension_max: f64,
    pub tension_min: f64,
    pub t_min: Py<PyAny>,
    pub t_max: Py<PyAny>,
    pub slack_events: u64,
    pub infeasible_steps: usize,
    pub saturated_steps: usize,
    pub fk_misses: usize,
    pub controller_time_mean: f64,
    pub controller_time_max: f64,
    pub control_rate: f64,
    pub plant_rate: f64,
    pub drive: String,
}

fn rows<'py, T: numpy::Element + Copy>(py: Python<'py>, rows: usize, cols: usize, flat: &[T]) -> PyResult<Py<PyAny>> {
    let array = Array2::from_shape_vec((rows, cols), try_copied(flat)?)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?
        .into_pyarray(py);
    Ok(read_only(array).into_any().unbind())
}

fn column<'py, T: numpy::Element + Copy>(py: Python<'py>, values: &[T]) -> PyResult<Py<PyAny>> {
    Ok(read_only(PyArray1::from_vec(py, try_copied(values)?))
        .into_any()
        .unbind())
}

impl ClosedLoopResult {
    fn new(py: Python<'_>, run: &ClosedLoopRun, plant: &PyPlant, control_rate: f64) -> PyResult<ClosedLoopResult> {
        let (samples, dof, n) = (run.samples, run.dof, run.n);
        let robot = plant.core.robot();
        let mean = run.controller_time.iter().sum::<f64>() / samples as f64;
        Ok(ClosedLoopResult {
            samples,
            time: column(py, &run.time)?,
            poses: rows(py, samples, dof, &run.poses)?,
            estimates: rows(py, samples, dof, &run.estimates)?,
            references: rows(py, samples, dof, &run.references)?,
            tensions: rows(py, samples, n, &run.tensions)?,
            unstrained_lengths: rows(py, samples, n, &run.unstrained_lengths)?,
            commands: rows(py, samples, n, &run.commands)?,
            torques: rows(py, samples, n, &run.torques)?,
            slack: rows(py, samples, n, &run.slack)?,
            saturated: column(py, &run.saturated)?,
            fk_missed: column(py, &run.fk_missed)?,
            feasible: column(py, &run.feasible)?,
            safe_stop: column(py, &run.safe_stop)?,
            controller_time: column(py, &run.controller_time)?,
            position_error: column(py, &run.position_error)?,
            orientation_error: column(py, &run.orientation_error)?,
            position_error_max: run.position_error_max(),
            position_error_rms: run.position_error_rms(),
            orientation_error_max: run.orientation_error_max(),
            tension_max: run.tension_max(),
            tension_min: run.tension_min(),
            t_min: column(py, robot.tension_min())?,
            t_max: column(py, robot.tension_max())?,
            slack_events: run.slack_events,
            infeasible_steps: run.infeasible_steps(),
            saturated_steps: run.saturated_steps(),
            fk_misses: run.fk_missed.iter().filter(|m| **m).count(),
            controller_time_mean: mean,
            controller_time_max: run.controller_time.iter().fold(0.0, |a, &b| a.max(b)),
            control_rate,
            plant_rate: plant.core.plant_rate(),
            drive: plant.core.spec().drive.name().to_string(),
        })
    }
}

#[pymethods]
impl ClosedLoopResult {
    /// Plots a closed-loop run (matplotlib).
    #[pyo3(signature = (path=None, **kwargs))]
    fn plot<'py>(
        slf: &Bound<'py, Self>,
        path: Option<&Bound<'py, PyAny>>,
        kwargs: Option<&Bound<'py, pyo3::types::PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let py = slf.py();
        py.import("cdpr.plot")?
            .getattr("closed_loop")?
            .call((slf, path), kwargs)
    }

    fn __repr__(&self) -> String {
        format!(
            "ClosedLoopResult(samples={}, position_error_max={:e}, position_error_rms={:e}, orientation_error_max={:e}, tension_min={}, tension_max={}, slack_events={}, infeasible_steps={}, fk_misses={})",
            self.samples,
            self.position_error_max,
            self.position_error_rms,
            self.orientation_error_max,
            self.tension_min,
            self.tension_max,
            self.slack_events,
            self.infeasible_steps,
            self.fk_misses
        )
    }
}

/// Simulates the robot under a controller in closed loop.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, *, control_rate=1000.0, plant_rate=None, disturbance=None, start=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_loop(
    py: Python<'_>,
    plant: &Bound<'_, PyPlant>,
    controller: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = super::args::float_arg::control_rate)] control_rate: f64,
    #[pyo3(from_py_with = super::args::optional_float::plant_rate)] plant_rate: Option<f64>,
    disturbance: Option<&Bound<'_, PyAny>>,
    start: Option<&Bound<'_, PyAny>>,
) -> PyResult<ClosedLoopResult> {
    let (dof, n, drive, motion) = {
        let p = plant
            .try_borrow()
            .map_err(|_| InvalidInputError::new_err("plant: in use by another call"))?;
        (
            p.core.dof(),
            p.core.n_cables(),
            p.core.spec().drive,
            p.core.robot().motion(),
        )
    };
    if let Ok(name) = reference.getattr("motion").and_then(|m| m.extract::<String>()) {
        if name != motion.name() {
            return Err(InvalidInputError::new_err(format!(
                "reference: a trajectory of motion '{name}' for a plant of motion '{}'",
                motion.name()
            )));
        }
    }
    let time_attr = reference.getattr("time").map_err(|_| {
        InvalidInputError::new_err("reference: expected a Trajectory (time, poses, velocities, accelerations)")
    })?;
    let time_array = floats("reference.time", &time_attr)?;
    if time_array.ndim() != 1 {
        return Err(InvalidInputError::new_err(format!(
            "reference.time: expected shape (N,), got {}",
            shape_text(time_array.shape())
        )));
    }
    let time = try_copied(slice(&time_array))?;
    let poses = reference_rows(reference, "poses", dof)?;
    let velocities = reference_rows(reference, "velocities", dof)?;
    let accelerations = reference_rows(reference, "accelerations", dof)?;
    let disturbance = match disturbance.filter(|d| !d.is_none()) {
        None => None,
        Some(d) => {
            let array = floats("disturbance", d)?;
            match array.shape() {
                [w] if *w == dof => {}
                [_, w] if *w == dof => {}
                shape => {
                    return Err(InvalidInputError::new_err(format!(
                        "disturbance: expected shape ({dof},) or (N, {dof}) (one row per control instant), got {}",
                        shape_text(shape)
                    )))
                }
            }
            Some(try_copied(slice(&array))?)
        }
    };
    let start = super::args::optional_vector("start", start, dof)?.map(|s| (slice(&s).to_vec(), vec![0.0; dof]));
    let options = LoopOptions {
        control_rate,
        plant_rate,
        start,
    };
    let mut p = plant
        .try_borrow_mut()
        .map_err(|_| InvalidInputError::new_err("plant: in use by another call"))?;
    let samples = ReferenceSamples {
        time: &time,
        poses: &poses,
        velocities: &velocities,
        accelerations: &accelerations,
    };
    let core = &mut p.core;
    let run = if is_rust_controller(controller) {
        super::controllers::with_controller(controller, |c| {
            py.detach(|| core_loop(core, c, &samples, disturbance.as_deref(), &options))
        })?
    } else {
        if !controller.hasattr("step")? {
            return Err(InvalidInputError::new_err(
                "controller: expected a cdpr.controllers controller or an object with step(measurement, reference, dt)",
            ));
        }
        let mode = match controller.getattr("mode").and_then(|m| m.extract::<String>()) {
            Ok(name) => super::signals::parse_mode(&name)?,
            Err(_) => drive,
        };
        let mut python_controller = PythonController {
            object: controller.clone().unbind(),
            n,
            dof,
            mode,
        };
        py.detach(|| core_loop(core, &mut python_controller, &samples, disturbance.as_deref(), &options))
    }
    .map_err(to_py_err)?;
    ClosedLoopResult::new(py, &run, &p, control_rate)
}
