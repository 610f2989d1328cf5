//! Interference bindings: the shapes (`cdpr.Box`, `Sphere`, `Cylinder`, `Mesh`, `ConvexHull`),
//! obstacle files, and `Robot.interference`, `interference_free`, `clearance`.

use std::sync::Arc;

use nalgebra::{Matrix3, Vector3};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyUntypedArrayMethods};

use pyo3::prelude::*;
use pyo3::IntoPyObjectExt;

use super::args::parse_model;
use super::args::{floats, points, read_only, shape_text, single_or_batch, slice, try_filled, vector};
use super::results::result_repr;
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::interference::{files, Detail, Interference, Mesh, Obstacle, ShapeKind};
use crate::pose::Pose;

fn v3(argument: &str, obj: &Bound<'_, PyAny>, dims: &[usize]) -> PyResult<(Vector3<f64>, usize)> {
    let a = floats(argument, obj)?;
    match a.shape() {
        [d] if dims.contains(d) => {
            let s = slice(&a);
            Ok((Vector3::new(s[0], s[1], if *d == 3 { s[2] } else { 0.0 }), *d))
        }
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected {} numbers, got shape {}",
            dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(" or "),
            shape_text(shape)
        ))),
    }
}

/// An optional vector argument of `dim` numbers, `default` when absent or None.
fn optional_v3(
    argument: &str,
    obj: Option<&Bound<'_, PyAny>>,
    dim: usize,
    default: Vector3<f64>,
) -> PyResult<Vector3<f64>> {
    match obj.filter(|o| !o.is_none()) {
        Some(o) => Ok(v3(argument, o, &[dim])?.0),
        None => Ok(default),
    }
}

fn rotation(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Matrix3<f64>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Matrix3::identity());
    };
    let a = floats("rotation", obj)?;
    let s = slice(&a);
    match a.shape() {
        [3] => Ok(Pose::from_full(&[0.0, 0.0, 0.0, s[0], s[1], s[2]]).rotation),
        [3, 3] => Ok(Matrix3::from_row_slice(s)),
        shape => Err(InvalidInputError::new_err(format!(
            "rotation: expected three angles (φx, φy, φz) or a 3×3 matrix, got shape {}",
            shape_text(shape)
        ))),
    }
}

/// The first `dim` coordinates of `v` (an empty array for a shape without it).
fn vec_array<'py>(py: Python<'py>, v: Option<&Vector3<f64>>, dim: usize) -> Bound<'py, PyArray1<f64>> {
    read_only(PyArray1::from_slice(py, v.map_or(&[][..], |v| &v.as_slice()[..dim])))
}

fn err(e: crate::CdprError) -> PyErr {
    to_py_err(e)
}

/// A box: an obstacle or a platform body.
#[pyclass(module = "cdpr", name = "Box", frozen)]
pub struct PyBox {
    kind: ShapeKind,
    dim: usize,
    obstacle: Option<Obstacle>,
}

#[pymethods]
impl PyBox {
    #[new]
    #[pyo3(signature = (size, *, centre=None, rotation=None))]
    fn new(
        size: &Bound<'_, PyAny>,
        centre: Option<&Bound<'_, PyAny>>,
        rotation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (size, dim) = v3("size", size, &[2, 3])?;
        let centre = optional_v3("centre", centre, dim, Vector3::zeros())?;
        let kind = ShapeKind::Box {
            size,
            centre,
            rotation: self::rotation(rotation)?,
        };
        kind.validate().map_err(err)?;
        let obstacle = if dim == 3 && size.iter().all(|s| *s > 0.0) {
            Some(Obstacle::new(kind.clone()).map_err(err)?)
        } else {
            None
        };
        Ok(PyBox { kind, dim, obstacle })
    }
    #[getter]
    fn size<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_array(py, self.kind.size(), self.dim)
    }
    #[getter]
    fn centre<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vec_array(py, self.kind.centre(), self.dim)
    }
    /// The box's rotation matrix.
    #[getter]
    fn rotation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rotation = self.kind.rotation().copied().unwrap_or_else(Matrix3::identity);
        read_only(Array2::from_shape_fn((3, 3), |(r, c)| rotation[(r, c)]).into_pyarray(py))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyBox>().is_ok_and(|o| o.get().kind == self.kind)
    }
    fn __repr__(&self) -> String {
        let first = |v: Option<&Vector3<f64>>| v.map(|v| v.as_slice()[..self.dim].to_vec()).unwrap_or_default();
        format!(
            "Box(size={:?}, centre={:?})",
            first(self.kind.size()),
            first(self.kind.centre())
        )
    }
}

