//! Cable mechanics in Python: `cdpr.Cables`, and the robot's `unstrained_lengths`,
//! `equilibrium`, `cable_wrench`, `stiffness_matrix` and `natural_frequencies`.

use numpy::PyArray1;
use pyo3::prelude::*;

use super::args::{floats, matrix, optional_vector, points_array, shape_text, slice, vector, Floats};
use super::args::{parse_cable, parse_model};
use super::names::parse_method;
use super::results::result_repr;
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
/// What `__reduce__` returns: the class and its arguments.
type Reduced<'py> = (
    Bound<'py, PyAny>,
    (Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>, Py<PyAny>),
);

use crate::cables::{CableKind, CableWorkspace, Cables, EquilibriumOptions};
use crate::model::Robot;
use crate::CableModel;

/// A scalar or a 1-D array of numbers.
fn scalar_or_list(argument: &str, obj: &Bound<'_, PyAny>) -> PyResult<(Vec<f64>, bool)> {
    let array = floats(argument, obj)?;
    match array.shape() {
        [] => Ok((slice(&array).to_vec(), true)),
        [_] => Ok((slice(&array).to_vec(), false)),
        shape => Err(InvalidInputError::new_err(format!(
            "{argument}: expected a number or a 1-D array (one per cable), got shape {}",
            shape_text(shape)
        ))),
    }
}

/// An optional scalar-or-list argument (`default` when None), each entry checked by `ok`
/// (`rule` says what it must be).
fn checked_values(
    argument: &str,
    obj: Option<&Bound<'_, PyAny>>,
    default: f64,
    ok: fn(f64) -> bool,
    rule: &str,
) -> PyResult<(Vec<f64>, bool)> {
    let (values, scalar) = match obj.filter(|m| !m.is_none()) {
        Some(m) => scalar_or_list(argument, m)?,
        None => (vec![default], true),
    };
    match values.iter().position(|v| !ok(*v)) {
        Some(i) => Err(InvalidInputError::new_err(format!(
            "{argument}: must be {rule}, got {} at entry {i}",
            values[i]
        ))),
        None => Ok((values, scalar)),
    }
}

/// Cable properties: axial stiffness and linear mass.
#[pyclass(module = "cdpr", name = "Cables", frozen)]
#[derive(Clone)]
pub struct PyCables {
    axial_stiffness: Vec<f64>,
    linear_mass: Vec<f64>,
    diameter: Vec<f64>,
    damping: Vec<f64>,
    layer: Vec<f64>,
    scalar_ea: bool,
    scalar_rho: bool,
    scalar_diameter: bool,
    scalar_damping: bool,
    scalar_layer: bool,
}

impl PyCables {
    /// The per-cable values for a robot of `n` cables.
    pub(crate) fn resolve(&self, n: usize) -> PyResult<Cables> {
        let spread = |argument: &str, values: &[f64], scalar: bool| {
            if scalar {
                Ok(vec![values[0]; n])
            } else if values.len() == n {
                Ok(values.to_vec())
            } else {
                Err(InvalidInputError::new_err(format!(
                    "cables.{argument}: expected one value per cable ({n}), got {}",
                    values.len()
                )))
            }
        };
        Ok(Cables {
            axial_stiffness: spread("axial_stiffness", &self.axial_stiffness, self.scalar_ea)?,
            linear_mass: spread("linear_mass", &self.linear_mass, self.scalar_rho)?,
            diameter: spread("diameter", &self.diameter, self.scalar_diameter)?,
            layer: spread("layer", &self.layer, self.scalar_layer)?,
            damping: spread("damping", &self.damping, self.scalar_damping)?,
        })
    }

    pub(crate) fn from_core(cables: &Cables) -> PyCables {
        PyCables {
            axial_stiffness: cables.axial_stiffness.clone(),
            linear_mass: cables.linear_mass.clone(),
            diameter: cables.diameter.clone(),
            damping: cables.damping.clone(),
            layer: cables.layer.clone(),
            scalar_ea: false,
            scalar_rho: false,
            scalar_diameter: false,
            scalar_damping: false,
            scalar_layer: false,
        }
    }
}

