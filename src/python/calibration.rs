//! Self-calibration (`cdpr.calibrate`): the core solver behind a dictionary of results, which
//! `cdpr/calibration.py` wraps in its `Calibration` class. The GIL is released while solving.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping};

use super::args::{parse_model, shorten};
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::calibration::resampling::{replicates, Resampling};
use crate::calibration::starts::fit;
use crate::calibration::{CalibrationOptions, Calibrator, Free, Loss};

fn text(obj: &Bound<'_, PyAny>) -> String {
    shorten(&obj.repr().map_or_else(|_| String::from("?"), |s| s.to_string()))
}

/// An integer option ≥ 0; out of range, a bool or not an integer is an InvalidInputError
/// naming it.
fn count(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected an integer >= 0, got {}",
            text(obj)
        )));
    }
    let index = obj
        .call_method0("__index__")
        .map_err(|_| InvalidInputError::new_err(format!("{argument}: expected an integer >= 0, got {}", text(obj))))?;
    match index.extract::<i64>() {
        Ok(v) if v >= 0 => Ok(v as usize),
        Ok(_) => Err(InvalidInputError::new_err(format!(
            "{argument}: expected an integer >= 0, got {}",
            text(obj)
        ))),
        Err(_) => Err(InvalidInputError::new_err(format!(
            "{argument}: the integer {} is out of range (at most 2**63 - 1)",
            text(obj)
        ))),
    }
}

/// A real option; what does not convert to a float (a string, 10**400) is an
/// InvalidInputError naming it. Finiteness and sign are the core's to check.
fn real(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    if obj.is_instance_of::<pyo3::types::PyBool>() || obj.is_instance_of::<pyo3::types::PyString>() {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected a number, got {}",
            text(obj)
        )));
    }
    obj.extract::<f64>().map_err(|_| {
        InvalidInputError::new_err(format!(
            "{argument}: expected a number representable as a float, got {}",
            text(obj)
        ))
    })
}

fn guesses(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<(String, f64)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let mapping = obj.cast::<PyMapping>().map_err(|_| {
        InvalidInputError::new_err(format!(
            "guess: expected a mapping of parameter names to numbers, e.g. {{'offsets[0]': 0.1}}, got {}",
            text(obj)
        ))
    })?;
    let mut out = Vec::new();
    for item in mapping.items()?.iter() {
        let (key, value): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
        let name: String = key.extract().map_err(|_| {
            InvalidInputError::new_err(format!("guess: keys are parameter names (str), got {}", text(&key)))
        })?;
        let value = real(&format!("guess['{name}']"), &value)?;
        out.push((name, value));
    }
    Ok(out)
}

fn names(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(one) = obj.extract::<String>() {
        return Ok(vec![one]);
    }
    let mut out = Vec::new();
    for item in obj
        .try_iter()
        .map_err(|_| InvalidInputError::new_err(format!("{argument}: expected names (str), got {}", text(obj))))?
    {
        let item = item?;
        out.push(item.extract::<String>().map_err(|_| {
            InvalidInputError::new_err(format!("{argument}: expected names (str), got {}", text(&item)))
        })?);
    }
    Ok(out)
}

#[allow(clippy::too_many_arguments)]
fn options(
    free: &Bound<'_, PyAny>,
    fixed: &Bound<'_, PyAny>,
    model: &str,
    loss: &str,
    loss_scale: Option<&Bound<'_, PyAny>>,
    guess: Option<&Bound<'_, PyAny>>,
    max_iterations: Option<&Bound<'_, PyAny>>,
    tol: Option<&Bound<'_, PyAny>>,
) -> PyResult<CalibrationOptions> {
    let defaults = CalibrationOptions::default();
    let loss = Loss::from_name(loss).ok_or_else(|| {
        let names: Vec<String> = Loss::ALL.iter().map(|l| format!("'{}'", l.name())).collect();
        InvalidInputError::new_err(format!("loss: expected one of {}, got '{loss}'", names.join(", ")))
    })?;
    Ok(CalibrationOptions {
        model: parse_model(model)?,
        free: Free::from_names(&names("free", free)?).map_err(to_py_err)?,
        fixed: names("fixed", fixed)?,
        loss,
        loss_scale: match loss_scale.filter(|o| !o.is_none()) {
            Some(v) => real("loss_scale", v)?,
            None => defaults.loss_scale,
        },
        guess: guesses(guess)?,
        max_iterations: match max_iterations.filter(|o| !o.is_none()) {
            Some(v) => count("max_iterations", v)?,
            None => defaults.max_iterations,
        },
        tol: match tol.filter(|o| !o.is_none()) {
            Some(v) => real("tol", v)?,
            None => defaults.tol,
        },
    })
}