/// The getters of a solid obstacle pyclass (its `obstacle` field), read from its shape: each of
/// `numbers` a float (NaN when the shape has none), each of `points` its 3 coordinates; and `==`.
macro_rules! solid_methods {
    ($ty:ident, numbers: [$($number:ident),*], points: [$($point:ident),*]) => {
        #[pymethods]
        impl $ty {
            $(#[getter]
            fn $number(&self) -> f64 {
                self.obstacle.kind().$number().unwrap_or(f64::NAN)
            })*
            $(#[getter]
            fn $point<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
                vec_array(py, self.obstacle.kind().$point(), 3)
            })*
            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other.cast::<$ty>().is_ok_and(|o| o.get().obstacle == self.obstacle)
            }
        }
    };
}

/// A solid sphere obstacle.
#[pyclass(module = "cdpr", name = "Sphere", frozen)]
pub struct PySphere {
    obstacle: Obstacle,
}

#[pymethods]
impl PySphere {
    #[new]
    #[pyo3(signature = (radius, *, centre=None))]
    fn new(
        #[pyo3(from_py_with = super::args::float_arg::radius)] radius: f64,
        centre: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let centre = optional_v3("centre", centre, 3, Vector3::zeros())?;
        let obstacle = Obstacle::new(ShapeKind::Sphere { radius, centre }).map_err(err)?;
        Ok(PySphere { obstacle })
    }
    fn __repr__(&self) -> String {
        format!("Sphere(radius={})", self.radius())
    }
}

solid_methods!(PySphere, numbers: [radius], points: [centre]);

/// A solid cylinder obstacle.
#[pyclass(module = "cdpr", name = "Cylinder", frozen)]
pub struct PyCylinder {
    obstacle: Obstacle,
}

#[pymethods]
impl PyCylinder {
    #[new]
    #[pyo3(signature = (radius, height, *, centre=None, axis=None))]
    fn new(
        #[pyo3(from_py_with = super::args::float_arg::radius)] radius: f64,
        #[pyo3(from_py_with = super::args::float_arg::height)] height: f64,
        centre: Option<&Bound<'_, PyAny>>,
        axis: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let centre = optional_v3("centre", centre, 3, Vector3::zeros())?;
        let axis = optional_v3("axis", axis, 3, Vector3::z())?;
        let obstacle = Obstacle::new(ShapeKind::Cylinder {
            radius,
            height,
            centre,
            axis,
        })
        .map_err(err)?;
        Ok(PyCylinder { obstacle })
    }
    fn __repr__(&self) -> String {
        format!("Cylinder(radius={}, height={})", self.radius(), self.height())
    }
}

solid_methods!(PyCylinder, numbers: [radius, height], points: [centre, axis]);

/// A triangle mesh obstacle.
#[pyclass(module = "cdpr", name = "Mesh", frozen)]
pub struct PyMesh {
    /// The mesh of `obstacle` (the same object).
    mesh: Arc<Mesh>,
    obstacle: Obstacle,
}

impl PyMesh {
    fn mesh(&self) -> &Mesh {
        &self.mesh
    }
    fn from_mesh(mesh: Mesh) -> PyResult<PyMesh> {
        let mesh = Arc::new(mesh);
        Ok(PyMesh {
            obstacle: Obstacle::new(ShapeKind::Mesh(mesh.clone())).map_err(err)?,
            mesh,
        })
    }
}