#[pymethods]
impl PyCables {
    #[new]
    #[pyo3(signature = (axial_stiffness=None, linear_mass=None, diameter=None, damping=None, layer=None))]
    fn new(
        axial_stiffness: Option<&Bound<'_, PyAny>>,
        linear_mass: Option<&Bound<'_, PyAny>>,
        diameter: Option<&Bound<'_, PyAny>>,
        damping: Option<&Bound<'_, PyAny>>,
        layer: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        let (eta, scalar_damping) = checked_values("damping", damping, 0.0, non_negative, "finite and ≥ 0 (N·s)")?;
        let (ea, scalar_ea) = checked_values(
            "axial_stiffness",
            axial_stiffness,
            f64::INFINITY,
            |v| v > 0.0,
            "> 0 (newtons; inf for an inextensible cable)",
        )?;
        let (d, scalar_diameter) = checked_values("diameter", diameter, 0.0, non_negative, "finite and ≥ 0 (m)")?;
        let (rho, scalar_rho) = checked_values("linear_mass", linear_mass, 0.0, non_negative, "finite and ≥ 0 (kg/m)")?;
        let (z, scalar_layer) = checked_values("layer", layer, 0.0, f64::is_finite, "finite (m)")?;
        Ok(PyCables {
            axial_stiffness: ea,
            linear_mass: rho,
            diameter: d,
            damping: eta,
            layer: z,
            scalar_ea,
            scalar_rho,
            scalar_diameter,
            scalar_damping,
            scalar_layer,
        })
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        match other.cast::<PyCables>() {
            Ok(o) => {
                let o = o.get();
                self.axial_stiffness == o.axial_stiffness
                    && self.linear_mass == o.linear_mass
                    && self.scalar_ea == o.scalar_ea
                    && self.scalar_rho == o.scalar_rho
                    && self.diameter == o.diameter
                    && self.scalar_diameter == o.scalar_diameter
                    && self.damping == o.damping
                    && self.scalar_damping == o.scalar_damping
                    && self.layer == o.layer
                    && self.scalar_layer == o.scalar_layer
            }
            Err(_) => false,
        }
    }
    fn __repr__(&self) -> String {
        let show = |v: &[f64], scalar: bool| {
            if scalar {
                format!("{}", v[0])
            } else {
                format!("{v:?}")
            }
        };
        // Keyword arguments left at their default (a scalar 0) are not shown.
        let optional = |name: &str, v: &[f64], scalar: bool| {
            if scalar && v[0] == 0.0 {
                String::new()
            } else {
                format!(", {name}={}", show(v, scalar))
            }
        };
        let diameter = optional("diameter", &self.diameter, self.scalar_diameter);
        let damping = optional("damping", &self.damping, self.scalar_damping);
        let layer = optional("layer", &self.layer, self.scalar_layer);
        format!(
            "Cables(axial_stiffness={}, linear_mass={}{diameter}{damping}{layer})",
            show(&self.axial_stiffness, self.scalar_ea),
            show(&self.linear_mass, self.scalar_rho)
        )
    }
    fn __reduce__<'py>(slf: &Bound<'py, Self>, py: Python<'py>) -> PyResult<Reduced<'py>> {
        let s = slf.get();
        Ok((
            slf.get_type().into_any(),
            (
                s.axial_stiffness(py)?,
                s.linear_mass(py)?,
                s.diameter(py)?,
                s.damping(py)?,
                s.layer(py)?,
            ),
        ))
    }
}

/// The `cables=` argument of `Robot(...)`: None or a `Cables`.
pub(crate) fn robot_cables(obj: Option<&Bound<'_, PyAny>>, n: usize) -> PyResult<Option<Cables>> {
    match obj.filter(|o| !o.is_none()) {
        None => Ok(None),
        Some(o) => {
            let cables = o
                .cast::<PyCables>()
                .map_err(|_| InvalidInputError::new_err("cables: expected a cdpr.Cables or None"))?;
            Ok(Some(cables.get().resolve(n)?))
        }
    }
}

fn values(py: Python<'_>, v: &[f64], scalar: bool) -> PyResult<Py<PyAny>> {
    Ok(if scalar {
        v[0].into_pyobject(py)?.into_any().unbind()
    } else {
        PyArray1::from_slice(py, v).into_any().unbind()
    })
}

