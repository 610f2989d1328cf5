//! `Command`, `Measurement` and `Reference`: the signals between a controller and a machine, as
//! frozen Python objects around the core's structs (`crate::signals`). Their arrays are read-only
//! copies; the Rust values are reached by [`PyCommand::core`] and friends.

use pyo3::prelude::*;

use super::args::{optional_vector, read_only_vector, slice};
use super::results::{value_getters, vector_getters};
use super::{to_py_err, InvalidInputError};
use crate::signals::{Command, DriveMode, Measurement, Reference};

/// The drive mode named `name`, or an error listing the modes.
pub(crate) fn parse_mode(name: &str) -> PyResult<DriveMode> {
    DriveMode::from_name(name).ok_or_else(|| {
        let names: Vec<_> = DriveMode::ALL.iter().map(|m| format!("{:?}", m.name())).collect();
        InvalidInputError::new_err(format!(
            "mode: expected one of {}, got {:?}",
            names.join(", "),
            super::args::shorten(name)
        ))
    })
}

/// A 1-D float argument of any length (it sets the number of cables).
fn any_vector(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    let array = super::args::floats(argument, obj)?;
    if array.ndim() != 1 {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected a 1-D array, got shape {}",
            super::args::shape_text(array.shape())
        )));
    }
    Ok(slice(&array).to_vec())
}

fn optional(argument: &str, obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<Vec<f64>>> {
    Ok(optional_vector(argument, obj, n)?.map(|a| slice(&a).to_vec()))
}

/// A frozen signal pyclass `$py` (Python name `$name`) around a core value: its accessor
/// ([`PyCommand::core`]), a pyclass holding a copy of one (`from_core`), and `==` by value.
macro_rules! signal_class {
    ($(#[$doc:meta])* $py:ident, $name:tt, $core:ty) => {
        $(#[$doc])*
        #[pyclass(name = $name, module = "cdpr", frozen)]
        pub struct $py {
            pub(crate) core: $core,
        }

        // The controllers' bindings use every accessor.
        #[allow(dead_code)]
        impl $py {
            /// The core value.
            pub(crate) fn core(&self) -> &$core {
                &self.core
            }

            /// A Python object holding a copy of `core`.
            pub(crate) fn from_core(core: &$core) -> $py {
                $py { core: core.clone() }
            }
        }

        #[pymethods]
        impl $py {
            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other
                    .cast::<$py>()
                    .map(|o| o.get().core == self.core)
                    .unwrap_or(false)
            }
        }
    };
}

/// `True` or `False`, as Python writes a bool.
pub(crate) fn bool_text(value: bool) -> &'static str {
    if value {
        "True"
    } else {
        "False"
    }
}

fn array_repr(py: Python<'_>, values: &[f64]) -> PyResult<String> {
    Ok(read_only_vector(py, values).repr()?.to_string())
}

signal_class!(
    /// What a controller writes for one control period.
    PyCommand,
    "Command",
    Command
);

#[pymethods]
impl PyCommand {
    #[new]
    #[pyo3(signature = (mode, values, *, feedforward=None, tensions=None, feasible=false, saturated=false, fk_converged=false, safe_stop=false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        mode: &str,
        values: &Bound<'_, PyAny>,
        feedforward: Option<&Bound<'_, PyAny>>,
        tensions: Option<&Bound<'_, PyAny>>,
        feasible: bool,
        saturated: bool,
        fk_converged: bool,
        safe_stop: bool,
    ) -> PyResult<PyCommand> {
        let mode = parse_mode(mode)?;
        let values = any_vector("values", values)?;
        let n = values.len();
        let mut core = Command::new(mode, n);
        core.values = values;
        if let Some(f) = optional("feedforward", feedforward, n)? {
            core.feedforward = f;
        }
        if let Some(t) = optional("tensions", tensions, n)? {
            core.tensions = t;
        }
        core.feasible = feasible;
        core.saturated = saturated;
        core.fk_converged = fk_converged;
        core.safe_stop = safe_stop;
        core.check(n).map_err(to_py_err)?;
        Ok(PyCommand { core })
    }

    #[getter]
    fn mode(&self) -> &'static str {
        self.core.mode.name()
    }
    #[getter]
    fn unit(&self) -> &'static str {
        self.core.mode.unit()
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let c = &self.core;
        Ok(format!(
            "Command({:?}, {}, feedforward={}, tensions={}, feasible={}, saturated={}, fk_converged={}, safe_stop={})",
            c.mode.name(),
            array_repr(py, &c.values)?,
            array_repr(py, &c.feedforward)?,
            array_repr(py, &c.tensions)?,
            bool_text(c.feasible),
            bool_text(c.saturated),
            bool_text(c.fk_converged),
            bool_text(c.safe_stop)
        ))
    }
}

