//! Levenberg–Marquardt on the Schur-reduced normal equations, the covariance and the
//! projected Jacobians.

use nalgebra::DMatrix;

use super::geometry::cable_jacobian;
use super::{
    linalg, restart, CalibrationOptions, CalibrationReport, Calibrator, Evaluation, Stop, GAIN, NONE, OFFSET, RADIUS,
    SLOTS,
};
use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::pose::{expand_coordinates, Pose};

/// Minimum damping and its bound.
const DAMPING_START: f64 = 1e-6;
const DAMPING_MAX: f64 = 1e16;
/// Largest damping at which the cost test may stop the iteration.
const COST_TEST_DAMPING: f64 = 1e-3;
/// Relative floor of the damping's diagonal.
const DIAGONAL_FLOOR: f64 = 1e-12;

impl Calibrator {
    /// Runs Levenberg–Marquardt from the current point; when it stops, samples whose pose
    /// sits in a wrong basin are re-solved (see `restart`) and the iteration resumes from the
    /// lower objective. Allocates nothing.
    pub fn solve(&mut self) -> CalibrationReport {
        let mut iterations = 0;
        let mut restarts = 0;
        let stop = loop {
            let stop = self.iterate(&mut iterations);
            if stop == Stop::MaxIterations || stop == Stop::ExactFit || restarts == restart::MAX_RESTARTS {
                break stop;
            }
            if self.repose() == 0 || self.evaluate_current().is_err() {
                break stop;
            }
            restarts += 1;
        };
        // Covariance at the final point from the undamped Schur complement.
        self.finish_covariance();
        let report = CalibrationReport {
            converged: stop.converged(),
            stop,
            iterations,
            cost: self.current.cost,
            objective: self.current.objective,
        };
        self.report = Some(report);
        report
    }

    /// One Levenberg–Marquardt run from the current point, counting into `iterations` (bounded
    /// by `max_iterations` over every run).
    fn iterate(&mut self, iterations: &mut usize) -> Stop {
        let tol = self.options.tol;
        let rounding = {
            let scale = self.length_scale();
            let level = 16.0 * f64::EPSILON * scale;
            level * level * self.n_residuals() as f64
        };
        let mut damping = DAMPING_START;
        let mut factor_up = 2.0;
        let stop;
        let mut fresh = true;
        loop {
            if self.current.cost <= rounding {
                stop = Stop::ExactFit;
                break;
            }
            if damping > DAMPING_MAX {
                stop = Stop::NoProgress;
                break;
            }
            // The gradient and the column norms do not depend on the damping.
            let built = self.build(damping).is_ok();
            if fresh && built && self.scaled_gradient() <= tol {
                stop = Stop::Gradient;
                break;
            }
            fresh = false;
            if *iterations == self.options.max_iterations {
                stop = Stop::MaxIterations;
                break;
            }
            if !built || self.solve_step().is_err() {
                damping *= factor_up;
                factor_up *= 2.0;
                *iterations += 1;
                continue;
            }
            *iterations += 1;
            let (step_norm, x_norm) = self.step_norms();
            let predicted = self.predicted_decrease();
            self.apply_step();
            let evaluated = {
                let Calibrator {
                    robot,
                    options,
                    readings,
                    reference,
                    trial,
                    n,
                    dof,
                    ..
                } = self;
                evaluate(robot, options, *n, *dof, readings, reference.as_ref(), trial, true)
            };
            let actual = if evaluated.is_ok() {
                self.current.objective - self.trial.objective
            } else {
                f64::NEG_INFINITY
            };
            let objective = self.current.objective;
            let ratio = if predicted > 0.0 { actual / predicted } else { -1.0 };
            if ratio > 1e-4 && actual > 0.0 {
                let nearly_gauss_newton = damping <= COST_TEST_DAMPING;
                std::mem::swap(&mut self.current, &mut self.trial);
                fresh = true;
                damping *= (1.0 / 3.0f64).max(1.0 - (2.0 * ratio - 1.0).powi(3));
                damping = damping.max(1e-15);
                factor_up = 2.0;
                // A heavily damped step is short whatever the slope: only a (nearly)
                // Gauss–Newton step's small decrease means a minimum.
                if nearly_gauss_newton && actual <= tol * objective && predicted <= tol * objective {
                    stop = Stop::Cost;
                    break;
                }
            } else {
                damping *= factor_up;
                factor_up *= 2.0;
            }
            if step_norm <= tol * (x_norm + tol) {
                stop = Stop::Step;
                break;
            }
        }
        stop
    }

