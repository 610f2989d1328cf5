//! `ControlLoop`: the fused loop step from Python, one FFI call writing into arrays it owns.

use std::sync::Arc;

use super::InvalidInputError;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::{PyTraverseError, PyVisit};

use super::convert::{optional_vector, read_only, slice, vector};
use super::robot::{fk_options, parse_model, PyRobot};
use super::statics::parse_method;
use super::to_py_err;
use crate::control::{ControlLoop as CoreLoop, LoopSettings};

/// A control loop for one robot; see `cdpr/_core.pyi`.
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

/// The outputs of the last step of a `ControlLoop`, overwritten by the next step.
#[pyclass(module = "cdpr", frozen)]
pub struct LoopState {
    owner: Py<ControlLoop>,
}

fn owned_array(py: Python<'_>, values: &[f64]) -> Py<PyArray1<f64>> {
    read_only(PyArray1::from_slice(py, values)).unbind()
}

/// Copies into an array this loop owns (read-only to its users).
fn refresh(py: Python<'_>, array: &Py<PyArray1<f64>>, values: &[f64]) {
    // SAFETY: the array was created by this loop, holds f64, is contiguous and of this length;
    // the GIL is held and no Rust borrow of it is alive.
    unsafe { array.bind(py).as_slice_mut() }
        .expect("owned arrays are contiguous")
        .copy_from_slice(values);
}

#[pymethods]
impl PyRobot {
    /// A `ControlLoop` for this robot; see `cdpr/_core.pyi`.
    #[pyo3(signature = (model="point", method="exact", *, start=None, home=None, tol=None, max_iterations=None, max_residual=None, extrapolate=true))]
    #[allow(clippy::too_many_arguments)]
    fn control_loop(
        slf: &Bound<'_, Self>,
        model: &str,
        method: &str,
        start: Option<&Bound<'_, PyAny>>,
        home: Option<&Bound<'_, PyAny>>,
        tol: Option<f64>,
        max_iterations: Option<i64>,
        max_residual: Option<f64>,
        extrapolate: bool,
    ) -> PyResult<ControlLoop> {
        let py = slf.py();
        let me = slf.get();
        let settings = LoopSettings {
            model: parse_model(model)?,
            method: parse_method(method)?,
            fk: fk_options(tol, max_iterations, max_residual)?,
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
    /// One step: FK of `measured_lengths` (warm), tensions and commanded lengths/angles for
    /// `target_pose`. Returns the loop's `LoopState`, overwritten by the next step.
    #[pyo3(signature = (measured_lengths, target_pose, *, velocity=None, acceleration=None, wrench=None))]
    fn step(
        mut slf: PyRefMut<'_, Self>,
        measured_lengths: &Bound<'_, PyAny>,
        target_pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Py<LoopState>> {
        let py = slf.py();
        let (n, dof) = (slf.core.robot().n_cables(), slf.core.robot().dof());
        let measured = vector("measured_lengths", measured_lengths, n)?;
        let target = vector("target_pose", target_pose, dof)?;
        let velocity = optional_vector("velocity", velocity, dof)?;
        let acceleration = optional_vector("acceleration", acceleration, dof)?;
        let wrench = optional_vector("wrench", wrench, dof)?;
        let this = &mut *slf;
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
        refresh(py, &this.pose, &out.pose);
        refresh(py, &this.tensions, &out.tensions);
        refresh(py, &this.lengths, &out.lengths);
        refresh(py, &this.angles, &out.angles);
        if let Some(state) = &this.state {
            return Ok(state.clone_ref(py));
        }
        let owner: Py<ControlLoop> = slf.into();
        let state = Py::new(
            py,
            LoopState {
                owner: owner.clone_ref(py),
            },
        )?;
        owner.borrow_mut(py).state = Some(state.clone_ref(py));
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

    /// Re-seeds the warm start at `pose` and forgets the velocity.
    fn reset(&mut self, pose: &Bound<'_, PyAny>) -> PyResult<()> {
        let pose = vector("pose", pose, self.core.robot().dof())?;
        self.core.reset(slice(&pose)).map_err(to_py_err)
    }

    #[getter]
    fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
        self.robot.clone_ref(py)
    }
    #[getter]
    fn model(&self) -> &'static str {
        self.core.settings().model.name()
    }
    #[getter]
    fn method(&self) -> &'static str {
        self.core.settings().method.name()
    }
    /// The warm start of the next step (a copy).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.core.estimate())
    }
}

impl LoopState {
    fn with<T>(&self, py: Python<'_>, f: impl FnOnce(&ControlLoop) -> T) -> T {
        f(&self.owner.borrow(py))
    }
}

#[pymethods]
impl LoopState {
    fn __traverse__(&self, visit: PyVisit<'_>) -> Result<(), PyTraverseError> {
        visit.call(&self.owner)
    }

    /// FK's estimate of the pose (dof,), from the measured lengths.
    #[getter]
    fn pose(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.with(py, |l| l.pose.clone_ref(py))
    }
    /// FK met its stopping test with residual ≤ max_residual.
    #[getter]
    fn converged(&self, py: Python<'_>) -> bool {
        self.with(py, |l| l.core.output().fk.converged)
    }
    /// ‖l(pose) − measured‖₂ in metres.
    #[getter]
    fn residual(&self, py: Python<'_>) -> f64 {
        self.with(py, |l| l.core.output().fk.residual)
    }
    #[getter]
    fn iterations(&self, py: Python<'_>) -> usize {
        self.with(py, |l| l.core.output().fk.iterations)
    }
    /// Tensions (n,) for the target's wrench.
    #[getter]
    fn tensions(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.with(py, |l| l.tensions.clone_ref(py))
    }
    /// A·t = w within the limits for `tensions`.
    #[getter]
    fn feasible(&self, py: Python<'_>) -> bool {
        self.with(py, |l| l.core.output().tension_report.feasible)
    }
    /// ‖A·t − w‖₂ of `tensions`.
    #[getter]
    fn tension_residual(&self, py: Python<'_>) -> f64 {
        self.with(py, |l| l.core.output().tension_report.residual)
    }
    /// Commanded cable lengths (n,) at the target.
    #[getter]
    fn lengths(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.with(py, |l| l.lengths.clone_ref(py))
    }
    /// Commanded actuator angles (n,), α = −(l − l_home)/r_w; NaN without a winch radius.
    #[getter]
    fn angles(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.with(py, |l| l.angles.clone_ref(py))
    }
    fn __repr__(&self, py: Python<'_>) -> String {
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
