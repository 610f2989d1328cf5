//! The geometry parameters of each cable: their slots, names and values.

use nalgebra::Vector3;

use super::geometry::CableParameters;
use crate::error::{CdprError, Result};
use crate::model::{FramePulleys, PlatformPulleys, Robot};

/// One parameter of a cable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Slot {
    /// Frame anchor coordinate (0 = x, 1 = y, 2 = z).
    Frame(usize),
    /// Platform anchor coordinate (0 = x, 1 = y, 2 = z).
    Platform(usize),
    Offset,
    Gain,
    /// Frame pulley radius.
    Radius,
}

impl Slot {
    /// Slots per cable; [`Slot::index`] runs over 0..COUNT.
    pub const COUNT: usize = 9;

    /// Position in a cable's slot array: frame x, y, z, platform x, y, z, offset, gain, radius.
    pub const fn index(self) -> usize {
        match self {
            Slot::Frame(axis) => axis,
            Slot::Platform(axis) => 3 + axis,
            Slot::Offset => 6,
            Slot::Gain => 7,
            Slot::Radius => 8,
        }
    }

    /// The slot at `index` (< [`Slot::COUNT`]).
    pub const fn from_index(index: usize) -> Slot {
        match index {
            0..=2 => Slot::Frame(index),
            3..=5 => Slot::Platform(index - 3),
            6 => Slot::Offset,
            7 => Slot::Gain,
            _ => Slot::Radius,
        }
    }

    /// Every slot in index order.
    pub fn all() -> impl Iterator<Item = Slot> {
        (0..Slot::COUNT).map(Slot::from_index)
    }
}

/// Parameter values of every cable (free or not).
#[derive(Clone, Debug)]
pub(super) struct Values {
    pub(super) frame: Vec<Vector3<f64>>,
    pub(super) platform: Vec<Vector3<f64>>,
    pub(super) offsets: Vec<f64>,
    pub(super) gains: Vec<f64>,
    pub(super) radii: Vec<f64>,
}

impl Values {
    pub(super) fn get(&self, cable: usize, slot: Slot) -> f64 {
        match slot {
            Slot::Frame(axis) => self.frame[cable][axis],
            Slot::Platform(axis) => self.platform[cable][axis],
            Slot::Offset => self.offsets[cable],
            Slot::Gain => self.gains[cable],
            Slot::Radius => self.radii[cable],
        }
    }
    pub(super) fn set(&mut self, cable: usize, slot: Slot, value: f64) {
        match slot {
            Slot::Frame(axis) => self.frame[cable][axis] = value,
            Slot::Platform(axis) => self.platform[cable][axis] = value,
            Slot::Offset => self.offsets[cable] = value,
            Slot::Gain => self.gains[cable] = value,
            Slot::Radius => self.radii[cable] = value,
        }
    }
    pub(super) fn cable(&self, i: usize) -> CableParameters {
        CableParameters {
            frame: self.frame[i],
            platform: self.platform[i],
            radius: self.radii[i],
        }
    }
    pub(super) fn copy_from(&mut self, other: &Values) {
        self.frame.copy_from_slice(&other.frame);
        self.platform.copy_from_slice(&other.platform);
        self.offsets.copy_from_slice(&other.offsets);
        self.gains.copy_from_slice(&other.gains);
        self.radii.copy_from_slice(&other.radii);
    }
}

/// The name of parameter `slot` of cable `i` (`frame_anchors[3].y`, `offsets[2]`, …).
pub fn parameter_name(cable: usize, slot: Slot) -> String {
    const AXES: [&str; 3] = ["x", "y", "z"];
    match slot {
        Slot::Frame(axis) => format!("frame_anchors[{cable}].{}", AXES[axis]),
        Slot::Platform(axis) => format!("platform_anchors[{cable}].{}", AXES[axis]),
        Slot::Offset => format!("offsets[{cable}]"),
        Slot::Gain => format!("gains[{cable}]"),
        Slot::Radius => format!("pulley_radii[{cable}]"),
    }
}

