//! Arguments from Python: any array-like in, contiguous float64 views out, with errors that
//! name the argument. A contiguous float64 ndarray is used in place; anything else (lists,
//! float32, Fortran order, strided views) goes through `numpy.asarray(..., order="C")` once.

use super::InvalidInputError;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::npyffi::NPY_ARRAY_WRITEABLE;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::IntoPyDict;

static ASARRAY: PyOnceLock<Py<PyAny>> = PyOnceLock::new();

fn asarray(py: Python<'_>) -> PyResult<&Bound<'_, PyAny>> {
    ASARRAY
        .get_or_try_init(py, || Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind()))
        .map(|f| f.bind(py))
}

/// A C-contiguous float64 array argument, read in place while the GIL is held.
///
/// Reads go straight to the array's memory, without rust-numpy's borrow tracking (which costs
/// more than a small kinematics call). That is sound because nothing in this crate writes to a
/// caller's array while holding a slice of it: `out=` buffers are written only after the inputs
/// have been read, and the batch calls that release the GIL only read their inputs.
pub(crate) struct Floats<'py>(Bound<'py, PyArrayDyn<f64>>);

impl<'py> Floats<'py> {
    pub(crate) fn shape(&self) -> &[usize] {
        self.0.shape()
    }
    pub(crate) fn ndim(&self) -> usize {
        self.0.ndim()
    }
    pub(crate) fn len(&self) -> usize {
        self.0.len()
    }
}

/// `obj` as a C-contiguous float64 array of any dimension.
pub(crate) fn floats<'py>(argument: &str, obj: &Bound<'py, PyAny>) -> PyResult<Floats<'py>> {
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>() {
        if array.is_c_contiguous() {
            return Ok(Floats(array.clone()));
        }
    }
    let py = obj.py();
    let converted = asarray(py)?
        .call((obj, "float64"), Some(&[("order", "C")].into_py_dict(py)?))
        .map_err(|e| InvalidInputError::new_err(format!("{argument}: expected an array of numbers ({e})")))?;
    Ok(Floats(converted.cast_into::<PyArrayDyn<f64>>()?))
}

/// Formats a shape like NumPy: `(3,)`, `(2, 4)`.
pub(crate) fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

/// A 1-D array of `expected` entries.
pub(crate) fn vector<'py>(argument: &str, obj: &Bound<'py, PyAny>, expected: usize) -> PyResult<Floats<'py>> {
    let array = floats(argument, obj)?;
    if array.shape() != [expected] {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape ({expected},), got {}",
            shape_text(array.shape())
        )));
    }
    Ok(array)
}

/// [`vector`] for an optional argument.
pub(crate) fn optional_vector<'py>(
    argument: &str,
    obj: Option<&Bound<'py, PyAny>>,
    expected: usize,
) -> PyResult<Option<Floats<'py>>> {
    obj.filter(|o| !o.is_none())
        .map(|o| vector(argument, o, expected))
        .transpose()
}

/// A (width,) vector or an (N, width) batch; errors name the motion when given.
pub(crate) fn single_or_batch<'py>(
    argument: &str,
    obj: &Bound<'py, PyAny>,
    width: usize,
    motion: Option<&str>,
) -> PyResult<(Floats<'py>, bool)> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [w] if *w == width => Ok((array, false)),
        [_, w] if *w == width => Ok((array, true)),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape ({width},) or (N, {width}){}, got {}",
            motion.map(|m| format!(" for motion {m}")).unwrap_or_default(),
            shape_text(shape)
        ))),
    }
}

/// An (N, width) batch.
pub(crate) fn batch<'py>(argument: &str, obj: &Bound<'py, PyAny>, width: usize) -> PyResult<Floats<'py>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [_, w] if *w == width => Ok(array),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape (N, {width}), got {}",
            shape_text(shape)
        ))),
    }
}

/// An optional (rows, width) array that goes with a batch of `rows` (`like`: what the message
/// says of that batch, e.g. " like the poses", or "").
pub(crate) fn optional_rows<'py>(
    argument: &str,
    obj: Option<&Bound<'py, PyAny>>,
    rows: usize,
    width: usize,
    like: &str,
) -> PyResult<Option<Floats<'py>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let array = floats(argument, obj)?;
    if array.shape() != [rows, width] {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape ({rows}, {width}){like}, got {}",
            shape_text(array.shape())
        )));
    }
    Ok(Some(array))
}

/// The contiguous data of an array from [`floats`]. Python code that ran since [`floats`]
/// checked it (an `__array__` of a later argument) may have changed it in place: an array no
/// longer C-contiguous float64 gives an empty slice, which the core rejects by its length.
pub(crate) fn slice<'a>(array: &'a Floats<'_>) -> &'a [f64] {
    if !array.0.dtype().is_equiv_to(&numpy::dtype::<f64>(array.0.py())) {
        return &[];
    }
    // SAFETY: C-contiguous float64 (`as_slice` checks the layout, the line above the dtype);
    // see `Floats` for why no Rust reference writes to it while this slice is alive.
    unsafe { array.0.as_slice() }.unwrap_or(&[])
}

