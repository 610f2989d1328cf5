//! `cdpr.controllers`: the Rust controllers as Python objects (`ComputedTorque`, `JointPID`,
//! `Impedance`), and the bounded least-squares wrench projection. A Python controller object *is*
//! the Rust controller: [`with_controller`] lends it to the closed loop, so a controller stepped
//! by `simulate_loop` and then by hand continues from its state.

use std::sync::Arc;

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use super::args::{fk_options, floats, parse_model, read_only_vector, shape_text, slice};
use super::names::parse_method;
use super::results::vector_getters;
use super::robot::PyRobot;
use super::signals::{bool_text, parse_mode, PyCommand, PyMeasurement, PyReference};
use super::{to_py_err, InvalidInputError};
use crate::cables::CableKind;
use crate::controllers::{
    project, AntiWindup, CommonOptions, ComputedTorque, Impedance, JointPid, JointPidOptions, ProjectionWorkspace,
};
use crate::signals::{Command, Controller, Reference};
use crate::winches::{Winches, DEFAULT_COULOMB_SPEED};

/// Runs `f` with the Rust controller behind any of this module's Python controllers. The error
/// names the argument `controller` when `obj` is none of them, or when it is in use (stepped on
/// another thread, or re-entered from inside `f`). The closed loop's binding calls it.
pub(crate) fn with_controller<R>(obj: &Bound<'_, PyAny>, f: impl FnOnce(&mut dyn Controller) -> R) -> PyResult<R> {
    let busy = |_| InvalidInputError::new_err("controller: the controller is in use (in the middle of a step)");
    if let Ok(c) = obj.cast::<PyComputedTorque>() {
        let mut c = c.try_borrow_mut().map_err(busy)?;
        return Ok(f(&mut c.core));
    }
    if let Ok(c) = obj.cast::<PyJointPid>() {
        let mut c = c.try_borrow_mut().map_err(busy)?;
        return Ok(f(&mut c.core));
    }
    if let Ok(c) = obj.cast::<PyImpedance>() {
        let mut c = c.try_borrow_mut().map_err(busy)?;
        return Ok(f(&mut c.core));
    }
    let name = obj
        .get_type()
        .name()
        .map_or_else(|_| String::from("?"), |n| n.to_string());
    Err(InvalidInputError::new_err(format!(
        "controller: expected a cdpr.controllers controller (ComputedTorque, JointPID or Impedance), got {name}"
    )))
}

/// The reference and command buffers of a Python controller (sized once).
struct Buffers {
    reference: Reference,
    command: Command,
}

impl Buffers {
    fn new(controller: &dyn Controller) -> Buffers {
        let (n, dof) = (controller.n_cables(), controller.dof());
        Buffers {
            reference: Reference::at_rest(&vec![0.0; dof], n),
            command: Command::new(controller.mode(), n),
        }
    }
}

fn length_error(argument: &str, expected: usize, got: usize) -> PyErr {
    InvalidInputError::new_err(format!("{argument}: expected length {expected}, got {got}"))
}

/// One step of `controller` from Python objects: a `Measurement`, a `Reference`, dt in seconds.
fn step(
    controller: &mut dyn Controller,
    buffers: &mut Buffers,
    measurement: &Bound<'_, PyAny>,
    reference: &Bound<'_, PyAny>,
    dt: f64,
) -> PyResult<PyCommand> {
    let measurement = measurement.cast::<PyMeasurement>().map_err(|_| {
        InvalidInputError::new_err("measurement: expected a cdpr.Measurement (angles, rates=, tensions=, time=)")
    })?;
    let reference = reference
        .cast::<PyReference>()
        .map_err(|_| InvalidInputError::new_err("reference: expected a cdpr.Reference (pose, velocity=, ...)"))?;
    let (n, dof) = (controller.n_cables(), controller.dof());
    let r = reference.get().core();
    let into = &mut buffers.reference;
    for (argument, source, target) in [
        ("reference.pose", &r.pose, &mut into.pose),
        ("reference.velocity", &r.velocity, &mut into.velocity),
        ("reference.acceleration", &r.acceleration, &mut into.acceleration),
    ] {
        if source.len() != dof {
            return Err(length_error(argument, dof, source.len()));
        }
        target.copy_from_slice(source);
    }
    into.has_tensions = r.has_tensions;
    if r.has_tensions {
        if r.tensions.len() != n {
            return Err(length_error("reference.tensions", n, r.tensions.len()));
        }
        into.tensions.copy_from_slice(&r.tensions);
    } else {
        into.tensions.fill(0.0);
    }
    controller
        .step(measurement.get().core(), &buffers.reference, dt, &mut buffers.command)
        .map_err(to_py_err)?;
    Ok(PyCommand::from_core(&buffers.command))
}

