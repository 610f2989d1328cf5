//! The study's and the workspace's results as core objects: `Trajectory`, `TrackingResult`,
//! `ErrorMap` and `WorkspaceGrid`. The core builds them; Python keeps no second copy. Each
//! pickles by its constructor arguments (`__reduce__`), so they cross processes (Dask).

use nalgebra::Vector3;
use numpy::ndarray::{Array2, ArrayD, IxDyn};
use numpy::{IntoPyArray, PyArray1, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PySlice, PyTuple};
use rayon::prelude::*;

use super::args::{fk_options, parse_model};
use super::args::{floats, make_path, matrix, shape_text, slice, try_filled, vector};
use super::names::parse_motion;
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::error::ErrorKind;
use crate::trajectory::{self, Path};
use crate::workspace::Feasibility;

/// (x, y, z) of a pose's centre: planar motions have z = 0.
fn centre3(centre: &[f64], planar: bool) -> PyResult<[f64; 3]> {
    let need = if planar { 2 } else { 3 };
    if centre.len() < need {
        return Err(InvalidInputError::new_err(format!(
            "centre: expected at least {need} coordinates, got {}",
            centre.len()
        )));
    }
    Ok([centre[0], centre[1], if planar { 0.0 } else { centre[2] }])
}

/// Sampled poses of a reference path.
#[pyclass(module = "cdpr._core", frozen, get_all)]
pub struct Trajectory {
    pub time: Py<PyAny>,
    pub poses: Py<PyAny>,
    pub velocities: Py<PyAny>,
    pub accelerations: Py<PyAny>,
    /// The trajectory's shape.
    pub shape: String,
    /// The shape's size.
    pub size: f64,
    /// The centre pose.
    pub centre: Py<PyAny>,
    pub plane: String,
    pub motion: String,
}

impl Trajectory {
    pub(crate) fn path(&self, py: Python<'_>) -> PyResult<crate::trajectory::Path> {
        let planar = parse_motion(&self.motion)?.is_planar();
        let centre = floats("centre", self.centre.bind(py))?;
        make_path(&self.shape, self.size, centre3(slice(&centre), planar)?, &self.plane)
    }

    /// The result of a tracking study along this trajectory, and its per-sample convergence.
    pub(crate) fn tracking_result<'py>(
        &self,
        py: Python<'py>,
        tracking: crate::study::Tracking,
    ) -> PyResult<(TrackingResult, Bound<'py, PyArray1<bool>>)> {
        let samples = tracking.error.len();
        let dof = tracking.actual.len() / samples.max(1);
        let result = TrackingResult {
            time: self.time.clone_ref(py),
            desired: self.poses.clone_ref(py),
            actual: matrix(py, samples, dof, tracking.actual)?.into_any().unbind(),
            error: PyArray1::from_vec(py, tracking.error).into_any().unbind(),
            path_error: PyArray1::from_vec(py, tracking.path_error).into_any().unbind(),
            residual: PyArray1::from_vec(py, tracking.residual).into_any().unbind(),
        };
        Ok((result, PyArray1::from_vec(py, tracking.converged)))
    }

    fn dims(&self) -> PyResult<usize> {
        Ok(parse_motion(&self.motion)?.position_dim())
    }
}

