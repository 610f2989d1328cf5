//! Self-calibration (`cdpr.calibrate`): the core solver behind a dictionary of results, which
//! `cdpr/calibration.py` wraps in its `Calibration` class. The GIL is released while solving.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use super::args::parse_model;
use super::robot::PyRobot;
use super::to_py_err;
use crate::calibration::{CalibrationOptions, Calibrator, Free, Loss};

#[allow(clippy::too_many_arguments)]
fn options(
    free: Vec<String>,
    fixed: Vec<String>,
    model: &str,
    loss: &str,
    loss_scale: f64,
    guess: Vec<(String, f64)>,
    max_iterations: usize,
    tol: f64,
) -> PyResult<CalibrationOptions> {
    let loss = Loss::from_name(loss)
        .ok_or_else(|| PyValueError::new_err(format!("loss: expected 'linear', 'huber' or 'soft_l1', got '{loss}'")))?;
    Ok(CalibrationOptions {
        model: parse_model(model)?,
        free: Free::from_names(&free).map_err(to_py_err)?,
        fixed,
        loss,
        loss_scale,
        guess,
        max_iterations,
        tol,
    })
}

fn rows(values: &[f64], width: usize) -> Array2<f64> {
    let count = values.len() / width.max(1);
    Array2::from_shape_fn((count, width), |(i, j)| values[i * width + j])
}

/// Runs the calibration; returns a dict of results (see `cdpr/calibration.py`).
#[pyfunction]
#[pyo3(signature = (robot, lengths, poses, reference, free, fixed, model, loss, loss_scale, guess, max_iterations, tol))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _calibrate<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    lengths: PyReadonlyArray2<'py, f64>,
    poses: Option<PyReadonlyArray2<'py, f64>>,
    reference: Option<PyReadonlyArray1<'py, f64>>,
    free: Vec<String>,
    fixed: Vec<String>,
    model: &str,
    loss: &str,
    loss_scale: f64,
    guess: Vec<(String, f64)>,
    max_iterations: usize,
    tol: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let core = robot.get().robot.clone();
    let options = options(free, fixed, model, loss, loss_scale, guess, max_iterations, tol)?;
    let n = core.n_cables();
    let dof = core.dof();
    let lengths = lengths.as_slice()?.to_vec();
    let poses = match &poses {
        Some(p) => Some(p.as_slice()?.to_vec()),
        None => None,
    };
    let reference = match &reference {
        Some(r) => Some(r.as_slice()?.to_vec()),
        None => None,
    };
    let (calibrator, report, calibrated) = py
        .detach(|| {
            let mut calibrator = Calibrator::new(&core, &lengths, poses.as_deref(), reference.as_deref(), options)?;
            let report = calibrator.solve();
            let calibrated = calibrator.calibrated_robot()?;
            Ok((calibrator, report, calibrated))
        })
        .map_err(to_py_err)?;
    let out = PyDict::new(py);
    let p = calibrator.n_parameters();
    let covariance = calibrator.covariance();
    let std: Vec<f64> = (0..p).map(|j| covariance[(j, j)].max(0.0).sqrt()).collect();
    out.set_item("parameters", calibrator.parameter_names())?;
    out.set_item("values", PyArray1::from_vec(py, calibrator.values()))?;
    out.set_item("nominal", PyArray1::from_vec(py, calibrator.nominal_values()))?;
    out.set_item("std", PyArray1::from_vec(py, std))?;
    out.set_item(
        "covariance",
        Array2::from_shape_fn((p, p), |(i, j)| covariance[(i, j)]).into_pyarray(py),
    )?;
    out.set_item("poses", rows(&calibrator.poses(), dof).into_pyarray(py))?;
    out.set_item("residuals", rows(calibrator.residuals(), n).into_pyarray(py))?;
    out.set_item("weights", rows(calibrator.weights(), n).into_pyarray(py))?;
    out.set_item("offsets", PyArray1::from_vec(py, calibrator.offsets()))?;
    out.set_item("gains", PyArray1::from_slice(py, calibrator.gains()))?;
    out.set_item("cost", report.cost)?;
    out.set_item("objective", report.objective)?;
    out.set_item("variance", calibrator.variance())?;
    out.set_item("converged", report.converged)?;
    out.set_item("iterations", report.iterations)?;
    out.set_item("message", report.stop.message())?;
    out.set_item("n_residuals", calibrator.n_residuals())?;
    out.set_item("n_unknowns", calibrator.n_unknowns())?;
    out.set_item("warnings", calibrator.warnings().to_vec())?;
    out.set_item("robot", Bound::new(py, PyRobot::from_robot(calibrated))?)?;
    Ok(out)
}

/// Per candidate pose, the projected Jacobian (I − P_k)·J_θ,k (K, n, p) of the free parameters
/// with the pose unknown, and the parameter names: the pieces of the reduced information
/// matrix Σ_k B_kᵀB_k that `plan_poses` maximises.
#[pyfunction]
#[pyo3(signature = (robot, poses, reference, free, fixed, model))]
pub(crate) fn _calibration_information<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    poses: PyReadonlyArray2<'py, f64>,
    reference: Option<PyReadonlyArray1<'py, f64>>,
    free: Vec<String>,
    fixed: Vec<String>,
    model: &str,
) -> PyResult<(Bound<'py, PyAny>, Vec<String>)> {
    let core = robot.get().robot.clone();
    let options = options(free, fixed, model, "linear", 1e-3, Vec::new(), 0, 1e-12)?;
    let poses = poses.as_slice()?.to_vec();
    let reference = match &reference {
        Some(r) => Some(r.as_slice()?.to_vec()),
        None => None,
    };
    let n = core.n_cables();
    let (blocks, names) = py
        .detach(|| {
            let mut calibrator = Calibrator::for_design(&core, &poses, reference.as_deref(), options)?;
            Ok((calibrator.projected_jacobians()?, calibrator.parameter_names()))
        })
        .map_err(to_py_err)?;
    let p = names.len();
    let k = blocks.len() / (n * p).max(1);
    let array =
        numpy::ndarray::Array3::from_shape_vec((k, n, p), blocks).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((array.into_pyarray(py).into_any(), names))
}
