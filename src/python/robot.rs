//! `cdpr.Robot`: the validated core robot itself, plus a preallocated `Data` for single-pose
//! calls. Every attribute is read back from the core; Python keeps no second copy.

use std::sync::{Arc, Mutex};

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use rayon::prelude::*;

use super::convert::{
    fill, floats, matrix, optional_rows, optional_vector, out_buffer, points, points_array, read_only,
    read_only_vector, shape_text, single_or_batch, slice, vector,
};
use super::names::{parse_design, parse_motion};
use super::pulleys::{self, frame_pulleys_object, platform_pulleys_object};
use super::results::{FKResult, IKResult};
use super::{to_py_err, InvalidInputError};
use crate::description::{Inertia, Limit, PerCable, RobotFile, TensionLimits, FORMAT};
use crate::{CableModel, Data, FkOptions, Motion, Robot};

/// A cable-driven parallel robot: the validated, immutable robot model of the Rust core.
///
/// Construct it from keywords, `Robot(motion, frame_anchors, platform_anchors, *,
/// frame_pulleys=None, platform_pulleys=None, mass=1.0, inertia=None, ...)` (the arguments
/// become a robot file's content, checked by the file schema), or from a robot file:
/// `Robot.from_file(path)` (TOML or JSON), `Robot.from_toml(text)`, `Robot.from_json(text)`,
/// `Robot.from_dict(d)`; presets are in `cdpr.presets`.
///
/// Design (Pinocchio's Model/Data): the robot is the model and never changes (copies are the
/// robot itself; it compares equal by description and pickles through its JSON file). Each
/// robot keeps a preallocated workspace (`Data`) that single-pose calls reuse, so they do not
/// allocate; batch calls ((N, dof) arrays) release the GIL and run in parallel with one
/// workspace per thread. Every attribute is read back from the core. See `cdpr/_core.pyi`
/// for the parameters.
#[pyclass(module = "cdpr", name = "Robot", frozen)]
pub struct PyRobot {
    pub(crate) robot: Arc<Robot>,
    data: Mutex<Data>,
    /// The cable-mechanics scratch, cached like `data` (see `with_cable_workspace`).
    pub(crate) cable_workspace: Mutex<crate::CableWorkspace>,
}

pub(crate) fn parse_model(model: &str) -> PyResult<CableModel> {
    CableModel::from_name(model)
        .ok_or_else(|| InvalidInputError::new_err(format!("model: expected 'point' or 'pulley', got '{model}'")))
}

/// Per-cable values from a scalar or an (n,) array, as the robot file holds them.
fn per_cable(argument: &str, obj: &Bound<'_, PyAny>, n: usize) -> PyResult<PerCable<f64>> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok(PerCable::All(slice(&array)[0])),
        [m] if *m == n => Ok(PerCable::Each(slice(&array).to_vec())),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a scalar or shape ({n},), got shape {}",
            shape_text(shape)
        ))),
    }
}