#[pymethods]
impl PyMesh {
    #[new]
    fn new(vertices: &Bound<'_, PyAny>, triangles: &Bound<'_, PyAny>) -> PyResult<Self> {
        let vertices = points("vertices", vertices, false)?;
        let t = super::args::indices("triangles", triangles)?;
        let shape = t.shape().to_vec();
        if shape.len() != 2 || shape[1] != 3 {
            return Err(InvalidInputError::new_err(format!(
                "triangles: expected shape (T, 3), got {}",
                shape_text(&shape)
            )));
        }
        let flat = t.as_slice().map_err(|e| InvalidInputError::new_err(e.to_string()))?;
        let mut triangles = Vec::with_capacity(shape[0]);
        for (i, row) in flat.chunks(3).enumerate() {
            if row.iter().any(|&k| k < 0 || k > u32::MAX as i64) {
                return Err(InvalidInputError::new_err(format!(
                    "triangles[{i}]: negative or too large index"
                )));
            }
            triangles.push([row[0] as u32, row[1] as u32, row[2] as u32]);
        }
        PyMesh::from_mesh(Mesh::new(vertices, triangles).map_err(err)?)
    }
    /// A mesh from an STL file.
    #[staticmethod]
    fn from_stl(path: std::path::PathBuf) -> PyResult<Self> {
        existing_file(&path)?;
        PyMesh::from_mesh(Mesh::from_stl(path).map_err(err)?)
    }
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        super::args::points_array(py, self.mesh().vertices(), 3)
    }
    #[getter]
    fn triangles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<i64>> {
        let t = self.mesh().triangles();
        read_only(Array2::from_shape_fn((t.len(), 3), |(i, k)| t[i][k] as i64).into_pyarray(py))
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyMesh>().is_ok_and(|o| o.get().obstacle == self.obstacle)
    }
    fn __repr__(&self) -> String {
        format!(
            "Mesh({} vertices, {} triangles)",
            self.mesh().vertices().len(),
            self.mesh().triangles().len()
        )
    }
}

/// A convex hull: a platform body.
#[pyclass(module = "cdpr", name = "ConvexHull", frozen)]
pub struct PyConvexHull {
    kind: ShapeKind,
    dim: usize,
}

#[pymethods]
impl PyConvexHull {
    #[new]
    fn new(points: &Bound<'_, PyAny>) -> PyResult<Self> {
        let a = floats("points", points)?;
        let dim = match a.shape() {
            [_, d @ (2 | 3)] => *d,
            shape => {
                return Err(InvalidInputError::new_err(format!(
                    "points: expected shape (k, 2) or (k, 3), got {}",
                    shape_text(shape)
                )))
            }
        };
        let pts = super::args::points("points", points, dim == 2)?;
        let kind = ShapeKind::ConvexHull { points: pts };
        kind.validate().map_err(err)?;
        Ok(PyConvexHull { kind, dim })
    }
    #[getter]
    fn points<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        super::args::points_array(py, self.kind.points().unwrap_or_default(), self.dim)
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyConvexHull>().is_ok_and(|o| o.get().kind == self.kind)
    }
    fn __repr__(&self) -> String {
        format!("ConvexHull({} points)", self.kind.points().unwrap_or_default().len())
    }
}

impl PyRobot {
    /// One field of each pose's summary against `obstacles` grown by `margin`, in parallel with
    /// the GIL released: an (N,) array for an (N, dof) batch, the value itself for one pose.
    #[allow(clippy::too_many_arguments)]
    fn per_pose<'py, T>(
        &self,
        py: Python<'py>,
        poses: &Bound<'py, PyAny>,
        model: &str,
        obstacles: Option<&Bound<'py, PyAny>>,
        margin: f64,
        detail: Detail,
        field: impl Fn(crate::interference::Summary) -> T + Sync + Send,
    ) -> PyResult<Bound<'py, PyAny>>
    where
        T: numpy::Element + Send + Clone + Default + IntoPyObject<'py>,
    {
        let model = parse_model(model)?;
        let checker = self.checker(obstacles, margin)?;
        let motion = self.robot.motion();
        let (array, batched) = single_or_batch("poses", poses, motion.dof(), Some(motion.name()))?;
        let flat = slice(&array);
        let mut out = try_filled(T::default(), flat.len() / motion.dof())?;
        let robot = &*self.robot;
        py.detach(|| checker.check_batch_into(robot, flat, model, detail, &mut out, field))
            .map_err(err)?;
        match (batched, out.first()) {
            (false, Some(value)) => value.clone().into_bound_py_any(py),
            _ => Ok(PyArray1::from_vec(py, out).into_any()),
        }
    }
}