/// Per-cable values from a scalar or an (n,) array.
fn per_cable(argument: &str, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f64>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok(vec![slice(&array)[0]; n]),
        [m] if *m == n => Ok(slice(&array).to_vec()),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar or shape ({n},), got shape {}",
            shape_text(shape)
        ))),
    }
}

/// A scalar or a 1-D array, as given (its length checked by the core).
fn values(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let array = floats(argument, obj)?;
    match array.ndim() {
        0 | 1 => Ok(slice(&array).to_vec()),
        _ => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar or a 1-D array, got shape {}",
            shape_text(array.shape())
        ))),
    }
}

/// A scalar, a 1-D array (the diagonal) or a (dof, dof) array, flattened row-major.
fn matrix_values(argument: &str, obj: &Bound<'_, PyAny>, dof: usize) -> PyResult<Vec<f64>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] | [_] => Ok(slice(&array).to_vec()),
        [r, c] if *r == dof && *c == dof => Ok(slice(&array).to_vec()),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar, a diagonal ({dof},) or a ({dof}, {dof}) matrix, got shape {}",
            shape_text(shape)
        ))),
    }
}

/// The controller's winch model from a `cdpr.Winches` (or any object with its attributes:
/// radius, inertia, viscous, coulomb, coulomb_speed, torque_limit).
fn winches(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Winches> {
    let field = |name: &str, default: Option<f64>| -> PyResult<Vec<f64>> {
        let argument = format!("winches.{name}");
        match obj.getattr(name) {
            Ok(v) if !v.is_none() => per_cable(&argument, &v, n),
            _ => default.map(|d| vec![d; n]).ok_or_else(|| {
                InvalidInputError::new_err(format!("winches: expected a cdpr.Winches (no attribute {name:?})"))
            }),
        }
    };
    let w = Winches {
        radius: field("radius", None)?,
        inertia: field("inertia", Some(0.0))?,
        viscous: field("viscous", Some(0.0))?,
        coulomb: field("coulomb", Some(0.0))?,
        coulomb_speed: field("coulomb_speed", Some(DEFAULT_COULOMB_SPEED))?,
        torque_limit: field("torque_limit", Some(f64::INFINITY))?,
        kp: None,
        kd: None,
        kv: None,
    };
    w.check(n).map_err(to_py_err)?;
    Ok(w)
}

/// The options every controller takes (see `cdpr/_core.pyi`).
/// `names` are `[method, model, drive, cable]`, `fk` is `(tol, max_iterations, max_residual)`.
fn common(
    robot: &PyRobot,
    names: [&str; 4],
    winch_model: Option<&Bound<'_, PyAny>>,
    home: Option<&Bound<'_, PyAny>>,
    max_fk_misses: Option<&Bound<'_, PyAny>>,
    fk: (Option<f64>, Option<&Bound<'_, PyAny>>, Option<f64>),
) -> PyResult<CommonOptions> {
    let [method, model, drive, cable] = names;
    let (tol, max_iterations, max_residual) = fk;
    let n = robot.robot.n_cables();
    let cable = match CableKind::from_name(cable) {
        Some(k @ (CableKind::Rigid | CableKind::Elastic)) => k,
        _ => {
            return Err(InvalidInputError::new_err(format!(
                "cable: expected 'rigid' or 'elastic', got {:?}",
                super::args::shorten(cable)
            )))
        }
    };
    let int = |argument: &str, obj: Option<&Bound<'_, PyAny>>| -> PyResult<Option<i64>> {
        obj.filter(|o| !o.is_none())
            .map(|o| super::args::int(argument, o))
            .transpose()
    };
    let max_fk_misses =
        int("max_fk_misses", max_fk_misses)?.unwrap_or(crate::controllers::DEFAULT_MAX_FK_MISSES as i64);
    if max_fk_misses < 1 {
        return Err(InvalidInputError::new_err(format!(
            "max_fk_misses: must be at least 1, got {max_fk_misses}"
        )));
    }
    let max_iterations = int("max_iterations", max_iterations)?;
    let home = match home.filter(|h| !h.is_none()) {
        Some(h) => Some(robot.home_or(Some(h))?),
        None => None,
    };
    Ok(CommonOptions {
        model: parse_model(model)?,
        method: parse_method(method)?,
        drive: parse_mode(drive).map_err(|_| {
            InvalidInputError::new_err(format!(
                "drive: expected 'tension', 'torque', 'position' or 'velocity', got {:?}",
                super::args::shorten(drive)
            ))
        })?,
        winches: winch_model
            .filter(|w| !w.is_none())
            .map(|w| winches(w, n))
            .transpose()?,
        cable,
        fk: fk_options(&robot.robot, tol, max_iterations, max_residual)?,
        max_fk_misses: max_fk_misses as usize,
        home,
    })
}

/// A controller pyclass's constructor and the methods every controller has (step, reset, robot,
/// drive, estimate, fk_misses, stopped). The constructor takes the robot, the positional `$data`
/// arrays, the keyword-only `$option`s (defaults in brackets), then the options of [`common`];
/// `$build` makes the core controller, with `$robot` the `PyRobot` and `$options` the
/// [`CommonOptions`].
macro_rules! controller_class {
    (
        $ty:ident, drive = $drive:tt,
        ($($data:ident),*),
        ($($(#[$attr:meta])* $option:ident: $option_ty:ty = [$($default:tt)*]),*),
        |$robot:ident, $options:ident| $build:block
    ) => {
        #[pymethods]
        impl $ty {
            #[new]
            #[pyo3(signature = (robot, $($data,)* *, $($option = $($default)*,)* drive = $drive, winches = None, method = "exact", model = "point", cable = "rigid", home = None, max_fk_misses = None, tol = None, max_iterations = None, max_residual = None))]
            #[allow(clippy::too_many_arguments)]
            fn new(
                robot: &Bound<'_, PyRobot>,
                $($data: &Bound<'_, PyAny>,)*
                $($(#[$attr])* $option: $option_ty,)*
                drive: &str,
                winches: Option<&Bound<'_, PyAny>>,
                method: &str,
                model: &str,
                cable: &str,
                home: Option<&Bound<'_, PyAny>>,
                max_fk_misses: Option<&Bound<'_, PyAny>>,
                #[pyo3(from_py_with = super::args::optional_float::tol)] tol: Option<f64>,
                max_iterations: Option<&Bound<'_, PyAny>>,
                #[pyo3(from_py_with = super::args::optional_float::max_residual)] max_residual: Option<f64>,
            ) -> PyResult<$ty> {
                let $robot = robot.get();
                let $options = common(
                    $robot,
                    [method, model, drive, cable],
                    winches,
                    home,
                    max_fk_misses,
                    (tol, max_iterations, max_residual),
                )?;
                let core = $build;
                Ok($ty {
                    buffers: Buffers::new(&core),
                    core,
                    robot: robot.clone().unbind(),
                })
            }

            /// One control period.
            fn step(
                &mut self,
                measurement: &Bound<'_, PyAny>,
                reference: &Bound<'_, PyAny>,
                #[pyo3(from_py_with = super::args::float_arg::dt)] dt: f64,
            ) -> PyResult<PyCommand> {
                step(&mut self.core, &mut self.buffers, measurement, reference, dt)
            }

            /// Resets the controller.
            fn reset(&mut self, pose: &Bound<'_, PyAny>) -> PyResult<()> {
                let pose = super::args::vector("pose", pose, self.core.dof())?;
                self.core.reset(slice(&pose)).map_err(to_py_err)
            }

            #[getter]
            fn robot(&self, py: Python<'_>) -> Py<PyRobot> {
                self.robot.clone_ref(py)
            }
            #[getter]
            fn drive(&self) -> &'static str {
                self.core.mode().name()
            }
            #[getter]
            fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                read_only_vector(py, self.core.estimate())
            }
            #[getter]
            fn fk_misses(&self) -> usize {
                self.core.fk_misses()
            }
            #[getter]
            fn stopped(&self) -> bool {
                self.core.stopped()
            }
        }
    };
}

/// Computed-torque control.
#[pyclass(name = "ComputedTorque", module = "cdpr.controllers")]
pub struct PyComputedTorque {
    core: ComputedTorque,
    buffers: Buffers,
    robot: Py<PyRobot>,
}

controller_class!(PyComputedTorque, drive = "tension", (kp, kd), (), |r, options| {
    ComputedTorque::new(Arc::clone(&r.robot), &values("kp", kp)?, &values("kd", kd)?, &options).map_err(to_py_err)?
});
vector_getters!(PyComputedTorque, core(): [kp, kd, weights, velocity, wrench]);

#[pymethods]
impl PyComputedTorque {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "ComputedTorque(kp={}, kd={}, drive='{}', stopped={})",
            read_only_vector(py, self.core.kp()).repr()?,
            read_only_vector(py, self.core.kd()).repr()?,
            self.core.mode().name(),
            bool_text(self.core.stopped())
        ))
    }
}

/// Per-cable length PID.
#[pyclass(name = "JointPID", module = "cdpr.controllers")]
pub struct PyJointPid {
    core: JointPid,
    buffers: Buffers,
    robot: Py<PyRobot>,
}

controller_class!(
    PyJointPid,
    drive = "torque",
    (kp, ki, kd),
    (
        feedforward: Option<&str> = [Some("tensions")],
        anti_windup: Option<&str> = [Some("clamp")],
        #[pyo3(from_py_with = super::args::optional_float::tracking_time)]
        tracking_time: Option<f64> = [None],
        output_limit: Option<&Bound<'_, PyAny>> = [None],
        rate_limit: Option<&Bound<'_, PyAny>> = [None]
    ),
    |r, options| {
        let feedforward = match feedforward {
            Some("tensions") => true,
            None => false,
            Some(other) => {
                return Err(InvalidInputError::new_err(format!(
                    "feedforward: expected 'tensions' or None, got {:?}",
                    super::args::shorten(other)
                )))
            }
        };
        let anti_windup = match anti_windup {
            None => AntiWindup::None,
            Some("clamp") => AntiWindup::Clamp,
            Some("back_calculation") => AntiWindup::BackCalculation { tracking_time },
            Some(other) => {
                return Err(InvalidInputError::new_err(format!(
                    "anti_windup: expected 'clamp', 'back_calculation' or None, got {:?}",
                    super::args::shorten(other)
                )))
            }
        };
        if tracking_time.is_some() && !matches!(anti_windup, AntiWindup::BackCalculation { .. }) {
            return Err(InvalidInputError::new_err(
                "tracking_time: only with anti_windup='back_calculation'",
            ));
        }
        let limit = |argument: &str, obj: Option<&Bound<'_, PyAny>>| -> PyResult<Vec<f64>> {
            obj.filter(|o| !o.is_none())
                .map_or(Ok(vec![f64::INFINITY]), |o| values(argument, o))
        };
        let pid = JointPidOptions {
            feedforward,
            anti_windup,
            output_limit: limit("output_limit", output_limit)?,
            rate_limit: limit("rate_limit", rate_limit)?,
        };
        JointPid::new(
            Arc::clone(&r.robot),
            &values("kp", kp)?,
            &values("ki", ki)?,
            &values("kd", kd)?,
            &options,
            &pid,
        )
        .map_err(to_py_err)?
    }
);
vector_getters!(PyJointPid, core(): [integral, error]);

#[pymethods]
impl PyJointPid {
    #[getter]
    fn anti_windup(&self) -> Option<&'static str> {
        match self.core.options().anti_windup {
            AntiWindup::None => None,
            other => Some(other.name()),
        }
    }

    fn __repr__(&self) -> String {
        format!(
            "JointPID(drive='{}', anti_windup={}, stopped={})",
            self.core.mode().name(),
            self.anti_windup()
                .map_or_else(|| String::from("None"), |a| format!("'{a}'")),
            bool_text(self.core.stopped())
        )
    }
}

