//! One cable's length at a pose for trial geometry, with its analytic derivatives: ∂l/∂q from
//! the structure matrix, ∂l/∂a_i, ∂l/∂b_i and ∂l/∂r_i (frame pulley radius).
//!
//! The lengths are the core's own (the point model, or [`pulley::solve_cable`]): only the
//! anchors and the frame pulley radius are replaced by trial values. No allocation.

use nalgebra::Vector3;

use crate::error::{CdprError, Result};
use crate::kinematics::pulley::{self, FramePulley};
use crate::kinematics::CableModel;
use crate::model::{FramePulleys, Robot};
use crate::pose::{angular_velocity_map, Pose};

/// Cables shorter than this are treated as passing through their anchor (as the core's IK).
const MIN_CABLE_LENGTH: f64 = 1e-12;

/// Length of one cable and its derivatives.
#[derive(Clone, Copy, Debug, Default)]
pub struct CableJacobian {
    pub length: f64,
    /// ∂l/∂a_i (world frame).
    pub d_frame: Vector3<f64>,
    /// ∂l/∂b_i (platform frame).
    pub d_platform: Vector3<f64>,
    /// ∂l/∂r_i of the frame pulley (0 without one).
    pub d_radius: f64,
    /// ∂l/∂q in the motion's coordinates (first dof entries).
    pub d_pose: [f64; 6],
}

/// Trial geometry of one cable.
#[derive(Clone, Copy, Debug)]
pub struct CableParameters {
    pub frame: Vector3<f64>,
    pub platform: Vector3<f64>,
    /// Frame pulley radius (ignored without pulleys or with the point model).
    pub radius: f64,
}

/// Whether `model` evaluates frame pulleys on `robot`.
pub fn uses_pulleys(robot: &Robot, model: CableModel) -> bool {
    model == CableModel::Pulley && robot.frame_pulleys().is_some()
}

/// Length and derivatives of cable `i` of `robot` at `pose`, with the anchors and the frame
/// pulley radius taken from `parameters` instead of the robot.
pub fn cable_jacobian(
    robot: &Robot,
    model: CableModel,
    i: usize,
    parameters: &CableParameters,
    pose: &Pose,
) -> Result<CableJacobian> {
    let e = pose.position + pose.rotation * parameters.platform;
    let (length, u, exit, d_radius) = if uses_pulleys(robot, model) {
        let frame = match robot.frame_pulleys() {
            Some(FramePulleys::Fixed { sense, .. }) => FramePulley::Fixed {
                centre: parameters.frame,
                radius: parameters.radius,
                sense: sense[i],
            },
            Some(FramePulleys::Swivel { axis, .. }) => FramePulley::Swivel {
                anchor: parameters.frame,
                radius: parameters.radius,
                axis: axis[i],
            },
            None => unreachable_point(),
        };
        let platform = robot.platform_pulley(pose, i);
        let cable = pulley::solve_cable(&frame, &e, platform.as_ref())
            .map_err(|source| CdprError::Pulley { cable: i, source })?;
        let u = cable.direction;
        // Envelope theorem: the tangent points are stationary, so ∂l/∂r is the wrap plus the
        // free segment's stretch as the pulley centre moves out along û (swivel pulleys only;
        // a fixed pulley's centre is the anchor).
        let d_radius = match &frame {
            FramePulley::Fixed { .. } => cable.frame_wrap,
            FramePulley::Swivel { axis, .. } => {
                let k = axis / axis.norm();
                let radial_of = |v: Vector3<f64>| {
                    let w = v - k * k.dot(&v);
                    let norm = w.norm();
                    (norm > 0.0).then(|| w / norm)
                };
                // The exit point is a + r(û + n) with n·û > −1 except at zero wrap.
                let from_exit = radial_of(cable.frame_exit - parameters.frame)
                    .filter(|_| (cable.frame_exit - parameters.frame).norm() > 1e-9 * parameters.radius);
                let radial = from_exit
                    .or_else(|| radial_of(e - parameters.frame))
                    .unwrap_or_else(Vector3::zeros);
                cable.frame_wrap + u.dot(&radial)
            }
        };
        (cable.total_length, u, cable.platform_exit, d_radius)
    } else {
        let d = parameters.frame - e;
        let length = d.norm();
        if length.is_nan() || length < MIN_CABLE_LENGTH {
            return Err(CdprError::ZeroLengthCable { cable: i });
        }
        (length, d / length, e, 0.0)
    };
    if !(length.is_finite() && u.iter().all(|c| c.is_finite())) {
        return Err(CdprError::NonFiniteGeometry { cable: i });
    }
    // l depends on the anchors only through e − a (and the platform's orientation):
    // ∂l/∂a = u, ∂l/∂e = −u, and e = p + R·b.
    let d_platform = -(pose.rotation.transpose() * u);
    // ∂l/∂(twist) = −[u ; (x − p) × u]: the structure matrix's column (virtual work).
    let moment = (exit - pose.position).cross(&u);
    let map = angular_velocity_map(&pose.angles);
    let mut d_pose = [0.0; 6];
    for (slot, &index) in d_pose.iter_mut().zip(robot.motion().coordinates()) {
        *slot = if index < 3 {
            -u[index]
        } else {
            -moment.dot(&map.column(index - 3))
        };
    }
    Ok(CableJacobian {
        length,
        d_frame: u,
        d_platform,
        d_radius,
        d_pose,
    })
}

#[inline]
fn unreachable_point() -> FramePulley {
    // `uses_pulleys` checked that the robot has frame pulleys.
    FramePulley::Fixed {
        centre: Vector3::zeros(),
        radius: 0.0,
        sense: crate::Sense::Cw,
    }
}

/// The robot's own parameters of cable `i` (anchors, frame pulley radius or 0).
pub fn nominal_parameters(robot: &Robot, i: usize) -> CableParameters {
    let radius = match robot.frame_pulleys() {
        Some(FramePulleys::Fixed { radius, .. }) | Some(FramePulleys::Swivel { radius, .. }) => radius[i],
        None => 0.0,
    };
    CableParameters {
        frame: robot.frame_anchors()[i],
        platform: robot.platform_anchors()[i],
        radius,
    }
}
