//! Unstrained lengths (IK with cable mechanics): the L0 that hold a pose in equilibrium.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use super::catenary::solve_catenary_ik;
use super::{CableKind, CableWorkspace, UnstrainedReport, FIXED_POINT_ITERATIONS, FIXED_POINT_TOL};
use crate::error::{check_vector, CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::Pose;
use crate::tensions::{distribute, Method, TensionWorkspace};
use nalgebra::DMatrix;

impl Robot {
    /// The unstrained lengths L0 that hold pose `q` in static equilibrium (with the external
    /// wrench `external`, motion rows): tensions by `method` on the structure matrix of the
    /// directions in which the cables pull (chords; sagging: the tangents at the platform,
    /// found by a fixed point), then L0 per cable. Results in `ws.unstrained`, `ws.tensions`
    /// and `ws.forces`.
    pub fn unstrained_lengths_mut(
        &self,
        q: &[f64],
        kind: CableKind,
        model: CableModel,
        method: Method,
        external: Option<&[f64]>,
        ws: &mut CableWorkspace,
    ) -> Result<UnstrainedReport> {
        self.check_cable_kind(kind, model, false)?;
        let dof = self.dof();
        check_vector("pose", q, dof)?;
        let mut wrench = [0.0; 6];
        self.static_wrench(q, external, &mut wrench[..dof])?;
        self.unstrained_lengths_for_wrench_mut(q, &wrench[..dof], kind, model, method, ws)
    }

    /// [`Robot::unstrained_lengths_mut`] for a given wrench `wrench` (dof, motion rows) that the
    /// cables exert on the platform at pose `q`, e.g. the required wrench of a moving platform
    /// (`required_wrench_mut`): A·t = `wrench` instead of the static −F_g − F_ext.
    pub fn unstrained_lengths_for_wrench_mut(
        &self,
        q: &[f64],
        wrench: &[f64],
        kind: CableKind,
        model: CableModel,
        method: Method,
        ws: &mut CableWorkspace,
    ) -> Result<UnstrainedReport> {
        self.check_cable_kind(kind, model, false)?;
        let pose = Pose::from_coordinates(self.motion(), q)?;
        check_vector("wrench", wrench, self.dof())?;
        let n = self.n_cables();
        let model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        self.inverse_kinematics_pose(&pose, model, &mut ws.data)?;
        self.fill_structure_matrix(&mut ws.data)?;
        for i in 0..n {
            ws.arms[i] = ws.data.platform_exits[i] - pose.position;
        }
        let tensions_for = |a: &DMatrix<f64>, tension_ws: &mut TensionWorkspace, t: &mut [f64]| {
            distribute(
                a,
                wrench,
                self.tension_min(),
                self.tension_max(),
                method,
                None,
                tension_ws,
                t,
            )
        };
        let mut report = tensions_for(&ws.data.structure, &mut ws.tension_ws, &mut ws.tensions[..])?;
        if kind != CableKind::Sagging {
            for i in 0..n {
                let t = ws.tensions[i];
                ws.forces[i] = ws.data.directions[i] * t;
                ws.unstrained[i] = match kind {
                    CableKind::Elastic => ws.data.lengths[i] / (1.0 + t / self.axial_stiffness(i)),
                    _ => ws.data.lengths[i],
                };
            }
            return Ok(UnstrainedReport {
                feasible: report.feasible,
                iterations: report.iterations,
                residual: report.residual,
            });
        }
        // Sagging: directions → tensions → catenaries → directions, to a fixed point.
        for i in 0..n {
            ws.forces[i] = ws.data.directions[i];
            ws.warm[i] = false;
        }
        let mut iterations = 0;
        let mut catenaries_ok = true;
        let mut fixed = false;
        while iterations < FIXED_POINT_ITERATIONS {
            iterations += 1;
            let mut change = 0.0f64;
            catenaries_ok = true;
            for i in 0..n {
                let t = ws.tensions[i];
                if !(t > 0.0) {
                    return Err(CdprError::entry(
                        "tensions",
                        i,
                        "cable='sagging' needs a positive tension at the platform end (raise tension_limits[0])",
                    ));
                }
                let e = ws.data.platform_exits[i];
                let (h, up, x, z) = self.cable_plane(&e, &self.frame_anchors()[i], i)?;
                let (c, w) = (self.compliance(i), self.weight_per_length(i));
                let start = ws.warm[i].then_some((ws.beta[i], ws.unstrained[i]));
                let (fx, fz, l0, beta, ok) = solve_catenary_ik(t, x, z, c, w, start);
                catenaries_ok &= ok;
                ws.warm[i] = ok;
                ws.beta[i] = beta;
                ws.fx[i] = fx;
                ws.fz[i] = fz;
                ws.unstrained[i] = l0;
                let u = (h * fx + up * (fz - w * l0)) / t;
                change = change.max((u - ws.forces[i]).norm());
                ws.forces[i] = u;
            }
            if change <= FIXED_POINT_TOL && iterations > 1 {
                fixed = true;
                break;
            }
            for i in 0..n {
                let u = ws.forces[i];
                let m = ws.arms[i].cross(&u);
                let column = [u.x, u.y, u.z, m.x, m.y, m.z];
                for (row, &index) in self.motion().coordinates().iter().enumerate() {
                    ws.structure[(row, i)] = column[index];
                }
            }
            report = tensions_for(&ws.structure, &mut ws.tension_ws, &mut ws.tensions[..])?;
        }
        for i in 0..n {
            ws.forces[i] *= ws.tensions[i];
        }
        for i in 0..n {
            ws.warm[i] = false; // beta/L0 are not an (fx, fz) warm start for the FK
        }
        let w6 = self.cable_wrench6(ws);
        let residual = self
            .motion()
            .coordinates()
            .iter()
            .zip(wrench.iter())
            .map(|(&k, &w)| (w6[k] - w).powi(2))
            .sum::<f64>()
            .sqrt();
        let scale = 1.0 + self.mass() * self.gravity().abs() + ws.tensions.iter().sum::<f64>();
        Ok(UnstrainedReport {
            feasible: report.feasible && catenaries_ok && fixed && residual <= 1e-10 * scale,
            iterations,
            residual,
        })
    }
}