/// Parses `frame_anchors[3].y`, `platform_anchors[0].z`, `offsets[2]`, `gains[1]`,
/// `pulley_radii[4]` into (cable, slot).
pub fn parse_parameter(name: &str, n: usize, position_dim: usize) -> Result<(usize, Slot)> {
    parse_parameter_of("fixed", name, n, position_dim)
}

/// [`parse_parameter`] for the option `argument` (named in the error).
pub fn parse_parameter_of(argument: &'static str, name: &str, n: usize, position_dim: usize) -> Result<(usize, Slot)> {
    let bad = || {
        CdprError::invalid(
            argument,
            format!(
                "'{name}' is not a parameter name: expected e.g. 'frame_anchors[0].x', \
                 'platform_anchors[1].y', 'offsets[2]', 'gains[0]' or 'pulley_radii[3]'"
            ),
        )
    };
    let open = name.find('[').ok_or_else(bad)?;
    let close = name.find(']').ok_or_else(bad)?;
    if close < open {
        return Err(bad());
    }
    let group = &name[..open];
    let cable: usize = name[open + 1..close].trim().parse().map_err(|_| bad())?;
    let rest = &name[close + 1..];
    if cable >= n {
        return Err(CdprError::invalid(
            argument,
            format!("'{name}': the robot has cables 0 to {}", n - 1),
        ));
    }
    let axis = |rest: &str| -> Result<usize> {
        let axis = match rest {
            ".x" => 0,
            ".y" => 1,
            ".z" => 2,
            _ => return Err(bad()),
        };
        if axis >= position_dim {
            return Err(CdprError::invalid(
                argument,
                format!("'{name}': a planar robot's anchors have x and y only"),
            ));
        }
        Ok(axis)
    };
    let slot = match group {
        "frame_anchors" => Slot::Frame(axis(rest)?),
        "platform_anchors" => Slot::Platform(axis(rest)?),
        "offsets" if rest.is_empty() => Slot::Offset,
        "gains" if rest.is_empty() => Slot::Gain,
        "pulley_radii" if rest.is_empty() => Slot::Radius,
        _ => return Err(bad()),
    };
    Ok((cable, slot))
}

/// The robot's description with the anchors and frame pulley radii of `values`.
pub(super) fn build_robot(robot: &Robot, values: &Values) -> Result<Robot> {
    let mut spec = robot.spec().clone();
    spec.frame_anchors.clone_from(&values.frame);
    spec.platform_anchors.clone_from(&values.platform);
    match &mut spec.frame_pulleys {
        Some(FramePulleys::Fixed { radius, .. }) | Some(FramePulleys::Swivel { radius, .. }) => {
            radius.clone_from(&values.radii);
        }
        None => {}
    }
    Robot::new(spec)
}

/// The robot of `values` with every length divided by `size` (anchors, pulley radii, the
/// home's position, the centre of mass; no platform body or cable properties): its forward
/// kinematics is the real robot's in units of its size, free of tolerances in metres.
pub(super) fn scaled_robot(robot: &Robot, values: &Values, size: f64) -> Result<Robot> {
    let mut spec = robot.spec().clone();
    spec.frame_anchors = values.frame.iter().map(|a| a / size).collect();
    spec.platform_anchors = values.platform.iter().map(|b| b / size).collect();
    match &mut spec.frame_pulleys {
        Some(FramePulleys::Fixed { radius, .. }) | Some(FramePulleys::Swivel { radius, .. }) => {
            *radius = values.radii.iter().map(|r| r / size).collect();
        }
        None => {}
    }
    match &mut spec.platform_pulleys {
        Some(PlatformPulleys::Fixed { radius, .. }) | Some(PlatformPulleys::Swivel { radius, .. }) => {
            radius.iter_mut().for_each(|r| *r /= size);
        }
        None => {}
    }
    let coordinates = spec.motion.coordinates();
    if let Some(home) = &mut spec.home {
        for (value, &c) in home.iter_mut().zip(coordinates) {
            if c < 3 {
                *value /= size;
            }
        }
    }
    spec.centre_of_mass /= size;
    spec.platform_body = None;
    spec.cables = None;
    Robot::new(spec)
}