/// The inertia argument as the robot file holds it: a 3×3 matrix, or (planar motions) I_zz.
fn inertia_table(obj: &Bound<'_, PyAny>, planar: bool) -> PyResult<Inertia> {
    let array = floats("inertia", obj)?;
    let values = slice(&array);
    match array.shape() {
        [] => Ok(Inertia::Scalar(values[0])),
        [3, 3] => Ok(Inertia::Matrix(values.chunks(3).map(<[f64]>::to_vec).collect())),
        shape => Err(InvalidInputError::new_err(format!(
            "inertia: expected a 3×3 matrix{}, got shape {}",
            if planar { " or a scalar" } else { "" },
            shape_text(shape)
        ))),
    }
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

    fn width(&self) -> usize {
        self.robot.motion().position_dim()
    }

    /// A (dof,) pose or an (N, dof) batch.
    pub(crate) fn poses<'py>(
        &self,
        argument: &str,
        obj: &Bound<'py, PyAny>,
    ) -> PyResult<(super::convert::Floats<'py>, bool)> {
        let motion = self.robot.motion();
        single_or_batch(argument, obj, motion.dof(), Some(motion.name()))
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

#[pymethods]
impl PyRobot {
    /// A cable-driven parallel robot: see the class documentation in `cdpr/_core.pyi`. The
    /// defaults of `mass` and `gravity` are `RobotSpec::MASS` and `RobotSpec::GRAVITY` (a
    /// signature shows literals only; tests/test_package.py checks that they agree).
    #[new]
    #[pyo3(signature = (
        motion, frame_anchors, platform_anchors, *, frame_pulleys=None, platform_pulleys=None,
        mass=1.0, inertia=None, centre_of_mass=None, gravity=9.81, tension_limits=None, winch_radius=None,
        home=None, name=None, cables=None, platform_body=None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        motion: &str,
        frame_anchors: &Bound<'_, PyAny>,
        platform_anchors: &Bound<'_, PyAny>,
        frame_pulleys: Option<&Bound<'_, PyAny>>,
        platform_pulleys: Option<&Bound<'_, PyAny>>,
        mass: f64,
        inertia: Option<&Bound<'_, PyAny>>,
        centre_of_mass: Option<&Bound<'_, PyAny>>,
        gravity: f64,
        tension_limits: Option<&Bound<'_, PyAny>>,
        winch_radius: Option<f64>,
        home: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
        cables: Option<&Bound<'_, PyAny>>,
        platform_body: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        // The arguments become a robot file's content, and the file schema makes the robot: one
        // way to build it. Here only Python objects are converted (with Python's messages).
        let kind = parse_motion(motion)?;
        let planar = kind.is_planar();
        let dim = kind.position_dim();
        let rows = |points: Vec<nalgebra::Vector3<f64>>| -> Vec<Vec<f64>> {
            points.iter().map(|p| p.as_slice()[..dim].to_vec()).collect()
        };
        let frame = points("frame_anchors", frame_anchors, planar)?;
        let platform = points("platform_anchors", platform_anchors, planar)?;
        let n = frame.len();
        if platform.len() != n {
            return Err(InvalidInputError::new_err(format!(
                "platform_anchors: has {} anchors but frame_anchors has {n}",
                platform.len()
            )));
        }
        let tension_limits = match tension_limits.filter(|t| !t.is_none()) {
            None => None,
            Some(limits) => {
                let pair = limits
                    .extract::<(Bound<'_, PyAny>, Bound<'_, PyAny>)>()
                    .map_err(|_| InvalidInputError::new_err("tension_limits: expected a pair (t_min, t_max)"))?;
                let limit = |values: PerCable<f64>| match values {
                    PerCable::All(v) => PerCable::All(Limit(v)),
                    PerCable::Each(v) => PerCable::Each(v.into_iter().map(Limit).collect()),
                };
                Some(TensionLimits {
                    min: limit(per_cable("tension_limits[0]", &pair.0, n)?),
                    max: limit(per_cable("tension_limits[1]", &pair.1, n)?),
                })
            }
        };
        let file = RobotFile {
            format: FORMAT,
            name,
            motion: motion.to_string(),
            mass: Some(mass),
            inertia: inertia
                .filter(|i| !i.is_none())
                .map(|i| inertia_table(i, planar))
                .transpose()?,
            centre_of_mass: optional_vector("centre_of_mass", centre_of_mass, dim)?.map(|c| slice(&c).to_vec()),
            gravity: Some(gravity),
            tension_limits,
            winch_radius,
            home: optional_vector("home", home, kind.dof())?.map(|h| slice(&h).to_vec()),
            frame_anchors: rows(frame),
            platform_anchors: rows(platform),
            frame_pulleys: pulleys::pulley_table("frame_pulleys", frame_pulleys)?,
            platform_pulleys: pulleys::pulley_table("platform_pulleys", platform_pulleys)?,
            cables: None,
            platform_body: None,
        };
        let mut spec = file.to_spec().map_err(to_py_err)?;
        spec.cables = super::cables::robot_cables(cables, n)?;
        spec.platform_body = super::interference::platform_body_arg(platform_body, planar)?;
        Ok(PyRobot::from_robot(Robot::new(spec).map_err(to_py_err)?))
    }

    // -- files and dicts ---------------------------------------------------------------
    /// A robot from a TOML or JSON robot file (by extension); see the README for the schema.
    #[staticmethod]
    fn from_file(path: std::path::PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| os_error(&path, &e))?;
        Ok(PyRobot::from_robot(
            Robot::from_file_text(&path, &text).map_err(to_py_err)?,
        ))
    }
    /// Writes the robot file (TOML or JSON, by extension); reading it back gives an equal robot.
    fn to_file(&self, path: std::path::PathBuf) -> PyResult<()> {
        let text = self.robot.to_file_text(&path).map_err(to_py_err)?;
        std::fs::write(&path, text).map_err(|e| os_error(&path, &e))
    }
    /// A robot from the text of a TOML robot file.
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(PyRobot::from_robot(Robot::from_toml_str(text).map_err(to_py_err)?))
    }
    /// The robot file as TOML text (canonical form: one value per cable).
    fn to_toml(&self) -> String {
        self.robot.to_toml_string()
    }
    /// A robot from the text of a JSON robot file.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(PyRobot::from_robot(Robot::from_json_str(text).map_err(to_py_err)?))
    }
    /// The robot file as JSON text (canonical form; an unbounded t_max is null).
    fn to_json(&self) -> String {
        self.robot.to_json_string()
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((
            slf.get_type().getattr("from_json")?,
            (slf.get().robot.to_json_string(),),
        ))
    }
    /// The robot is immutable: copies are the robot itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    // -- description -------------------------------------------------------------------
    /// The motion pattern's name ("2T", "1R2T", "3T", "1R3T" or "3R3T").
    #[getter]
    fn motion(&self) -> &'static str {
        self.robot.motion().name()
    }
    /// The number of pose coordinates.
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    /// The number of cables n.
    #[getter]
    fn n_cables(&self) -> usize {
        self.robot.n_cables()
    }
    /// Whether the robot moves in the x–y plane (2T, 1R2T).
    #[getter]
    fn is_planar(&self) -> bool {
        self.robot.motion().is_planar()
    }
    /// Whether the robot has frame or platform pulleys (the geometry of `model="pulley"`).
    #[getter]
    fn has_pulleys(&self) -> bool {
        self.robot.has_pulleys()
    }
    /// Frame anchors a_i (n, 2) planar or (n, 3) spatial, world frame.
    #[getter]
    fn frame_anchors<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_array(py, self.robot.frame_anchors(), self.width())
    }
    /// Platform anchors b_i (n, 2) planar or (n, 3) spatial, platform frame.
    #[getter]
    fn platform_anchors<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        points_array(py, self.robot.platform_anchors(), self.width())
    }
    /// The frame pulleys (`FixedPulleys`, `SwivelPulleys`) or None.
    #[getter]
    fn frame_pulleys(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        frame_pulleys_object(py, self.robot.frame_pulleys())
    }
    /// The platform pulleys (`FixedPulleys`, `SwivelPulleys`) or None.
    #[getter]
    fn platform_pulleys(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        platform_pulleys_object(py, self.robot.platform_pulleys())
    }
    /// The platform mass, kg.
    #[getter]
    fn mass(&self) -> f64 {
        self.robot.mass()
    }
    /// 3×3, about the centre of mass, platform frame.
    #[getter]
    fn inertia<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray2<f64>> {
        let i = self.robot.inertia();
        read_only(Array2::from_shape_fn((3, 3), |(r, c)| i[(r, c)]).into_pyarray(py))
    }
    /// The gravitational acceleration, m/s² (along −y planar, −z spatial).
    #[getter]
    fn gravity(&self) -> f64 {
        self.robot.gravity()
    }
    /// (t_min, t_max), per cable.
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
    /// The winch drum radius r_w (m), or None.
    #[getter]
    fn winch_radius(&self) -> Option<f64> {
        self.robot.winch_radius()
    }
    /// The calibration pose, if any.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.robot.home().map(|h| read_only_vector(py, h))
    }
    /// Centre of mass in the platform frame, (2,) planar or (3,) spatial.
    #[getter]
    fn centre_of_mass<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let c = self.robot.centre_of_mass();
        read_only_vector(py, &c.as_slice()[..self.width()])
    }
    /// The robot's label, or None.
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

    // -- kinematics --------------------------------------------------------------------
    /// Cable lengths: (n,) for a pose, (N, n) for a batch (in parallel). `out=`: an (n,)
    /// float64 buffer for a single pose. A batch with `check=False` gives a NaN row for each
    /// pose without a cable geometry instead of raising (bad input still raises).
    #[pyo3(signature = (pose, model="point", *, out=None, check=true))]
    fn cable_lengths<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        model: &str,
        out: Option<&Bound<'py, PyAny>>,
        check: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let (array, batched) = self.poses("pose", pose)?;
        let q = slice(&array);
        if batched {
            if out.is_some() {
                return Err(InvalidInputError::new_err("out: only for a single pose"));
            }
            let (dof, n) = (self.robot.dof(), self.robot.n_cables());
            let lengths = self.batch(py, q, dof, n, |robot, data, q, slot: &mut [f64]| {
                match robot.inverse_kinematics_mut(q, model, data) {
                    Ok(()) => slot.copy_from_slice(&data.lengths),
                    Err(e) if check || e.kind() == crate::error::ErrorKind::InvalidInput => return Err(e),
                    Err(_) => slot.fill(f64::NAN),
                }
                Ok(())
            })?;
            return Ok(matrix(py, q.len() / dof, n, lengths)?.into_any());
        }
        self.with_data(|robot, data| {
            robot.inverse_kinematics_mut(q, model, data).map_err(to_py_err)?;
            write_out(py, out, &data.lengths)
        })
    }

    /// Lengths, directions and (pulley model) wraps, swivels and exit points of one pose.
    #[pyo3(signature = (pose, model="point"))]
    fn inverse_kinematics(&self, py: Python<'_>, pose: &Bound<'_, PyAny>, model: &str) -> PyResult<IKResult> {
        let model = parse_model(model)?;
        let q = vector("pose", pose, self.robot.dof())?;
        let width = self.width();
        self.with_data(|robot, data| {
            robot
                .inverse_kinematics_mut(slice(&q), model, data)
                .map_err(to_py_err)?;
            let v = |values: &[f64]| PyArray1::from_slice(py, values).into_any().unbind();
            let p = |values: &[nalgebra::Vector3<f64>]| points_array(py, values, width).into_any().unbind();
            Ok(IKResult {
                lengths: v(&data.lengths),
                directions: p(&data.directions),
                free_lengths: v(&data.free_lengths),
                frame_wrap: v(&data.frame_wrap),
                frame_swivel: v(&data.frame_swivel),
                platform_wrap: v(&data.platform_wrap),
                platform_swivel: v(&data.platform_swivel),
                frame_exits: p(&data.frame_exits),
                platform_exits: p(&data.platform_exits),
            })
        })
    }

    /// Eq. 1: α = −(l(pose) − l(home)) / r_w. (n,) or (N, n) for a batch.
    #[pyo3(signature = (pose, home=None, model="point"))]
    fn actuator_angles<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        home: Option<&Bound<'py, PyAny>>,
        model: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let home = self.home_or(home)?;
        let (array, batched) = self.poses("pose", pose)?;
        let q = slice(&array);
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let angles = self.batch(py, q, dof, n, |robot, data, q, slot: &mut [f64]| {
            robot.actuator_angles_mut(q, &home, model, data, slot)
        })?;
        if batched {
            Ok(matrix(py, q.len() / dof, n, angles)?.into_any())
        } else {
            Ok(PyArray1::from_vec(py, angles).into_any())
        }
    }

    /// Structure matrix A (dof, n), columns [u_i; (x_i − p) × u_i] in the motion's rows.
    /// A batch (N, dof) gives (N, dof, n). `out=`: a (dof, n) float64 buffer (single pose).
    #[pyo3(signature = (pose, model="point", *, out=None))]
    fn structure_matrix<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        model: &str,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model = parse_model(model)?;
        let (array, batched) = self.poses("pose", pose)?;
        let q = slice(&array);
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        if batched {
            if out.is_some() {
                return Err(InvalidInputError::new_err("out: only for a single pose"));
            }
            let flat = self.batch(py, q, dof, dof * n, |robot, data, q, slot: &mut [f64]| {
                robot.structure_matrix_mut(q, model, data)?;
                copy_row_major(&data.structure, slot);
                Ok(())
            })?;
            return Ok(Array3::from_shape_vec((q.len() / dof, dof, n), flat)
                .map_err(|e| InvalidInputError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any());
        }
        self.with_data(|robot, data| {
            robot.structure_matrix_mut(q, model, data).map_err(to_py_err)?;
            match out {
                Some(buffer) => {
                    let target = out_buffer(buffer, &[dof, n])?;
                    // SAFETY: as in `fill`: checked, and no Rust reference into it is alive.
                    copy_row_major(&data.structure, unsafe { target.as_slice_mut() }.expect("contiguous"));
                    Ok(buffer.clone())
                }
                None => {
                    let array = numpy::PyArray2::<f64>::zeros(py, [dof, n], false);
                    // SAFETY: the array was just created here and is not shared yet.
                    copy_row_major(&data.structure, unsafe { array.as_slice_mut() }.expect("contiguous"));
                    Ok(array.into_any())
                }
            }
        })
    }

    /// Pose from cable lengths by damped Newton (Levenberg–Marquardt); see `cdpr/_core.pyi`.
    #[pyo3(signature = (lengths, model="point", guess=None, tol=None, max_iterations=None, *, max_residual=None, out=None, check=true))]
    #[allow(clippy::too_many_arguments)]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        lengths: &Bound<'py, PyAny>,
        model: &str,
        guess: Option<&Bound<'py, PyAny>>,
        tol: Option<f64>,
        max_iterations: Option<super::convert::Int>,
        max_residual: Option<f64>,
        out: Option<&Bound<'py, PyAny>>,
        check: bool,
    ) -> PyResult<FKResult> {
        let model = parse_model(model)?;
        let options = fk_options(tol, max_iterations.map(|v| v.0), max_residual)?;
        let (dof, n) = (self.robot.dof(), self.robot.n_cables());
        let (array, batched) = single_or_batch("lengths", lengths, n, None)?;
        let flat = slice(&array);
        if !batched {
            let guess = optional_vector("guess", guess, dof)?;
            let guess = guess.as_ref().map(slice);
            let mut q = [0.0; 6];
            let report = self.with_data(|robot, data| {
                robot
                    .forward_kinematics_mut(flat, model, guess, &options, data, &mut q[..dof])
                    .map_err(to_py_err)
            })?;
            warn_if_singular(py, self.robot.motion(), [&q[..dof]].into_iter())?;
            return Ok(FKResult {
                pose: write_out(py, out, &q[..dof])?.unbind(),
                converged: report.converged.into_pyobject(py)?.to_owned().into_any().unbind(),
                iterations: report.iterations.into_pyobject(py)?.into_any().unbind(),
                residual: report.residual.into_pyobject(py)?.into_any().unbind(),
                errors: pyo3::types::PyDict::new(py).unbind(),
            });
        }
        if out.is_some() {
            return Err(InvalidInputError::new_err("out: only for a single set of lengths"));
        }
        let count = flat.len() / n.max(1);
        let guess = optional_rows("guess", guess, count, dof, "")?;
        let guess_flat = guess.as_ref().map(slice);
        let robot = &*self.robot;
        // Per pose: the pose and FK's report, or the error of a pose without a geometry or a
        // start (bad input, the same for every pose, raises whatever `check` says).
        let results: Vec<std::result::Result<([f64; 6], crate::FkReport), crate::CdprError>> = py.detach(|| {
            (0..count)
                .into_par_iter()
                .map_init(
                    || robot.data(),
                    |data, k| {
                        let mut q = [0.0; 6];
                        let guess = guess_flat.map(|g| &g[k * dof..(k + 1) * dof]);
                        robot
                            .forward_kinematics_mut(
                                &flat[k * n..(k + 1) * n],
                                model,
                                guess,
                                &options,
                                data,
                                &mut q[..dof],
                            )
                            .map(|report| (q, report))
                    },
                )
                .collect()
        });
        let errors = pyo3::types::PyDict::new(py);
        for (k, result) in results.iter().enumerate() {
            if let Err(e) = result {
                if check || e.kind() == crate::error::ErrorKind::InvalidInput {
                    return Err(to_py_err(e.clone()));
                }
                errors.set_item(k, e.to_string())?;
            }
        }
        let failed = (
            [f64::NAN; 6],
            crate::FkReport {
                converged: false,
                iterations: 0,
                residual: f64::NAN,
            },
        );
        let results: Vec<&([f64; 6], crate::FkReport)> =
            results.iter().map(|r| r.as_ref().unwrap_or(&failed)).collect();
        warn_if_singular(py, self.robot.motion(), results.iter().map(|r| &r.0[..dof]))?;
        let poses = Array2::from_shape_fn((count, dof), |(k, j)| results[k].0[j]);
        let converged: Array1<bool> = results.iter().map(|r| r.1.converged).collect();
        let iterations: Array1<usize> = results.iter().map(|r| r.1.iterations).collect();
        let residual: Array1<f64> = results.iter().map(|r| r.1.residual).collect();
        Ok(FKResult {
            pose: poses.into_pyarray(py).into_any().unbind(),
            converged: converged.into_pyarray(py).into_any().unbind(),
            iterations: iterations.into_pyarray(py).into_any().unbind(),
            residual: residual.into_pyarray(py).into_any().unbind(),
            errors: errors.unbind(),
        })
    }
}

