//! Arguments from Python, the bindings' leaf (it imports no other binding module): arrays,
//! numbers, names and `out=` buffers, with errors that name the argument. A contiguous float64
//! ndarray is used in place; anything else (lists, float32, Fortran order, strided views) goes
//! through `numpy.asarray(..., order="C")` once.

use super::InvalidInputError;
use crate::cables::CableKind;
use crate::trajectory::{Path, Plane, Shape};
use crate::{CableModel, FkOptions};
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

/// `obj` as a C-contiguous int64 array of any dimension: any array-like of integers (a list,
/// int32, uint32, ...) is converted, a non-integer one is refused.
pub(crate) fn indices<'py>(argument: &str, obj: &Bound<'py, PyAny>) -> PyResult<numpy::PyReadonlyArrayDyn<'py, i64>> {
    let py = obj.py();
    let refused =
        |detail: String| InvalidInputError::new_err(format!("{argument}: expected an array of integers{detail}"));
    let array = asarray(py)?.call1((obj,)).map_err(|e| refused(format!(" ({e})")))?;
    let kind: String = array
        .getattr("dtype")
        .and_then(|d| d.getattr("kind"))
        .and_then(|k| k.extract())
        .unwrap_or_default();
    if array.getattr("size").and_then(|s| s.extract::<usize>()).unwrap_or(1) > 0 && kind != "i" && kind != "u" {
        return Err(refused(format!(
            ", got dtype {}",
            array
                .getattr("dtype")
                .map_or_else(|_| "?".to_string(), |d| d.to_string())
        )));
    }
    // A uint64 index beyond the int64 range becomes negative here, which the caller refuses.
    let converted = asarray(py)?
        .call((array, "int64"), Some(&[("order", "C")].into_py_dict(py)?))
        .map_err(|e| refused(format!(" ({e})")))?;
    Ok(converted.cast_into::<PyArrayDyn<i64>>()?.readonly())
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

/// A number as `f64`; a non-number or an integer beyond the float range (`10**400`) is an
/// `InvalidInputError` naming `argument`, not Python's `TypeError` or `OverflowError`.
pub(crate) fn float(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    match obj.extract::<f64>() {
        Ok(v) => Ok(v),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => Err(InvalidInputError::new_err(
            format!("{argument}: {} is too large for a float", shorten(&text_of(obj))),
        )),
        Err(_) => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a number, got {}",
            type_name(obj)
        ))),
    }
}

/// An integer as `i64`; a non-integer or one beyond the range (`2**63`, `10**400`) is an
/// `InvalidInputError` naming `argument`.
pub(crate) fn int(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<i64> {
    match obj.extract::<i64>() {
        Ok(v) => Ok(v),
        Err(e) if e.is_instance_of::<pyo3::exceptions::PyOverflowError>(obj.py()) => {
            Err(InvalidInputError::new_err(format!(
                "{argument}: the integer {} is out of range (at most 2**63 - 1)",
                shorten(&text_of(obj))
            )))
        }
        Err(_) => Err(InvalidInputError::new_err(format!(
            "{argument}: expected an integer, got {}",
            type_name(obj)
        ))),
    }
}

/// A finite number as `f64`.
pub(crate) fn finite(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<f64> {
    let v = float(argument, obj)?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(InvalidInputError::new_err(format!(
            "{argument}: must be finite, got {v}"
        )))
    }
}

/// A count (an integer ≥ 0) as `usize`.
pub(crate) fn count(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let v = int(argument, obj)?;
    usize::try_from(v).map_err(|_| InvalidInputError::new_err(format!("{argument}: must be ≥ 0, got {v}")))
}

fn text_of(obj: &Bound<'_, PyAny>) -> String {
    obj.str().map_or_else(|_| String::from("?"), |s| s.to_string())
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| String::from("?"), |n| n.to_string())
}

/// `#[pyo3(from_py_with = ...)]` extractors named after their argument, so that the error names
/// it: `args::float::tol`, `args::optional_float::tol`, `args::int::substeps`, ...
macro_rules! named {
    ($kind:ident, $optional:ident, $convert:ident -> $ty:ty: $($name:ident),* $(,)?) => {
        /// Each kind holds every name; an argument uses the one of its type.
        #[allow(dead_code)]
        pub(crate) mod $kind {
            use pyo3::prelude::*;
            $(pub(crate) fn $name(obj: &Bound<'_, PyAny>) -> PyResult<$ty> {
                super::$convert(stringify!($name), obj)
            })*
        }
        #[allow(dead_code)]
        pub(crate) mod $optional {
            use pyo3::prelude::*;
            $(pub(crate) fn $name(obj: &Bound<'_, PyAny>) -> PyResult<Option<$ty>> {
                if obj.is_none() { Ok(None) } else { super::$convert(stringify!($name), obj).map(Some) }
            })*
        }
    };
}

