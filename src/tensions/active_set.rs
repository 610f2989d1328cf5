//! Dual active-set method of Goldfarb & Idnani (1983) for the least-distance problem in the
//! null space: minimise ½‖λ − λ*‖² subject to `lo_i ≤ n_iᵀλ ≤ hi_i`, where `n_i` is row i of the
//! orthonormal null basis N (n × d). With the identity Hessian the method keeps `J` (d × d,
//! orthogonal) and `R` (upper triangular) with `N_active = J·[R; 0]`, updated by Givens rotations.
//!
//! Constraint `2i` is `n_iᵀλ ≥ lo_i`, constraint `2i + 1` is `−n_iᵀλ ≥ −hi_i`.

use super::householder::norm2;
use crate::scratch::scratch;

/// A new constraint whose normal leaves less than this (relative) component outside the span of
/// the active normals counts as linearly dependent on them.
const DEPENDENT_RTOL: f64 = 1e-12;

pub(super) enum DualOutcome {
    /// `x` is the constrained minimiser.
    Optimal,
    /// A violated constraint is a non-positive combination of active ones: the dual is unbounded
    /// and the constraints have no common point (Farkas).
    Infeasible,
    IterationLimit,
}

scratch! {
    #[derive(Clone, Debug)]
    pub(super) struct DualWorkspace;
    pub(super) fn new(max_n);
    j, r: Vec<f64> = vec![0.0; max_n * max_n];
    active: Vec<usize> = vec![0; max_n];
    dual, normal, d_vec, z, r_step: Vec<f64> = vec![0.0; max_n];
}

/// The constraints of one problem, read from the workspace of the caller.
pub(super) struct NullSpaceBounds<'a> {
    pub null_basis: &'a [f64],
    pub n: usize,
    pub d: usize,
    pub lo: &'a [f64],
    pub hi: &'a [f64],
    /// The absolute bounds, for the tolerance of each constraint.
    pub t_min: &'a [f64],
    pub t_max: &'a [f64],
    /// Constraint c holds when violated by at most `tol_scale` times its bound's tolerance.
    pub tol_scale: f64,
    /// Rows of N shorter than this are skipped (the caller checks those cables).
    pub row_tiny: f64,
}

impl NullSpaceBounds<'_> {
    pub(super) fn row_dot(&self, i: usize, x: &[f64]) -> f64 {
        (0..self.d).map(|k| self.null_basis[i + k * self.n] * x[k]).sum()
    }

    pub(super) fn row_norm(&self, i: usize) -> f64 {
        (0..self.d)
            .map(|k| self.null_basis[i + k * self.n].powi(2))
            .sum::<f64>()
            .sqrt()
    }

    /// Slack of constraint `c` at `x` (negative when violated).
    fn slack(&self, c: usize, x: &[f64]) -> f64 {
        let i = c / 2;
        let v = self.row_dot(i, x);
        if c & 1 == 0 {
            v - self.lo[i]
        } else {
            self.hi[i] - v
        }
    }

    /// The tolerance of constraint `c` (infinite for an infinite bound).
    pub(super) fn tol(&self, c: usize) -> f64 {
        let i = c / 2;
        let bound = if c & 1 == 0 { self.t_min[i] } else { self.t_max[i] };
        self.tol_scale * super::bound_tol(bound)
    }

    /// The most violated constraint (by more than its tolerance) and its slack.
    fn most_violated(&self, x: &[f64]) -> Option<(usize, f64)> {
        let mut worst: Option<(usize, f64)> = None;
        for i in 0..self.n {
            if self.row_norm(i) <= self.row_tiny {
                continue;
            }
            for c in [2 * i, 2 * i + 1] {
                let s = self.slack(c, x);
                if s < -self.tol(c) && worst.is_none_or(|(_, ws)| s < ws) {
                    worst = Some((c, s));
                }
            }
        }
        worst
    }
}

