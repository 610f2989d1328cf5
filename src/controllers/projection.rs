//! The feasible wrench closest to an infeasible one: bounded least squares on the tensions,
//!
//!   minimise Σ_k W_k·(A·t − w)_k²  over  t_min ≤ t ≤ t_max,
//!
//! with W a diagonal weight per wrench row (for the controllers, 1 for force rows and 1/L² for
//! moment rows, L the robot's size: [`wrench_weights`]). The weighted wrench A·t of a minimiser
//! is unique (the objective is strictly convex in it); the tensions are not when n > m, so a
//! regularisation μ·‖t − t_ref‖² with μ = [`REGULARISATION`]·max_j (AᵀWA)_jj picks the minimiser
//! nearest the reference t_ref (the start).
//!
//! Solver: a primal active-set method on the box-constrained quadratic program (each iteration
//! one Cholesky factorisation of the free block), at most [`max_iterations`] iterations.
//! Allocation-free after [`ProjectionWorkspace::new`]. Whatever happens, the tensions returned
//! lie within the bounds.
#![allow(clippy::needless_range_loop)]

use crate::model::Robot;
use crate::scratch::scratch;

/// Relative weight of the tie-breaking term μ·‖t − t_ref‖².
pub const REGULARISATION: f64 = 1e-12;

/// The iteration cap for n cables: 4·n + 20 active-set changes.
pub fn max_iterations(n: usize) -> usize {
    4 * n + 20
}

/// Outcome of [`project`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectionReport {
    /// The optimality conditions (KKT) hold at the returned tensions.
    pub converged: bool,
    /// Active-set changes taken.
    pub iterations: usize,
    /// √(Σ_k W_k·(A·t − w)_k²) at the returned tensions.
    pub residual: f64,
}

scratch! {
    /// Scratch of [`project`] for up to `max_m` rows and `max_n` cables.
    #[derive(Clone, Debug)]
    pub struct ProjectionWorkspace;
    pub fn new(max_m, max_n);
    max_m: usize = max_m;
    max_n: usize = max_n;
    // q: Q = AᵀWA + μI, n × n column-major; chol: the Cholesky factor of the free block.
    q, chol: Vec<f64> = vec![0.0; max_n * max_n];
    // c = AᵀWw + μ·t_ref.
    c, rhs, x, t_ref: Vec<f64> = vec![0.0; max_n];
    // −1: at the lower bound, +1: at the upper bound, 0: free.
    state: Vec<i8> = vec![0; max_n];
    free: Vec<usize> = vec![0; max_n];
}

impl ProjectionWorkspace {
    pub fn max_m(&self) -> usize {
        self.max_m
    }

    pub fn max_n(&self) -> usize {
        self.max_n
    }
}

/// The wrench-row weights of the controllers' projection: 1 for force rows, 1/L² for moment
/// rows, with L the largest distance of a frame anchor from the anchors' centroid (m).
pub fn wrench_weights(robot: &Robot, out: &mut [f64]) {
    let anchors = robot.frame_anchors();
    let centroid = anchors.iter().fold(nalgebra::Vector3::zeros(), |s, a| s + a) / anchors.len().max(1) as f64;
    let size = anchors.iter().map(|a| (a - centroid).norm()).fold(0.0_f64, f64::max);
    let size = if size > 0.0 && size.is_finite() { size } else { 1.0 };
    for (w, &index) in out.iter_mut().zip(robot.motion().coordinates()) {
        *w = if index < 3 { 1.0 } else { 1.0 / (size * size) };
    }
}

