//! NumPy ⇄ nalgebra conversions with argument-named errors.

use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// (n, 2) or (n, 3) array of points; planar rows get z = 0.
pub(crate) fn points(argument: &str, array: &PyReadonlyArray2<'_, f64>, planar: bool) -> PyResult<Vec<Vector3<f64>>> {
    let view = array.as_array();
    let width = if planar { 2 } else { 3 };
    if view.ncols() != width {
        return Err(PyValueError::new_err(format!(
            "{argument}: expected shape (n, {width}) for a {} robot, got {:?}",
            if planar { "planar" } else { "spatial" },
            view.shape()
        )));
    }
    if view.iter().any(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!("{argument}: contains NaN or inf")));
    }
    Ok(view
        .rows()
        .into_iter()
        .map(|row| Vector3::new(row[0], row[1], if planar { 0.0 } else { row[2] }))
        .collect())
}

/// A contiguous 1-D array as a slice, with its length checked when `expected` is given.
pub(crate) fn vector<'a>(
    argument: &str,
    array: &'a PyReadonlyArray1<'_, f64>,
    expected: Option<usize>,
) -> PyResult<&'a [f64]> {
    let slice = array
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{argument}: must be a contiguous 1-D array")))?;
    if let Some(n) = expected {
        if slice.len() != n {
            return Err(PyValueError::new_err(format!(
                "{argument}: expected shape ({n},), got ({},)",
                slice.len()
            )));
        }
    }
    Ok(slice)
}

/// A C-contiguous (N, width) array as a flat slice.
pub(crate) fn rows<'a>(argument: &str, array: &'a PyReadonlyArray2<'_, f64>, width: usize) -> PyResult<&'a [f64]> {
    let shape = array.as_array().shape().to_vec();
    if shape[1] != width {
        return Err(PyValueError::new_err(format!(
            "{argument}: expected shape (N, {width}), got {shape:?}"
        )));
    }
    array
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{argument}: must be a C-contiguous array")))
}

/// [`vector`] for an optional argument.
pub(crate) fn optional_vector<'a>(
    argument: &str,
    array: &'a Option<PyReadonlyArray1<'_, f64>>,
    expected: Option<usize>,
) -> PyResult<Option<&'a [f64]>> {
    array.as_ref().map(|a| vector(argument, a, expected)).transpose()
}

/// A row-major (rows, cols) array from a flat vector.
pub(crate) fn matrix<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    flat: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), flat)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| PyValueError::new_err(e.to_string()))
}