/// Task-space impedance.
#[pyclass(name = "Impedance", module = "cdpr.controllers")]
pub struct PyImpedance {
    core: Impedance,
    buffers: Buffers,
    robot: Py<PyRobot>,
}

controller_class!(
    PyImpedance,
    drive = "tension",
    (stiffness, damping),
    (pretension: Option<&Bound<'_, PyAny>> = [None]),
    |r, options| {
        let pretension = pretension
            .filter(|p| !p.is_none())
            .map(|p| values("pretension", p))
            .transpose()?;
        Impedance::new(
            Arc::clone(&r.robot),
            &matrix_values("stiffness", stiffness, r.robot.dof())?,
            &matrix_values("damping", damping, r.robot.dof())?,
            pretension.as_deref(),
            &options,
        )
        .map_err(to_py_err)?
    }
);
vector_getters!(PyImpedance, core(): [velocity, wrench]);

#[pymethods]
impl PyImpedance {
    /// The stiffness matrix K.
    #[getter]
    fn stiffness<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.square(py, self.core.stiffness())
    }
    /// The damping matrix D.
    #[getter]
    fn damping<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.square(py, self.core.damping())
    }
    #[getter]
    fn pretension<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.core.pretension().map(|p| read_only_vector(py, p))
    }

    fn __repr__(&self) -> String {
        format!(
            "Impedance(drive='{}', stopped={})",
            self.core.mode().name(),
            bool_text(self.core.stopped())
        )
    }
}

