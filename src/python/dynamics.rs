//! Forward dynamics.

use super::InvalidInputError;
use pyo3::prelude::*;

use super::args::parse_model;
use super::args::{floats, matrix, optional_vector, shape_text, slice, try_copied, try_filled, vector};
use super::results::SimulationResult;
use super::robot::PyRobot;
use super::to_py_err;

#[pymethods]
impl PyRobot {
    /// Integrates the platform's motion under given cable tensions.
    #[pyo3(signature = (pose, velocity, time, tensions, *, model="point", wrench=None, substeps=4))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        velocity: &Bound<'py, PyAny>,
        time: &Bound<'py, PyAny>,
        tensions: &Bound<'py, PyAny>,
        model: &str,
        wrench: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = super::args::int_arg::substeps)] substeps: i64,
    ) -> PyResult<SimulationResult> {
        let model = parse_model(model)?;
        // The work is samples × substeps integration steps: a bound keeps a call finite.
        const MAX_SUBSTEPS: i64 = 10_000;
        if !(1..=MAX_SUBSTEPS).contains(&substeps) {
            return Err(InvalidInputError::new_err(format!(
                "substeps: must be between 1 and {MAX_SUBSTEPS}, got {substeps}"
            )));
        }
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let q0 = vector("pose", pose, dof)?;
        let v0 = vector("velocity", velocity, dof)?;
        let time_array = floats("time", time)?;
        if time_array.ndim() != 1 {
            return Err(InvalidInputError::new_err(format!(
                "time: expected a 1-D array, got shape {}",
                shape_text(time_array.shape())
            )));
        }
        let samples = time_array.len();
        let tensions = floats("tensions", tensions)?;
        if tensions.shape() != [samples, n] {
            return Err(InvalidInputError::new_err(format!(
                "tensions: expected shape ({samples}, {n}), got {}",
                shape_text(tensions.shape())
            )));
        }
        let external = optional_vector("wrench", wrench, dof)?;
        let (q0, v0, time, t, e) = (
            slice(&q0),
            slice(&v0),
            slice(&time_array),
            slice(&tensions),
            external.as_ref().map(slice),
        );
        let robot = &*self.robot;
        let mut out_q = try_filled(0.0, samples.saturating_mul(dof))?;
        let mut out_v = try_filled(0.0, samples.saturating_mul(dof))?;
        let out_time = try_copied(time)?;
        py.detach(|| robot.simulate(q0, v0, time, t, model, e, substeps as usize, &mut out_q, &mut out_v))
            .map_err(to_py_err)?;
        Ok(SimulationResult {
            time: numpy::PyArray1::from_vec(py, out_time).into_any().unbind(),
            poses: matrix(py, samples, dof, out_q)?.into_any().unbind(),
            velocities: matrix(py, samples, dof, out_v)?.into_any().unbind(),
        })
    }
}
