//! Tension distribution, inverse dynamics and the wrench-feasible workspace.

use std::cell::RefCell;

use super::InvalidInputError;
use nalgebra::DMatrixView;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyFloat;
use pyo3::IntoPyObjectExt;
use rayon::prelude::*;

use super::args::{floats, matrix, optional_rows, optional_vector, shape_text, slice, try_filled, vector, Floats};
use super::args::{parse_model, write_out};
use super::names::parse_method;
use super::results::TensionResult;
use super::robot::PyRobot;
use super::{to_py_err, InfeasibleError};
use crate::tensions::{distribute, Method, TensionReport, TensionWorkspace};
use crate::workspace::Feasibility;

/// Scratch of `distribute_tensions`, grown to the largest problem seen on this thread.
struct Scratch {
    workspace: TensionWorkspace,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

thread_local! {
    static SCRATCH: RefCell<Scratch> = RefCell::new(Scratch {
        workspace: TensionWorkspace::new(6, 16),
        lower: vec![0.0; 16],
        upper: vec![0.0; 16],
    });
}

fn result(py: Python<'_>, tensions: Bound<'_, PyAny>, report: TensionReport) -> PyResult<TensionResult> {
    Ok(TensionResult {
        tensions: tensions.unbind(),
        feasible: report.feasible.into_pyobject(py)?.to_owned().into_any().unbind(),
        method: report.method.name(),
        iterations: report.iterations.into_pyobject(py)?.into_any().unbind(),
        residual: report.residual.into_pyobject(py)?.into_any().unbind(),
    })
}

/// Per-cable bounds: an (n,) array read in place, or a scalar spread into `spread`.
enum Bounds<'py> {
    Array(Floats<'py>),
    Scalar(f64),
}

impl Bounds<'_> {
    fn values<'a>(&'a self, spread: &'a mut [f64]) -> &'a [f64] {
        match self {
            Bounds::Array(a) => slice(a),
            Bounds::Scalar(v) => {
                spread.fill(*v);
                spread
            }
        }
    }
}

fn bounds<'py>(argument: &str, obj: &Bound<'py, PyAny>, n: usize) -> PyResult<Bounds<'py>> {
    if let Ok(value) = obj.cast::<PyFloat>() {
        return Ok(Bounds::Scalar(value.value()));
    }
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok(Bounds::Scalar(slice(&array)[0])),
        [m] if *m == n => Ok(Bounds::Array(array)),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar or shape ({n},), got shape {}",
            shape_text(shape)
        ))),
    }
}

/// Tension distribution for any structure matrix and wrench.
#[pyfunction]
#[pyo3(signature = (a, w, t_min, t_max, *, method="exact", reference=None))]
pub(crate) fn distribute_tensions<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    w: &Bound<'py, PyAny>,
    t_min: &Bound<'py, PyAny>,
    t_max: &Bound<'py, PyAny>,
    method: &str,
    reference: Option<&Bound<'py, PyAny>>,
) -> PyResult<TensionResult> {
    let method = parse_method(method)?;
    let a = floats("A", a)?;
    let [m, n] = *a.shape() else {
        return Err(InvalidInputError::new_err(format!(
            "A: expected a 2-D structure matrix (m, n), got shape {}",
            shape_text(a.shape())
        )));
    };
    if n > crate::model::MAX_CABLES {
        return Err(InvalidInputError::new_err(format!(
            "A: {n} cables (columns): at most {} are supported",
            crate::model::MAX_CABLES
        )));
    }
    let w_array = floats("w", w)?;
    if w_array.len() != m || w_array.ndim() > 2 || (w_array.ndim() == 2 && w_array.shape()[1] != 1) {
        return Err(InvalidInputError::new_err(format!(
            "w: expected shape ({m},), got {}",
            shape_text(w_array.shape())
        )));
    }
    let (t_min, t_max) = (bounds("t_min", t_min, n)?, bounds("t_max", t_max, n)?);
    let reference = optional_vector("reference", reference, n)?;
    let t = PyArray1::<f64>::zeros(py, n, false);
    let report = SCRATCH
        .with_borrow_mut(|scratch| {
            let Scratch {
                workspace,
                lower,
                upper,
            } = scratch;
            if workspace.max_m() < m || workspace.max_n() < n {
                *workspace = TensionWorkspace::new(m.max(workspace.max_m()), n.max(workspace.max_n()));
            }
            lower.resize(lower.len().max(n), 0.0);
            upper.resize(upper.len().max(n), 0.0);
            let row_major = slice(&a);
            if row_major.len() != m * n {
                // Changed in place by the conversion of a later argument.
                return Err(crate::tensions::TensionError::DimensionMismatch(format!(
                    "A changed during the call: it now has {} entries, expected {m} x {n}",
                    row_major.len()
                )));
            }
            // SAFETY: `t` was just created here and is not shared yet.
            let t = unsafe { t.as_slice_mut() }.expect("new arrays are contiguous");
            // NumPy's row-major A, read in place through its strides (its length was checked above).
            distribute(
                &DMatrixView::from_slice_with_strides(row_major, m, n, n, 1),
                slice(&w_array),
                t_min.values(&mut lower[..n]),
                t_max.values(&mut upper[..n]),
                method,
                reference.as_ref().map(slice),
                workspace,
                t,
            )
        })
        .map_err(|e| to_py_err(e.into()))?;
    result(py, t.into_any(), report)
}