named!(float_arg, optional_float, float -> f64:
    tol, max_residual, margin, radius, height, mass, gravity, winch_radius, size, duration, rate, dt, time, noise,
    counts_per_turn, control_rate, plant_rate, tracking_time);
named!(finite_arg, optional_finite, finite -> f64: platform_radius, z);
named!(int_arg, optional_int, int -> i64: max_iterations, substeps);
named!(count_arg, optional_count, count -> usize: samples, failed, undefined, solver_failed);

/// The cable model named `model`.
pub(crate) fn parse_model(model: &str) -> PyResult<CableModel> {
    CableModel::from_name(model)
        .ok_or_else(|| InvalidInputError::new_err(format!("model: expected 'point' or 'pulley', got '{model}'")))
}

/// The cable mechanics named `cable`.
pub(crate) fn parse_cable(cable: &str) -> PyResult<CableKind> {
    CableKind::from_name(cable).ok_or_else(|| {
        InvalidInputError::new_err(format!(
            "cable: expected 'rigid', 'elastic' or 'sagging', got '{cable}'"
        ))
    })
}

/// FK options from the Python arguments; `None` keeps the core's default for `robot`
/// ([`crate::Robot::fk_options`]).
pub(crate) fn fk_options(
    robot: &crate::Robot,
    tol: Option<f64>,
    max_iterations: Option<i64>,
    max_residual: Option<f64>,
) -> PyResult<FkOptions> {
    let mut options = robot.fk_options();
    if let Some(tol) = tol {
        if !(tol.is_finite() && tol > 0.0) {
            return Err(InvalidInputError::new_err(format!(
                "tol: must be finite and > 0, got {tol}"
            )));
        }
        options.tolerance = tol;
    }
    if let Some(m) = max_iterations {
        if m < 1 {
            return Err(InvalidInputError::new_err(format!(
                "max_iterations: must be ≥ 1, got {m}"
            )));
        }
        options.max_iterations = m as usize;
    }
    if let Some(r) = max_residual {
        if r.is_nan() || r < 0.0 {
            return Err(InvalidInputError::new_err(format!(
                "max_residual: must be ≥ 0 (metres), got {r}"
            )));
        }
        options.max_residual = r;
    }
    Ok(options)
}

/// Writes `values` into the caller's `out=` buffer (checked), or into a new array.
pub(crate) fn write_out<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    values: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    match out {
        Some(buffer) => {
            fill(out_buffer(buffer, &[values.len()])?, values)?;
            Ok(buffer.clone())
        }
        None => Ok(PyArray1::from_slice(py, values).into_any()),
    }
}

/// A path from its Python description: (shape, size, centre, plane).
pub(crate) fn make_path(shape: &str, size: f64, centre: [f64; 3], plane: &str) -> PyResult<Path> {
    let plane = Plane::from_name(plane)
        .ok_or_else(|| InvalidInputError::new_err(format!("plane: expected 'xy', 'xz' or 'yz', got '{plane}'")))?;
    let shape = match shape {
        "circle" => Shape::Circle { diameter: size },
        "rhombus" => Shape::Rhombus { side: size },
        other => {
            return Err(InvalidInputError::new_err(format!(
                "shape: expected 'circle' or 'rhombus', got '{other}'"
            )))
        }
    };
    Path::new(Vector3::from(centre), plane, shape).map_err(|e| super::to_py_err(e.into()))
}

/// `vec![value; n]`, or a `MemoryError` instead of aborting when the memory is not there.
pub(crate) fn try_filled<T: Clone>(value: T, n: usize) -> PyResult<Vec<T>> {
    let mut v = try_empty(n)?;
    v.resize(n, value);
    Ok(v)
}

/// `values.to_vec()`, or a `MemoryError` instead of aborting when the memory is not there.
pub(crate) fn try_copied<T: Clone>(values: &[T]) -> PyResult<Vec<T>> {
    let mut v = try_empty(values.len())?;
    v.extend_from_slice(values);
    Ok(v)
}

/// An empty vector with room for `n` entries, or a `MemoryError`.
fn try_empty<T>(n: usize) -> PyResult<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|e| pyo3::exceptions::PyMemoryError::new_err(format!("{n} entries: {e}")))?;
    Ok(v)
}