/// The Python object of an obstacle.
fn obstacle_object(py: Python<'_>, obstacle: &Obstacle) -> PyResult<Py<PyAny>> {
    Ok(match obstacle.kind() {
        ShapeKind::Box { .. } => Py::new(
            py,
            PyBox {
                kind: obstacle.kind().clone(),
                dim: 3,
                obstacle: Some(obstacle.clone()),
            },
        )?
        .into_any(),
        ShapeKind::Sphere { .. } => Py::new(
            py,
            PySphere {
                obstacle: obstacle.clone(),
            },
        )?
        .into_any(),
        ShapeKind::Cylinder { .. } => Py::new(
            py,
            PyCylinder {
                obstacle: obstacle.clone(),
            },
        )?
        .into_any(),
        ShapeKind::Mesh(mesh) => Py::new(
            py,
            PyMesh {
                mesh: mesh.clone(),
                obstacle: obstacle.clone(),
            },
        )?
        .into_any(),
        ShapeKind::ConvexHull { .. } => {
            return Err(InvalidInputError::new_err(
                "a convex hull is a platform body, not an obstacle",
            ))
        }
    })
}

/// The `obstacles=` argument: a sequence of shapes, or the path of an obstacle file.
pub(crate) fn obstacles_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Obstacle>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    if let Ok(path) = obj.extract::<std::path::PathBuf>() {
        return read_obstacle_file(&path);
    }
    let mut out = Vec::new();
    for (k, item) in obj
        .try_iter()
        .map_err(|_| InvalidInputError::new_err("obstacles: expected a sequence of shapes or an obstacle file"))?
        .enumerate()
    {
        let item = item?;
        let obstacle = if let Ok(b) = item.cast::<PyBox>() {
            b.get().obstacle.clone().ok_or_else(|| {
                InvalidInputError::new_err(format!("obstacles[{k}]: an obstacle box needs 3 positive edge lengths"))
            })?
        } else if let Ok(s) = item.cast::<PySphere>() {
            s.get().obstacle.clone()
        } else if let Ok(c) = item.cast::<PyCylinder>() {
            c.get().obstacle.clone()
        } else if let Ok(m) = item.cast::<PyMesh>() {
            m.get().obstacle.clone()
        } else {
            return Err(InvalidInputError::new_err(format!(
                "obstacles[{k}]: expected a cdpr.Box, Sphere, Cylinder or Mesh"
            )));
        };
        out.push(obstacle);
    }
    Ok(out)
}

/// Python's `FileNotFoundError` or `IsADirectoryError` unless `path` is a file.
fn existing_file(path: &std::path::Path) -> PyResult<()> {
    if !path.exists() {
        return Err(pyo3::exceptions::PyFileNotFoundError::new_err(format!(
            "no such file: {}",
            path.display()
        )));
    }
    if path.is_dir() {
        return Err(pyo3::exceptions::PyIsADirectoryError::new_err(format!(
            "is a directory: {}",
            path.display()
        )));
    }
    Ok(())
}

fn read_obstacle_file(path: &std::path::Path) -> PyResult<Vec<Obstacle>> {
    existing_file(path)?;
    files::obstacles_from_file(path).map_err(err)
}

/// Obstacles from an obstacle file.
#[pyfunction]
pub fn read_obstacles(py: Python<'_>, path: std::path::PathBuf) -> PyResult<Vec<Py<PyAny>>> {
    read_obstacle_file(&path)?
        .iter()
        .map(|o| obstacle_object(py, o))
        .collect()
}

/// The `platform_body=` argument of `Robot(...)`.
pub(crate) fn platform_body_arg(obj: Option<&Bound<'_, PyAny>>, planar: bool) -> PyResult<Option<ShapeKind>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let want = if planar { 2 } else { 3 };
    let (kind, dim) = if let Ok(b) = obj.cast::<PyBox>() {
        (b.get().kind.clone(), b.get().dim)
    } else if let Ok(h) = obj.cast::<PyConvexHull>() {
        (h.get().kind.clone(), h.get().dim)
    } else {
        return Err(InvalidInputError::new_err(
            "platform_body: expected a cdpr.ConvexHull or a cdpr.Box",
        ));
    };
    if dim != want {
        return Err(InvalidInputError::new_err(format!(
            "platform_body: a {} robot's body has {want}-D coordinates, got {dim}-D",
            if planar { "planar" } else { "spatial" }
        )));
    }
    Ok(Some(kind))
}

/// One pose's interference.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct InterferenceResult {
    pub free: bool,
    pub clearance: f64,
    pub distances: Py<PyAny>,
    pub cable_pairs: Py<PyAny>,
    pub unchecked: Py<PyAny>,
    pub platform: Py<PyAny>,
    pub obstacles: Py<PyAny>,
    pub platform_obstacles: Py<PyAny>,
}