fn format_vector(values: &[f64]) -> String {
    format!(
        "[{}]",
        values.iter().map(|v| format!("{v:.4}")).collect::<Vec<_>>().join(" ")
    )
}

impl PyRobot {
    /// The cable wrench for (pose, velocity, acceleration) and an external wrench, into `out`.
    fn required<'py>(
        &self,
        pose: &[f64],
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        out: &mut [f64],
    ) -> PyResult<()> {
        let dof = self.robot.dof();
        let velocity = optional_vector("velocity", velocity, dof)?;
        let acceleration = optional_vector("acceleration", acceleration, dof)?;
        let external = optional_vector("wrench", wrench, dof)?;
        for (argument, values) in [("pose", Some(pose)), ("wrench", external.as_ref().map(slice))] {
            if values.is_some_and(|v| !v.iter().all(|x| x.is_finite())) {
                return Err(InvalidInputError::new_err(format!("{argument}: contains NaN or inf")));
            }
        }
        let rest = &[0.0; 6][..dof];
        self.robot
            .required_wrench_mut(
                pose,
                velocity.as_ref().map_or(rest, slice),
                acceleration.as_ref().map_or(rest, slice),
                external.as_ref().map(slice),
                out,
            )
            .map_err(to_py_err)
    }
}

#[pymethods]
impl PyRobot {
    /// The cable wrench that makes the platform follow a state.
    #[pyo3(signature = (pose, *, velocity=None, acceleration=None, wrench=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dof = self.robot.dof();
        let q = vector("pose", pose, dof)?;
        let mut out = [0.0; 6];
        self.required(slice(&q), velocity, acceleration, wrench, &mut out[..dof])?;
        Ok(PyArray1::from_slice(py, &out[..dof]))
    }

    /// Cable tensions for a state's wrench.
    #[pyo3(signature = (pose, *, model="point", method="exact", velocity=None, acceleration=None, wrench=None, check=true, out=None))]
    #[allow(clippy::too_many_arguments)]
    fn tensions<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        model: &str,
        method: &str,
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        check: bool,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<TensionResult> {
        let (model, method) = (parse_model(model)?, parse_method(method)?);
        let (array, batched) = self.poses_with_out(pose, out)?;
        let q = slice(&array);
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        if batched {
            return self.tensions_batch(py, q, velocity, acceleration, wrench, model, method, check);
        }
        let mut required = [0.0; 6];
        let required = &mut required[..dof];
        self.required(q, velocity, acceleration, wrench, required)?;
        let mut t = [0.0; 64];
        let mut heap;
        let t: &mut [f64] = if n <= t.len() {
            &mut t[..n]
        } else {
            heap = vec![0.0; n];
            &mut heap
        };
        let report = self.with_data(|robot, data| {
            robot
                .tensions_for_wrench_mut(q, model, required, method, data, t)
                .map_err(to_py_err)
        })?;
        if check && !report.feasible {
            return Err(InfeasibleError::new_err(format!(
                "no tensions within the limits produce the wrench {} at pose {} (method {}, residual {:.3e})",
                format_vector(required),
                format_vector(q),
                report.method.name(),
                report.residual
            )));
        }
        result(py, write_out(py, out, t)?, report)
    }
}

