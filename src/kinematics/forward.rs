//! Forward kinematics: Gauss–Newton on the cable lengths, damped (Levenberg–Marquardt) only
//! when a step fails to lower the cost; in the least-squares sense when there are more
//! cables than degrees of freedom.

use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use super::CableModel;
use crate::data::Data;
use crate::error::{check_length, check_vector, CdprError, Result};
use crate::model::Robot;
use crate::pose::{angular_velocity_map, expand_coordinates, wrap_pose_angles, Pose};

/// Solver settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkOptions {
    /// Stopping test, relative to the robot's length scale L ([`Robot::length_scale`]). The
    /// solver stops when the residual ‖l(q) − l‖₂ is at most `tolerance·L`, when the
    /// Gauss–Newton step is at most `tolerance·(1 + |q̂|)` with positions measured in units of
    /// L (q̂ = (p/L, φ): angles are already dimensionless), or at a first-order stationary
    /// point, ‖Jᵀr‖ ≤ tol_g·‖J‖_F·‖r‖ (J with respect to q̂) with tol_g = 1e-10, raised to the rounding floor of the
    /// lengths when that is larger (the least-squares minimum when n > dof, to working
    /// precision). A robot scaled by any factor therefore stops at the same iterate. Default 1e-12.
    pub tolerance: f64,
    /// Bound on the Gauss–Newton iterations (each one Jacobian). Default 100.
    pub max_iterations: usize,
    /// Largest residual ‖l(q) − l‖₂ (metres) that still counts as converged. Default 1e-3:
    /// a controller whose length sensors resolve millimetres accepts a 1 mm residual;
    /// [`Robot::fk_options`] lowers it to 1e-3·L for a robot smaller than 1 m, where 1 mm would
    /// accept any fit. Lengths that no pose produces within `max_residual` give
    /// `converged = false`, whatever the solver did. `f64::INFINITY` accepts any least-squares
    /// fit (as the tracking-error study does: the real robot settles at the fit, whatever its
    /// residual).
    pub max_residual: f64,
}

impl Default for FkOptions {
    fn default() -> Self {
        FkOptions {
            tolerance: 1e-12,
            max_iterations: 100,
            max_residual: DEFAULT_MAX_RESIDUAL,
        }
    }
}

/// The default `max_residual` (metres) of a robot whose length scale is 1 m or more; it is
/// that fraction of L for a smaller one.
pub const DEFAULT_MAX_RESIDUAL: f64 = 1e-3;

/// Convergence report; the pose itself is written to the caller's buffer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FkReport {
    /// The stopping test was met *and* `residual ≤ max_residual`. False when the iteration
    /// bound ran out, when no step lowered the cost, or when the pose that the solver found
    /// (a least-squares minimum, or a stationary point such as a symmetric singular start)
    /// misses the lengths by more than `max_residual`.
    pub converged: bool,
    /// Gauss–Newton iterations taken.
    pub iterations: usize,
    /// ‖l(q) − l_target‖₂ at the returned pose, metres. Always set.
    pub residual: f64,
}

/// Levenberg–Marquardt damping, relative to the largest diagonal entry of JᵀJ (J in the scaled
/// coordinates q̂ = (p/L, φ), as every matrix of the iteration): zero (pure
/// Gauss–Newton) until a step fails to lower the cost, then raised, and lowered again after
/// each accepted step until it drops back to zero.
const DAMPING_START: f64 = 1e-3;
const DAMPING_DOWN: f64 = 1.0 / 3.0;
const DAMPING_UP: f64 = 4.0;
const DAMPING_MAX: f64 = 1e12;
const DAMPING_OFF: f64 = 1e-7;
const TRIALS_PER_ITERATION: usize = 30;
/// Regularisation of the undamped Gauss–Newton system, relative to the largest diagonal
/// entry of JᵀJ, so that a rank-deficient Jacobian still gives a (minimum-norm-like) step.
const REGULARISATION: f64 = 1e-14;
/// First-order optimality: ‖Jᵀr‖ ≤ tol_g·‖J‖_F·‖r‖, i.e. the residual is orthogonal to the
/// Jacobian's range to tol_g rad, with tol_g = max(GRADIENT_TOLERANCE, rounding floor); see
/// [`gradient_tolerance`]. Relative, so independent of units and of the robot's size.
const GRADIENT_TOLERANCE: f64 = 1e-10;

