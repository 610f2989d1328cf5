//! `ControlLoop`: the fused loop step from Python, one FFI call writing into arrays it owns.

use std::sync::Arc;

use super::InvalidInputError;
use numpy::{PyArray1, PyArrayDescrMethods, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::{PyTraverseError, PyVisit};

use super::args::{fk_options, parse_model};
use super::args::{optional_vector, read_only, slice, vector};
use super::names::parse_method;
use super::robot::PyRobot;
use super::to_py_err;
use crate::control::{ControlLoop as CoreLoop, LoopSettings};

/// A control loop for one robot.
#[pyclass(module = "cdpr")]
pub struct ControlLoop {
    core: CoreLoop,
    robot: Py<PyRobot>,
    pose: Py<PyArray1<f64>>,
    tensions: Py<PyArray1<f64>>,
    lengths: Py<PyArray1<f64>>,
    angles: Py<PyArray1<f64>>,
    state: Option<Py<LoopState>>,
}

/// The outputs of a `ControlLoop`'s last step.
#[pyclass(module = "cdpr", frozen)]
pub struct LoopState {
    owner: Py<ControlLoop>,
}

fn owned_array(py: Python<'_>, values: &[f64]) -> Py<PyArray1<f64>> {
    read_only(PyArray1::from_slice(py, values)).unbind()
}

/// Copies into an array this loop owns (read-only to its users). A user can still change a
/// returned array in place (its `dtype`, `shape` or `strides`, `resize(refcheck=False)`): such an
/// array is left to the user and replaced by a new one, so the next step always works.
fn refresh(py: Python<'_>, array: &mut Py<PyArray1<f64>>, values: &[f64]) {
    let intact = {
        let a = array.bind(py);
        a.ndim() == 1
            && a.len() == values.len()
            && a.is_c_contiguous()
            && a.dtype().is_equiv_to(&numpy::dtype::<f64>(py))
    };
    if intact {
        // SAFETY: checked just above: a 1-D, C-contiguous float64 array of this length; the GIL
        // is held, no Rust borrow of it is alive, and nothing runs Python code until the copy ends.
        if let Ok(target) = unsafe { array.bind(py).as_slice_mut() } {
            target.copy_from_slice(values);
            return;
        }
    }
    *array = owned_array(py, values);
}

/// The loop is borrowed mutably by a step (an `__array__` of an argument, or another thread,
/// reads it meanwhile).
fn busy() -> PyErr {
    PyRuntimeError::new_err("the ControlLoop is in the middle of a step: read it after the step returns")
}

#[pymethods]
impl PyRobot {
    /// A `ControlLoop` for this robot.
    #[pyo3(signature = (*, model="point", method="exact", start=None, home=None, tol=None, max_iterations=None, max_residual=None, extrapolate=true, cable))]
    #[allow(clippy::too_many_arguments)]
    fn control_loop(
        slf: &Bound<'_, Self>,
        model: &str,
        method: &str,
        start: Option<&Bound<'_, PyAny>>,
        home: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::optional_float::tol)] tol: Option<f64>,
        #[pyo3(from_py_with = super::args::optional_int::max_iterations)] max_iterations: Option<i64>,
        #[pyo3(from_py_with = super::args::optional_float::max_residual)] max_residual: Option<f64>,
        extrapolate: bool,
        cable: &str,
    ) -> PyResult<ControlLoop> {
        let py = slf.py();
        let me = slf.get();
        let settings = LoopSettings {
            model: parse_model(model)?,
            method: parse_method(method)?,
            fk: fk_options(&me.robot, tol, max_iterations, max_residual)?,
            extrapolate,
        };
        let home = match (home.filter(|h| !h.is_none()), me.robot.home()) {
            (None, None) if me.robot.winch_radius().is_some() => {
                return Err(InvalidInputError::new_err(
                    "home: pass a home pose for the actuator angles (this robot has no default home)",
                ))
            }
            (None, None) => None,
            _ => Some(me.home_or(home)?),
        };
        let start = match optional_vector("start", start, me.robot.dof())? {
            Some(s) => slice(&s).to_vec(),
            None => home.clone().ok_or_else(|| {
                InvalidInputError::new_err("start: pass a starting pose (this robot has no default home)")
            })?,
        };
        let core = CoreLoop::new(
            Arc::clone(&me.robot),
            settings,
            &start,
            home.as_deref().unwrap_or(&start),
        )
        .map_err(to_py_err)?;
        let core = super::cables::loop_with_cables(core, cable, home.as_deref().unwrap_or(&start))?;
        let out = core.output();
        Ok(ControlLoop {
            pose: owned_array(py, &out.pose),
            tensions: owned_array(py, &out.tensions),
            lengths: owned_array(py, &out.lengths),
            angles: owned_array(py, &out.angles),
            robot: slf.clone().unbind(),
            core,
            state: None,
        })
    }
}