impl PyImpedance {
    /// A read-only (dof, dof) array of a row-major gain matrix.
    fn square<'py>(&self, py: Python<'py>, values: &[f64]) -> PyResult<Bound<'py, PyAny>> {
        let dof = self.core.dof();
        read_only_vector(py, values).reshape([dof, dof]).map(|a| a.into_any())
    }
}

/// The outcome of `project_wrench`.
#[pyclass(name = "WrenchProjection", module = "cdpr.controllers", frozen)]
pub struct WrenchProjection {
    tensions: Vec<f64>,
    wrench: Vec<f64>,
    residual: f64,
    converged: bool,
    iterations: usize,
}

#[pymethods]
impl WrenchProjection {
    #[getter]
    fn tensions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        read_only_vector(py, &self.tensions)
    }
    /// The projected wrench.
    #[getter]
    fn wrench<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        read_only_vector(py, &self.wrench)
    }
    #[getter]
    fn residual(&self) -> f64 {
        self.residual
    }
    #[getter]
    fn converged(&self) -> bool {
        self.converged
    }
    #[getter]
    fn iterations(&self) -> usize {
        self.iterations
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "WrenchProjection(tensions={}, wrench={}, residual={:?}, converged={}, iterations={})",
            read_only_vector(py, &self.tensions).repr()?,
            read_only_vector(py, &self.wrench).repr()?,
            self.residual,
            bool_text(self.converged),
            self.iterations
        ))
    }
}