    /// max_j |g_j| / (‖J_j‖·‖r‖) over every unknown (the cosine between r and column j).
    fn scaled_gradient(&self) -> f64 {
        let r_norm = self.weighted_cost(&self.current).sqrt();
        if r_norm == 0.0 {
            return 0.0;
        }
        let mut worst = 0.0f64;
        for (g, d) in self.gradient.iter().zip(&self.theta_diag) {
            if *d > 0.0 {
                worst = worst.max(g.abs() / (d.sqrt() * r_norm));
            }
        }
        for k in 0..self.samples {
            for j in 0..self.pose_dim[k] {
                let d = self.pose_diag[k][j];
                if d > 0.0 {
                    worst = worst.max(self.pose_gradient[k][j].abs() / (d.sqrt() * r_norm));
                }
            }
        }
        worst
    }

    /// Weighted Jacobian row of sample k, cable i, in the sample's unknown pose coordinates.
    #[inline]
    fn pose_row(&self, evaluation: &Evaluation, k: usize, i: usize, out: &mut [f64; 6]) -> usize {
        let sw = evaluation.weights[k * self.n + i].sqrt();
        let row = &evaluation.d_pose[(k * self.n + i) * 6..(k * self.n + i) * 6 + 6];
        let mut d = 0;
        for j in 0..self.dof {
            if self.pose_free[k][j] {
                out[d] = row[j] * sw;
                d += 1;
            }
        }
        d
    }