#[pymethods]
impl InterferenceResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let count = |o: &Py<PyAny>| o.bind(py).len().unwrap_or(0);
        format!(
            "InterferenceResult(free={}, clearance={:.6}, {} cable pairs, {} through the platform, {} obstacle contacts)",
            if self.free { "True" } else { "False" },
            self.clearance,
            count(&self.cable_pairs),
            count(&self.platform),
            count(&self.obstacles),
        )
    }
}

/// The first contact along a path.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct PathInterference {
    pub free: bool,
    pub parameter: Option<f64>,
    pub time: Option<f64>,
    pub evaluations: usize,
}

result_repr!(
    PathInterference,
    "PathInterference",
    [free, parameter, time, evaluations]
);

/// Vertices (k, 3) and faces (vertex indices) of a body.
type BodyMesh<'py> = (Bound<'py, PyArray2<f64>>, Vec<Vec<usize>>);

fn pairs<'py>(py: Python<'py>, rows: &[[usize; 2]]) -> Py<PyAny> {
    Array2::from_shape_fn((rows.len(), 2), |(i, k)| rows[i][k] as i64)
        .into_pyarray(py)
        .into_any()
        .unbind()
}

fn indices<'py>(py: Python<'py>, v: &[usize]) -> Py<PyAny> {
    PyArray1::from_iter(py, v.iter().map(|&i| i as i64)).into_any().unbind()
}

impl PyRobot {
    fn checker(&self, obstacles: Option<&Bound<'_, PyAny>>, margin: f64) -> PyResult<Interference> {
        Interference::new(&self.robot, obstacles_arg(obstacles)?, margin).map_err(err)
    }

    /// (N, dof) poses and the sample times of a path or a `cdpr.trajectory.Trajectory`.
    fn path_arg<'py>(
        &self,
        poses: &Bound<'py, PyAny>,
        times: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(Vec<f64>, Option<Vec<f64>>)> {
        let (poses, times) = match (poses.getattr("poses"), poses.getattr("time")) {
            (Ok(p), Ok(t)) => (p, Some(t)),
            _ => (poses.clone(), times.filter(|t| !t.is_none()).cloned()),
        };
        let motion = self.robot.motion();
        let array = super::args::batch("poses", &poses, motion.dof())?;
        let flat = slice(&array).to_vec();
        let rows = flat.len() / motion.dof();
        let times = match times {
            Some(t) => {
                let t = vector("times", &t, rows)?;
                let t = slice(&t).to_vec();
                if t.windows(2).any(|w| w[1] < w[0]) || t.iter().any(|x| !x.is_finite()) {
                    return Err(InvalidInputError::new_err("times: must be finite and non-decreasing"));
                }
                Some(t)
            }
            None => None,
        };
        Ok((flat, times))
    }
}