impl PyRobot {
    /// `answer` of each pose's static-equilibrium outcome, in parallel with the GIL released: an
    /// (N,) array, or for one pose with `single` the value itself.
    fn feasibility<'py, T>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        model: &str,
        wrench: Option<&Bound<'py, PyAny>>,
        single: bool,
        answer: fn(Feasibility) -> T,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        T: numpy::Element + Copy + IntoPyObject<'py>,
    {
        let model = parse_model(model)?;
        let (array, batched) = self.poses("poses", poses)?;
        let flat = slice(&array);
        let external = optional_vector("wrench", wrench, self.robot.dof())?;
        let external = external.as_ref().map(slice);
        let robot = &*self.robot;
        let dof = robot.dof();
        let mut outcome = try_filled(Feasibility::Feasible, flat.len() / dof)?;
        py.detach(|| {
            outcome.par_iter_mut().zip(flat.par_chunks(dof)).try_for_each_init(
                || robot.data(),
                |data, (slot, q)| {
                    *slot = robot.wrench_feasibility_mut(q, model, external, data)?;
                    Ok(())
                },
            )
        })
        .map_err(to_py_err)?;
        let mut out = try_filled(answer(Feasibility::Feasible), outcome.len())?;
        for (slot, f) in out.iter_mut().zip(&outcome) {
            *slot = answer(*f);
        }
        match (single && !batched, out.first()) {
            (true, Some(value)) => (*value).into_bound_py_any(py),
            _ => Ok(PyArray1::from_vec(py, out).into_any()),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn tensions_batch<'py>(
        &self,
        py: Python<'py>,
        poses: &[f64],
        velocity: Option<&Bound<'py, PyAny>>,
        acceleration: Option<&Bound<'py, PyAny>>,
        wrench: Option<&Bound<'py, PyAny>>,
        model: crate::CableModel,
        method: Method,
        check: bool,
    ) -> PyResult<TensionResult> {
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let count = poses.len() / dof;
        let velocity = optional_rows("velocity", velocity, count, dof, " like the poses")?;
        let acceleration = optional_rows("acceleration", acceleration, count, dof, " like the poses")?;
        let external = optional_vector("wrench", wrench, dof)?;
        let (v, a, e) = (
            velocity.as_ref().map(slice),
            acceleration.as_ref().map(slice),
            external.as_ref().map(slice),
        );
        let robot = &*self.robot;
        let batch = py
            .detach(|| robot.tensions_batch(poses, v, a, e, model, method))
            .map_err(to_py_err)?;
        if check {
            if let Some(k) = batch.feasible.iter().position(|f| !f) {
                return Err(InfeasibleError::new_err(format!(
                    "no tensions within the limits at sample {k} of {count} (pose {}, method {}, residual {:.3e})",
                    format_vector(&poses[k * dof..(k + 1) * dof]),
                    method.name(),
                    batch.residual[k]
                )));
            }
        }
        Ok(TensionResult {
            tensions: matrix(py, count, n, batch.tensions)?.into_any().unbind(),
            feasible: PyArray1::from_vec(py, batch.feasible).into_any().unbind(),
            method: method.name(),
            iterations: PyArray1::from_vec(py, batch.iterations).into_any().unbind(),
            residual: PyArray1::from_vec(py, batch.residual).into_any().unbind(),
        })
    }
}

/// `#[pymethods]` of `PyRobot` that answer from each pose's static-equilibrium outcome
/// ([`PyRobot::feasibility`]), all with the same arguments: `name(single) => answer`, `single`
/// when one pose gives a value rather than a (1,) array.
macro_rules! feasibility_methods {
    ($($(#[$doc:meta])* $name:ident($single:literal) => $answer:expr;)*) => {
        #[pymethods]
        impl PyRobot {
            $($(#[$doc])*
            #[pyo3(signature = (poses, *, model="point", wrench=None))]
            fn $name<'py>(
                &self, py: Python<'py>, poses: &Bound<'py, PyAny>, model: &str, wrench: Option<&Bound<'py, PyAny>>,
            ) -> PyResult<Bound<'py, PyAny>> {
                self.feasibility(py, poses, model, wrench, $single, $answer)
            })*
        }
    };
}

feasibility_methods! {
    /// Whether tensions within the limits hold each pose in static equilibrium.
    wrench_feasible(true) => |f| f == Feasibility::Feasible;
    /// Outcome codes of the static-equilibrium test.
    _wrench_feasibility(false) => |f| f.code() as i8;
}