    /// Builds the damped reduced system: `reduced` = S + λ·D_θ − Σ W V⁻¹ Wᵀ and
    /// `reduced_gradient`, with the pose blocks' Cholesky factors. Err when a pose block is
    /// singular (cannot happen with λ > 0 unless a pose has no information at all).
    pub(super) fn build(&mut self, damping: f64) -> std::result::Result<(), usize> {
        let n = self.n;
        let p = self.free.len();
        let evaluation = &self.current;
        self.reduced.fill(0.0);
        self.gradient.fill(0.0);
        // Block-diagonal part JθᵀJθ and the gradient Jθᵀr.
        for k in 0..self.samples {
            for i in 0..n {
                let index = k * n + i;
                let w = evaluation.weights[index];
                let r = evaluation.residuals[index];
                let row = &evaluation.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let (count, pairs) = &self.compact[i];
                for &(a, ga) in &pairs[..*count] {
                    self.gradient[ga] += w * row[a] * r;
                    for &(b, gb) in &pairs[..*count] {
                        self.reduced[(ga, gb)] += w * row[a] * row[b];
                    }
                }
            }
        }
        let diag_max = (0..p).fold(0.0f64, |m, j| m.max(self.reduced[(j, j)]));
        for j in 0..p {
            self.theta_diag[j] = self.reduced[(j, j)];
            self.reduced[(j, j)] += damping * self.theta_diag[j].max(DIAGONAL_FLOOR * diag_max);
        }
        self.reduced_gradient.copy_from_slice(&self.gradient);
        // Eliminate each pose block.
        let mut row = [0.0; 6];
        for k in 0..self.samples {
            let d = self.pose_dim[k];
            if d == 0 {
                continue;
            }
            let mut v = [0.0; 36];
            let mut gq = [0.0; 6];
            for i in 0..n {
                let index = k * n + i;
                self.pose_row(&self.current, k, i, &mut row);
                let rw = self.current.residuals[index] * self.current.weights[index].sqrt();
                for a in 0..d {
                    gq[a] += row[a] * rw;
                    for b in 0..d {
                        v[a * 6 + b] += row[a] * row[b];
                    }
                }
            }
            let vmax = (0..d).fold(0.0f64, |m, a| m.max(v[a * 6 + a]));
            for a in 0..d {
                self.pose_diag[k][a] = v[a * 6 + a];
                v[a * 6 + a] += damping * v[a * 6 + a].max(DIAGONAL_FLOOR * vmax);
            }
            self.pose_gradient[k] = gq;
            if !linalg::cholesky_small(&mut v, d) {
                return Err(k);
            }
            self.pose_factor[k] = v;
            // y = V⁻¹ gq; hat = Jq·y; projector P = Jq V⁻¹ Jqᵀ = ZᵀZ with Z = L⁻¹Jqᵀ.
            let mut y = gq;
            linalg::cholesky_solve_small(&v, d, &mut y);
            let mut z = [[0.0; 6]; 64];
            let use_stack = n <= 64;
            for i in 0..n {
                self.pose_row(&self.current, k, i, &mut row);
                self.hat[i] = (0..d).map(|a| row[a] * y[a]).sum();
                if use_stack {
                    let mut column = row;
                    linalg::forward_substitute_small(&v, d, &mut column);
                    z[i] = column;
                }
            }
            if use_stack {
                for i in 0..n {
                    for j in i..n {
                        let value: f64 = (0..d).map(|a| z[i][a] * z[j][a]).sum();
                        self.projector[i * n + j] = value;
                        self.projector[j * n + i] = value;
                    }
                }
            } else {
                for i in 0..n {
                    for j in i..n {
                        let mut ri = [0.0; 6];
                        let mut rj = [0.0; 6];
                        self.pose_row(&self.current, k, i, &mut ri);
                        self.pose_row(&self.current, k, j, &mut rj);
                        linalg::cholesky_solve_small(&v, d, &mut rj);
                        let value: f64 = (0..d).map(|a| ri[a] * rj[a]).sum();
                        self.projector[i * n + j] = value;
                        self.projector[j * n + i] = value;
                    }
                }
            }
            for i in 0..n {
                let index_i = k * n + i;
                let swi = self.current.weights[index_i].sqrt();
                let row_i = &self.current.d_theta[index_i * SLOTS..index_i * SLOTS + SLOTS];
                let (count_i, pairs_i) = &self.compact[i];
                for &(a, ga) in &pairs_i[..*count_i] {
                    self.reduced_gradient[ga] -= row_i[a] * swi * self.hat[i];
                }
                for j in 0..n {
                    let pij = self.projector[i * n + j];
                    if pij == 0.0 {
                        continue;
                    }
                    let index_j = k * n + j;
                    let swj = self.current.weights[index_j].sqrt();
                    let row_j = &self.current.d_theta[index_j * SLOTS..index_j * SLOTS + SLOTS];
                    let (count_j, pairs_j) = &self.compact[j];
                    for &(a, ga) in &pairs_i[..*count_i] {
                        let left = pij * row_i[a] * swi;
                        for &(b, gb) in &pairs_j[..*count_j] {
                            self.reduced[(ga, gb)] -= left * row_j[b] * swj;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves the reduced system and back-substitutes the pose steps.
    pub(super) fn solve_step(&mut self) -> std::result::Result<(), ()> {
        let p = self.free.len();
        self.factor.copy_from(&self.reduced);
        if !linalg::cholesky(&mut self.factor) {
            return Err(());
        }
        for j in 0..p {
            self.step_theta[j] = -self.reduced_gradient[j];
        }
        linalg::cholesky_solve(&self.factor, &mut self.step_theta);
        let n = self.n;
        let mut row = [0.0; 6];
        for k in 0..self.samples {
            let d = self.pose_dim[k];
            if d == 0 {
                continue;
            }
            // δq = −V⁻¹ (gq + Wᵀδθ), Wᵀδθ = Σ_i Jq_iᵀ (j_i·δθ).
            let mut rhs = self.pose_gradient[k];
            for i in 0..n {
                let index = k * n + i;
                let sw = self.current.weights[index].sqrt();
                let dtheta = &self.current.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let mut s = 0.0;
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        s += dtheta[a] * sw * self.step_theta[g];
                    }
                }
                self.pose_row(&self.current, k, i, &mut row);
                for a in 0..d {
                    rhs[a] += row[a] * s;
                }
            }
            linalg::cholesky_solve_small(&self.pose_factor[k], d, &mut rhs);
            for value in rhs.iter_mut().take(d) {
                *value = -*value;
            }
            self.step_pose[k] = rhs;
        }
        if self.step_theta.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(())
        }
    }

    /// (‖D·δ‖, ‖D·x‖) with D the column norms of the Jacobian.
    fn step_norms(&self) -> (f64, f64) {
        let mut step = 0.0;
        let mut x = 0.0;
        for (j, &(c, s)) in self.free.iter().enumerate() {
            let d = self.theta_diag[j];
            step += d * self.step_theta[j] * self.step_theta[j];
            let value = self.current.values.get(c, s);
            x += d * value * value;
        }
        for k in 0..self.samples {
            let mut a = 0;
            for j in 0..self.dof {
                if self.pose_free[k][j] {
                    let d = self.pose_diag[k][a];
                    step += d * self.step_pose[k][a] * self.step_pose[k][a];
                    let value = self.current.poses[k * self.dof + j];
                    x += d * value * value;
                    a += 1;
                }
            }
        }
        (step.sqrt(), x.sqrt())
    }

    /// Σ w r² − Σ w (r + Jδ)²: the decrease that the IRLS model predicts.
    fn predicted_decrease(&self) -> f64 {
        let n = self.n;
        let mut decrease = 0.0;
        for k in 0..self.samples {
            for i in 0..n {
                let index = k * n + i;
                let w = self.current.weights[index];
                let r = self.current.residuals[index];
                let dtheta = &self.current.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let mut change = 0.0;
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        change += dtheta[a] * self.step_theta[g];
                    }
                }
                let dpose = &self.current.d_pose[index * 6..index * 6 + 6];
                let mut a = 0;
                for j in 0..self.dof {
                    if self.pose_free[k][j] {
                        change += dpose[j] * self.step_pose[k][a];
                        a += 1;
                    }
                }
                let linear = r + change;
                decrease += w * (r * r - linear * linear);
            }
        }
        decrease
    }

    /// trial = current + step (values and poses; the trial's Jacobians are evaluated next).
    fn apply_step(&mut self) {
        self.trial.values.copy_from(&self.current.values);
        self.trial.poses.copy_from_slice(&self.current.poses);
        for (j, &(c, s)) in self.free.iter().enumerate() {
            let value = self.current.values.get(c, s) + self.step_theta[j];
            self.trial.values.set(c, s, value);
        }
        for k in 0..self.samples {
            let mut a = 0;
            for j in 0..self.dof {
                if self.pose_free[k][j] {
                    self.trial.poses[k * self.dof + j] += self.step_pose[k][a];
                    a += 1;
                }
            }
        }
    }

    fn finish_covariance(&mut self) {
        let p = self.free.len();
        let variance = self.variance();
        let ok = self.build(0.0).is_ok() && {
            self.factor.copy_from(&self.reduced);
            linalg::cholesky(&mut self.factor)
        };
        if !ok {
            self.covariance.fill(f64::NAN);
            return;
        }
        let mut column = [0.0; 1];
        let _ = &mut column;
        for j in 0..p {
            // Column j of S⁻¹, written into the covariance matrix in place.
            for i in 0..p {
                self.covariance[(i, j)] = if i == j { 1.0 } else { 0.0 };
            }
            let mut col = self.covariance.column_mut(j);
            linalg::cholesky_solve(&self.factor, col.as_mut_slice());
        }
        self.covariance *= variance;
    }

    /// Leverage h of every residual (K × n): the diagonal of the hat matrix J(JᵀJ)⁻¹Jᵀ of the
    /// weighted Jacobian in every unknown, h = P_k,ii + b_kiᵀ S⁻¹ b_ki with P_k the projector onto
    /// sample k's pose columns, b_ki the projected geometry row and S the reduced information.
    /// NaN when S is singular.
    pub fn leverages(&mut self) -> Result<Vec<f64>> {
        let n = self.n;
        let p = self.free.len();
        let projected = self.projected_jacobians()?;
        let mut out = vec![0.0; self.samples * n];
        let factor_ok = p == 0
            || (self.build(0.0).is_ok() && {
                self.factor.copy_from(&self.reduced);
                linalg::cholesky(&mut self.factor)
            });
        let mut row = [0.0; 6];
        let mut b = vec![0.0; p];
        for k in 0..self.samples {
            let d = self.pose_dim[k];
            let mut v = [0.0; 36];
            if d > 0 {
                for i in 0..n {
                    self.pose_row(&self.current, k, i, &mut row);
                    for a in 0..d {
                        for c in 0..d {
                            v[a * 6 + c] += row[a] * row[c];
                        }
                    }
                }
                if !linalg::cholesky_small(&mut v, d) {
                    out[k * n..(k + 1) * n].fill(f64::NAN);
                    continue;
                }
            }
            for i in 0..n {
                let mut h = 0.0;
                if d > 0 {
                    self.pose_row(&self.current, k, i, &mut row);
                    let mut t = row;
                    linalg::cholesky_solve_small(&v, d, &mut t);
                    h += (0..d).map(|a| row[a] * t[a]).sum::<f64>();
                }
                if p > 0 {
                    if !factor_ok {
                        h = f64::NAN;
                    } else {
                        let source = &projected[(k * n + i) * p..(k * n + i + 1) * p];
                        b.copy_from_slice(source);
                        linalg::cholesky_solve(&self.factor, &mut b);
                        h += source.iter().zip(&b).map(|(x, y)| x * y).sum::<f64>();
                    }
                }
                out[k * n + i] = h;
            }
        }
        Ok(out)
    }

    /// The reduced information matrix S = JθᵀJθ − Σ W V⁻¹ Wᵀ at the current point (λ = 0),
    /// or None when a pose block is singular.
    pub(crate) fn reduced_information(&mut self) -> std::result::Result<DMatrix<f64>, usize> {
        self.build(0.0)?;
        Ok(self.reduced.clone())
    }

    /// Per sample k, (I − P_k)·√w·Jθ_k (n × p, P_k the projector onto the pose block's range):
    /// the factor whose Gram matrix is the sample's contribution to the reduced information.
    pub fn projected_jacobians(&mut self) -> Result<Vec<f64>> {
        let n = self.n;
        let p = self.free.len();
        let mut out = vec![0.0; self.samples * n * p];
        let mut row = [0.0; 6];
        let mut dense = vec![0.0; n * p];
        for k in 0..self.samples {
            dense.fill(0.0);
            for i in 0..n {
                let index = k * n + i;
                let sw = self.current.weights[index].sqrt();
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        dense[i * p + g] = self.current.d_theta[index * SLOTS + a] * sw;
                    }
                }
            }
            let d = self.pose_dim[k];
            let target = &mut out[k * n * p..(k + 1) * n * p];
            target.copy_from_slice(&dense);
            if d > 0 {
                let mut v = [0.0; 36];
                let mut rows = vec![[0.0; 6]; n];
                for (i, r) in rows.iter_mut().enumerate() {
                    self.pose_row(&self.current, k, i, &mut row);
                    *r = row;
                    for a in 0..d {
                        for b in 0..d {
                            v[a * 6 + b] += row[a] * row[b];
                        }
                    }
                }
                if !linalg::cholesky_small(&mut v, d) {
                    return Err(CdprError::invalid(
                        "poses",
                        format!("sample {k}: the cables do not determine this pose (a singular pose)"),
                    ));
                }
                // target -= Jq V⁻¹ Jqᵀ dense.
                for j in 0..p {
                    let mut t = [0.0; 6];
                    for i in 0..n {
                        for a in 0..d {
                            t[a] += rows[i][a] * dense[i * p + j];
                        }
                    }
                    linalg::cholesky_solve_small(&v, d, &mut t);
                    for i in 0..n {
                        let s: f64 = (0..d).map(|a| rows[i][a] * t[a]).sum();
                        target[i * p + j] -= s;
                    }
                }
            }
        }
        Ok(out)
    }
}