/// tol_g for the residual in `data` (squared norm `cost`): max(1e-10, √(ε·max|l_i| / ‖r‖)).
///
/// The floor is where rounding takes over. A length is known to about η = ε·|l|, so a cost
/// change below about η·‖r‖ cannot be seen, and no step can be seen to lower the cost once
/// ‖Jᵀr‖²/λ ≲ η·‖r‖ (λ: the curvature JᵀJ along the step). With λ ≤ ‖J‖², that is a ratio
/// ‖Jᵀr‖/(‖J‖‖r‖) of order √(η/‖r‖) at most: the least-squares minimum to working precision.
/// For ‖r‖ = 0.1 mm on the 0.5 m seed robot the floor is 1e-6; for a 1 m miss, 1e-8. The pose
/// is then within about tol_g·‖J‖‖r‖/σ_min² of the stationary point (below 1e-7 m there).
fn gradient_tolerance(data: &Data, cost: f64) -> f64 {
    let length_scale = data.lengths.iter().fold(0.0f64, |m, l| m.max(l.abs()));
    let floor = (f64::EPSILON * length_scale / cost.sqrt()).sqrt();
    GRADIENT_TOLERANCE.max(floor)
}

impl Robot {
    /// The default FK options of this robot: [`FkOptions::default`] with `max_residual`
    /// = 1e-3·min(L, 1 m), so that a robot smaller than a metre accepts 1e-3 of its size, not 1 mm.
    pub fn fk_options(&self) -> FkOptions {
        FkOptions {
            max_residual: DEFAULT_MAX_RESIDUAL * self.length_scale().min(1.0),
            ..FkOptions::default()
        }
    }

    /// Forward kinematics: the pose whose `model` cable lengths best match `lengths`.
    ///
    /// Starts from `guess`, or from [`Robot::initial_estimate_mut`] when there is none.
    /// Writes the pose to `q_out` (length dof, angles wrapped to (−π, π]) and leaves `data`
    /// at that pose. See [`FkReport::converged`] for what convergence promises.
    pub fn forward_kinematics_mut(
        &self,
        lengths: &[f64],
        model: CableModel,
        guess: Option<&[f64]>,
        options: &FkOptions,
        data: &mut Data,
        q_out: &mut [f64],
    ) -> Result<FkReport> {
        let n = self.n_cables();
        let dof = self.dof();
        data.check(self)?;
        check_vector("lengths", lengths, n)?;
        check_length("q_out", q_out, dof)?;
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(CdprError::InvalidArgument {
                argument: "tol",
                reason: String::from("must be finite and > 0"),
            });
        }
        if options.max_residual.is_nan() || options.max_residual < 0.0 {
            return Err(CdprError::InvalidArgument {
                argument: "max_residual",
                reason: String::from("must be >= 0 (metres; inf accepts any fit)"),
            });
        }
        match guess {
            Some(g) => {
                check_vector("guess", g, dof)?;
                q_out.copy_from_slice(g);
            }
            None => self.initial_estimate_mut(lengths, model, data, q_out)?,
        }