/// A `RuntimeWarning` (shown once per call site by Python's default filter) when an FK pose
/// of a 3R3T robot is near the Euler singularity |φy| = π/2, where φx and φz are not
/// separable ([`crate::pose::near_euler_singularity`]).
fn warn_if_singular<'a>(py: Python<'_>, motion: Motion, mut poses: impl Iterator<Item = &'a [f64]>) -> PyResult<()> {
    if poses.any(|q| crate::pose::near_euler_singularity(motion, q)) {
        let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
        PyErr::warn(
            py,
            &category,
            c"forward kinematics: the pose is near the 3R3T Euler-angle singularity |phi_y| = pi/2 \
              (|cos phi_y| < 1e-3): phi_x and phi_z are not separable there",
            1,
        )?;
    }
    Ok(())
}

/// FK options from the Python arguments; `None` keeps the core's default.
pub(crate) fn fk_options(
    tol: Option<f64>,
    max_iterations: Option<i64>,
    max_residual: Option<f64>,
) -> PyResult<FkOptions> {
    let mut options = FkOptions::default();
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

/// Copies a dof × n matrix into a row-major slice.
fn copy_row_major(a: &nalgebra::DMatrix<f64>, out: &mut [f64]) {
    let n = a.ncols();
    for r in 0..a.nrows() {
        for c in 0..n {
            out[r * n + c] = a[(r, c)];
        }
    }
}

/// A preset robot of the core (`crate::presets`), with the options of `cdpr.presets`.
#[pyfunction]
#[pyo3(signature = (name, design="conventional", *, platform_radius=None, platform_sense=None, platform_axis=None, motion=None))]
pub(crate) fn _preset(
    name: &str,
    design: &str,
    platform_radius: Option<f64>,
    platform_sense: Option<(String, String)>,
    platform_axis: Option<[f64; 3]>,
    motion: Option<&str>,
) -> PyResult<PyRobot> {
    use crate::presets;
    let design = parse_design(design)?;
    let radius = platform_radius.unwrap_or(presets::PULLEY_RADIUS);
    let robot = match name {
        "seed_planar" => {
            let sense = match platform_sense {
                Some((a, b)) => [
                    super::pulleys::parse_sense("platform_sense", &a)?,
                    super::pulleys::parse_sense("platform_sense", &b)?,
                ],
                None => presets::PLANAR_SENSES,
            };
            presets::seed_planar_with(design, radius, sense)
        }
        "seed_spatial" => {
            let motion = match motion {
                Some(m) => parse_motion(m)?,
                None => Motion::R1T3,
            };
            let axis = nalgebra::Vector3::from(platform_axis.unwrap_or([0.0, 0.0, 1.0]));
            presets::seed_spatial_with(design, radius, axis, motion)
        }
        "example_6dof" => Ok(presets::example_6dof()),
        other => return Err(InvalidInputError::new_err(format!("name: no preset '{other}'"))),
    }
    .map_err(to_py_err)?;
    Ok(PyRobot::from_robot(robot))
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
                    super::convert::shorten(&i.to_string())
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
                    super::convert::shorten(&k.repr().map_or_else(|_| String::from("?"), |r| r.to_string()))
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

/// JSON as Python values; `null` in the tension limits is an unbounded limit (inf).
fn from_json_value<'py>(py: Python<'py>, value: &serde_json::Value, in_limits: bool) -> PyResult<Bound<'py, PyAny>> {
    use pyo3::types::{PyDict, PyList};
    use serde_json::Value;
    Ok(match value {
        Value::Null if in_limits => f64::INFINITY.into_pyobject(py)?.into_any(),
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => pyo3::types::PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) => i.into_pyobject(py)?.into_any(),
            None => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => PyList::new(
            py,
            items
                .iter()
                .map(|v| from_json_value(py, v, in_limits))
                .collect::<PyResult<Vec<_>>>()?,
        )?
        .into_any(),
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(
                    k,
                    from_json_value(py, v, in_limits || k == "tension_limits" || k == "axial_stiffness")?,
                )?;
            }
            dict.into_any()
        }
    })
}

#[pymethods]
impl PyRobot {
    /// A robot from a dict in the robot-file schema (the keys of the TOML/JSON files; arrays
    /// may be lists or NumPy arrays).
    #[staticmethod]
    fn from_dict(description: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text = to_json_value(description, 0)?.to_string();
        Ok(PyRobot::from_robot(Robot::from_json_str(&text).map_err(to_py_err)?))
    }

    /// The robot as a dict in the robot-file schema (canonical form: one value per cable).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = serde_json::to_value(self.robot.description())
            .map_err(|e| InvalidInputError::new_err(format!("robot dict: {e}")))?;
        from_json_value(py, &value, false)
    }
}