/// Bounded weighted least squares (module doc). `a` is m × n column-major, `w` and `weights`
/// (each > 0) have m entries, `t_min`, `t_max` and `t` n (`t_max` may be infinite, `t_min`
/// finite). `t` holds the start on entry (clamped into the bounds first; it is also t_ref) and
/// the answer on return. The caller checks sizes and finiteness; with m or n beyond the
/// workspace nothing is solved (`converged` false, `t` clamped). Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn project(
    a: &[f64],
    m: usize,
    w: &[f64],
    weights: &[f64],
    t_min: &[f64],
    t_max: &[f64],
    ws: &mut ProjectionWorkspace,
    t: &mut [f64],
) -> ProjectionReport {
    let n = t.len();
    for i in 0..n {
        t[i] = t[i].clamp(t_min[i], t_max[i]);
    }
    if m > ws.max_m || n > ws.max_n || a.len() < m * n || w.len() < m || weights.len() < m {
        return ProjectionReport {
            converged: false,
            iterations: 0,
            residual: weighted_residual(a, m, w, weights, t),
        };
    }
    // Q = AᵀWA, c = AᵀWw.
    let mut diag_max = 0.0_f64;
    for j in 0..n {
        for i in 0..=j {
            let v: f64 = (0..m).map(|k| a[k + i * m] * weights[k] * a[k + j * m]).sum();
            ws.q[i + j * n] = v;
            ws.q[j + i * n] = v;
        }
        diag_max = diag_max.max(ws.q[j + j * n]);
        ws.c[j] = (0..m).map(|k| a[k + j * m] * weights[k] * w[k]).sum();
    }
    let mu = REGULARISATION * diag_max.max(f64::MIN_POSITIVE);
    ws.t_ref[..n].copy_from_slice(t);
    for j in 0..n {
        ws.q[j + j * n] += mu;
        ws.c[j] += mu * t[j];
    }
    let scale = 1.0 + ws.c[..n].iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let kkt_tol = 1e-11 * scale;
    for i in 0..n {
        ws.state[i] = if t[i] <= t_min[i] {
            -1
        } else if t[i] >= t_max[i] {
            1
        } else {
            0
        };
    }
    let cap = max_iterations(n);
    let mut iterations = 0;
    let mut converged = false;
    while iterations <= cap {
        // The minimiser over the free variables with the others held at their bounds.
        let nf = free_minimiser(ws, n, t);
        let inside = (0..nf).all(|k| {
            let i = ws.free[k];
            ws.x[k] >= t_min[i] && ws.x[k] <= t_max[i]
        });
        if inside {
            for k in 0..nf {
                t[ws.free[k]] = ws.x[k];
            }
            // Multipliers of the fixed variables: the gradient g = Q·t − c.
            let mut worst = (kkt_tol, usize::MAX);
            for i in 0..n {
                if ws.state[i] == 0 {
                    continue;
                }
                let g: f64 = (0..n).map(|j| ws.q[i + j * n] * t[j]).sum::<f64>() - ws.c[i];
                // At the lower bound g must be ≥ 0, at the upper bound ≤ 0.
                let violation = if ws.state[i] < 0 { -g } else { g };
                if violation > worst.0 {
                    worst = (violation, i);
                }
            }
            if worst.1 == usize::MAX {
                converged = true;
                break;
            }
            ws.state[worst.1] = 0;
        } else {
            // Step from t towards x until the first free variable meets its bound.
            let (mut alpha, mut blocking) = (1.0_f64, usize::MAX);
            for k in 0..nf {
                let i = ws.free[k];
                let d = ws.x[k] - t[i];
                let step = if ws.x[k] < t_min[i] && d < 0.0 {
                    (t_min[i] - t[i]) / d
                } else if ws.x[k] > t_max[i] && d > 0.0 {
                    (t_max[i] - t[i]) / d
                } else {
                    continue;
                };
                if step < alpha {
                    alpha = step;
                    blocking = k;
                }
            }
            let alpha = alpha.clamp(0.0, 1.0);
            for k in 0..nf {
                let i = ws.free[k];
                t[i] = (t[i] + alpha * (ws.x[k] - t[i])).clamp(t_min[i], t_max[i]);
            }
            if blocking != usize::MAX {
                let i = ws.free[blocking];
                if ws.x[blocking] < t_min[i] {
                    t[i] = t_min[i];
                    ws.state[i] = -1;
                } else {
                    t[i] = t_max[i];
                    ws.state[i] = 1;
                }
            }
        }
        iterations += 1;
    }
    for i in 0..n {
        t[i] = t[i].clamp(t_min[i], t_max[i]);
    }
    ProjectionReport {
        converged,
        iterations,
        residual: weighted_residual(a, m, w, weights, t),
    }
}

