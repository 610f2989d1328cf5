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
    /// Total cable lengths.
    pub lengths: Py<PyAny>,
    /// Cable directions, from the platform towards the frame.
    pub directions: Py<PyAny>,
    pub free_lengths: Py<PyAny>,
    pub frame_wrap: Py<PyAny>,
    pub frame_swivel: Py<PyAny>,
    pub platform_wrap: Py<PyAny>,
    pub platform_swivel: Py<PyAny>,
    /// Where the cables leave the frame.
    pub frame_exits: Py<PyAny>,
    /// Where the cable forces act on the platform.
    pub platform_exits: Py<PyAny>,
}

result_repr!(IKResult, "IKResult", [lengths]);

/// Forward kinematics of one set of lengths.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct FKResult {
    /// The pose.
    pub pose: Py<PyAny>,
    /// Whether FK converged.
    pub converged: Py<PyAny>,
    pub iterations: Py<PyAny>,
    /// The length residual.
    pub residual: Py<PyAny>,
    /// Errors of the poses of a batch that failed.
    pub errors: Py<pyo3::types::PyDict>,
}

result_repr!(FKResult, "FKResult", [pose, converged, iterations, residual]);

/// Cable tensions of one state or a batch.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct TensionResult {
    /// The tensions.
    pub tensions: Py<PyAny>,
    /// Whether the tensions are feasible.
    pub feasible: Py<PyAny>,
    pub method: &'static str,
    pub iterations: Py<PyAny>,
    /// The wrench residual of the tensions.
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
    /// Poses at each time sample.
    pub poses: Py<PyAny>,
    /// Velocities at each time sample.
    pub velocities: Py<PyAny>,
}
result_repr!(SimulationResult, "SimulationResult", [time, poses, velocities]);
