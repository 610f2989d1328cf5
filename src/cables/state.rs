//! The cables' state at a pose: tensions, forces and force gradients of elastic and sagging
//! cables, and their wrench.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use nalgebra::{Matrix2, Matrix3, Matrix6, Vector3, Vector6};

use super::catenary::{catenary, solve_catenary};
use super::{CableKind, CableWorkspace, TAUT_RTOL};
use crate::error::{check_length, check_vector, CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::Pose;

impl Robot {
    /// The robot's cable properties (None: rigid and massless).
    pub fn cables(&self) -> Option<&crate::cable_properties::Cables> {
        self.spec().cables.as_ref()
    }
    /// EA of cable i (inf for rigid cables).
    pub fn axial_stiffness(&self, i: usize) -> f64 {
        self.cables().map_or(f64::INFINITY, |c| c.axial_stiffness[i])
    }
    /// ρ of cable i (0 for rigid cables).
    pub fn linear_mass(&self, i: usize) -> f64 {
        self.cables().map_or(0.0, |c| c.linear_mass[i])
    }
    pub(super) fn weight_per_length(&self, i: usize) -> f64 {
        self.linear_mass(i) * self.gravity()
    }
    pub(super) fn compliance(&self, i: usize) -> f64 {
        1.0 / self.axial_stiffness(i)
    }

    /// Checks that `kind` and `model` go together and that the cables have what `kind` needs;
    /// `equilibrium`: for the FK, which needs cables that stretch or sag.
    pub(super) fn check_cable_kind(&self, kind: CableKind, model: CableModel, equilibrium: bool) -> Result<()> {
        match kind {
            CableKind::Rigid if equilibrium => Err(CdprError::invalid(
                "cable",
                "rigid cables have no equilibrium of their own: use forward_kinematics",
            )),
            CableKind::Rigid => Ok(()),
            CableKind::Elastic => {
                if let Some(i) = (0..self.n_cables()).find(|&i| !self.axial_stiffness(i).is_finite()) {
                    return Err(CdprError::entry(
                        "cables.axial_stiffness",
                        i,
                        "cable='elastic' needs a finite axial stiffness (give the robot cables=Cables(axial_stiffness=EA, ...))",
                    ));
                }
                Ok(())
            }
            CableKind::Sagging => {
                if model == CableModel::Pulley && self.has_pulleys() {
                    return Err(CdprError::invalid(
                        "model",
                        "cable='sagging' is for the point model only (model='point')",
                    ));
                }
                let w_up = self.gravity();
                if !(w_up > 0.0) {
                    return Err(CdprError::invalid("gravity", "cable='sagging' needs gravity > 0"));
                }
                if let Some(i) =
                    (0..self.n_cables()).find(|&i| !self.axial_stiffness(i).is_finite() && !(self.linear_mass(i) > 0.0))
                {
                    return Err(CdprError::entry(
                        "cables",
                        i,
                        "cable='sagging' needs a finite axial_stiffness or a linear_mass > 0",
                    ));
                }
                Ok(())
            }
        }
    }

    /// Horizontal unit vector from platform point e towards frame anchor a, the horizontal
    /// distance X and the rise Z. Planar robots: the plane itself is the cable's plane.
    pub(super) fn cable_plane(
        &self,
        e: &Vector3<f64>,
        a: &Vector3<f64>,
        i: usize,
    ) -> Result<(Vector3<f64>, Vector3<f64>, f64, f64)> {
        let mut up = Vector3::zeros();
        up[self.motion().vertical_axis()] = 1.0;
        let d = a - e;
        let z = d.dot(&up);
        let horizontal = d - up * z;
        let x = horizontal.norm();
        if !(x > 1e-12 * (1.0 + z.abs())) {
            return Err(CdprError::entry(
                "pose",
                i,
                "cable='sagging': the cable is vertical, so its plane is undefined",
            ));
        }
        Ok((horizontal / x, up, x, z))
    }

    /// The cables' state at pose `q` with unstrained lengths `l0`: tensions, forces on the
    /// platform, and the per-cable force gradients ∂f/∂e, into `ws`. Sagging cables start from
    /// the workspace's previous (fx, fz). Returns whether every catenary converged.
    pub fn cable_state_mut(
        &self,
        q: &[f64],
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
    ) -> Result<bool> {
        check_vector("unstrained_lengths", l0, self.n_cables())?;
        if let Some(i) = l0.iter().position(|l| !(*l > 0.0)) {
            return Err(CdprError::entry(
                "unstrained_lengths",
                i,
                format!("must be > 0, got {}", l0[i]),
            ));
        }
        self.check_cable_kind(kind, model, true)?;
        let pose = Pose::from_coordinates(self.motion(), q)?;
        self.state_at(&pose, l0, kind, model, ws)
    }

    pub(super) fn state_at(
        &self,
        pose: &Pose,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
    ) -> Result<bool> {
        let model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        self.inverse_kinematics_pose(pose, model, &mut ws.data)?;
        ws.swivel_used = kind == CableKind::Elastic && model == CableModel::Pulley;
        let mut all = true;
        ws.taut = 0;
        for i in 0..self.n_cables() {
            let exit = ws.data.platform_exits[i];
            ws.arms[i] = exit - pose.position;
            match kind {
                CableKind::Rigid => unreachable!("checked"),
                CableKind::Elastic => {
                    let (l, u, free) = (ws.data.lengths[i], ws.data.directions[i], ws.data.free_lengths[i]);
                    let ea = self.axial_stiffness(i);
                    let t = if l > l0[i] { ea * (l - l0[i]) / l0[i] } else { 0.0 };
                    ws.tensions[i] = t;
                    ws.forces[i] = u * t;
                    let uu = u * u.transpose();
                    let taut = l >= l0[i] * (1.0 - TAUT_RTOL);
                    ws.taut += usize::from(taut);
                    ws.gradients[i] = if taut {
                        -uu * (ea / l0[i]) - (Matrix3::identity() - uu) * (t / free)
                    } else {
                        Matrix3::zeros()
                    };
                    if ws.swivel_used {
                        ws.swivel[i] = if taut {
                            self.swivel_stiffness(pose, &ws.data, i, t)
                        } else {
                            Matrix6::zeros()
                        };
                    }
                }
                CableKind::Sagging => {
                    let a = self.frame_anchors()[i];
                    let (h, up, x, z) = self.cable_plane(&exit, &a, i)?;
                    let (c, w) = (self.compliance(i), self.weight_per_length(i));
                    let start = ws.warm[i].then_some((ws.fx[i], ws.fz[i]));
                    let (fx, fz, ok) = solve_catenary(l0[i], x, z, c, w, start);
                    all &= ok;
                    ws.warm[i] = ok && fx > 0.0;
                    ws.fx[i] = fx;
                    ws.fz[i] = fz;
                    let f = h * fx + up * (fz - w * l0[i]);
                    ws.forces[i] = f;
                    ws.tensions[i] = f.norm();
                    ws.gradients[i] = if fx > 0.0 {
                        let (_, _, flex) = catenary(fx, fz, l0[i], c, w);
                        let k = flex.try_inverse().unwrap_or_else(Matrix2::zeros);
                        let basis = nalgebra::Matrix3x2::from_columns(&[h, up]);
                        let p = Matrix3::identity() - up * up.transpose() - h * h.transpose();
                        -basis * k * basis.transpose() - p * (fx / x)
                    } else {
                        Matrix3::zeros()
                    };
                    ws.taut += usize::from(ws.gradients[i] != Matrix3::zeros());
                }
            }
        }
        Ok(all)
    }

    /// w = −F_g − F_ext (motion rows) at `pose`, F_g = [m·g; (R·c) × m·g]: what
    /// [`Robot::static_wrench`] gives, from the pose's rotation (no trigonometry).
    pub(super) fn static_wrench_at(&self, pose: &Pose, external: Option<&[f64]>, out: &mut [f64; 6]) {
        let force = -self.gravity_vector() * self.mass();
        let torque = (pose.rotation * self.centre_of_mass()).cross(&force);
        for (row, &k) in self.motion().coordinates().iter().enumerate() {
            let w = if k < 3 { force[k] } else { torque[k - 3] };
            out[row] = w - external.map_or(0.0, |e| e[row]);
        }
    }

    /// Σ [f_i; r_i × f_i] of the state in `ws` (all six rows).
    pub(super) fn cable_wrench6(&self, ws: &CableWorkspace) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for i in 0..self.n_cables() {
            let (f, r) = (ws.forces[i], ws.arms[i]);
            let m = r.cross(&f);
            w += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        }
        w
    }

    /// The cable wrench Σ [f_i; r_i × f_i] (motion rows, into `out`) of the state in `ws`.
    pub fn cable_wrench_of(&self, ws: &CableWorkspace, out: &mut [f64]) -> Result<()> {
        check_length("out", out, self.dof())?;
        let w6 = self.cable_wrench6(ws);
        for (slot, &k) in out.iter_mut().zip(self.motion().coordinates()) {
            *slot = w6[k];
        }
        Ok(())
    }
}
