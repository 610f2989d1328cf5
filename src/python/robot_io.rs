//! A robot's files, text and dicts (TOML, JSON, Python dicts) and its pickling.

use pyo3::prelude::*;

use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::Robot;

#[pymethods]
impl PyRobot {
    // -- files and dicts ---------------------------------------------------------------
    /// A robot from a robot file.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| os_error(&path, &e))?;
        Ok(PyRobot::from_robot(
            Robot::from_file_text(&path, &text).map_err(to_py_err)?,
        ))
    }
    /// Writes the robot file.
    fn to_file(&self, path: std::path::PathBuf) -> PyResult<()> {
        let text = self.robot.to_file_text(&path).map_err(to_py_err)?;
        std::fs::write(&path, text).map_err(|e| os_error(&path, &e))
    }
    /// A robot from TOML text.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(PyRobot::from_robot(Robot::from_toml_str(text).map_err(to_py_err)?))
    }
    /// The robot file as TOML text.
    fn to_toml(&self) -> String {
        self.robot.to_toml_string()
    }
    /// A robot from JSON text.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(PyRobot::from_robot(Robot::from_json_str(text).map_err(to_py_err)?))
    }
    /// The robot file as JSON text.
    fn to_json(&self) -> String {
        self.robot.to_json_string()
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((
            slf.get_type().getattr("from_json")?,
            (slf.get().robot.to_json_string(),),
        ))
    }
    /// Copies of the immutable robot are the robot itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }
}

/// Python's own `OSError` subclass for an I/O error on `path` (`FileNotFoundError`,
/// `IsADirectoryError`, `PermissionError`, ...): `OSError(errno, message, filename)` picks it.
fn os_error(path: &std::path::Path, error: &std::io::Error) -> PyErr {
    let message = error.kind().to_string();
    match error.raw_os_error() {
        Some(code) => pyo3::exceptions::PyOSError::new_err((code, message, path.display().to_string())),
        None => pyo3::exceptions::PyOSError::new_err(format!("{}: {error}", path.display())),
    }
}

/// How deeply a robot dict may nest: the schema needs 4 levels (a table of per-cable lists of
/// vectors); deeper input, or a list that holds itself, is refused before it exhausts the stack.
const MAX_DICT_DEPTH: usize = 16;

/// A Python value (dict, list, tuple, ndarray, number, str, bool, None) as JSON. Floats that
/// JSON cannot hold become the strings "inf", "-inf" and "nan", which the schema names.
fn to_json_value(obj: &Bound<'_, PyAny>, depth: usize) -> PyResult<serde_json::Value> {
    use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
    use serde_json::Value;
    if depth > MAX_DICT_DEPTH {
        return Err(InvalidInputError::new_err(format!(
            "robot dict: nested more than {MAX_DICT_DEPTH} levels deep (or a list that contains itself)"
        )));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = obj.cast::<PyInt>() {
        return match i.extract::<i64>() {
            Ok(v) => Ok(Value::from(v)),
            Err(_) => match i.extract::<f64>() {
                Ok(v) => Ok(Value::from(v)),
                Err(_) => Err(InvalidInputError::new_err(format!(
                    "robot dict: the integer {} is too large (beyond the range of a float)",
                    super::args::shorten(&i.to_string())
                ))),
            },
        };
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    if obj.cast::<PyFloat>().is_ok() || obj.hasattr("dtype")? && obj.getattr("ndim")?.extract::<usize>()? == 0 {
        let v: f64 = obj.extract()?;
        return Ok(serde_json::Number::from_f64(v).map(Value::Number).unwrap_or_else(|| {
            Value::String(
                if v.is_nan() {
                    "nan"
                } else if v > 0.0 {
                    "inf"
                } else {
                    "-inf"
                }
                .into(),
            )
        }));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = serde_json::Map::new();
        // A snapshot of the items: a value's `tolist()` may change the dict while it is read.
        for item in d.items().iter() {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let key = k.cast::<PyString>().map_err(|_| {
                InvalidInputError::new_err(format!(
                    "robot dict: keys must be strings, got {}",
                    super::args::shorten(&k.repr().map_or_else(|_| String::from("?"), |r| r.to_string()))
                ))
            })?;
            map.insert(key.to_cow()?.into_owned(), to_json_value(&v, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.hasattr("tolist")? && obj.hasattr("dtype")? {
        return to_json_value(&obj.call_method0("tolist")?, depth + 1);
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        return obj
            .try_iter()?
            .map(|item| to_json_value(&item?, depth + 1))
            .collect::<PyResult<Vec<_>>>()
            .map(Value::Array);
    }
    Err(InvalidInputError::new_err(format!(
        "robot dict: cannot represent {} in a robot file",
        obj.get_type().name()?
    )))
}

#[pymethods]
impl PyRobot {
    /// A robot from a dict in the robot-file schema.
    #[staticmethod]
    fn from_dict(description: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = to_json_value(description, 0)?.to_string();
        Ok(PyRobot::from_robot(Robot::from_json_str(&text).map_err(to_py_err)?))
    }

    /// The robot as a dict in the robot-file schema.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        pythonize::pythonize(py, &self.robot.description())
            .map_err(|e| InvalidInputError::new_err(format!("robot dict: {e}")))
    }
}
