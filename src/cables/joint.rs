//! Sagging equilibrium solved jointly: one Newton on the pose and every cable's force (fx, fz)
//! at its frame end, instead of solving each catenary inside every pose evaluation (the nested
//! form of `equilibrium.rs`).
//!
//! Unknowns (q, f_i); residuals R = W(x, f) − w (the wrench balance) and S_i = c(f_i) − (X_i, Z_i)
//! (the catenary's span against the pose's). Linearising S_i gives δf_i = F_i⁻¹·(J_i·δx − S_i),
//! F_i the flexibility, J_i·δx = −[h, e_z]ᵀ·δe_i; substituted into R it leaves the nested form's
//! pose system with a corrected right-hand side:
//!
//!   K·T·δq = r − Σ B_i·F_i⁻¹·S_i,   B_i = [h; r_i × h | e_z; r_i × e_z],
//!
//! K the same stiffness (with the catenaries' F⁻¹), so one step costs one catenary evaluation
//! per cable where the nested form runs a catenary Newton per cable.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use nalgebra::{Matrix2, Matrix3, Matrix3x2, Vector2, Vector3, Vector6};

use super::catenary::{catenary, CLOSURE_TOL};
use super::equilibrium::{halving_search, newton_step, pose_step};
use super::{CableKind, CableWorkspace, EquilibriumOptions, EquilibriumReport};
use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::STACK_CABLES;
use crate::model::{Motion, Robot};
use crate::pose::{angular_velocity_map, wrap_pose_angles, Pose};

impl Robot {
    /// The joint state at `pose` with the frame-end forces `fx`, `fz` (not solved): tensions,
    /// forces, gradients and arms into `ws` (as the nested state), each catenary's span error
    /// S_i into `ws.span` and F_i⁻¹ into `ws.span_stiffness`. Returns (‖r‖, the merit
    /// ‖r‖² + Σ ‖scale_i·S_i‖², every catenary closed to its tolerance).
    fn joint_state(
        &self,
        pose: &Pose,
        l0: &[f64],
        fx: &[f64],
        fz: &[f64],
        external: Option<&[f64]>,
        scale: &[f64],
        ws: &mut CableWorkspace,
        r: &mut [f64; 6],
    ) -> Result<(f64, f64, bool)> {
        self.inverse_kinematics_pose(pose, CableModel::Point, &mut ws.data)?;
        ws.swivel_used = false;
        ws.taut = 0;
        let mut closed = true;
        let mut merit = 0.0;
        for i in 0..self.n_cables() {
            let exit = ws.data.platform_exits[i];
            ws.arms[i] = exit - pose.position;
            let (h, up, x, z) = self.cable_plane(&exit, &self.frame_anchors()[i], i)?;
            let (c, w) = (self.compliance(i), self.weight_per_length(i));
            if !(fx[i] > 0.0) {
                return Err(CdprError::entry("pose", i, "cable='sagging': no horizontal force"));
            }
            let (cx, cz, flex) = catenary(fx[i], fz[i], l0[i], c, w);
            let s = Vector2::new(cx - x, cz - z);
            closed &= s.norm() <= CLOSURE_TOL * (1.0 + l0[i]);
            merit += (scale[i] * s.norm()).powi(2);
            // The span error as a force (F⁻¹·S, after the flexibility below), for the test.
            ws.span_force[i] = 0.0;
            ws.span[i] = s;
            ws.horizontal[i] = h;
            ws.fx[i] = fx[i];
            ws.fz[i] = fz[i];
            let f = h * fx[i] + up * (fz[i] - w * l0[i]);
            ws.forces[i] = f;
            ws.tensions[i] = f.norm();
            let k = flex.try_inverse().unwrap_or_else(Matrix2::zeros);
            ws.span_stiffness[i] = k;
            ws.span_force[i] = (k * s).norm() * (1.0 + ws.arms[i].norm());
            let basis = Matrix3x2::from_columns(&[h, up]);
            let p = Matrix3::identity() - up * up.transpose() - h * h.transpose();
            ws.gradients[i] = -basis * k * basis.transpose() - p * (fx[i] / x);
            ws.taut += usize::from(k != Matrix2::zeros());
        }
        let norm = self.wrench_residual_squared(pose, external, ws, r);
        Ok((norm.sqrt(), norm + merit, closed))
    }