vector_getters!(PyCommand, core: [values, feedforward, tensions]);
value_getters!(PyCommand, core: [feasible: bool, saturated: bool, fk_converged: bool, safe_stop: bool]);
value_getters!(PyCommand, core(): [n_cables: usize]);

signal_class!(
    /// What the sensors read at one instant.
    PyMeasurement,
    "Measurement",
    Measurement
);

#[pymethods]
impl PyMeasurement {
    #[new]
    #[pyo3(signature = (angles, *, rates=None, tensions=None, time=0.0))]
    fn new(
        angles: &Bound<'_, PyAny>,
        rates: Option<&Bound<'_, PyAny>>,
        tensions: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::float_arg::time)] time: f64,
    ) -> PyResult<PyMeasurement> {
        let angles = any_vector("angles", angles)?;
        let n = angles.len();
        let mut core = Measurement::new(n);
        core.angles = angles;
        core.time = time;
        if let Some(r) = optional("rates", rates, n)? {
            core.rates = r;
            core.has_rates = true;
        }
        if let Some(t) = optional("tensions", tensions, n)? {
            core.tensions = t;
            core.has_tensions = true;
        }
        core.check(n).map_err(to_py_err)?;
        Ok(PyMeasurement { core })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let c = &self.core;
        let mut text = format!("Measurement({}", array_repr(py, &c.angles)?);
        if c.has_rates {
            text += &format!(", rates={}", array_repr(py, &c.rates)?);
        }
        if c.has_tensions {
            text += &format!(", tensions={}", array_repr(py, &c.tensions)?);
        }
        text += &format!(", time={:?})", c.time);
        Ok(text)
    }
}

value_getters!(PyMeasurement, core: [time: f64]);
vector_getters!(PyMeasurement, core: [angles]);
vector_getters!(PyMeasurement, core: [
    /// Measured winch rates.
    rates if has_rates,
    /// Measured cable tensions.
    tensions if has_tensions,
]);
value_getters!(PyMeasurement, core(): [n_cables: usize]);

signal_class!(
    /// The state a controller tracks at one instant.
    PyReference,
    "Reference",
    Reference
);

#[pymethods]
impl PyReference {
    #[new]
    #[pyo3(signature = (pose, *, velocity=None, acceleration=None, tensions=None))]
    fn new(
        pose: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        acceleration: Option<&Bound<'_, PyAny>>,
        tensions: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyReference> {
        let pose = any_vector("pose", pose)?;
        let dof = pose.len();
        let velocity = optional("velocity", velocity, dof)?.unwrap_or_else(|| vec![0.0; dof]);
        let acceleration = optional("acceleration", acceleration, dof)?.unwrap_or_else(|| vec![0.0; dof]);
        let (tensions, has_tensions) = match tensions.filter(|t| !t.is_none()) {
            Some(t) => (any_vector("tensions", t)?, true),
            None => (Vec::new(), false),
        };
        let core = Reference {
            pose,
            velocity,
            acceleration,
            tensions,
            has_tensions,
        };
        core.check(dof, core.tensions.len()).map_err(to_py_err)?;
        Ok(PyReference { core })
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let c = &self.core;
        let mut text = format!(
            "Reference({}, velocity={}, acceleration={}",
            array_repr(py, &c.pose)?,
            array_repr(py, &c.velocity)?,
            array_repr(py, &c.acceleration)?
        );
        if c.has_tensions {
            text += &format!(", tensions={}", array_repr(py, &c.tensions)?);
        }
        Ok(text + ")")
    }
}

vector_getters!(PyReference, core: [pose, velocity, acceleration]);
vector_getters!(PyReference, core: [
    /// Planned tensions.
    tensions if has_tensions
]);
value_getters!(PyReference, core(): [dof: usize]);

/// A `Reference` sized for a robot of `dof` coordinates and `n` cables: one built without
/// tensions gets n zero tensions (flagged absent). For the controllers' bindings.
#[allow(dead_code)]
pub(crate) fn sized_reference(reference: &Reference, dof: usize, n: usize) -> crate::error::Result<Reference> {
    let mut r = reference.clone();
    if !r.has_tensions && r.tensions.len() != n {
        r.tensions = vec![0.0; n];
    }
    r.check(dof, n)?;
    Ok(r)
}