/// At most 200 characters of `text`, with non-printable characters escaped: safe to echo in
/// an error message or on a terminal.
pub(crate) fn shorten(text: &str) -> String {
    let escaped: String = text.chars().flat_map(char::escape_debug).collect();
    match escaped.char_indices().nth(200) {
        Some((end, _)) => format!("{}...", &escaped[..end]),
        None => escaped,
    }
}

/// Checks a caller's `out=` buffer: a writeable, C-contiguous float64 array of exactly `shape`.
pub(crate) fn out_buffer<'a, 'py>(
    obj: &'a Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<&'a Bound<'py, PyArrayDyn<f64>>> {
    let array = obj.cast::<PyArrayDyn<f64>>().map_err(|_| {
        InvalidInputError::new_err(format!(
            "out: expected a float64 numpy array of shape {}, got {}",
            shape_text(shape),
            describe(obj)
        ))
    })?;
    if array.shape() != shape {
        return Err(InvalidInputError::new_err(format!(
            "out: expected shape {}, got {}",
            shape_text(shape),
            shape_text(array.shape())
        )));
    }
    if !array.is_c_contiguous() {
        return Err(InvalidInputError::new_err("out: must be C-contiguous"));
    }
    // SAFETY: `array` is a live ndarray; reading its flags field has no side effect.
    let flags = unsafe { (*array.as_array_ptr()).fields.flags };
    if flags & NPY_ARRAY_WRITEABLE == 0 {
        return Err(InvalidInputError::new_err("out: the array is read-only"));
    }
    Ok(array)
}

/// Copies `values` into a buffer checked by [`out_buffer`] (or created here).
pub(crate) fn fill(array: &Bound<'_, PyArrayDyn<f64>>, values: &[f64]) -> PyResult<()> {
    // SAFETY: checked C-contiguous, writeable float64 of this size; the GIL is held and the
    // callers hold no Rust reference into it (inputs are read before results are written).
    match unsafe { array.as_slice_mut() } {
        Ok(target) if target.len() == values.len() => {
            target.copy_from_slice(values);
            Ok(())
        }
        _ => Err(InvalidInputError::new_err(
            "out: the array changed shape or layout during the call",
        )),
    }
}

fn describe(obj: &Bound<'_, PyAny>) -> String {
    match obj.getattr("dtype") {
        Ok(dtype) => format!("an array of dtype {dtype}"),
        Err(_) => obj
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into()),
    }
}

/// (n, 2) or (n, 3) points; planar rows get z = 0.
pub(crate) fn points(argument: &str, obj: &Bound<'_, PyAny>, planar: bool) -> PyResult<Vec<Vector3<f64>>> {
    let array = floats(argument, obj)?;
    let width = if planar { 2 } else { 3 };
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != width {
        return Err(InvalidInputError::new_err(format!(
            "{argument}: expected shape (n, {width}) for a {} robot, got {}",
            if planar { "planar" } else { "spatial" },
            shape_text(&shape)
        )));
    }
    Ok(slice(&array)
        .chunks(width)
        .map(|row| Vector3::new(row[0], row[1], if planar { 0.0 } else { row[2] }))
        .collect())
}

/// A read-only (n, width) array of points.
pub(crate) fn points_array<'py>(py: Python<'py>, points: &[Vector3<f64>], width: usize) -> Bound<'py, PyArray2<f64>> {
    read_only(Array2::from_shape_fn((points.len(), width), |(i, k)| points[i][k]).into_pyarray(py))
}

/// A read-only 1-D array.
pub(crate) fn read_only_vector<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    read_only(PyArray1::from_slice(py, values))
}

/// Clears the array's writeable flag (it shows a fact of the robot, not a buffer).
pub(crate) fn read_only<'py, T>(array: Bound<'py, T>) -> Bound<'py, T> {
    let _ = array.as_any().call_method1("setflags", (false,));
    array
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
        .map_err(|e| InvalidInputError::new_err(e.to_string()))
}

/// An integer argument as `i64`. One beyond its range (`2**63`, `10**400`) is a `ValueError`
/// that says so, not Python's `OverflowError`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Int(pub i64);

impl<'a, 'py> FromPyObject<'a, 'py> for Int {
    type Error = PyErr;

    fn extract(obj: pyo3::Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        match obj.extract::<i64>() {
            Ok(v) => Ok(Int(v)),
            Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => {
                let text = obj.str().map_or_else(|_| String::from("?"), |s| s.to_string());
                Err(InvalidInputError::new_err(format!(
                    "the integer {} is out of range (at most 2**63 - 1)",
                    shorten(&text)
                )))
            }
            Err(e) => Err(e),
        }
    }
}