#[pymethods]
impl Trajectory {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        time: Py<PyAny>,
        poses: Py<PyAny>,
        velocities: Py<PyAny>,
        accelerations: Py<PyAny>,
        shape: String,
        #[pyo3(from_py_with = super::args::float_arg::size)] size: f64,
        centre: Py<PyAny>,
        plane: String,
        motion: String,
    ) -> PyResult<Self> {
        let out = Trajectory {
            time,
            poses,
            velocities,
            accelerations,
            shape,
            size,
            centre,
            plane,
            motion,
        };
        if out.shape != "path" {
            out.path(py)?;
        }
        Ok(out)
    }

    /// Samples a reference trajectory (backs `cdpr.trajectory`).
    #[staticmethod]
    #[allow(clippy::too_many_arguments)]
    fn _sample(
        py: Python<'_>,
        shape: &str,
        #[pyo3(from_py_with = super::args::float_arg::size)] size: f64,
        centre: &Bound<'_, PyAny>,
        plane: &str,
        #[pyo3(from_py_with = super::args::float_arg::duration)] duration: f64,
        #[pyo3(from_py_with = super::args::float_arg::rate)] rate: f64,
        motion: &str,
    ) -> PyResult<Self> {
        let kind = parse_motion(motion)?;
        let (dof, dims) = (kind.dof(), kind.position_dim());
        let centre = vector("centre", centre, dof)?;
        let centre = slice(&centre).to_vec();
        let path = make_path(shape, size, centre3(&centre, kind.is_planar())?, plane)?;
        let (time, pos, vel, acc) = sampled(&path, duration, rate)?;
        let n = time.len();
        // Positions from the path, the other coordinates the centre's (poses) or zero (rates).
        let rows = |points: &[Vector3<f64>], rest: &[f64]| {
            Array2::from_shape_fn((n, dof), |(k, j)| if j < dims { points[k][j] } else { rest[j] })
                .into_pyarray(py)
                .into_any()
                .unbind()
        };
        let zeros = vec![0.0; dof];
        Ok(Trajectory {
            time: PyArray1::from_vec(py, time).into_any().unbind(),
            poses: rows(&pos, &centre),
            velocities: rows(&vel, &zeros),
            accelerations: rows(&acc, &zeros),
            shape: shape.to_string(),
            size,
            centre: PyArray1::from_vec(py, centre).into_any().unbind(),
            plane: plane.to_string(),
            motion: kind.name().to_string(),
        })
    }

    /// Positions of the samples.
    #[getter]
    fn positions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let columns = PySlice::new(py, 0, self.dims()? as isize, 1);
        self.poses.bind(py).get_item((PySlice::full(py), columns))
    }

    /// Distance of each position to the reference path.
    fn path_distance<'py>(
        &self,
        py: Python<'py>,
        positions: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let path = self.path(py)?;
        let points = floats("positions", positions)?;
        let width = match points.shape() {
            [w] | [_, w] if *w == 2 || *w == 3 => *w,
            shape => {
                return Err(InvalidInputError::new_err(format!(
                    "positions: expected shape (N, 2) or (N, 3), got {}",
                    shape_text(shape)
                )))
            }
        };
        let out: Vec<f64> = slice(&points)
            .chunks_exact(width)
            .map(|p| path.distance(&Vector3::new(p[0], p[1], if width == 3 { p[2] } else { 0.0 })))
            .collect();
        Ok(PyArray1::from_vec(py, out))
    }

    /// Points along the reference path, for plots.
    #[pyo3(signature = (samples=400))]
    fn reference_path<'py>(
        &self,
        py: Python<'py>,
        #[pyo3(from_py_with = super::args::count_arg::samples)] samples: usize,
    ) -> PyResult<Bound<'py, PyAny>> {
        if samples < 2 {
            return Err(InvalidInputError::new_err(format!(
                "samples: must be ≥ 2, got {samples}"
            )));
        }
        let path = self.path(py)?;
        let dims = self.dims()?;
        // The time law only re-spaces the samples; the curve is the same.
        let (duration, rate) = (1.0, (samples - 1) as f64);
        let (_, pos, _, _) = sampled(&path, duration, rate)?;
        let n = pos.len();
        Ok(Array2::from_shape_fn((n, dims), |(k, j)| pos[k][j])
            .into_pyarray(py)
            .into_any())
    }

    fn __repr__(&self) -> String {
        format!(
            "Trajectory(shape='{}', size={}, plane='{}', motion='{}')",
            self.shape, self.size, self.plane, self.motion
        )
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (
            me.time.clone_ref(py),
            me.poses.clone_ref(py),
            me.velocities.clone_ref(py),
            me.accelerations.clone_ref(py),
            me.shape.clone(),
            me.size,
            me.centre.clone_ref(py),
            me.plane.clone(),
            me.motion.clone(),
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// `array.method()` as a float (NumPy's own reduction, so the values are NumPy's).
fn reduce(py: Python<'_>, array: &Py<PyAny>, method: &str) -> PyResult<f64> {
    array.bind(py).call_method0(method)?.extract()
}

/// `numpy.function(array)` as a float.
fn numpy_reduce(py: Python<'_>, array: &Py<PyAny>, function: &str) -> PyResult<f64> {
    py.import("numpy")?
        .getattr(function)?
        .call1((array.bind(py),))?
        .extract()
}

/// Tracking errors of one run along a trajectory.
#[pyclass(module = "cdpr._core", frozen, get_all)]
pub struct TrackingResult {
    pub time: Py<PyAny>,
    /// Desired poses.
    pub desired: Py<PyAny>,
    /// Poses the real robot reaches.
    pub actual: Py<PyAny>,
    /// Position error per sample.
    pub error: Py<PyAny>,
    /// Path error per sample.
    pub path_error: Py<PyAny>,
    /// FK length residual per sample.
    pub residual: Py<PyAny>,
}

#[pymethods]
impl TrackingResult {
    #[new]
    fn new(
        time: Py<PyAny>,
        desired: Py<PyAny>,
        actual: Py<PyAny>,
        error: Py<PyAny>,
        path_error: Py<PyAny>,
        residual: Py<PyAny>,
    ) -> Self {
        TrackingResult {
            time,
            desired,
            actual,
            error,
            path_error,
            residual,
        }
    }

    /// Largest error.
    #[getter]
    fn max(&self, py: Python<'_>) -> PyResult<f64> {
        reduce(py, &self.error, "max")
    }
    /// Mean error.
    #[getter]
    fn mean(&self, py: Python<'_>) -> PyResult<f64> {
        reduce(py, &self.error, "mean")
    }
    /// Largest path error.
    #[getter]
    fn path_max(&self, py: Python<'_>) -> PyResult<f64> {
        reduce(py, &self.path_error, "max")
    }
    /// Mean path error.
    #[getter]
    fn path_mean(&self, py: Python<'_>) -> PyResult<f64> {
        reduce(py, &self.path_error, "mean")
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "TrackingResult(samples={}, max={:.6e}, mean={:.6e})",
            self.error.bind(py).len()?,
            self.max(py)?,
            self.mean(py)?
        ))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = PyTuple::new(
            py,
            [
                &me.time,
                &me.desired,
                &me.actual,
                &me.error,
                &me.path_error,
                &me.residual,
            ],
        )?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// Static positioning error over a grid of positions.
#[pyclass(module = "cdpr._core", frozen, get_all)]
pub struct ErrorMap {
    /// The grid's axes.
    pub axes: Py<PyTuple>,
    /// Position error at each grid point.
    pub error: Py<PyAny>,
    pub home: Py<PyAny>,
    /// The height of a spatial robot's map slice.
    pub z: Option<f64>,
    /// Grid points without an error value.
    pub failed: usize,
}

#[pymethods]
impl ErrorMap {
    #[new]
    #[pyo3(signature = (axes, error, home, z=None, failed=0))]
    fn new(
        axes: Py<PyTuple>,
        error: Py<PyAny>,
        home: Py<PyAny>,
        #[pyo3(from_py_with = super::args::optional_finite::z)] z: Option<f64>,
        #[pyo3(from_py_with = super::args::count_arg::failed)] failed: usize,
    ) -> Self {
        ErrorMap {
            axes,
            error,
            home,
            z,
            failed,
        }
    }

    /// Largest error.
    #[getter]
    fn max(&self, py: Python<'_>) -> PyResult<f64> {
        numpy_reduce(py, &self.error, "nanmax")
    }
    /// Mean error.
    #[getter]
    fn mean(&self, py: Python<'_>) -> PyResult<f64> {
        numpy_reduce(py, &self.error, "nanmean")
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let shape: Vec<usize> = self.error.bind(py).getattr("shape")?.extract()?;
        Ok(format!(
            "ErrorMap(shape={}, z={}, failed={})",
            shape_text(&shape),
            self.z.map_or_else(|| String::from("None"), |z| z.to_string()),
            self.failed
        ))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (
            me.axes.clone_ref(py),
            me.error.clone_ref(py),
            me.home.clone_ref(py),
            me.z,
            me.failed,
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

/// The axes of a grid as vectors (from a tuple of 1-D arrays).
fn grid_axes(axes: &Bound<'_, PyTuple>) -> PyResult<Vec<Vec<f64>>> {
    axes.iter()
        .map(|axis| {
            let a = floats("axes", &axis)?;
            if a.ndim() != 1 {
                return Err(InvalidInputError::new_err(format!(
                    "axes: expected 1-D arrays, got shape {}",
                    shape_text(a.shape())
                )));
            }
            Ok(slice(&a).to_vec())
        })
        .collect()
}

/// The grid's points in C order (the last axis fastest), as `numpy.meshgrid(..., indexing="ij")`.
fn grid_points(axes: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut points: Vec<Vec<f64>> = vec![Vec::new()];
    for axis in axes {
        points = points
            .iter()
            .flat_map(|p| {
                axis.iter().map(move |v| {
                    let mut q = p.clone();
                    q.push(*v);
                    q
                })
            })
            .collect();
    }
    points
}

/// Feasibility of every grid point.
#[pyclass(module = "cdpr._core", frozen, get_all)]
pub struct WorkspaceGrid {
    pub axes: Py<PyTuple>,
    pub feasible: Py<PyAny>,
    pub model: String,
    /// The orientation held fixed over the grid.
    pub orientation: Py<PyAny>,
    /// Grid points where the cable geometry is undefined.
    pub undefined: usize,
    /// Grid points where the pulley solver did not converge.
    pub solver_failed: usize,
    /// Each criterion's mask, if criteria were given.
    pub criteria: Option<Py<PyDict>>,
}

impl WorkspaceGrid {
    fn mask<'py>(py: Python<'py>, obj: &Bound<'py, PyAny>) -> PyResult<PyReadonlyArrayDyn<'py, bool>> {
        let array = py
            .import("numpy")?
            .getattr("asarray")?
            .call((obj,), Some(&[("dtype", "bool")].into_py_dict(py)?))?;
        array.extract::<PyReadonlyArrayDyn<'py, bool>>()
    }

    /// Volume of one grid cell (m³; m² planar): the product of the steps (1 for a single point).
    fn cell(&self, py: Python<'_>) -> PyResult<f64> {
        let axes = grid_axes(self.axes.bind(py))?;
        Ok(axes
            .iter()
            .map(|a| if a.len() > 1 { a[1] - a[0] } else { 1.0 })
            .product())
    }

    fn count(py: Python<'_>, mask: &Bound<'_, PyAny>) -> PyResult<usize> {
        Ok(Self::mask(py, mask)?.as_array().iter().filter(|&&b| b).count())
    }
}

#[pymethods]
impl WorkspaceGrid {
    #[new]
    #[pyo3(signature = (axes, feasible, model, orientation, undefined=0, solver_failed=0, criteria=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        axes: Py<PyTuple>,
        feasible: Py<PyAny>,
        model: String,
        orientation: Py<PyAny>,
        #[pyo3(from_py_with = super::args::count_arg::undefined)] undefined: usize,
        #[pyo3(from_py_with = super::args::count_arg::solver_failed)] solver_failed: usize,
        criteria: Option<Py<PyDict>>,
    ) -> Self {
        WorkspaceGrid {
            axes,
            feasible,
            model,
            orientation,
            undefined,
            solver_failed,
            criteria,
        }
    }

    /// The grid from the core's per-point feasibility codes.
    #[staticmethod]
    fn _from_codes(
        py: Python<'_>,
        axes: Py<PyTuple>,
        codes: PyReadonlyArrayDyn<'_, i8>,
        model: String,
        orientation: Py<PyAny>,
    ) -> PyResult<Self> {
        let shape: Vec<usize> = grid_axes(axes.bind(py))?.iter().map(Vec::len).collect();
        let codes: Vec<i8> = codes.as_array().iter().copied().collect();
        if codes.len() != shape.iter().product::<usize>() {
            return Err(InvalidInputError::new_err(format!(
                "codes: {} outcomes for a grid of shape {}",
                codes.len(),
                shape_text(&shape)
            )));
        }
        let is = |f: Feasibility| codes.iter().filter(|&&c| c == f.code() as i8).count();
        let feasible: Vec<bool> = codes.iter().map(|&c| c == Feasibility::Feasible.code() as i8).collect();
        let feasible =
            ArrayD::from_shape_vec(IxDyn(&shape), feasible).map_err(|e| InvalidInputError::new_err(e.to_string()))?;
        Ok(WorkspaceGrid {
            axes,
            feasible: feasible.into_pyarray(py).into_any().unbind(),
            model,
            orientation,
            undefined: is(Feasibility::NoGeometry),
            solver_failed: is(Feasibility::SolverFailed),
            criteria: None,
        })
    }

    /// The grid with each criterion's mask.
    fn _with_criteria(&self, py: Python<'_>, criteria: Bound<'_, PyDict>) -> PyResult<Self> {
        let shape: Vec<usize> = self.feasible.bind(py).getattr("shape")?.extract()?;
        let mut usable = ArrayD::from_elem(IxDyn(&shape), true);
        for (name, mask) in criteria.iter() {
            let mask = Self::mask(py, &mask)?;
            if mask.shape() != shape.as_slice() {
                return Err(InvalidInputError::new_err(format!(
                    "criteria[{name}]: shape {}, but the grid is {}",
                    shape_text(mask.shape()),
                    shape_text(&shape)
                )));
            }
            usable.zip_mut_with(&mask.as_array(), |u, &m| *u &= m);
        }
        Ok(WorkspaceGrid {
            axes: self.axes.clone_ref(py),
            feasible: usable.into_pyarray(py).into_any().unbind(),
            model: self.model.clone(),
            orientation: self.orientation.clone_ref(py),
            undefined: self.undefined,
            solver_failed: self.solver_failed,
            criteria: Some(criteria.unbind()),
        })
    }

    /// Volume of each criterion's region and of the usable one.
    fn volumes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let cell = self.cell(py)?;
        let out = PyDict::new(py);
        if let Some(criteria) = &self.criteria {
            for (name, mask) in criteria.bind(py).iter() {
                out.set_item(name, Self::count(py, &mask)? as f64 * cell)?;
            }
        }
        out.set_item("usable", Self::count(py, self.feasible.bind(py))? as f64 * cell)?;
        Ok(out)
    }

    /// Fraction of feasible grid points.
    #[getter]
    fn fraction(&self, py: Python<'_>) -> PyResult<f64> {
        let mask = Self::mask(py, self.feasible.bind(py))?;
        let total = mask.len();
        let count = mask.as_array().iter().filter(|&&b| b).count();
        Ok(if total == 0 {
            f64::NAN
        } else {
            count as f64 / total as f64
        })
    }

    /// Feasible positions.
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let axes = grid_axes(self.axes.bind(py))?;
        let mask = Self::mask(py, self.feasible.bind(py))?;
        let shape: Vec<usize> = axes.iter().map(Vec::len).collect();
        if mask.shape() != shape.as_slice() {
            return Err(InvalidInputError::new_err(format!(
                "feasible: shape {}, but the axes give {}",
                shape_text(mask.shape()),
                shape_text(&shape)
            )));
        }
        let chosen: Vec<Vec<f64>> = grid_points(&axes)
            .into_iter()
            .zip(mask.as_array().iter())
            .filter_map(|(p, &ok)| ok.then_some(p))
            .collect();
        let width = axes.len();
        Ok(Array2::from_shape_fn((chosen.len(), width), |(i, k)| chosen[i][k])
            .into_pyarray(py)
            .into_any())
    }

    /// Extent of the feasible positions.
    fn extent<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let points = self.points(py)?;
        let points: PyReadonlyArrayDyn<'_, f64> = points.extract()?;
        let points = points.as_array();
        let (count, width) = (points.shape()[0], points.shape()[1]);
        let pairs: Vec<(f64, f64)> = (0..width)
            .map(|k| {
                if count == 0 {
                    return (f64::NAN, f64::NAN);
                }
                let column = (0..count).map(|i| points[[i, k]]);
                (
                    column.clone().fold(f64::INFINITY, f64::min),
                    column.fold(f64::NEG_INFINITY, f64::max),
                )
            })
            .collect();
        PyTuple::new(py, pairs)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let shape: Vec<usize> = self.feasible.bind(py).getattr("shape")?.extract()?;
        Ok(format!(
            "WorkspaceGrid(shape={}, model='{}', fraction={:.6}, undefined={}, solver_failed={})",
            shape_text(&shape),
            self.model,
            self.fraction(py)?,
            self.undefined,
            self.solver_failed
        ))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let args = (
            me.axes.clone_ref(py),
            me.feasible.clone_ref(py),
            me.model.clone(),
            me.orientation.clone_ref(py),
            me.undefined,
            me.solver_failed,
            me.criteria.as_ref().map(|c| c.clone_ref(py)),
        )
            .into_pyobject(py)?;
        Ok((slf.get_type().into_any(), args))
    }
}

#[pymethods]
impl PyRobot {
    /// Static error map on a grid (backs `cdpr.study.error_map`).
    fn _error_map(
        &self,
        py: Python<'_>,
        axes: Py<PyTuple>,
        rotation: &Bound<'_, PyAny>,
        home: Py<PyAny>,
        controller_model: &str,
    ) -> PyResult<ErrorMap> {
        let controller = parse_model(controller_model)?;
        let robot = &*self.robot;
        let (dof, n, dims) = (robot.dof(), robot.n_cables(), robot.motion().position_dim());
        let grid = grid_axes(axes.bind(py))?;
        if grid.len() != dims {
            return Err(InvalidInputError::new_err(format!(
                "axes: expected {dims} position axes, got {}",
                grid.len()
            )));
        }
        let rotation = vector("orientation", rotation, dof - dims)?;
        let rotation = slice(&rotation).to_vec();
        let home_values = vector("home", home.bind(py), dof)?;
        let home_values = slice(&home_values).to_vec();
        let mut offset = vec![0.0; n];
        self.with_data(|robot, data| robot.calibration_offset_mut(&home_values, controller, data, &mut offset))
            .map_err(to_py_err)?;
        let mut options = fk_options(&self.robot, None, None, None)?;
        // The real robot settles at the least-squares fit whatever its residual (the study's model).
        options.max_residual = f64::INFINITY;
        let desired: Vec<f64> = grid_points(&grid)
            .into_iter()
            .flat_map(|mut p| {
                p.extend_from_slice(&rotation);
                p
            })
            .collect();
        // A point without a geometry or an FK start is NaN; bad input (a NaN orientation) raises.
        let error: Vec<f64> = py
            .detach(|| {
                desired
                    .par_chunks(dof)
                    .map_init(
                        || (robot.data(), vec![0.0; n], vec![0.0; dof]),
                        |(data, target, q_a), q_d| match robot
                            .static_error_mut(q_d, &offset, controller, &options, data, target, q_a)
                        {
                            Ok((e, report)) if report.converged => Ok(e),
                            Ok(_) => Ok(f64::NAN),
                            Err(e) if e.kind() == ErrorKind::InvalidInput => Err(e),
                            Err(_) => Ok(f64::NAN),
                        },
                    )
                    .collect::<crate::Result<Vec<f64>>>()
            })
            .map_err(to_py_err)?;
        let failed = error.iter().filter(|e| e.is_nan()).count();
        let mut shape: Vec<usize> = grid.iter().map(Vec::len).collect();
        let (mut axes, mut z) = (axes, None);
        if dims == 3 && shape[2] == 1 {
            // A horizontal slice: a 2-D map at the height z.
            z = Some(grid[2][0]);
            shape.pop();
            let first_two = axes.bind(py).get_slice(0, 2);
            axes = first_two.unbind();
        }
        let error =
            ArrayD::from_shape_vec(IxDyn(&shape), error).map_err(|e| InvalidInputError::new_err(e.to_string()))?;
        Ok(ErrorMap {
            axes,
            error: error.into_pyarray(py).into_any().unbind(),
            home,
            z,
            failed,
        })
    }
}

/// Samples of `path` under the Bézier time law: (time, positions, velocities, accelerations).
#[allow(clippy::type_complexity)]
fn sampled(
    path: &Path,
    duration: f64,
    rate: f64,
) -> PyResult<(Vec<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>, Vec<Vector3<f64>>)> {
    let n = trajectory::sample_count(duration, rate).map_err(|e| to_py_err(e.into()))?;
    let mut time = try_filled(0.0, n)?;
    let (mut pos, mut vel, mut acc) = (
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
        try_filled(Vector3::zeros(), n)?,
    );
    trajectory::sample(path, duration, rate, &mut time, &mut pos, &mut vel, &mut acc)
        .map_err(|e| to_py_err(e.into()))?;
    Ok((time, pos, vel, acc))
}
