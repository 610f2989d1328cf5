//! Equilibrium (FK with cable mechanics): the pose where given unstrained lengths hold the
//! platform.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use nalgebra::{Matrix6, Vector6};

use super::{CableKind, CableWorkspace, EquilibriumOptions, EquilibriumReport, EQUILIBRIUM_HALVINGS};
use crate::error::{check_length, check_vector, CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::{Motion, Robot};
use crate::pose::{angular_velocity_map, wrap_pose_angles, Pose};

impl Robot {
    /// The wrench tolerance of an equilibrium, in N, as a function of the tensions:
    /// tol·(1 + m·g + |external| + Σt), never below the rounding floor (a pose known to ε·L
    /// moves a cable's force by ε·L·EA/L0 ≈ ε·EA).
    pub(super) fn balance_tolerance(
        &self,
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
    ) -> impl Fn(&[f64]) -> f64 {
        let external_norm = external.map_or(0.0, |e| e.iter().map(|v| v * v).sum::<f64>().sqrt());
        let base_scale = 1.0 + self.mass() * self.gravity().abs() + external_norm;
        let floor = 64.0
            * f64::EPSILON
            * (0..self.n_cables())
                .map(|i| self.axial_stiffness(i))
                .filter(|ea| ea.is_finite())
                .sum::<f64>();
        let tol = options.tolerance;
        move |tensions: &[f64]| {
            let sum = tensions.iter().sum::<f64>();
            (tol * (base_scale + sum)).max(floor + 64.0 * f64::EPSILON * sum)
        }
    }

    /// An equilibrium's start pose into `q` (dof): `guess`, or the rigid FK of `l0` with
    /// `model` (then the catenaries' warm start is dropped).
    pub(super) fn equilibrium_start(
        &self,
        l0: &[f64],
        model: CableModel,
        guess: Option<&[f64]>,
        ws: &mut CableWorkspace,
        q: &mut [f64],
    ) -> Result<()> {
        match guess {
            Some(g) => {
                check_vector("guess", g, q.len())?;
                q.copy_from_slice(g);
            }
            None => {
                let fk = FkOptions {
                    max_residual: f64::INFINITY,
                    ..FkOptions::default()
                };
                self.forward_kinematics_mut(l0, model, None, &fk, &mut ws.data, q)?;
                ws.reset_warm_start();
            }
        }
        Ok(())
    }

    /// The inputs every equilibrium solve checks: `l0` (n, each > 0), `external` (dof),
    /// `q_out` (dof) and a finite, positive tolerance.
    pub(super) fn check_equilibrium_inputs(
        &self,
        l0: &[f64],
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
        q_out: &[f64],
    ) -> Result<()> {
        let (n, dof) = (self.n_cables(), self.dof());
        check_vector("unstrained_lengths", l0, n)?;
        if let Some(i) = l0.iter().position(|l| !(*l > 0.0)) {
            return Err(CdprError::entry(
                "unstrained_lengths",
                i,
                format!("must be > 0, got {}", l0[i]),
            ));
        }
        check_length("q_out", q_out, dof)?;
        if let Some(e) = external {
            check_vector("wrench", e, dof)?;
        }
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(CdprError::invalid(
                "tol",
                format!("must be finite and > 0, got {}", options.tolerance),
            ));
        }
        Ok(())
    }

    /// Wrench balance r = W_cables − w (motion rows) at `pose`; returns (‖r‖, catenaries ok).
    pub(super) fn balance(
        &self,
        pose: &Pose,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        external: Option<&[f64]>,
        ws: &mut CableWorkspace,
        r: &mut [f64; 6],
    ) -> Result<(f64, bool)> {
        let ok = self.state_at(pose, l0, kind, model, ws)?;
        Ok((self.wrench_residual(pose, external, ws, r), ok))
    }

    /// r = W_cables − w (motion rows) from the cable forces in `ws`; returns ‖r‖².
    pub(super) fn wrench_residual_squared(
        &self,
        pose: &Pose,
        external: Option<&[f64]>,
        ws: &CableWorkspace,
        r: &mut [f64; 6],
    ) -> f64 {
        let mut w = [0.0; 6];
        self.static_wrench_at(pose, external, &mut w);
        let w6 = self.cable_wrench6(ws);
        let mut norm = 0.0;
        for (row, &k) in self.motion().coordinates().iter().enumerate() {
            r[row] = w6[k] - w[row];
            norm += r[row] * r[row];
        }
        norm
    }

    /// ‖r‖ of [`wrench_residual_squared`](Self::wrench_residual_squared).
    fn wrench_residual(&self, pose: &Pose, external: Option<&[f64]>, ws: &CableWorkspace, r: &mut [f64; 6]) -> f64 {
        self.wrench_residual_squared(pose, external, ws, r).sqrt()
    }

    /// The pose where cables of unstrained lengths `l0` hold the platform (static equilibrium,
    /// with the external wrench `external`): damped Newton on the pose with the analytic
    /// stiffness as Jacobian, from `guess` or from the rigid FK of `l0`. Writes the pose to
    /// `q_out`; the tensions and forces stay in `ws`. Sagging cables: one Newton on the pose
    /// and every catenary's (fx, fz) ([`Robot::equilibrium_joint_mut`]), which falls back on
    /// the nested form if it does not converge.
    pub fn equilibrium_mut(
        &self,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        guess: Option<&[f64]>,
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
        ws: &mut CableWorkspace,
        q_out: &mut [f64],
    ) -> Result<EquilibriumReport> {
        if kind == CableKind::Sagging {
            self.check_cable_kind(kind, model, true)?;
            return self.equilibrium_joint_mut(l0, guess, external, options, ws, q_out);
        }
        self.equilibrium_nested_mut(l0, kind, model, guess, external, options, ws, q_out)
    }

    /// [`Robot::equilibrium_mut`] in the nested form: sagging cables solve every catenary for
    /// its (fx, fz) inside each pose evaluation (warm-started), so the pose Newton sees the
    /// catenary unknowns eliminated. The reference of the joint solve, and its fallback.
    pub fn equilibrium_nested_mut(
        &self,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        guess: Option<&[f64]>,
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
        ws: &mut CableWorkspace,
        q_out: &mut [f64],
    ) -> Result<EquilibriumReport> {
        let (dof, motion) = (self.dof(), self.motion());
        self.check_equilibrium_inputs(l0, external, options, q_out)?;
        self.check_cable_kind(kind, model, true)?;
        let rigid_model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        let mut q = [0.0; 6];
        self.equilibrium_start(l0, rigid_model, guess, ws, &mut q[..dof])?;
        let tolerance = self.balance_tolerance(external, options);
        let tolerance = |ws: &CableWorkspace| tolerance(&ws.tensions);
        let step_limit = 0.2 * l0.iter().fold(f64::INFINITY, |m, &l| m.min(l));

        // Iterate on wrapped angles: a huge angle (1e300 rad) is a different rotation once
        // reduced (2π is not exact in floating point), and a Newton step cannot move it.
        wrap_pose_angles(motion, &mut q[..dof]);
        let mut r = [0.0; 6];
        let mut pose = Pose::from_coordinates(motion, &q[..dof])?;
        let mut start = self.balance(&pose, l0, kind, model, external, ws, &mut r);
        // A guess where fewer than dof cables are taut gives no Newton step: start from the
        // rigid FK of L0 instead.
        let slack_start = match &start {
            Ok(_) => ws.taut < dof,
            Err(_) => true,
        };
        if guess.is_some() && slack_start {
            let fk = FkOptions {
                max_residual: f64::INFINITY,
                ..FkOptions::default()
            };
            self.forward_kinematics_mut(l0, rigid_model, None, &fk, &mut ws.data, &mut q[..dof])?;
            ws.reset_warm_start();
            pose = Pose::from_coordinates(motion, &q[..dof])?;
            start = self.balance(&pose, l0, kind, model, external, ws, &mut r);
        }
        let (mut norm, mut ok) = start?;
        let mut iterations = 0;
        // Newton converges quadratically with the exact Jacobian: once within the tolerance,
        // one more step polishes the pose (1e-3 of the tolerance, or the rounding floor).
        let mut polished = false;
        let mut restarted = false;
        while iterations < options.max_iterations && !(ok && norm <= 1e-3 * tolerance(ws)) {
            if ok && norm <= tolerance(ws) {
                if polished || !options.polish {
                    break;
                }
                polished = true;
            }
            iterations += 1;
            // Jacobian of r in q: −(K_cables − K_g)·T, T = ∂x/∂q.
            let k6 = self.cable_stiffness6(ws) - self.gravity_stiffness6(&pose);
            let Some(exact) = newton_step(motion, &pose, &k6, &r, step_limit) else {
                break;
            };
            let (step, mut alpha) = exact;
            let met = ok && norm <= tolerance(ws);
            let trial = halving_search(&mut alpha, |alpha| {
                let trial_q = pose_step(&q, &step, alpha, dof);
                let trial_pose = Pose::from_coordinates(motion, &trial_q[..dof])?;
                let mut trial_r = [0.0; 6];
                match self.balance(&trial_pose, l0, kind, model, external, ws, &mut trial_r) {
                    Ok((trial_norm, trial_ok)) if trial_ok && (trial_norm < norm || !ok) => {
                        Ok(Some((trial_q, trial_pose, trial_r, trial_norm)))
                    }
                    Ok(_)
                    | Err(
                        CdprError::ZeroLengthCable { .. } | CdprError::Pulley { .. } | CdprError::InvalidEntry { .. },
                    ) => Ok(None),
                    Err(e) => Err(e),
                }
            })?;
            let accepted = trial.is_some();
            if let Some(accepted) = trial {
                (q, pose, r, norm) = accepted;
                ok = true;
            }
            // A step from the guess that the cap or the line search cuts short means the guess
            // lies outside the smooth region around the solution: some cables are slack and the
            // few taut ones resist some motion weakly (the extrapolation past a corner of a
            // path, a cold first sample). Short steps creep there, so restart once from the
            // rigid FK of L0, which leaves every cable near taut; keep it if it converges.
            if guess.is_some() && !restarted && !met && (!accepted || alpha < 1.0 / 16.0) {
                restarted = true;
                let mut cold = [0.0; 6];
                let again =
                    self.equilibrium_nested_mut(l0, kind, model, None, external, options, ws, &mut cold[..dof])?;
                if again.converged {
                    q_out.copy_from_slice(&cold[..dof]);
                    return Ok(EquilibriumReport {
                        iterations: iterations + again.iterations,
                        ..again
                    });
                }
                // Go on from the guess's iterate.
                (norm, ok) = self.balance(&pose, l0, kind, model, external, ws, &mut r)?;
                if !accepted {
                    break;
                }
                continue;
            }
            if !accepted {
                // Restore the state of the current pose (the trials overwrote it).
                let (n0, o0) = self.balance(&pose, l0, kind, model, external, ws, &mut r)?;
                norm = n0;
                ok = o0;
                break;
            }
        }
        let mut wrapped = q;
        wrap_pose_angles(motion, &mut wrapped[..dof]);
        if wrapped != q {
            // The balance and state of the wrapped pose, the one returned.
            q = wrapped;
            let pose = Pose::from_coordinates(motion, &q[..dof])?;
            (norm, ok) = self.balance(&pose, l0, kind, model, external, ws, &mut r)?;
        }
        let converged = ok && norm <= tolerance(ws);
        if !converged && guess.is_some() && !restarted {
            // The guess led Newton into a stall (e.g. cables gone slack): once more from the
            // rigid FK of L0; keep whichever ends with the smaller residual.
            let mut cold = [0.0; 6];
            let again = self.equilibrium_nested_mut(l0, kind, model, None, external, options, ws, &mut cold[..dof])?;
            if again.converged || again.residual < norm {
                q_out.copy_from_slice(&cold[..dof]);
                return Ok(EquilibriumReport {
                    iterations: iterations + again.iterations,
                    ..again
                });
            }
            let pose = Pose::from_coordinates(motion, &q[..dof])?;
            self.balance(&pose, l0, kind, model, external, ws, &mut r)?;
        }
        q_out.copy_from_slice(&q[..dof]);
        Ok(EquilibriumReport {
            converged,
            iterations,
            residual: norm,
        })
    }
}

