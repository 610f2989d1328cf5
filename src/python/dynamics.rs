//! Inverse and forward dynamics.

use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use super::convert::{matrix, optional_vector, rows, vector};
use super::robot::{parse_model, RobotCore};
use super::to_py_err;

#[pymethods]
impl RobotCore {
    /// Cable wrench (dof) for the motion (pose, velocity, acceleration) and an external wrench.
    #[pyo3(signature = (pose, velocity, acceleration, external=None))]
    fn required_wrench<'py>(
        &self,
        py: Python<'py>,
        pose: PyReadonlyArray1<'py, f64>,
        velocity: PyReadonlyArray1<'py, f64>,
        acceleration: PyReadonlyArray1<'py, f64>,
        external: Option<PyReadonlyArray1<'py, f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dof = self.robot.dof();
        let q = vector("pose", &pose, Some(dof))?;
        let v = vector("velocity", &velocity, Some(dof))?;
        let a = vector("acceleration", &acceleration, Some(dof))?;
        let external = optional_vector("wrench", &external, Some(dof))?;
        let mut out = vec![0.0; dof];
        self.robot
            .required_wrench_mut(q, v, a, external, &mut out)
            .map_err(to_py_err)?;
        Ok(PyArray1::from_vec(py, out))
    }

    /// RK4 forward dynamics under sampled tensions (N, n). Returns (poses, velocities), (N, dof) each.
    #[pyo3(signature = (q0, v0, time, tensions, model, external, substeps))]
    #[allow(clippy::too_many_arguments, clippy::type_complexity)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        q0: PyReadonlyArray1<'py, f64>,
        v0: PyReadonlyArray1<'py, f64>,
        time: PyReadonlyArray1<'py, f64>,
        tensions: PyReadonlyArray2<'py, f64>,
        model: &str,
        external: Option<PyReadonlyArray1<'py, f64>>,
        substeps: usize,
    ) -> PyResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
        let model = parse_model(model)?;
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let q0 = vector("q0", &q0, Some(dof))?;
        let v0 = vector("v0", &v0, Some(dof))?;
        let time = vector("time", &time, None)?;
        let tensions = rows("tensions", &tensions, n)?;
        if tensions.len() != time.len() * n {
            return Err(PyValueError::new_err(format!(
                "tensions: expected shape ({}, {n}), one row per time sample, got {} rows",
                time.len(),
                tensions.len() / n.max(1)
            )));
        }
        let external = optional_vector("wrench", &external, Some(dof))?;
        let samples = time.len();
        let robot = &self.robot;
        let (out_q, out_v) = py
            .detach(|| {
                let mut out_q = vec![0.0; samples * dof];
                let mut out_v = vec![0.0; samples * dof];
                robot
                    .simulate(
                        q0, v0, time, tensions, model, external, substeps, &mut out_q, &mut out_v,
                    )
                    .map(|_| (out_q, out_v))
            })
            .map_err(to_py_err)?;
        Ok((matrix(py, samples, dof, out_q)?, matrix(py, samples, dof, out_v)?))
    }
}
