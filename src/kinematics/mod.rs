//! Inverse kinematics (point and pulley models) and the structure matrix.

pub mod forward;
pub mod pulley;

use nalgebra::Vector3;

use crate::data::Data;
use crate::error::{CdprError, Result};
use crate::model::{FramePulleys, PlatformPulleys, Robot};
use crate::names::named_enum;
use crate::pose::Pose;
use pulley::{FramePulley, PlatformPulley};

named_enum! {
    /// Which cable geometry to evaluate.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum CableModel {
        /// Straight cables from the frame anchors to the platform anchors (seed §2.1).
        Point => "point",
        /// The robot's real geometry over its frame (and platform) pulleys.
        Pulley => "pulley",
    }
}

/// Cables shorter than this are treated as passing through their anchor.
const MIN_CABLE_LENGTH: f64 = 1e-12;

impl Robot {
    /// Inverse kinematics of pose vector `q` into `data`.
    pub fn inverse_kinematics_mut(&self, q: &[f64], model: CableModel, data: &mut Data) -> Result<()> {
        let pose = Pose::from_coordinates(self.motion(), q)?;
        self.inverse_kinematics_pose(&pose, model, data)
    }

    /// Inverse kinematics of an already expanded pose.
    ///
    /// Errors, never panics: a `data` made for another robot ([`CdprError::WrongLength`]), a pose
    /// with NaN or inf, an undefined cable geometry, or a pose so far away that the lengths
    /// overflow ([`CdprError::NonFiniteGeometry`]).
    pub fn inverse_kinematics_pose(&self, pose: &Pose, model: CableModel, data: &mut Data) -> Result<()> {
        data.check(self)?;
        let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
        if !(finite(&pose.position) && finite(&pose.angles) && pose.rotation.iter().all(|x| x.is_finite())) {
            return Err(CdprError::NonFinite { argument: "pose" });
        }
        data.pose = *pose;
        match self.frame_pulleys() {
            Some(frame) if !self.is_point_geometry(model) => self.pulley_ik(pose, frame, data)?,
            // The point model checks its few outputs itself.
            _ => return self.point_ik(pose, data),
        }
        // A finite pose far enough away overflows the lengths (1e300 squared): not a geometry.
        for i in 0..self.n_cables() {
            let ok = data.lengths[i].is_finite()
                && data.free_lengths[i].is_finite()
                && finite(&data.directions[i])
                && finite(&data.platform_exits[i])
                && finite(&data.frame_exits[i])
                && data.frame_wrap[i].is_finite()
                && data.frame_swivel[i].is_finite()
                && data.platform_wrap[i].is_finite()
                && data.platform_swivel[i].is_finite();
            if !ok {
                return Err(CdprError::NonFiniteGeometry { cable: i });
            }
        }
        Ok(())
    }

    /// World position of platform anchor i.
    #[inline]
    pub(crate) fn platform_point(&self, pose: &Pose, i: usize) -> Vector3<f64> {
        pose.position + pose.rotation * self.platform_anchors()[i]
    }

    /// Platform pulley i at `pose` (axis and end angle turned into the world), if there is one.
    #[inline]
    pub(crate) fn platform_pulley(&self, pose: &Pose, i: usize) -> Option<PlatformPulley> {
        self.platform_pulleys().map(|p| match p {
            PlatformPulleys::Fixed {
                radius,
                sense,
                end_angle,
            } => PlatformPulley::Fixed {
                radius: radius[i],
                sense: sense[i],
                end_angle: end_angle[i] + pose.angles.z,
            },
            PlatformPulleys::Swivel { radius, axis } => PlatformPulley::Swivel {
                radius: radius[i],
                axis: pose.rotation * axis[i],
            },
        })
    }

    /// Whether `model` is the point model's geometry on this robot (a robot without frame
    /// pulleys has `model="pulley"` equal to `model="point"`).
    #[inline]
    pub(crate) fn is_point_geometry(&self, model: CableModel) -> bool {
        model == CableModel::Point || self.frame_pulleys().is_none()
    }

    /// Cable i of the point model: its frame anchor, platform point and length, or the error
    /// of a cable through its anchor.
    #[inline]
    pub(crate) fn point_cable(&self, pose: &Pose, i: usize) -> Result<(Vector3<f64>, Vector3<f64>, f64)> {
        let a = self.frame_anchors()[i];
        let e = self.platform_point(pose, i);
        let length = (a - e).norm();
        if length.is_nan() || length < MIN_CABLE_LENGTH {
            return Err(CdprError::ZeroLengthCable { cable: i });
        }
        Ok((a, e, length))
    }