#[pymethods]
impl ControlLoop {
    /// One step of the control loop.
    #[pyo3(signature = (measured_lengths, target_pose, *, velocity=None, acceleration=None, wrench=None))]
    fn step(
        slf: &Bound<'_, Self>,
        measured_lengths: &Bound<'_, PyAny>,
        target_pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<LoopState>> {
        let py = slf.py();
        let (n, dof) = {
            let this = slf.try_borrow().map_err(|_| busy())?;
            (this.core.robot().n_cables(), this.core.robot().dof())
        };
        // The arguments are converted before the loop is borrowed: their `__array__` may read it.
        let measured = vector("measured_lengths", measured_lengths, n)?;
        let target = vector("target_pose", target_pose, dof)?;
        let velocity = optional_vector("velocity", velocity, dof)?;
        let acceleration = optional_vector("acceleration", acceleration, dof)?;
        let wrench = optional_vector("wrench", wrench, dof)?;
        let mut guard = slf.try_borrow_mut().map_err(|_| busy())?;
        let this = &mut *guard;
        let out = this
            .core
            .step(
                slice(&measured),
                slice(&target),
                velocity.as_ref().map(slice),
                acceleration.as_ref().map(slice),
                wrench.as_ref().map(slice),
            )
            .map_err(to_py_err)?;
        refresh(py, &mut this.pose, &out.pose);
        refresh(py, &mut this.tensions, &out.tensions);
        refresh(py, &mut this.lengths, &out.lengths);
        refresh(py, &mut this.angles, &out.angles);
        if let Some(state) = &this.state {
            return Ok(state.clone_ref(py));
        }
        let state = Py::new(
            py,
            LoopState {
                owner: slf.clone().unbind(),
            },
        )?;
        this.state = Some(state.clone_ref(py));
        Ok(state)
    }

    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        visit.call(&self.robot)?;
        if let Some(state) = &self.state {
            visit.call(state)?;
        }
        Ok(())
    }

    fn __clear__(&mut self) {
        self.state = None;
    }

    /// Re-seeds the loop's warm start.
    fn reset(&mut self, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let pose = vector("pose", pose, self.core.robot().dof())?;
        self.core.reset(slice(&pose)).map_err(to_py_err)
    }

    /// The robot the loop controls.
    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
        self.robot.clone_ref(py)
    }
    /// The cable model of the loop's kinematics ("point" or "pulley").
    #[getter]
    fn model(&self) -> &'static str {
        self.core.settings().model.name()
    }
    /// The tension distribution method.
    #[getter]
    fn method(&self) -> &'static str {
        self.core.settings().method.name()
    }
    /// The warm start of the next step.
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.core.estimate())
    }
}

impl LoopState {
    fn with<T>(&self, py: Python<'_>, f: impl FnOnce(&ControlLoop) -> T) -> PyResult<T> {
        let owner = self.owner.bind(py).try_borrow().map_err(|_| busy())?;
        Ok(f(&owner))
    }
}

#[pymethods]
impl LoopState {
    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        visit.call(&self.owner)
    }

    /// FK's estimate of the pose.
    #[getter]
    fn pose(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.with(py, |l| l.pose.clone_ref(py))
    }
    /// Whether FK converged.
    #[getter]
    fn converged(&self, py: Python<'_>) -> PyResult<bool> {
        self.with(py, |l| l.core.output().fk.converged)
    }
    /// FK's length residual.
    #[getter]
    fn residual(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |l| l.core.output().fk.residual)
    }
    /// FK iterations of the step.
    #[getter]
    fn iterations(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |l| l.core.output().fk.iterations)
    }
    /// Tensions for the target's wrench.
    #[getter]
    fn tensions(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.with(py, |l| l.tensions.clone_ref(py))
    }
    /// Whether the tensions are feasible.
    #[getter]
    fn feasible(&self, py: Python<'_>) -> PyResult<bool> {
        self.with(py, |l| l.core.output().tension_report.feasible)
    }
    /// The tensions' wrench residual.
    #[getter]
    fn tension_residual(&self, py: Python<'_>) -> PyResult<f64> {
        self.with(py, |l| l.core.output().tension_report.residual)
    }
    /// Commanded cable lengths.
    #[getter]
    fn lengths(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.with(py, |l| l.lengths.clone_ref(py))
    }
    /// Commanded actuator angles.
    #[getter]
    fn angles(&self, py: Python<'_>) -> PyResult<Py<PyArray1<f64>>> {
        self.with(py, |l| l.angles.clone_ref(py))
    }
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |l| {
            let out = l.core.output();
            format!(
                "LoopState(pose={:?}, converged={}, residual={:.3e}, feasible={})",
                out.pose,
                if out.fk.converged { "True" } else { "False" },
                out.fk.residual,
                if out.tension_report.feasible { "True" } else { "False" }
            )
        })
    }
}
