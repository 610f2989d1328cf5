//! Frozen result objects (for a batch, the per-state fields have a leading (N,) axis), and the
//! macros that write the pyclasses' repeated `#[pymethods]`.

use pyo3::prelude::*;

/// `#[getter]`s of a pyclass that read its `$inner` field: `value_getters!(T, core: [a: f64])`
/// returns `self.core.a`, `value_getters!(T, core(): [a: f64])` returns `self.core.a()`.
macro_rules! value_getters {
    ($ty:ty, $inner:ident: [$($(#[$doc:meta])* $name:ident: $out:ty),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            $($(#[$doc])* #[getter] fn $name(&self) -> $out { self.$inner.$name })*
        }
    };
    ($ty:ty, $inner:ident(): [$($(#[$doc:meta])* $name:ident: $out:ty),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            $($(#[$doc])* #[getter] fn $name(&self) -> $out { self.$inner.$name() })*
        }
    };
}
pub(crate) use value_getters;

/// `#[getter]`s returning read-only float64 vectors of the pyclass's `$inner` field:
/// `vector_getters!(T, core: [a])` shows `self.core.a`, `vector_getters!(T, core(): [a])` shows
/// `self.core.a()`, and `vector_getters!(T, core: [a if has_a])` shows `self.core.a` when
/// `self.core.has_a`, else None.
macro_rules! vector_getters {
    ($ty:ty, $inner:ident: [$($(#[$doc:meta])* $name:ident if $flag:ident),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            $($(#[$doc])* #[getter]
            fn $name<'py>(&self, py: pyo3::Python<'py>) -> Option<pyo3::Bound<'py, numpy::PyArray1<f64>>> {
                self.$inner.$flag.then(|| crate::python::args::read_only_vector(py, &self.$inner.$name))
            })*
        }
    };
    ($ty:ty, $inner:ident: [$($(#[$doc:meta])* $name:ident),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            $($(#[$doc])* #[getter]
            fn $name<'py>(&self, py: pyo3::Python<'py>) -> pyo3::Bound<'py, numpy::PyArray1<f64>> {
                crate::python::args::read_only_vector(py, &self.$inner.$name)
            })*
        }
    };
    ($ty:ty, $inner:ident(): [$($(#[$doc:meta])* $name:ident),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            $($(#[$doc])* #[getter]
            fn $name<'py>(&self, py: pyo3::Python<'py>) -> pyo3::Bound<'py, numpy::PyArray1<f64>> {
                crate::python::args::read_only_vector(py, self.$inner.$name())
            })*
        }
    };
}
pub(crate) use vector_getters;

/// `__repr__` of a result class: `Name(field=repr(field), ...)`, each field shown by Python's
/// own `repr` (so `None`, `True`, `0.3` and arrays read like Python).
macro_rules! result_repr {
    ($ty:ty, $name:literal, [$($field:ident),* $(,)?]) => {
        #[pyo3::pymethods]
        impl $ty {
            fn __repr__(&self, py: pyo3::Python<'_>) -> pyo3::PyResult<String> {
                use pyo3::prelude::*;
                let fields: Vec<String> = vec![$(format!(
                    "{}={}",
                    stringify!($field),
                    pyo3::BoundObject::into_bound((&self.$field).into_pyobject(py).map_err(Into::<pyo3::PyErr>::into)?)
                        .into_any()
                        .repr()?
                )),*];
                Ok(format!("{}({})", $name, fields.join(", ")))
            }
        }
    };
}
pub(crate) use result_repr;

/// Inverse kinematics of one pose.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct IKResult {
    /// Total cable lengths (n,). Pulley model: r·wrap + free length (+ platform wrap).
    pub lengths: Py<PyAny>,
    /// Unit vectors (n, d) from the platform towards the frame, along the free segment.
    pub directions: Py<PyAny>,
    pub free_lengths: Py<PyAny>,
    pub frame_wrap: Py<PyAny>,
    pub frame_swivel: Py<PyAny>,
    pub platform_wrap: Py<PyAny>,
    pub platform_swivel: Py<PyAny>,
    /// Points (n, d) where the cables leave the frame (the anchors in the point model).
    pub frame_exits: Py<PyAny>,
    /// Points (n, d) where the cable forces act on the platform, world frame.
    pub platform_exits: Py<PyAny>,
}

result_repr!(IKResult, "IKResult", [lengths]);

/// Forward kinematics of one set of lengths.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct FKResult {
    /// (dof,) pose, angles wrapped to (−π, π].
    pub pose: Py<PyAny>,
    /// The solver met its stopping test and residual ≤ max_residual.
    pub converged: Py<PyAny>,
    pub iterations: Py<PyAny>,
    /// ‖l(pose) − lengths‖₂ in metres.
    pub residual: Py<PyAny>,
    /// A batch with `check=False`: pose index → the error of each pose without a geometry or an
    /// FK start (its pose and residual are NaN, `converged` False). Empty otherwise.
    pub errors: Py<pyo3::types::PyDict>,
}

result_repr!(FKResult, "FKResult", [pose, converged, iterations, residual]);

/// Cable tensions of one state or a batch.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct TensionResult {
    /// (n,) newtons, always within the limits; when infeasible, see `residual`.
    pub tensions: Py<PyAny>,
    /// A·t = w and t_min ≤ t ≤ t_max hold: ‖A·t − w‖ ≤ 1e-10·(1 + |w|∞ + max|A|·Σ|t|).
    pub feasible: Py<PyAny>,
    pub method: &'static str,
    pub iterations: Py<PyAny>,
    /// ‖A·t − w‖₂ of the returned tensions.
    pub residual: Py<PyAny>,
}

result_repr!(
    TensionResult,
    "TensionResult",
    [tensions, feasible, method, iterations, residual]
);

/// Forward dynamics: the state at each time sample.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct SimulationResult {
    pub time: Py<PyAny>,
    /// (N, dof).
    pub poses: Py<PyAny>,
    /// (N, dof), time derivatives of the pose coordinates.
    pub velocities: Py<PyAny>,
}
result_repr!(SimulationResult, "SimulationResult", [time, poses, velocities]);
