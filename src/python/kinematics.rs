//! Kinematics of `cdpr.Robot`: cable lengths, inverse and forward kinematics, actuator angles
//! and the structure matrix, for one pose or a batch.

use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use rayon::prelude::*;

use super::args::{
    fk_options, matrix, optional_rows, optional_vector, out_buffer, parse_model, points_array, single_or_batch, slice,
    try_filled, vector, write_out,
};
use super::results::{FKResult, IKResult};
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::Motion;

#[pymethods]
impl PyRobot {
    // -- kinematics --------------------------------------------------------------------
    /// Cable lengths of a pose or a batch.
    #[pyo3(signature = (pose, *, model="point", out=None, check=true))]
    fn cable_lengths<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        model: &str,
        out: Option<&Bound<'py, PyAny>>,
        check: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let (array, batched) = self.poses_with_out(pose, out)?;
        let q = slice(&array);
        if batched {
            let (dof, n) = (self.robot.dof(), self.robot.n_cables());
            let lengths = self.batch(py, q, dof, n, |robot, data, q, slot: &mut [f64]| {
                match robot.inverse_kinematics_mut(q, model, data) {
                    Ok(()) => slot.copy_from_slice(&data.lengths),
                    Err(e) if check || e.kind() == crate::error::ErrorKind::InvalidInput => return Err(e),
                    Err(_) => slot.fill(f64::NAN),
                }
                Ok(())
            })?;
            return Ok(matrix(py, q.len() / dof, n, lengths)?.into_any());
        }
        self.with_data(|robot, data| {
            robot.inverse_kinematics_mut(q, model, data).map_err(to_py_err)?;
            write_out(py, out, &data.lengths)
        })
    }

    /// Inverse kinematics of one pose.
    #[pyo3(signature = (pose, *, model="point"))]
    fn inverse_kinematics(&self, py: Python<'_>, pose: &Bound<'_, PyAny>, model: &str) -> PyResult<IKResult> {
        let model = parse_model(model)?;
        let q = vector("pose", pose, self.robot.dof())?;
        let width = self.width();
        self.with_data(|robot, data| {
            robot
                .inverse_kinematics_mut(slice(&q), model, data)
                .map_err(to_py_err)?;
            let v = |values: &[f64]| PyArray1::from_slice(py, values).into_any().unbind();
            let p = |values: &[nalgebra::Vector3<f64>]| points_array(py, values, width).into_any().unbind();
            Ok(IKResult {
                lengths: v(&data.lengths),
                directions: p(&data.directions),
                free_lengths: v(&data.free_lengths),
                frame_wrap: v(&data.frame_wrap),
                frame_swivel: v(&data.frame_swivel),
                platform_wrap: v(&data.platform_wrap),
                platform_swivel: v(&data.platform_swivel),
                frame_exits: p(&data.frame_exits),
                platform_exits: p(&data.platform_exits),
            })
        })
    }

    /// Actuator angles of a pose or a batch.
    #[pyo3(signature = (pose, home=None, *, model="point"))]
    fn actuator_angles<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        home: Option<&Bound<'py, PyAny>>,
        model: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let home = self.home_or(home)?;
        let (array, batched) = self.poses("pose", pose)?;
        let q = slice(&array);
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let angles = self.batch(py, q, dof, n, |robot, data, q, slot: &mut [f64]| {
            robot.actuator_angles_mut(q, &home, model, data, slot)
        })?;
        if batched {
            Ok(matrix(py, q.len() / dof, n, angles)?.into_any())
        } else {
            Ok(PyArray1::from_vec(py, angles).into_any())
        }
    }

    /// Structure matrix of a pose or a batch.
    #[pyo3(signature = (pose, *, model="point", out=None))]
    fn structure_matrix<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        model: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let (array, batched) = self.poses_with_out(pose, out)?;
        let q = slice(&array);
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        if batched {
            let flat = self.batch(py, q, dof, dof * n, |robot, data, q, slot: &mut [f64]| {
                robot.structure_matrix_mut(q, model, data)?;
                copy_row_major(&data.structure, slot);
                Ok(())
            })?;
            return Ok(Array3::from_shape_vec((q.len() / dof, dof, n), flat)
                .map_err(|e| InvalidInputError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any());
        }
        self.with_data(|robot, data| {
            robot.structure_matrix_mut(q, model, data).map_err(to_py_err)?;
            match out {
                Some(buffer) => {
                    let target = out_buffer(buffer, &[dof, n])?;
                    // SAFETY: as in `fill`: checked, and no Rust reference into it is alive.
                    copy_row_major(&data.structure, unsafe { target.as_slice_mut() }.expect("contiguous"));
                    Ok(buffer.clone())
                }
                None => {
                    let array = numpy::PyArray2::<f64>::zeros(py, [dof, n], false);
                    // SAFETY: the array was just created here and is not shared yet.
                    copy_row_major(&data.structure, unsafe { array.as_slice_mut() }.expect("contiguous"));
                    Ok(array.into_any())
                }
            }
        })
    }

    /// Forward kinematics: the pose from cable lengths.
    #[pyo3(signature = (lengths, *, model="point", guess=None, tol=None, max_iterations=None, max_residual=None, out=None, check=true))]
    #[allow(clippy::too_many_arguments)]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        lengths: &Bound<'py, PyAny>,
        model: &str,
        guess: Option<&Bound<'py, PyAny>>,
        #[pyo3(from_py_with = super::args::optional_float::tol)] tol: Option<f64>,
        #[pyo3(from_py_with = super::args::optional_int::max_iterations)] max_iterations: Option<i64>,
        #[pyo3(from_py_with = super::args::optional_float::max_residual)] max_residual: Option<f64>,
        out: Option<&Bound<'py, PyAny>>,
        check: bool,
    ) -> PyResult<FKResult> {
        let model = parse_model(model)?;
        let options = fk_options(&self.robot, tol, max_iterations, max_residual)?;
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let (array, batched) = single_or_batch("lengths", lengths, n, None)?;
        let flat = slice(&array);
        if !batched {
            let guess = optional_vector("guess", guess, dof)?;
            let guess = guess.as_ref().map(slice);
            let mut q = [0.0; 6];
            let report = self.with_data(|robot, data| {
                robot
                    .forward_kinematics_mut(flat, model, guess, &options, data, &mut q[..dof])
                    .map_err(to_py_err)
            })?;
            warn_if_singular(py, self.robot.motion(), [&q[..dof]].into_iter())?;
            return Ok(FKResult {
                pose: write_out(py, out, &q[..dof])?.unbind(),
                converged: report.converged.into_pyobject(py)?.to_owned().into_any().unbind(),
                iterations: report.iterations.into_pyobject(py)?.into_any().unbind(),
                residual: report.residual.into_pyobject(py)?.into_any().unbind(),
                errors: pyo3::types::PyDict::new(py).unbind(),
            });
        }
        if out.is_some() {
            return Err(InvalidInputError::new_err("out: only for a single set of lengths"));
        }
        let count = flat.len() / n.max(1);
        let guess = optional_rows("guess", guess, count, dof, "")?;
        let guess_flat = guess.as_ref().map(slice);
        let robot = &*self.robot;
        // Per pose: the pose and FK's report, or the error of a pose without a geometry or a
        // start (bad input, the same for every pose, raises whatever `check` says).
        let failed = (
            [f64::NAN; 6],
            crate::FkReport {
                converged: false,
                iterations: 0,
                residual: f64::NAN,
            },
        );
        let mut results: Vec<std::result::Result<([f64; 6], crate::FkReport), crate::CdprError>> =
            try_filled(Ok(failed), count)?;
        py.detach(|| {
            results.par_iter_mut().enumerate().for_each_init(
                || robot.data(),
                |data, (k, slot)| {
                    let mut q = [0.0; 6];
                    let guess = guess_flat.map(|g| &g[k * dof..(k + 1) * dof]);
                    *slot = robot
                        .forward_kinematics_mut(&flat[k * n..(k + 1) * n], model, guess, &options, data, &mut q[..dof])
                        .map(|report| (q, report));
                },
            )
        });
        let errors = pyo3::types::PyDict::new(py);
        for (k, result) in results.iter().enumerate() {
            if let Err(e) = result {
                if check || e.kind() == crate::error::ErrorKind::InvalidInput {
                    return Err(to_py_err(e.clone()));
                }
                errors.set_item(k, e.to_string())?;
            }
        }
        let outcome = |r: &'_ std::result::Result<([f64; 6], crate::FkReport), crate::CdprError>| match r {
            Ok(v) => *v,
            Err(_) => failed,
        };
        warn_if_singular(
            py,
            self.robot.motion(),
            results.iter().filter_map(|r| r.as_ref().ok()).map(|r| &r.0[..dof]),
        )?;
        let mut poses = try_filled(0.0, count * dof)?;
        let mut converged = try_filled(false, count)?;
        let mut iterations = try_filled(0usize, count)?;
        let mut residual = try_filled(0.0, count)?;
        for (k, r) in results.iter().enumerate() {
            let (q, report) = outcome(r);
            poses[k * dof..(k + 1) * dof].copy_from_slice(&q[..dof]);
            converged[k] = report.converged;
            iterations[k] = report.iterations;
            residual[k] = report.residual;
        }
        Ok(FKResult {
            pose: matrix(py, count, dof, poses)?.into_any().unbind(),
            converged: PyArray1::from_vec(py, converged).into_any().unbind(),
            iterations: PyArray1::from_vec(py, iterations).into_any().unbind(),
            residual: PyArray1::from_vec(py, residual).into_any().unbind(),
            errors: errors.unbind(),
        })
    }
}

/// A `RuntimeWarning` (shown once per call site by Python's default filter) when an FK pose
/// of a 3R3T robot is near the Euler singularity |φy| = π/2, where φx and φz are not
/// separable ([`crate::pose::near_euler_singularity`]).
fn warn_if_singular<'a>(py: Python<'_>, motion: Motion, mut poses: impl Iterator<Item = &'a [f64]>) -> PyResult<()> {
    if poses.any(|q| crate::pose::near_euler_singularity(motion, q)) {
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        PyErr::warn(
            py,
            &category,
            c"forward kinematics: the pose is near the 3R3T Euler-angle singularity |phi_y| = pi/2 \
              (|cos phi_y| < 1e-3): phi_x and phi_z are not separable there",
            1,
        )?;
    }
    Ok(())
}

/// Copies a dof × n matrix into a row-major slice.
fn copy_row_major(a: &nalgebra::DMatrix<f64>, out: &mut [f64]) {
    let n = a.ncols();
    for r in 0..a.nrows() {
        for c in 0..n {
            out[r * n + c] = a[(r, c)];
        }
    }
}