    /// [`Robot::equilibrium_mut`] for sagging cables with the joint Newton on the pose and the
    /// catenaries' (fx, fz) (module docs): the same convergence test, with every catenary
    /// closed to its tolerance at the returned pose. Starts the forces from the workspace's
    /// previous (fx, fz) where they are warm, else solves the catenaries at the start pose.
    pub fn equilibrium_joint_mut(
        &self,
        l0: &[f64],
        guess: Option<&[f64]>,
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
        ws: &mut CableWorkspace,
        q_out: &mut [f64],
    ) -> Result<EquilibriumReport> {
        let (n, dof, motion) = (self.n_cables(), self.dof(), self.motion());
        self.check_equilibrium_inputs(l0, external, options, q_out)?;
        if n > STACK_CABLES {
            return Err(CdprError::invalid(
                "unstrained_lengths",
                format!("{n} cables: at most STACK_CABLES = {STACK_CABLES} (the stack buffers of the sagging solve)"),
            ));
        }
        self.check_cable_kind(CableKind::Sagging, CableModel::Point, true)?;
        let nested = |ws: &mut CableWorkspace, q_out: &mut [f64]| {
            let (kind, model) = (CableKind::Sagging, CableModel::Point);
            self.equilibrium_nested_mut(l0, kind, model, guess, external, options, ws, q_out)
        };
        let mut q = [0.0; 6];
        self.equilibrium_start(l0, CableModel::Point, guess, ws, &mut q[..dof])?;
        wrap_pose_angles(motion, &mut q[..dof]);
        let mut pose = Pose::from_coordinates(motion, &q[..dof])?;
        // Forces: warm from the previous solve, else the catenaries solved at the start pose.
        if !ws.warm.iter().all(|w| *w) {
            let ok = self.state_at(&pose, l0, CableKind::Sagging, CableModel::Point, ws)?;
            if !ok || ws.fx.iter().any(|f| !(*f > 0.0)) {
                // No catenary to start from here: the nested form handles it (restarts).
                return nested(ws, q_out);
            }
        }
        let (mut fx, mut fz) = ([0.0; STACK_CABLES], [0.0; STACK_CABLES]);
        fx[..n].copy_from_slice(&ws.fx);
        fz[..n].copy_from_slice(&ws.fz);
        let mut scale = [1.0; STACK_CABLES];
        let mut r = [0.0; 6];
        let (mut norm, _, mut closed) =
            self.joint_state(&pose, l0, &fx[..n], &fz[..n], external, &scale[..n], ws, &mut r)?;
        let tolerance = self.balance_tolerance(external, options);
        let tolerance = |ws: &CableWorkspace| tolerance(&ws.tensions);
        let step_limit = 0.2 * l0.iter().fold(f64::INFINITY, |m, &l| m.min(l));
        let mut iterations = 0;
        let mut polished = false;
        let mut failed = false;
        while iterations < options.max_iterations {
            if closed && norm + ws.span_force.iter().sum::<f64>() <= tolerance(ws) {
                if polished || !options.polish || norm <= 1e-3 * tolerance(ws) {
                    break;
                }
                polished = true;
            }
            iterations += 1;
            // Merit scale: each catenary's span error as a force, |F⁻¹| (fixed in this step).
            for i in 0..n {
                scale[i] = ws.span_stiffness[i].abs().max();
            }
            let merit = norm * norm + (0..n).map(|i| (scale[i] * ws.span[i].norm()).powi(2)).sum::<f64>();
            let k6 = self.cable_stiffness6(ws) - self.gravity_stiffness6(&pose);
            // r − Σ B_i·F_i⁻¹·S_i.
            let mut rhs = r;
            let mut correction = Vector6::zeros();
            for i in 0..n {
                let (h, arm) = (ws.horizontal[i], ws.arms[i]);
                let mut up = Vector3::zeros();
                up[motion.vertical_axis()] = 1.0;
                let df = ws.span_stiffness[i] * ws.span[i];
                let force = h * df.x + up * df.y;
                let moment = arm.cross(&force);
                correction += Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z);
            }
            for (row, &k) in motion.coordinates().iter().enumerate() {
                rhs[row] -= correction[k];
            }
            let Some((step, mut alpha)) = newton_step(motion, &pose, &k6, &rhs, step_limit) else {
                failed = true;
                break;
            };
            // δx = T·δq, then each cable's δf = F⁻¹·(J·δx − S), J·δx = −[h, e_z]ᵀ·δe.
            let mut dx = [0.0; 6];
            for (row, &k) in motion.coordinates().iter().enumerate() {
                dx[k] = step[row];
            }
            let mut dtheta = Vector3::new(dx[3], dx[4], dx[5]);
            if motion == Motion::R3T3 {
                dtheta = angular_velocity_map(&pose.angles) * dtheta;
            }
            let dp = Vector3::new(dx[0], dx[1], dx[2]);
            let (mut dfx, mut dfz) = ([0.0; STACK_CABLES], [0.0; STACK_CABLES]);
            for i in 0..n {
                let de = dp + dtheta.cross(&ws.arms[i]);
                let mut up = Vector3::zeros();
                up[motion.vertical_axis()] = 1.0;
                let j = Vector2::new(-ws.horizontal[i].dot(&de), -up.dot(&de));
                let df = ws.span_stiffness[i] * (j - ws.span[i]);
                dfx[i] = df.x;
                dfz[i] = df.y;
                if fx[i] + alpha * dfx[i] < 0.1 * fx[i] {
                    alpha = 0.9 * fx[i] / -dfx[i];
                }
            }
            let (mut trial_fx, mut trial_fz) = ([0.0; STACK_CABLES], [0.0; STACK_CABLES]);
            let trial = halving_search(&mut alpha, |alpha| {
                let trial_q = pose_step(&q, &step, alpha, dof);
                for i in 0..n {
                    trial_fx[i] = fx[i] + alpha * dfx[i];
                    trial_fz[i] = fz[i] + alpha * dfz[i];
                }
                let trial_pose = Pose::from_coordinates(motion, &trial_q[..dof])?;
                let mut trial_r = [0.0; 6];
                match self.joint_state(
                    &trial_pose,
                    l0,
                    &trial_fx[..n],
                    &trial_fz[..n],
                    external,
                    &scale[..n],
                    ws,
                    &mut trial_r,
                ) {
                    Ok((trial_norm, trial_merit, trial_closed)) if trial_merit < merit => {
                        Ok(Some((trial_q, trial_pose, trial_r, trial_norm, trial_closed)))
                    }
                    Ok(_)
                    | Err(
                        CdprError::ZeroLengthCable { .. }
                        | CdprError::NonFiniteGeometry { .. }
                        | CdprError::InvalidEntry { .. },
                    ) => Ok(None),
                    Err(e) => Err(e),
                }
            })?;
            if let Some(accepted) = trial {
                (q, pose, r, norm, closed) = accepted;
                fx = trial_fx;
                fz = trial_fz;
            } else {
                failed = true;
                break;
            }
        }
        let mut wrapped = q;
        wrap_pose_angles(motion, &mut wrapped[..dof]);
        let state = if failed || wrapped != q {
            q = wrapped;
            pose = Pose::from_coordinates(motion, &q[..dof])?;
            self.joint_state(&pose, l0, &fx[..n], &fz[..n], external, &scale[..n], ws, &mut r)
        } else {
            Ok((norm, 0.0, closed))
        };
        let mut converged = match state {
            Ok((norm2, _, closed2)) => {
                norm = norm2;
                closed2 && norm2 + ws.span_force.iter().sum::<f64>() <= tolerance(ws)
            }
            Err(_) => false,
        };
        if converged {
            // The promise is the balance of the solved catenaries at the returned pose (the
            // joint (fx, fz) close their spans only to a tolerance): evaluate it, warm from them.
            for i in 0..n {
                ws.warm[i] = true;
            }
            converged = match self.balance(&pose, l0, CableKind::Sagging, CableModel::Point, external, ws, &mut r) {
                Ok((exact, ok)) => {
                    norm = exact;
                    ok && exact <= tolerance(ws)
                }
                Err(_) => false,
            };
        }
        if !converged {
            // The nested form, with its restarts, from the same guess.
            ws.reset_warm_start();
            let again = nested(ws, q_out)?;
            return Ok(EquilibriumReport {
                iterations: iterations + again.iterations,
                ..again
            });
        }
        for i in 0..n {
            ws.warm[i] = true;
        }
        q_out.copy_from_slice(&q[..dof]);
        Ok(EquilibriumReport {
            converged,
            iterations,
            residual: norm,
        })
    }
}