/// Tensions within the limits whose wrench is closest to a requested one.
#[pyfunction]
#[pyo3(signature = (structure, wrench, t_min, t_max, *, weights=None, start=None))]
pub(crate) fn project_wrench(
    structure: &Bound<'_, PyAny>,
    wrench: &Bound<'_, PyAny>,
    t_min: &Bound<'_, PyAny>,
    t_max: &Bound<'_, PyAny>,
    weights: Option<&Bound<'_, PyAny>>,
    start: Option<&Bound<'_, PyAny>>,
) -> PyResult<WrenchProjection> {
    let a = floats("structure", structure)?;
    let (m, n) = match a.shape() {
        [m, n] if *m >= 1 && *n >= 1 && *m <= 6 && *n <= crate::model::MAX_CABLES => (*m, *n),
        shape => {
            return Err(InvalidInputError::new_err(format!(
                "structure: expected an (m, n) matrix with 1 <= m <= 6 and 1 <= n <= {}, got shape {}",
                crate::model::MAX_CABLES,
                shape_text(shape)
            )))
        }
    };
    let rows = slice(&a);
    if rows.iter().any(|v| !v.is_finite()) {
        return Err(InvalidInputError::new_err("structure: contains NaN or inf"));
    }
    // Column-major for the core.
    let mut columns = vec![0.0; m * n];
    for i in 0..m {
        for j in 0..n {
            columns[i + j * m] = rows[i * n + j];
        }
    }
    let finite = |argument: &str, v: Vec<f64>| -> PyResult<Vec<f64>> {
        if v.iter().all(|x| x.is_finite()) {
            Ok(v)
        } else {
            Err(InvalidInputError::new_err(format!("{argument}: contains NaN or inf")))
        }
    };
    let w = finite("wrench", slice(&super::args::vector("wrench", wrench, m)?).to_vec())?;
    let lo = finite("t_min", per_cable("t_min", t_min, n)?)?;
    let hi = per_cable("t_max", t_max, n)?;
    if let Some(i) = (0..n).position(|i| hi[i].is_nan() || hi[i] < lo[i]) {
        return Err(InvalidInputError::new_err(format!(
            "t_max[{i}]: must be >= t_min[{i}] = {}, got {}",
            lo[i], hi[i]
        )));
    }
    let weights = match weights.filter(|o| !o.is_none()) {
        Some(o) => per_cable("weights", o, m)?,
        None => vec![1.0; m],
    };
    if let Some(i) = weights.iter().position(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(InvalidInputError::new_err(format!(
            "weights[{i}]: must be finite and > 0, got {}",
            weights[i]
        )));
    }
    let mut t = match start.filter(|o| !o.is_none()) {
        Some(o) => finite("start", per_cable("start", o, n)?)?,
        None => (0..n)
            .map(|i| {
                if hi[i].is_finite() {
                    0.5 * (lo[i] + hi[i])
                } else {
                    lo[i]
                }
            })
            .collect(),
    };
    let mut ws = ProjectionWorkspace::new(m, n);
    let report = project(&columns, m, &w, &weights, &lo, &hi, &mut ws, &mut t);
    let wrench: Vec<f64> = (0..m)
        .map(|i| (0..n).map(|j| columns[i + j * m] * t[j]).sum())
        .collect();
    Ok(WrenchProjection {
        tensions: t,
        wrench,
        residual: report.residual,
        converged: report.converged,
        iterations: report.iterations,
    })
}