fn rows(values: &[f64], width: usize) -> Array2<f64> {
    let count = values.len() / width.max(1);
    Array2::from_shape_fn((count, width), |(i, j)| values[i * width + j])
}

/// Runs the calibration (backs `cdpr.calibration`).
#[pyfunction]
#[pyo3(signature = (robot, lengths, poses, reference, free, fixed, model, loss, loss_scale, guess, max_iterations, tol, starts, seed, jackknife=false, bootstrap=None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _calibrate<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    lengths: PyReadonlyArray2<'py, f64>,
    poses: Option<PyReadonlyArray2<'py, f64>>,
    reference: Option<PyReadonlyArray1<'py, f64>>,
    free: &Bound<'py, PyAny>,
    fixed: &Bound<'py, PyAny>,
    model: &str,
    loss: &str,
    loss_scale: Option<&Bound<'py, PyAny>>,
    guess: Option<&Bound<'py, PyAny>>,
    max_iterations: Option<&Bound<'py, PyAny>>,
    tol: Option<&Bound<'py, PyAny>>,
    starts: &Bound<'py, PyAny>,
    seed: &Bound<'py, PyAny>,
    jackknife: bool,
    bootstrap: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let core = robot.get().robot.clone();
    let options = options(free, fixed, model, loss, loss_scale, guess, max_iterations, tol)?;
    let starts = count("starts", starts)?;
    let seed = count("seed", seed)? as u64;
    let resampling = match (jackknife, bootstrap.filter(|o| !o.is_none())) {
        (true, Some(_)) => {
            return Err(InvalidInputError::new_err(
                "bootstrap: give either jackknife=True or bootstrap=, not both",
            ))
        }
        (true, None) => Some(Resampling::Jackknife),
        (false, Some(b)) => Some(Resampling::Bootstrap(count("bootstrap", b)?)),
        (false, None) => None,
    };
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
    let (fitted, calibrated, leverage, resampled) = py
        .detach(|| {
            let mut fitted = fit(
                &core,
                &lengths,
                poses.as_deref(),
                reference.as_deref(),
                options.clone(),
                starts,
                seed,
            )?;
            let calibrated = fitted.calibrator.calibrated_robot()?;
            let leverage = fitted.calibrator.leverages()?;
            let resampled = match resampling {
                Some(method) => Some(replicates(
                    &core,
                    &lengths,
                    poses.as_deref(),
                    reference.as_deref(),
                    &options,
                    &fitted.calibrator,
                    method,
                    seed,
                )?),
                None => None,
            };
            Ok((fitted, calibrated, leverage, resampled))
        })
        .map_err(to_py_err)?;
    let calibrator = &fitted.calibrator;
    let report = fitted.report;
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
    out.set_item("leverage", rows(&leverage, n).into_pyarray(py))?;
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
    out.set_item("start_objectives", PyArray1::from_slice(py, &fitted.start_objectives))?;
    out.set_item("best_start", fitted.best)?;
    out.set_item("warnings", calibrator.warnings().to_vec())?;
    if let Some(resampled) = resampled {
        out.set_item("replicates", rows(&resampled.values, p).into_pyarray(py))?;
        out.set_item("resampling", if jackknife { "jackknife" } else { "bootstrap" })?;
    }
    out.set_item("robot", Bound::new(py, PyRobot::from_robot(calibrated))?)?;
    Ok(out)
}

/// The pieces of the reduced information matrix that `plan_poses` maximises.
#[pyfunction]
#[pyo3(signature = (robot, poses, reference, free, fixed, model))]
pub(crate) fn _calibration_information<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    poses: PyReadonlyArray2<'py, f64>,
    reference: Option<PyReadonlyArray1<'py, f64>>,
    free: &Bound<'py, PyAny>,
    fixed: &Bound<'py, PyAny>,
    model: &str,
) -> PyResult<(Bound<'py, PyAny>, Vec<String>)> {
    let core = robot.get().robot.clone();
    let options = options(free, fixed, model, "linear", None, None, None, None)?;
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
    let array = numpy::ndarray::Array3::from_shape_vec((k, n, p), blocks)
        .map_err(|e| InvalidInputError::new_err(e.to_string()))?;
    Ok((array.into_pyarray(py).into_any(), names))
}
