//! `cdpr.Robot`: the validated core robot itself, plus a preallocated `Data` for single-pose
//! calls. Every attribute is read back from the core; Python keeps no second copy.

use std::sync::{Arc, Mutex};

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

use super::args::{points_array, read_only, read_only_vector, single_or_batch, slice, vector};
use super::pulleys::{frame_pulleys_object, platform_pulleys_object};
use super::{to_py_err, InvalidInputError};
use crate::{Data, Robot};

/// A cable-driven parallel robot: the immutable model of the Rust core.
#[pyclass(module = "cdpr", name = "Robot", frozen)]
pub struct PyRobot {
    pub(crate) robot: Arc<Robot>,
    data: Mutex<Data>,
    /// The cable-mechanics scratch, cached like `data` (see `with_cable_workspace`).
    pub(crate) cable_workspace: Mutex<crate::CableWorkspace>,
}

impl PyRobot {
    pub(crate) fn from_robot(robot: Robot) -> PyRobot {
        let data = Mutex::new(robot.data());
        let cable_workspace = Mutex::new(crate::CableWorkspace::new(&robot));
        PyRobot {
            robot: Arc::new(robot),
            data,
            cable_workspace,
        }
    }

    /// Runs `f` with the shared `Data`. A lock poisoned by an earlier panic is recovered
    /// (`Data` is scratch, overwritten by every call); only when another thread holds it (a
    /// free-threaded interpreter) does the call use a `Data` of its own.
    pub(crate) fn with_data<T>(&self, f: impl FnOnce(&Robot, &mut Data) -> T) -> T {
        let robot = &*self.robot;
        crate::data::with_scratch(&self.data, || robot.data(), |data| f(robot, data))
    }

    pub(crate) fn width(&self) -> usize {
        self.robot.motion().position_dim()
    }

    /// A (dof,) pose or an (N, dof) batch.
    pub(crate) fn poses<'py>(
        &self,
        argument: &str,
        obj: &Bound<'py, PyAny>,
    ) -> PyResult<(super::args::Floats<'py>, bool)> {
        let motion = self.robot.motion();
        single_or_batch(argument, obj, motion.dof(), Some(motion.name()))
    }

    /// [`Self::poses`] of the argument `pose`, for a call whose `out=` buffer is only for a
    /// single pose.
    pub(crate) fn poses_with_out<'py>(
        &self,
        pose: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<(super::args::Floats<'py>, bool)> {
        let (array, batched) = self.poses("pose", pose)?;
        if batched && out.is_some() {
            return Err(InvalidInputError::new_err("out: only for a single pose"));
        }
        Ok((array, batched))
    }

    /// The home pose, or an error naming the argument that needs one.
    pub(crate) fn home_or(&self, home: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        match home.filter(|h| !h.is_none()) {
            Some(h) => Ok(slice(&vector("home", h, self.robot.dof())?).to_vec()),
            None => {
                self.robot.home().map(<[f64]>::to_vec).ok_or_else(|| {
                    InvalidInputError::new_err("home: pass a home pose (this robot has no default home)")
                })
            }
        }
    }

    /// Runs `per_pose` on every row of `poses` in parallel with one `Data` per worker, GIL released.
    pub(crate) fn batch<T: Send + Clone + Default>(
        &self,
        py: Python<'_>,
        poses: &[f64],
        width: usize,
        out_width: usize,
        per_pose: impl Fn(&Robot, &mut Data, &[f64], &mut [T]) -> crate::Result<()> + Sync,
    ) -> PyResult<Vec<T>> {
        let count = poses.len() / width.max(1);
        let robot = &*self.robot;
        let size = count.checked_mul(out_width).ok_or_else(|| {
            pyo3::exceptions::PyMemoryError::new_err(format!("{count} poses: the result is too large"))
        })?;
        let mut out = Vec::new();
        out.try_reserve_exact(size).map_err(|e| {
            pyo3::exceptions::PyMemoryError::new_err(format!("{count} poses: cannot allocate the result ({e})"))
        })?;
        out.resize(size, T::default());
        py.detach(|| {
            out.par_chunks_mut(out_width.max(1))
                .zip(poses.par_chunks(width.max(1)))
                .try_for_each_init(|| robot.data(), |data, (slot, q)| per_pose(robot, data, q, slot))
                .map(|_| out)
        })
        .map_err(to_py_err)
    }
}

#[pymethods]
impl PyRobot {
    // -- description -------------------------------------------------------------------
    /// The motion pattern's name.
    #[getter]
    fn motion(&self) -> &'static str {
        self.robot.motion().name()
    }
    /// The number of pose coordinates.
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    /// The number of cables.
    #[getter]
    fn n_cables(&self) -> usize {
        self.robot.n_cables()
    }
    /// Whether the robot is planar.
    #[getter]
    fn is_planar(&self) -> bool {
        self.robot.motion().is_planar()
    }
    /// The length scale of forward kinematics' tolerances.
    #[getter]
    fn length_scale(&self) -> f64 {
        self.robot.length_scale()
    }
    /// Whether the robot has pulleys.
    #[getter]
    fn has_pulleys(&self) -> bool {
        self.robot.has_pulleys()
    }
    /// Frame anchors.
    #[getter]
    fn frame_anchors<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_array(py, self.robot.frame_anchors(), self.width())
    }
    /// Platform anchors.
    #[getter]
    fn platform_anchors<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_array(py, self.robot.platform_anchors(), self.width())
    }
    /// The frame pulleys, if any.
    #[getter]
    fn frame_pulleys(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        frame_pulleys_object(py, self.robot.frame_pulleys())
    }
    /// The platform pulleys, if any.
    #[getter]
    fn platform_pulleys(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        platform_pulleys_object(py, self.robot.platform_pulleys())
    }
    /// The platform mass.
    #[getter]
    fn mass(&self) -> f64 {
        self.robot.mass()
    }
    /// The platform inertia.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let i = self.robot.inertia();
        read_only(Array2::from_shape_fn((3, 3), |(r, c)| i[(r, c)]).into_pyarray(py))
    }
    /// The gravitational acceleration.
    #[getter]
    fn gravity(&self) -> f64 {
        self.robot.gravity()
    }
    /// The tension limits.
    #[getter]
    fn tension_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        PyTuple::new(
            py,
            [
                read_only_vector(py, self.robot.tension_min()),
                read_only_vector(py, self.robot.tension_max()),
            ],
        )
    }
    /// The winch drum radius, if any.
    #[getter]
    fn winch_radius(&self) -> Option<f64> {
        self.robot.winch_radius()
    }
    /// The calibration pose, if any.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.robot.home().map(|h| read_only_vector(py, h))
    }
    /// The platform's centre of mass.
    #[getter]
    fn centre_of_mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = self.robot.centre_of_mass();
        read_only_vector(py, &c.as_slice()[..self.width()])
    }
    /// The robot's label, if any.
    #[getter]
    fn name(&self) -> Option<&str> {
        self.robot.name()
    }

    fn __repr__(&self) -> String {
        let pulleys = match (self.robot.frame_pulleys(), self.robot.platform_pulleys()) {
            (_, Some(_)) => "frame and platform pulleys",
            (Some(_), None) => "pulleys",
            (None, None) => "no pulleys",
        };
        let name = self.robot.name().map(|n| format!("name='{n}', ")).unwrap_or_default();
        format!(
            "Robot({name}motion='{}', n_cables={}, {pulleys})",
            self.robot.motion().name(),
            self.robot.n_cables()
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyRobot>() {
            Ok(o) => *self.robot == *o.get().robot,
            Err(_) => false,
        }
    }
}