    /// The straight cables; a length, direction or platform point that overflowed (a finite
    /// pose far away) is [`CdprError::NonFiniteGeometry`], as in the pulley model.
    fn point_ik(&self, pose: &Pose, data: &mut Data) -> Result<()> {
        for i in 0..self.n_cables() {
            let (a, e, length) = self.point_cable(pose, i)?;
            let d = a - e;
            let direction = d / length;
            if !(length.is_finite() && direction.iter().chain(e.iter()).all(|x| x.is_finite())) {
                return Err(CdprError::NonFiniteGeometry { cable: i });
            }
            data.lengths[i] = length;
            data.free_lengths[i] = length;
            data.frame_wrap[i] = 0.0;
            data.frame_swivel[i] = 0.0;
            data.platform_wrap[i] = 0.0;
            data.platform_swivel[i] = 0.0;
            data.directions[i] = direction;
            data.frame_exits[i] = a;
            data.platform_exits[i] = e;
        }
        Ok(())
    }

    fn pulley_ik(&self, pose: &Pose, frame: &FramePulleys, data: &mut Data) -> Result<()> {
        for i in 0..self.n_cables() {
            let a = self.frame_anchors()[i];
            let frame_pulley = match frame {
                FramePulleys::Fixed { radius, sense } => FramePulley::Fixed {
                    centre: a,
                    radius: radius[i],
                    sense: sense[i],
                },
                FramePulleys::Swivel { radius, axis } => FramePulley::Swivel {
                    anchor: a,
                    radius: radius[i],
                    axis: axis[i],
                },
            };
            let platform_pulley = self.platform_pulley(pose, i);
            let e = self.platform_point(pose, i);
            let cable = pulley::solve_cable(&frame_pulley, &e, platform_pulley.as_ref())
                .map_err(|source| CdprError::Pulley { cable: i, source })?;
            data.lengths[i] = cable.total_length;
            data.free_lengths[i] = cable.free_length;
            data.frame_wrap[i] = cable.frame_wrap;
            data.frame_swivel[i] = cable.frame_swivel;
            data.platform_wrap[i] = cable.platform_wrap;
            data.platform_swivel[i] = cable.platform_swivel;
            data.directions[i] = cable.direction;
            data.frame_exits[i] = cable.frame_exit;
            data.platform_exits[i] = cable.platform_exit;
        }
        Ok(())
    }

    /// Column i of the full 6-row structure matrix, [u_i ; (x_i − p) × u_i], for the state in `data`.
    #[inline]
    pub(crate) fn wrench_column(&self, data: &Data, i: usize) -> [f64; 6] {
        let u = data.directions[i];
        let m = (data.platform_exits[i] - data.pose.position).cross(&u);
        [u.x, u.y, u.z, m.x, m.y, m.z]
    }

    /// Structure matrix (dof × n, the motion's wrench rows) at `q`, into `data.structure`.
    pub fn structure_matrix_mut(&self, q: &[f64], model: CableModel, data: &mut Data) -> Result<()> {
        self.inverse_kinematics_mut(q, model, data)?;
        self.fill_structure_matrix(data)
    }

    /// Fills `data.structure` from the inverse kinematics already in `data`.
    pub fn fill_structure_matrix(&self, data: &mut Data) -> Result<()> {
        data.check(self)?;
        let coordinates = self.motion().coordinates();
        let dof = coordinates.len();
        for i in 0..self.n_cables() {
            let column = self.wrench_column(data, i);
            // Column-major: column i of the dof × n matrix.
            let out = &mut data.structure.as_mut_slice()[i * dof..(i + 1) * dof];
            for (slot, &index) in out.iter_mut().zip(coordinates) {
                *slot = column[index];
            }
        }
        Ok(())
    }

    /// Actuator angles (eq. 1): α_i = −(l_i(q) − l_i(home)) / r_w. `out` has length n.
    pub fn actuator_angles_mut(
        &self,
        q: &[f64],
        home: &[f64],
        model: CableModel,
        data: &mut Data,
        out: &mut [f64],
    ) -> Result<()> {
        data.check(self)?;
        let winch_radius = self.winch_radius().ok_or(CdprError::NoWinchRadius)?;
        if out.len() != self.n_cables() {
            return Err(CdprError::WrongLength {
                argument: "out",
                expected: self.n_cables(),
                got: out.len(),
            });
        }
        self.inverse_kinematics_mut(home, model, data)?;
        out.copy_from_slice(&data.lengths);
        self.inverse_kinematics_mut(q, model, data)?;
        for (alpha, l) in out.iter_mut().zip(&data.lengths) {
            *alpha = -(l - *alpha) / winch_radius;
        }
        Ok(())
    }
}