/// Halves the step length `alpha` (in/out) until `trial(alpha)` accepts a step (Some), at
/// most [`EQUILIBRIUM_HALVINGS`] times; `alpha` is left at the accepted length, or below the
/// last one tried. An error of `trial` ends the search.
pub(super) fn halving_search<T>(alpha: &mut f64, mut trial: impl FnMut(f64) -> Result<Option<T>>) -> Result<Option<T>> {
    for _ in 0..EQUILIBRIUM_HALVINGS {
        if let Some(accepted) = trial(*alpha)? {
            return Ok(Some(accepted));
        }
        *alpha *= 0.5;
    }
    Ok(None)
}

/// The coordinates q + α·δq on the first `dof` entries (the rest 0).
pub(super) fn pose_step(q: &[f64; 6], step: &Vector6<f64>, alpha: f64, dof: usize) -> [f64; 6] {
    let mut out = [0.0; 6];
    for j in 0..dof {
        out[j] = q[j] + alpha * step[j];
    }
    out
}

/// The damped Newton step δq = (K·T)⁻¹·r for stiffness `k6` (6 × 6, δW = −K·δx) and the
/// balance `r` (motion rows), T = ∂x/∂q; and its length α ≤ 1 under the caps (positions by
/// `step_limit`, angles by 0.5 rad). None when K·T is singular even regularised.
pub(super) fn newton_step(
    motion: Motion,
    pose: &Pose,
    k6: &Matrix6<f64>,
    r: &[f64; 6],
    step_limit: f64,
) -> Option<(Vector6<f64>, f64)> {
    let dof = motion.dof();
    let mut t6 = Matrix6::identity();
    if motion == Motion::R3T3 {
        t6.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&angular_velocity_map(&pose.angles));
    }
    let kt = k6 * t6;
    let idx = motion.coordinates();
    let mut a = Matrix6::identity();
    let mut rhs = Vector6::zeros();
    for (row, &ki) in idx.iter().enumerate() {
        for (col, &kj) in idx.iter().enumerate() {
            a[(row, col)] = kt[(ki, kj)];
        }
        rhs[row] = r[row];
    }
    let step = match a.lu().solve(&rhs) {
        Some(s) if s.iter().all(|v| v.is_finite()) => s,
        _ => {
            let scale = (0..dof).fold(0.0f64, |m, i| m.max(a[(i, i)].abs())).max(1e-300);
            let mut reg = a;
            for i in 0..dof {
                reg[(i, i)] += 1e-8 * scale;
            }
            reg.lu().solve(&rhs)?
        }
    };
    let (mut position, mut angle) = (0.0f64, 0.0f64);
    for (row, &k) in idx.iter().enumerate() {
        if k < 3 {
            position += step[row] * step[row];
        } else {
            angle = angle.max(step[row].abs());
        }
    }
    let alpha = 1.0f64
        .min(step_limit / position.sqrt().max(1e-300))
        .min(0.5 / angle.max(1e-300));
    Some((step, alpha))
}