/// Solves Q_FF·x = c_F − Q_FB·t_B for the free set F (into `ws.free`, `ws.x`); returns |F|.
fn free_minimiser(ws: &mut ProjectionWorkspace, n: usize, t: &[f64]) -> usize {
    let mut nf = 0;
    for i in 0..n {
        if ws.state[i] == 0 {
            ws.free[nf] = i;
            nf += 1;
        }
    }
    for r in 0..nf {
        let i = ws.free[r];
        let mut v = ws.c[i];
        for j in 0..n {
            if ws.state[j] != 0 {
                v -= ws.q[i + j * n] * t[j];
            }
        }
        ws.rhs[r] = v;
        for s in 0..nf {
            ws.chol[r + s * nf] = ws.q[i + ws.free[s] * n];
        }
    }
    // Cholesky L·Lᵀ in the lower triangle (Q_FF is positive definite: μ > 0).
    for j in 0..nf {
        let mut d = ws.chol[j + j * nf];
        for k in 0..j {
            d -= ws.chol[j + k * nf] * ws.chol[j + k * nf];
        }
        let d = d.max(f64::MIN_POSITIVE).sqrt();
        ws.chol[j + j * nf] = d;
        for i in j + 1..nf {
            let mut v = ws.chol[i + j * nf];
            for k in 0..j {
                v -= ws.chol[i + k * nf] * ws.chol[j + k * nf];
            }
            ws.chol[i + j * nf] = v / d;
        }
    }
    for i in 0..nf {
        let mut v = ws.rhs[i];
        for k in 0..i {
            v -= ws.chol[i + k * nf] * ws.x[k];
        }
        ws.x[i] = v / ws.chol[i + i * nf];
    }
    for i in (0..nf).rev() {
        let mut v = ws.x[i];
        for k in i + 1..nf {
            v -= ws.chol[k + i * nf] * ws.x[k];
        }
        ws.x[i] = v / ws.chol[i + i * nf];
    }
    nf
}

/// √(Σ_k W_k·(A·t − w)_k²).
pub fn weighted_residual(a: &[f64], m: usize, w: &[f64], weights: &[f64], t: &[f64]) -> f64 {
    let n = t.len();
    if a.len() < m * n || w.len() < m || weights.len() < m {
        return f64::NAN;
    }
    (0..m)
        .map(|k| {
            let r: f64 = (0..n).map(|j| a[k + j * m] * t[j]).sum::<f64>() - w[k];
            weights[k] * r * r
        })
        .sum::<f64>()
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The reference: cyclic coordinate descent on the unregularised problem (each coordinate
    /// minimised exactly and clamped), run to convergence.
    #[test]
    fn box_least_squares_matches_coordinate_descent() {
        let mut rng = crate::splitmix::SplitMix64(7);
        for case in 0..200 {
            let (m, n) = (1 + case % 6, 1 + case % 6 + case % 4);
            let a: Vec<f64> = (0..m * n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let w: Vec<f64> = (0..m).map(|_| rng.uniform(-5.0, 5.0)).collect();
            let weights: Vec<f64> = (0..m).map(|_| rng.uniform(0.2, 2.0)).collect();
            let t_min: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 1.0)).collect();
            let t_max: Vec<f64> = t_min.iter().map(|lo| lo + rng.uniform(0.1, 3.0)).collect();
            let mut ws = ProjectionWorkspace::new(6, 12);
            let mut t: Vec<f64> = (0..n).map(|i| 0.5 * (t_min[i] + t_max[i])).collect();
            let report = project(&a, m, &w, &weights, &t_min, &t_max, &mut ws, &mut t);
            assert!(report.converged, "case {case}: {report:?}");
            for i in 0..n {
                assert!(t[i] >= t_min[i] && t[i] <= t_max[i]);
            }
            let q = |i: usize, j: usize| (0..m).map(|k| a[k + i * m] * weights[k] * a[k + j * m]).sum::<f64>();
            let c: Vec<f64> = (0..n)
                .map(|j| (0..m).map(|k| a[k + j * m] * weights[k] * w[k]).sum())
                .collect();
            let qm: Vec<f64> = (0..n * n).map(|k| q(k % n, k / n)).collect();
            let mut r: Vec<f64> = (0..n).map(|i| 0.5 * (t_min[i] + t_max[i])).collect();
            for _ in 0..20_000 {
                for j in 0..n {
                    let g: f64 = (0..n).map(|l| qm[j + l * n] * r[l]).sum::<f64>() - c[j];
                    r[j] = (r[j] - g / qm[j + j * n]).clamp(t_min[j], t_max[j]);
                }
            }
            let reference = weighted_residual(&a, m, &w, &weights, &r);
            assert!(
                report.residual <= reference + 1e-8 * (1.0 + reference),
                "case {case}: {} > {reference}",
                report.residual
            );
            assert!(report.residual >= reference - 1e-6 * (1.0 + reference));
        }
    }
}