/// `Cables`' getters: each property a float (given as one, its `scalar` flag set) or an (n,)
/// array.
macro_rules! property_getters {
    ($($(#[$doc:meta])* $name:ident if $scalar:ident),* $(,)?) => {
        #[pymethods]
        impl PyCables {
            $($(#[$doc])*
            #[getter]
            fn $name(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
                values(py, &self.$name, self.$scalar)
            })*
        }
    };
}

property_getters! {
    /// Axial stiffness EA.
    axial_stiffness if scalar_ea,
    /// Linear mass ρ.
    linear_mass if scalar_rho,
    /// Cable diameter.
    diameter if scalar_diameter,
    /// Cable damping.
    damping if scalar_damping,
    /// A planar robot's out-of-plane layer of each cable.
    layer if scalar_layer,
}

/// Unstrained lengths that hold a pose, with the tensions they give.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct UnstrainedResult {
    pub lengths: Py<PyAny>,
    pub tensions: Py<PyAny>,
    pub forces: Py<PyAny>,
    pub feasible: bool,
    pub iterations: usize,
    pub residual: f64,
    pub fx: Py<PyAny>,
    pub fz: Py<PyAny>,
}

result_repr!(
    UnstrainedResult,
    "UnstrainedResult",
    [lengths, tensions, feasible, iterations, residual]
);

/// Equilibrium pose of given unstrained lengths.
#[pyclass(module = "cdpr", frozen, get_all)]
pub struct EquilibriumResult {
    pub pose: Py<PyAny>,
    pub tensions: Py<PyAny>,
    pub forces: Py<PyAny>,
    pub converged: bool,
    pub iterations: usize,
    pub residual: f64,
}

result_repr!(
    EquilibriumResult,
    "EquilibriumResult",
    [pose, converged, iterations, residual]
);

impl PyRobot {
    /// Runs `f` with the cached cable workspace (as `with_data`: a poisoned lock is recovered,
    /// a busy one gives a workspace of its own). The sagging warm start is reset first, so a
    /// call's result never depends on the previous call.
    pub(crate) fn with_cable_workspace<T>(&self, f: impl FnOnce(&Robot, &mut CableWorkspace) -> T) -> T {
        let robot = &*self.robot;
        crate::data::with_scratch(
            &self.cable_workspace,
            || CableWorkspace::new(robot),
            |ws| {
                ws.reset_warm_start();
                f(robot, ws)
            },
        )
    }
}

/// What a cable call at a pose with the cable tensions returns: a (dof, dof) matrix or a (dof,)
/// vector.
#[derive(Clone, Copy)]
enum Shape {
    Square,
    Vector,
}

impl Shape {
    fn len(self, dof: usize) -> usize {
        match self {
            Shape::Square => dof * dof,
            Shape::Vector => dof,
        }
    }

    fn array(self, py: Python<'_>, dof: usize, values: Vec<f64>) -> PyResult<Bound<'_, PyAny>> {
        match self {
            Shape::Square => Ok(matrix(py, dof, dof, values)?.into_any()),
            Shape::Vector => Ok(PyArray1::from_vec(py, values).into_any()),
        }
    }
}

impl PyRobot {
    /// The arguments of a cable call at a pose with one value per cable (`name`): the cable
    /// kind, the model, the pose (dof,) and the values (n,).
    fn cable_arguments<'py>(
        &self,
        cable: &str,
        model: &str,
        pose: &Bound<'py, PyAny>,
        name: &str,
        values: &Bound<'py, PyAny>,
    ) -> PyResult<(CableKind, CableModel, Floats<'py>, Floats<'py>)> {
        let kind = parse_cable(cable)?;
        let model = parse_model(model)?;
        let q = vector("pose", pose, self.robot.dof())?;
        let values = vector(name, values, self.robot.n_cables())?;
        Ok((kind, model, q, values))
    }
}

/// `#[pymethods]` of `PyRobot` that run a cable call at `pose` with `tensions`, all with the
/// same arguments: `name: call => Shape`.
macro_rules! at_tensions_methods {
    ($($(#[$doc:meta])* $name:ident: $call:path => $shape:ident;)*) => {
        #[pymethods]
        impl PyRobot {
            $($(#[$doc])*
            #[pyo3(signature = (pose, tensions, *, cable, model="point"))]
            fn $name<'py>(
                &self, py: Python<'py>, pose: &Bound<'py, PyAny>, tensions: &Bound<'py, PyAny>, cable: &str, model: &str,
            ) -> PyResult<Bound<'py, PyAny>> {
                let (kind, model, q, t) = self.cable_arguments(cable, model, pose, "tensions", tensions)?;
                let (dof, shape) = (self.robot.dof(), Shape::$shape);
                let out = self.with_cable_workspace(|robot, ws| {
                    let mut out = vec![0.0; shape.len(dof)];
                    $call(robot, slice(&q), slice(&t), kind, model, ws, &mut out).map_err(to_py_err)?;
                    Ok::<_, PyErr>(out)
                })?;
                shape.array(py, dof, out)
            })*
        }
    };
}

at_tensions_methods! {
    /// The cables' stiffness matrix.
    stiffness_matrix: Robot::stiffness_matrix_mut => Square;
    /// The platform's natural frequencies on its cables.
    natural_frequencies: Robot::natural_frequencies_mut => Vector;
}

#[pymethods]
impl PyRobot {
    /// The cable properties, or None for rigid, massless cables.
    #[getter]
    fn cables(&self) -> Option<PyCables> {
        self.robot.cables().map(PyCables::from_core)
    }

    /// Unstrained lengths that hold a pose in static equilibrium.
    #[pyo3(signature = (pose, *, cable, model="point", method="exact", wrench=None))]
    fn unstrained_lengths(
        &self,
        py: Python<'_>,
        pose: &Bound<'_, PyAny>,
        cable: &str,
        model: &str,
        method: &str,
        wrench: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<UnstrainedResult> {
        let kind = parse_cable(cable)?;
        let model = parse_model(model)?;
        let method = parse_method(method)?;
        let robot = &*self.robot;
        let q = vector("pose", pose, robot.dof())?;
        let external = optional_vector("wrench", wrench, robot.dof())?;
        self.with_cable_workspace(|robot, ws| {
            let report = robot
                .unstrained_lengths_mut(slice(&q), kind, model, method, external.as_ref().map(slice), ws)
                .map_err(to_py_err)?;
            let width = robot.motion().position_dim();
            let sag = |v: &[f64]| -> Py<PyAny> {
                if kind == CableKind::Sagging {
                    PyArray1::from_slice(py, v).into_any().unbind()
                } else {
                    py.None()
                }
            };
            Ok(UnstrainedResult {
                lengths: PyArray1::from_slice(py, &ws.unstrained).into_any().unbind(),
                tensions: PyArray1::from_slice(py, &ws.tensions).into_any().unbind(),
                forces: points_array(py, &ws.forces, width).into_any().unbind(),
                feasible: report.feasible,
                iterations: report.iterations,
                residual: report.residual,
                fx: sag(&ws.fx),
                fz: sag(&ws.fz),
            })
        })
    }

    /// The pose where cables of given unstrained lengths hold the platform.
    #[pyo3(signature = (unstrained_lengths, *, cable, model="point", guess=None, wrench=None, tol=None, max_iterations=None))]
    #[allow(clippy::too_many_arguments)]
    fn equilibrium(
        &self,
        py: Python<'_>,
        unstrained_lengths: &Bound<'_, PyAny>,
        cable: &str,
        model: &str,
        guess: Option<&Bound<'_, PyAny>>,
        wrench: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::optional_float::tol)] tol: Option<f64>,
        #[pyo3(from_py_with = super::args::optional_int::max_iterations)] max_iterations: Option<i64>,
    ) -> PyResult<EquilibriumResult> {
        let kind = parse_cable(cable)?;
        let model = parse_model(model)?;
        let robot = &*self.robot;
        let (n, dof) = (robot.n_cables(), robot.dof());
        let l0 = vector("unstrained_lengths", unstrained_lengths, n)?;
        let guess = optional_vector("guess", guess, dof)?;
        let external = optional_vector("wrench", wrench, dof)?;
        let mut options = EquilibriumOptions::default();
        if let Some(t) = tol {
            if !(t.is_finite() && t > 0.0) {
                return Err(InvalidInputError::new_err(format!(
                    "tol: must be finite and > 0, got {t}"
                )));
            }
            options.tolerance = t;
        }
        if let Some(m) = max_iterations {
            if m < 1 {
                return Err(InvalidInputError::new_err(format!(
                    "max_iterations: must be ≥ 1, got {m}"
                )));
            }
            options.max_iterations = m as usize;
        }
        self.with_cable_workspace(|robot, ws| {
            let mut q = [0.0; 6];
            let report = robot
                .equilibrium_mut(
                    slice(&l0),
                    kind,
                    model,
                    guess.as_ref().map(slice),
                    external.as_ref().map(slice),
                    &options,
                    ws,
                    &mut q[..dof],
                )
                .map_err(to_py_err)?;
            Ok(EquilibriumResult {
                pose: PyArray1::from_slice(py, &q[..dof]).into_any().unbind(),
                tensions: PyArray1::from_slice(py, &ws.tensions).into_any().unbind(),
                forces: points_array(py, &ws.forces, robot.motion().position_dim())
                    .into_any()
                    .unbind(),
                converged: report.converged,
                iterations: report.iterations,
                residual: report.residual,
            })
        })
    }

    /// The cables' wrench on the platform for given unstrained lengths.
    #[pyo3(signature = (pose, unstrained_lengths, *, cable, model="point"))]
    fn cable_wrench<'py>(
        &self,
        py: Python<'py>,
        pose: &Bound<'py, PyAny>,
        unstrained_lengths: &Bound<'py, PyAny>,
        cable: &str,
        model: &str,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (kind, model, q, l0) =
            self.cable_arguments(cable, model, pose, "unstrained_lengths", unstrained_lengths)?;
        self.with_cable_workspace(|robot, ws| {
            let ok = robot
                .cable_state_mut(slice(&q), slice(&l0), kind, model, ws)
                .map_err(to_py_err)?;
            if !ok {
                return Err(super::ConvergenceError::new_err(
                    "cable_wrench: a sagging cable's catenary did not converge",
                ));
            }
            let mut out = vec![0.0; robot.dof()];
            robot.cable_wrench_of(ws, &mut out).map_err(to_py_err)?;
            Ok(PyArray1::from_vec(py, out))
        })
    }

    /// The platform's mass matrix in the motion's coordinates.
    fn mass_matrix<'py>(&self, py: Python<'py>, pose: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let robot = &*self.robot;
        let dof = robot.dof();
        let q = vector("pose", pose, dof)?;
        let p = crate::Pose::from_coordinates(robot.motion(), slice(&q)).map_err(to_py_err)?;
        let m = robot.mass_matrix6(&p);
        let idx = robot.motion().coordinates();
        let flat = idx.iter().flat_map(|&r| idx.iter().map(move |&c| m[(r, c)])).collect();
        Ok(matrix(py, dof, dof, flat)?.into_any())
    }
}