/// Times a controller's reset and step in Rust, for the benchmarks.
#[pyfunction]
#[pyo3(signature = (controller, measurement, reference, dt, start, *, samples=20000))]
pub(crate) fn _time_controller_step<'py>(
    py: Python<'py>,
    controller: &Bound<'py, PyAny>,
    measurement: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::args::float_arg::dt)] dt: f64,
    start: &Bound<'py, PyAny>,
    #[pyo3(from_py_with = super::args::count_arg::samples)] samples: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    if !(1..=1_000_000).contains(&samples) {
        return Err(InvalidInputError::new_err(format!(
            "samples: must be between 1 and 1000000, got {samples}"
        )));
    }
    let measurement = measurement
        .cast::<PyMeasurement>()
        .map_err(|_| InvalidInputError::new_err("measurement: expected a cdpr.Measurement"))?
        .get()
        .core()
        .clone();
    let reference = reference
        .cast::<PyReference>()
        .map_err(|_| InvalidInputError::new_err("reference: expected a cdpr.Reference"))?
        .get()
        .core()
        .clone();
    let start = floats("start", start)?;
    let start = slice(&start).to_vec();
    let times = with_controller(controller, |c| -> crate::error::Result<Vec<f64>> {
        let reference = super::signals::sized_reference(&reference, c.dof(), c.n_cables())?;
        let mut command = Command::new(c.mode(), c.n_cables());
        let mut out = Vec::with_capacity(samples);
        for k in 0..samples + samples / 10 + 1 {
            let begin = std::time::Instant::now();
            c.reset(&start)?;
            c.step(&measurement, &reference, dt, &mut command)?;
            let elapsed = begin.elapsed().as_nanos() as f64;
            if k > samples / 10 {
                out.push(elapsed);
            }
        }
        Ok(out)
    })?
    .map_err(to_py_err)?;
    Ok(PyArray1::from_vec(py, times))
}
