//! Per-call timings of the Rust core, for `python -m cdpr bench`: the same calls as the Python
//! ones, timed one by one in Rust so that the table compares like with like in one run.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Instant;

use super::InvalidInputError;
use numpy::PyArray1;
use pyo3::prelude::*;

use super::args::parse_model;
use super::args::{slice, vector};
use super::names::parse_method;
use super::robot::PyRobot;
use super::to_py_err;
use crate::control::{ControlLoop, LoopSettings};
use crate::tensions::{distribute, TensionWorkspace};
use crate::FkOptions;

/// The most calls one timing makes (80 MB of results; minutes at 10 µs a call).
pub(crate) const MAX_SAMPLES: usize = 10_000_000;

/// Nanoseconds of each of `samples` calls of `f` (the timer's own cost subtracted).
fn time_calls(samples: usize, mut f: impl FnMut() -> crate::Result<()>) -> crate::Result<Vec<f64>> {
    if !(1..=MAX_SAMPLES).contains(&samples) {
        return Err(crate::CdprError::invalid(
            "samples",
            format!("must be between 1 and {MAX_SAMPLES}, got {samples}"),
        ));
    }
    let mut timer = Vec::with_capacity(samples.min(10_000));
    for _ in 0..samples.min(10_000) {
        let start = Instant::now();
        timer.push(start.elapsed().as_nanos() as f64);
    }
    timer.sort_by(f64::total_cmp);
    let overhead = timer.get(timer.len() / 2).copied().unwrap_or(0.0);
    for _ in 0..samples / 10 + 1 {
        f()?; // warm-up
    }
    let mut out = Vec::with_capacity(samples);
    for _ in 0..samples {
        let start = Instant::now();
        f()?;
        out.push((start.elapsed().as_nanos() as f64 - overhead).max(0.0));
    }
    Ok(out)
}

/// Times one of the control loop's calls in Rust, for the benchmarks.
#[pyfunction]
#[pyo3(signature = (robot, call, pose, guess, *, model="point", method="exact", samples=20000))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn _time_rust<'py>(
    py: Python<'py>,
    robot: &Bound<'py, PyRobot>,
    call: &str,
    pose: &Bound<'py, PyAny>,
    guess: &Bound<'py, PyAny>,
    model: &str,
    method: &str,
    #[pyo3(from_py_with = super::args::count_arg::samples)] samples: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let (model, method) = (parse_model(model)?, parse_method(method)?);
    let shared: Arc<crate::Robot> = Arc::clone(&robot.get().robot);
    let r = &*shared;
    let (n, dof) = (r.n_cables(), r.dof());
    let q = slice(&vector("pose", pose, dof)?).to_vec();
    let guess = slice(&vector("guess", guess, dof)?).to_vec();
    let mut data = r.data();
    r.inverse_kinematics_mut(&q, model, &mut data).map_err(to_py_err)?;
    let lengths = data.lengths.clone();
    let mut wrench = vec![0.0; dof];
    r.static_wrench(&q, None, &mut wrench).map_err(to_py_err)?;
    let mut t = vec![0.0; n];
    let mut out = vec![0.0; dof];
    let fk = FkOptions::default();
    let times = py.detach(|| -> crate::Result<Vec<f64>> {
        match call {
            "cable_lengths" => time_calls(samples, || r.inverse_kinematics_mut(black_box(&q), model, &mut data)),
            "structure_matrix" => time_calls(samples, || r.structure_matrix_mut(black_box(&q), model, &mut data)),
            "forward_kinematics" => time_calls(samples, || {
                r.forward_kinematics_mut(black_box(&lengths), model, Some(&guess), &fk, &mut data, &mut out)
                    .map(|_| ())
            }),
            "tensions" => time_calls(samples, || {
                let rest = [0.0; 6];
                r.required_wrench_mut(black_box(&q), &rest[..dof], &rest[..dof], None, &mut wrench)?;
                r.tensions_for_wrench_mut(&q, model, &wrench, method, &mut data, &mut t)
                    .map(|_| ())
            }),
            "distribute_tensions" => {
                r.structure_matrix_mut(&q, model, &mut data)?;
                let a = data.structure.clone();
                let mut ws = TensionWorkspace::new(dof, n);
                time_calls(samples, || {
                    distribute(
                        &a,
                        black_box(&wrench),
                        r.tension_min(),
                        r.tension_max(),
                        method,
                        None,
                        &mut ws,
                        &mut t,
                    )
                    .map(|_| ())
                    .map_err(Into::into)
                })
            }
            "loop_step" => {
                let settings = LoopSettings {
                    model,
                    method,
                    ..LoopSettings::default()
                };
                let mut lp = ControlLoop::new(Arc::clone(&shared), settings, &guess, &guess)?;
                time_calls(samples, || {
                    lp.reset(&guess)?;
                    lp.step(black_box(&lengths), &q, None, None, None).map(|_| ())
                })
            }
            _ => Err(crate::CdprError::invalid("call", "unknown call")),
        }
    });
    let times = times.map_err(|e| match e {
        crate::CdprError::InvalidArgument { argument: "call", .. } => InvalidInputError::new_err(format!(
            "call: expected 'cable_lengths', 'structure_matrix', 'forward_kinematics', 'tensions', \
             'distribute_tensions' or 'loop_step', got '{call}'"
        )),
        e => to_py_err(e),
    })?;
    Ok(PyArray1::from_vec(py, times))
}
