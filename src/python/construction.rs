//! `cdpr.Robot(...)` and `cdpr._core._preset`: a robot from keyword arguments (they become a
//! robot file's content) or from a preset of the core.

use pyo3::prelude::*;

use super::args::{floats, optional_vector, points, shape_text, slice};
use super::names::{parse_design, parse_motion};
use super::pulleys::{self};
use super::robot::PyRobot;
use super::{to_py_err, InvalidInputError};
use crate::description::{Inertia, Limit, PerCable, RobotFile, TensionLimits, FORMAT};
use crate::{Motion, Robot};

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

#[pymethods]
impl PyRobot {
    /// Builds a robot from keywords (defaults must agree with `RobotSpec`, checked in tests).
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
        #[pyo3(from_py_with = super::args::float_arg::mass)] mass: f64,
        inertia: Option<&Bound<'_, PyAny>>,
        centre_of_mass: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::float_arg::gravity)] gravity: f64,
        tension_limits: Option<&Bound<'_, PyAny>>,
        #[pyo3(from_py_with = super::args::optional_float::winch_radius)] winch_radius: Option<f64>,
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
}

/// A preset robot of the core (backs `cdpr.presets`).
#[pyfunction]
#[pyo3(signature = (name, design="conventional", *, platform_radius=None, platform_sense=None, platform_axis=None, motion=None))]
pub(crate) fn _preset(
    name: &str,
    design: &str,
    #[pyo3(from_py_with = super::args::optional_finite::platform_radius)] platform_radius: Option<f64>,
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