        // Iterate on wrapped angles: a huge angle (1e150 rad) is a different rotation once
        // reduced (2π is not exact in floating point), so the pose returned must be the one
        // whose residual is reported.
        wrap_pose_angles(self.motion(), q_out);
        let (met, iterations, mut cost) = match dof {
            2 => self.gauss_newton::<2>(lengths, model, options, data, q_out)?,
            3 => self.gauss_newton::<3>(lengths, model, options, data, q_out)?,
            4 => self.gauss_newton::<4>(lengths, model, options, data, q_out)?,
            _ => self.gauss_newton::<6>(lengths, model, options, data, q_out)?,
        };
        let mut wrapped = [0.0; 6];
        wrapped[..dof].copy_from_slice(q_out);
        wrap_pose_angles(self.motion(), &mut wrapped[..dof]);
        if wrapped[..dof] != q_out[..] {
            // The residual and `data` of the wrapped pose, the one returned.
            q_out.copy_from_slice(&wrapped[..dof]);
            cost = self.residual_at(q_out, lengths, model, data)?;
        }
        let residual = cost.sqrt();
        Ok(FkReport {
            converged: met && residual <= options.max_residual,
            iterations,
            residual,
        })
    }

    /// The iteration, on fixed-size D × D normal equations (D = dof). Starts from and writes
    /// to `q` (unwrapped); returns (stopping test met, iterations, squared residual norm).
    fn gauss_newton<const D: usize>(
        &self,
        lengths: &[f64],
        model: CableModel,
        options: &FkOptions,
        data: &mut Data,
        q_io: &mut [f64],
    ) -> Result<(bool, usize, f64)> {
        let mut q = SVector::<f64, D>::from_column_slice(q_io);
        // Invariant: `data` holds the inverse kinematics of `q`, and `data.fk_residual` its
        // residual l(q) − l, whose squared norm is `cost`.
        let mut cost = self.residual_at(q.as_slice(), lengths, model, data)?;
        let mut damping = 0.0;
        let mut met = false;
        let mut iterations = 0;
        let mut trial = SVector::<f64, D>::zeros();
        // The iteration runs in q̂ = q ⊘ unit: positions in units of the length scale, angles as
        // they are. Every column of the Jacobian in q̂ then scales with the robot, so the
        // damping, the regularisation and the stopping tests do not depend on the unit.
        let length_scale = self.length_scale();
        let coordinates = self.motion().coordinates();
        let unit = SVector::<f64, D>::from_fn(|j, _| if coordinates[j] < 3 { length_scale } else { 1.0 });
        loop {
            if cost.sqrt() <= options.tolerance * length_scale {
                met = true;
                break;
            }
            let (normal, gradient) = self.normal_equations::<D>(data);
            let normal = SMatrix::<f64, D, D>::from_fn(|i, j| normal[(i, j)] * unit[i] * unit[j]);
            let gradient = gradient.component_mul(&unit);
            let jacobian_norm = normal.trace().sqrt();
            if gradient.norm() <= gradient_tolerance(data, cost) * jacobian_norm * cost.sqrt() {
                met = true;
                break;
            }
            if iterations == options.max_iterations {
                break;
            }
            let scale = normal.diagonal().max().max(f64::MIN_POSITIVE);
            let gauss_newton = solve_damped(&normal, &gradient, REGULARISATION * scale);
            if let Some(step) = &gauss_newton {
                if step.norm() <= options.tolerance * (1.0 + q.component_div(&unit).norm()) {
                    met = true;
                    break;
                }
            }
            iterations += 1;
            let mut accepted = false;
            for _ in 0..TRIALS_PER_ITERATION {
                let step = if damping == 0.0 {
                    gauss_newton
                } else {
                    solve_damped(&normal, &gradient, damping * scale)
                };
                if let Some(step) = step {
                    trial.copy_from(&(q + step.component_mul(&unit)));
                    match self.residual_at(trial.as_slice(), lengths, model, data) {
                        Ok(trial_cost) if trial_cost < cost => {
                            q.copy_from(&trial);
                            cost = trial_cost;
                            damping *= DAMPING_DOWN;
                            if damping < DAMPING_OFF {
                                damping = 0.0;
                            }
                            accepted = true;
                            break;
                        }
                        _ => {}
                    }
                }
                damping = if damping == 0.0 {
                    DAMPING_START
                } else {
                    damping * DAMPING_UP
                };
                if damping > DAMPING_MAX {
                    break;
                }
            }
            if !accepted {
                // Stalled: no step lowers the cost. Put `data` back at the best pose.
                cost = self.residual_at(q.as_slice(), lengths, model, data)?;
                break;
            }
        }
        q_io.copy_from_slice(q.as_slice());
        Ok((met, iterations, cost))
    }

    /// ‖l(q) − target‖² with the inverse kinematics of the motion's pose vector `q` left in
    /// `data` and the residual vector in `data.fk_residual`.
    fn residual_at(&self, q: &[f64], target: &[f64], model: CableModel, data: &mut Data) -> Result<f64> {
        let pose = Pose::from_full(&expand_coordinates(self.motion(), q));
        self.inverse_kinematics_pose(&pose, model, data)?;
        let mut sum = 0.0;
        for ((residual, length), target) in data.fk_residual.iter_mut().zip(&data.lengths).zip(target) {
            *residual = length - target;
            sum += *residual * *residual;
        }
        Ok(sum)
    }

    /// JᵀJ and Jᵀr for J = ∂l/∂q (n × D) from the inverse kinematics in `data`. Row i of J
    /// is −[u_i ; (x_i − p) × u_i]ᵀ, its moment part mapped to the pose's angle rates.
    fn normal_equations<const D: usize>(&self, data: &Data) -> (SMatrix<f64, D, D>, SVector<f64, D>) {
        let coordinates = self.motion().coordinates();
        let rate_map = angular_velocity_map(&data.pose.angles);
        let mut normal = SMatrix::<f64, D, D>::zeros();
        let mut gradient = SVector::<f64, D>::zeros();
        for (i, &residual) in data.fk_residual.iter().enumerate() {
            let column = self.wrench_column(data, i);
            let moment = Vector3::new(column[3], column[4], column[5]);
            let rates = rate_map.tr_mul(&moment);
            let full = [column[0], column[1], column[2], rates.x, rates.y, rates.z];
            let row = SVector::<f64, D>::from_fn(|j, _| -full[coordinates[j]]);
            normal.syger(1.0, &row, &row, 1.0);
            gradient.axpy(residual, &row, 1.0);
        }
        normal.fill_upper_triangle_with_lower_triangle();
        (normal, gradient)
    }

    /// Starting pose for FK: the box that holds every sphere of radius l_i + |b_i| about a_i
    /// (under gravity, clipped at the highest frame anchor), sampled on a 3-point grid per
    /// axis; the sample with the smallest residual wins. Orientation starts at zero.
    pub fn initial_estimate_mut(
        &self,
        lengths: &[f64],
        model: CableModel,
        data: &mut Data,
        q_out: &mut [f64],
    ) -> Result<()> {
        data.check(self)?;
        check_vector("lengths", lengths, self.n_cables())?;
        check_length("q_out", q_out, self.dof())?;
        let motion = self.motion();
        let dims = motion.position_dim();
        let mut lower = Vector3::repeat(f64::NEG_INFINITY);
        let mut upper = Vector3::repeat(f64::INFINITY);
        for ((length, a), b) in lengths.iter().zip(self.frame_anchors()).zip(self.platform_anchors()) {
            let reach = length.abs() + b.norm();
            for k in 0..dims {
                lower[k] = lower[k].max(a[k] - reach);
                upper[k] = upper[k].min(a[k] + reach);
            }
        }
        // Cables only pull and gravity points down: a platform in equilibrium is never above
        // every frame anchor. Clipping the box there drops the mirror assembly modes.
        if self.gravity() > 0.0 {
            let vertical = motion.vertical_axis();
            let highest_anchor = self
                .frame_anchors()
                .iter()
                .map(|a| a[vertical])
                .fold(f64::NEG_INFINITY, f64::max);
            let largest_offset = self.platform_anchors().iter().map(|b| b.norm()).fold(0.0, f64::max);
            upper[vertical] = upper[vertical].min(highest_anchor + largest_offset);
        }
        let fractions = [0.5, 1.0 / 6.0, 5.0 / 6.0];
        let mut best_cost = f64::INFINITY;
        let mut best = Vector6::zeros();
        let mut candidate = Vector6::zeros();
        let count = 3usize.pow(dims as u32);
        for index in 0..count {
            let mut code = index;
            for k in 0..dims {
                let f = fractions[code % 3];
                code /= 3;
                candidate[k] = lower[k] + f * (upper[k] - lower[k]);
            }
            if let Ok(cost) = self.residual_at(candidate.as_slice(), lengths, model, data) {
                if cost < best_cost {
                    best_cost = cost;
                    best = candidate;
                }
            }
        }
        if !best_cost.is_finite() {
            return Err(CdprError::FkNoStart);
        }
        q_out.copy_from_slice(&best.as_slice()[..motion.dof()]);
        Ok(())
    }
}

/// Solves (JᵀJ + μ·I) δ = −Jᵀr by Cholesky; None when it fails or the step is not finite.
fn solve_damped<const D: usize>(
    normal: &SMatrix<f64, D, D>,
    gradient: &SVector<f64, D>,
    damping: f64,
) -> Option<SVector<f64, D>> {
    let mut system = *normal;
    for k in 0..D {
        system[(k, k)] += damping;
    }
    let step = system.cholesky()?.solve(&(-gradient));
    step.iter().all(|s| s.is_finite()).then_some(step)
}