#[pymethods]
impl PyRobot {
    /// Tracking-error study with elastic or sagging cables (backs `cdpr.cables.tracking_error`).
    #[pyo3(signature = (trajectory, home, controller_model, cable, tension_aware))]
    fn _track_cables<'py>(
        &self,
        py: Python<'py>,
        trajectory: &Bound<'py, super::study_results::Trajectory>,
        home: &Bound<'py, PyAny>,
        controller_model: &str,
        cable: &str,
        tension_aware: bool,
    ) -> PyResult<(super::study_results::TrackingResult, Bound<'py, PyArray1<bool>>)> {
        let trajectory = trajectory.get();
        let input = super::study::TrackingInput::parse(py, &self.robot, trajectory, home, controller_model)?;
        let kind = parse_cable(cable)?;
        let (controller, path, dof) = (input.controller, input.path, self.robot.dof());
        let (home, flat) = (slice(&input.home), slice(&input.desired));
        let samples = flat.len() / dof;
        let tracking = py
            .detach(|| {
                self.with_cable_workspace(|robot, ws| {
                    let mut out = crate::study::Tracking::try_with_capacity(samples, dof)?;
                    robot
                        .track_cables_mut(
                            flat,
                            home,
                            controller,
                            kind,
                            tension_aware,
                            path.as_ref(),
                            &EquilibriumOptions::default(),
                            ws,
                            &mut out,
                        )
                        .map(|_| out)
                })
            })
            .map_err(to_py_err)?;
        trajectory.tracking_result(py, tracking)
    }
}

/// The `cable=` option of `Robot.control_loop`: the loop with elastic or sagging cables (their
/// equilibrium with its default options); "rigid" leaves it unchanged.
pub(crate) fn loop_with_cables(
    core: crate::control::ControlLoop,
    cable: &str,
    home: &[f64],
) -> PyResult<crate::control::ControlLoop> {
    match parse_cable(cable)? {
        CableKind::Rigid => Ok(core),
        kind => core
            .with_cables(kind, home, EquilibriumOptions::default())
            .map_err(to_py_err),
    }
}