impl DualWorkspace {
    /// Solves the problem from the unconstrained minimiser `x = λ*` (in/out, length d).
    /// Returns the outcome and the number of active-set changes (adds + drops).
    pub(super) fn solve(
        &mut self,
        bounds: &NullSpaceBounds<'_>,
        x: &mut [f64],
        max_iterations: usize,
    ) -> (DualOutcome, usize) {
        let d = bounds.d;
        let jm = &mut self.j[..d * d];
        jm.fill(0.0);
        for k in 0..d {
            jm[k + k * d] = 1.0;
        }
        let mut q = 0; // number of active constraints
        let mut iterations = 0;
        loop {
            let Some((p, mut slack_p)) = bounds.most_violated(x) else {
                return (DualOutcome::Optimal, iterations);
            };
            let sign = if p & 1 == 0 { 1.0 } else { -1.0 };
            for k in 0..d {
                self.normal[k] = sign * bounds.null_basis[p / 2 + k * bounds.n];
            }
            let normal_norm = norm2(&self.normal[..d]);
            let mut dual_p = 0.0;
            loop {
                if iterations >= max_iterations {
                    return (DualOutcome::IterationLimit, iterations);
                }
                iterations += 1;
                self.step_directions(d, q);
                let z_dot_normal: f64 = self.d_vec[q..d].iter().map(|v| v * v).sum();
                // Largest dual step keeping the active multipliers non-negative.
                let mut dual_step = f64::INFINITY;
                let mut drop_at = None;
                for k in 0..q {
                    if self.r_step[k] > 0.0 {
                        let ratio = self.dual[k] / self.r_step[k];
                        if ratio < dual_step {
                            dual_step = ratio;
                            drop_at = Some(k);
                        }
                    }
                }
                let dependent = z_dot_normal.sqrt() <= DEPENDENT_RTOL * normal_norm;
                let primal_step = if dependent {
                    f64::INFINITY
                } else {
                    (-slack_p).max(0.0) / z_dot_normal
                };
                let step = primal_step.min(dual_step);
                if !step.is_finite() {
                    // No primal direction and no multiplier limits the dual ray.
                    return (DualOutcome::Infeasible, iterations);
                }
                if !dependent {
                    for (xk, zk) in x[..d].iter_mut().zip(&self.z[..d]) {
                        *xk += step * zk;
                    }
                }
                for k in 0..q {
                    self.dual[k] = (self.dual[k] - step * self.r_step[k]).max(0.0);
                }
                dual_p += step;
                if primal_step <= dual_step {
                    self.add_constraint(d, q, p, dual_p);
                    q += 1;
                    break;
                }
                if let Some(k) = drop_at {
                    self.drop_constraint(d, q, k);
                    q -= 1;
                }
                slack_p = bounds.slack(p, x);
            }
        }
    }

    /// From `normal`: `d_vec = Jᵀ·normal`, primal direction `z = J₂·J₂ᵀ·normal` and the dual
    /// direction `r_step = R⁻¹·J₁ᵀ·normal` (J₁ = first q columns of J).
    fn step_directions(&mut self, d: usize, q: usize) {
        let jm = &self.j[..d * d];
        for c in 0..d {
            self.d_vec[c] = (0..d).map(|l| jm[l + c * d] * self.normal[l]).sum();
        }
        for l in 0..d {
            self.z[l] = (q..d).map(|c| jm[l + c * d] * self.d_vec[c]).sum();
        }
        let rm = &self.r[..d * d];
        for i in (0..q).rev() {
            let mut s = self.d_vec[i];
            for l in i + 1..q {
                s -= rm[i + l * d] * self.r_step[l];
            }
            self.r_step[i] = s / rm[i + i * d];
        }
    }

    /// Appends constraint `p` (its `d_vec` is current) to the active set of size `q`.
    fn add_constraint(&mut self, d: usize, q: usize, p: usize, dual_p: f64) {
        for i in (q + 1..d).rev() {
            let (a, b) = (self.d_vec[i - 1], self.d_vec[i]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            self.d_vec[i - 1] = h;
            self.d_vec[i] = 0.0;
            rotate_columns(&mut self.j[..d * d], d, i - 1, c, s);
        }
        for i in 0..d {
            self.r[i + q * d] = if i <= q { self.d_vec[i] } else { 0.0 };
        }
        self.active[q] = p;
        self.dual[q] = dual_p;
    }

    /// Removes the active constraint at position `k` of an active set of size `q`.
    fn drop_constraint(&mut self, d: usize, q: usize, k: usize) {
        for col in k..q - 1 {
            for i in 0..d {
                self.r[i + col * d] = self.r[i + (col + 1) * d];
            }
            self.active[col] = self.active[col + 1];
            self.dual[col] = self.dual[col + 1];
        }
        let q_new = q - 1;
        for jc in k..q_new {
            let (a, b) = (self.r[jc + jc * d], self.r[jc + 1 + jc * d]);
            if b == 0.0 {
                continue;
            }
            let h = a.hypot(b);
            let (c, s) = (a / h, b / h);
            for col in jc..q_new {
                let (x, y) = (self.r[jc + col * d], self.r[jc + 1 + col * d]);
                self.r[jc + col * d] = c * x + s * y;
                self.r[jc + 1 + col * d] = -s * x + c * y;
            }
            self.r[jc + 1 + jc * d] = 0.0;
            rotate_columns(&mut self.j[..d * d], d, jc, c, s);
        }
        for i in 0..d {
            self.r[i + q_new * d] = 0.0;
        }
    }
}

/// `J ← J·Gᵀ` for the rotation G = [[c, s], [−s, c]] acting on columns `i`, `i + 1`.
fn rotate_columns(j: &mut [f64], d: usize, i: usize, c: f64, s: f64) {
    for l in 0..d {
        let (x, y) = (j[l + i * d], j[l + (i + 1) * d]);
        j[l + i * d] = c * x + s * y;
        j[l + (i + 1) * d] = -s * x + c * y;
    }
}