/// Residuals, weights and Jacobians of `evaluation` at its own values and poses.
#[allow(clippy::too_many_arguments)]
pub(super) fn evaluate(
    robot: &Robot,
    options: &CalibrationOptions,
    n: usize,
    dof: usize,
    readings: &[f64],
    reference: Option<&Pose>,
    evaluation: &mut Evaluation,
    _jacobian: bool,
) -> Result<()> {
    let motion = robot.motion();
    let model = options.model;
    if let Some(pose) = reference {
        for i in 0..n {
            let jac = cable_jacobian(robot, model, i, &evaluation.values.cable(i), pose)?;
            evaluation.reference_lengths[i] = jac.length;
            let d = &mut evaluation.reference_d[i * SLOTS..(i + 1) * SLOTS];
            d[..3].copy_from_slice(jac.d_frame.as_slice());
            d[3..6].copy_from_slice(jac.d_platform.as_slice());
            d[OFFSET] = 0.0;
            d[GAIN] = 0.0;
            d[RADIUS] = jac.d_radius;
        }
    }
    let mut cost = 0.0;
    let mut objective = 0.0;
    let samples = readings.len() / n;
    for k in 0..samples {
        let pose = Pose::from_full(&expand_coordinates(motion, &evaluation.poses[k * dof..(k + 1) * dof]));
        for i in 0..n {
            let index = k * n + i;
            let jac = cable_jacobian(robot, model, i, &evaluation.values.cable(i), &pose)?;
            let reading = readings[index];
            let gain = evaluation.values.gains[i];
            let r = match reference {
                Some(_) => gain * reading - jac.length + evaluation.reference_lengths[i],
                None => gain * reading - jac.length - evaluation.values.offsets[i],
            };
            let (rho, weight) = options.loss.eval(r, options.loss_scale);
            evaluation.residuals[index] = r;
            evaluation.weights[index] = weight;
            cost += r * r;
            objective += rho;
            let d = &mut evaluation.d_theta[index * SLOTS..(index + 1) * SLOTS];
            for a in 0..3 {
                d[a] = -jac.d_frame[a];
                d[3 + a] = -jac.d_platform[a];
            }
            d[OFFSET] = -1.0;
            d[GAIN] = reading;
            d[RADIUS] = -jac.d_radius;
            if reference.is_some() {
                let reference_d = &evaluation.reference_d[i * SLOTS..(i + 1) * SLOTS];
                for a in 0..SLOTS {
                    d[a] += reference_d[a];
                }
                d[OFFSET] = 0.0;
            }
            let dq = &mut evaluation.d_pose[index * 6..index * 6 + 6];
            for j in 0..dof {
                dq[j] = -jac.d_pose[j];
            }
        }
    }
    if !(cost.is_finite() && objective.is_finite()) {
        return Err(CdprError::invalid("lengths", "the residuals are not finite"));
    }
    evaluation.cost = cost;
    evaluation.objective = objective;
    Ok(())
}