#[pymethods]
impl PyRobot {
    /// Interference at one pose.
    #[pyo3(signature = (pose, *, model="point", obstacles=None, margin=0.0))]
    fn interference(
        &self,
        py: Python<'_>,
        pose: &Bound<'_, PyAny>,
        model: &str,
        obstacles: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::float_arg::margin)] margin: f64,
    ) -> PyResult<InterferenceResult> {
        let model = parse_model(model)?;
        let q = vector("pose", pose, self.robot.dof())?;
        let checker = self.checker(obstacles, margin)?;
        let mut scratch = checker.data();
        let summary = self
            .with_data(|robot, data| checker.check_mut(robot, slice(&q), model, Detail::Full, data, &mut scratch))
            .map_err(err)?;
        let n = self.robot.n_cables();
        Ok(InterferenceResult {
            free: summary.free,
            clearance: summary.clearance,
            distances: Array2::from_shape_vec((n, n), scratch.distances.clone())
                .map_err(|e| InvalidInputError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any()
                .unbind(),
            cable_pairs: pairs(py, &scratch.cable_pairs),
            unchecked: pairs(py, &scratch.unchecked),
            platform: indices(py, &scratch.platform),
            obstacles: pairs(py, &scratch.obstacles),
            platform_obstacles: indices(py, &scratch.body_obstacles),
        })
    }

    /// The first contact along a path.
    #[pyo3(signature = (path, *, model="point", obstacles=None, margin=0.0, times=None))]
    fn path_interference(
        &self,
        py: Python<'_>,
        path: &Bound<'_, PyAny>,
        model: &str,
        obstacles: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::float_arg::margin)] margin: f64,
        times: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PathInterference> {
        let model = parse_model(model)?;
        let checker = self.checker(obstacles, margin)?;
        let (flat, times) = self.path_arg(path, times)?;
        let robot = &*self.robot;
        let contact = py
            .detach(|| {
                let mut data = robot.data();
                let mut scratch = checker.data();
                checker.first_contact_model(robot, &flat, model, &mut data, &mut scratch)
            })
            .map_err(err)?;
        let time = match (contact.parameter, &times) {
            (Some(s), Some(t)) => {
                let k = (s.floor() as usize).min(t.len() - 1);
                let f = s - k as f64;
                Some(if k + 1 < t.len() {
                    t[k] + f * (t[k + 1] - t[k])
                } else {
                    t[k]
                })
            }
            _ => None,
        };
        Ok(PathInterference {
            free: contact.parameter.is_none(),
            parameter: contact.parameter,
            time,
            evaluations: contact.evaluations,
        })
    }

    /// The platform body, if any.
    #[getter]
    fn platform_body(&self, py: Python<'_>) -> PyResult<Option<Py<PyAny>>> {
        let dim = self.robot.motion().position_dim();
        Ok(match &self.robot.spec().platform_body {
            None => None,
            Some(kind @ ShapeKind::Box { .. }) => Some(
                Py::new(
                    py,
                    PyBox {
                        kind: kind.clone(),
                        dim,
                        obstacle: None,
                    },
                )?
                .into_any(),
            ),
            Some(kind) => Some(
                Py::new(
                    py,
                    PyConvexHull {
                        kind: kind.clone(),
                        dim,
                    },
                )?
                .into_any(),
            ),
        })
    }

    /// The platform body's convex hull as vertices and faces, for drawings.
    fn _platform_body_mesh<'py>(&self, py: Python<'py>) -> PyResult<Option<BodyMesh<'py>>> {
        let Some(kind) = &self.robot.spec().platform_body else {
            return Ok(None);
        };
        let body = crate::interference::Body::new(kind, self.robot.motion().is_planar()).map_err(err)?;
        let (vertices, faces) = body.faces();
        Ok(Some((super::args::points_array(py, &vertices, 3), faces)))
    }
}

/// `#[pymethods]` of `PyRobot` that answer per pose from one field of the interference summary
/// ([`PyRobot::per_pose`]), all with the same arguments: `name: Detail => |summary| field`.
macro_rules! per_pose_methods {
    ($($(#[$doc:meta])* $name:ident: $detail:ident => |$summary:ident| $field:expr;)*) => {
        #[pymethods]
        impl PyRobot {
            $($(#[$doc])*
            #[pyo3(signature = (poses, *, model="point", obstacles=None, margin=0.0))]
            fn $name<'py>(
                &self, py: Python<'py>, poses: &Bound<'py, PyAny>, model: &str, obstacles: Option<&Bound<'py, PyAny>>,
                #[pyo3(from_py_with = super::args::float_arg::margin)] margin: f64,
            ) -> PyResult<Bound<'py, PyAny>> {
                self.per_pose(py, poses, model, obstacles, margin, Detail::$detail, |$summary| $field)
            })*
        }
    };
}

per_pose_methods! {
    /// Whether each pose is interference-free.
    interference_free: Free => |s| s.free;
    /// The clearance of each pose.
    clearance: Clearance => |s| s.clearance;
}

/// `cdpr._core._planar_hull(points)`: the convex hull of (n, 2) points, counter-clockwise,
/// collinear and repeated points dropped (the outline the plots draw).
#[pyfunction]
pub(crate) fn _planar_hull<'py>(py: Python<'py>, points: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let array = floats("points", points)?;
    let shape = array.shape().to_vec();
    if shape.len() != 2 || shape[1] != 2 {
        return Err(InvalidInputError::new_err(format!(
            "points: expected shape (n, 2), got {}",
            shape_text(&shape)
        )));
    }
    let values = slice(&array);
    if let Some(bad) = values.iter().find(|v| !v.is_finite()) {
        return Err(InvalidInputError::new_err(format!(
            "points: expected finite numbers, got {bad}"
        )));
    }
    let rows: Vec<[f64; 2]> = values.chunks_exact(2).map(|r| [r[0], r[1]]).collect();
    let hull = py.detach(|| crate::shapes::planar_hull(&rows));
    Ok(Array2::from_shape_fn((hull.len(), 2), |(i, k)| hull[i][k]).into_pyarray(py))
}
