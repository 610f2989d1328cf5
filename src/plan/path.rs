//! The geometric path of a plan: a C² natural cubic spline through waypoints in the pose
//! coordinates, parametrised by s ∈ [0, 1] proportional to the chord length between waypoints
//! (angles unwrapped first, so a turn through ±π is the short way round).

use crate::error::{CdprError, Result};
use crate::model::Motion;

/// Largest number of waypoints (a trajectory of 1000 s at 10 kHz).
pub const MAX_WAYPOINTS: usize = 10_000_001;

/// A C² cubic spline q(s), s ∈ [0, 1], through K ≥ 2 waypoints (natural ends: q″ = 0 at s = 0
/// and s = 1). Knots s_k are the cumulative chord lengths ‖q_k − q_{k−1}‖₂ over all pose
/// coordinates, divided by their total.
#[derive(Clone, Debug, PartialEq)]
pub struct SplinePath {
    dof: usize,
    /// K knots, s_0 = 0, s_{K−1} = 1, strictly increasing.
    knots: Vec<f64>,
    /// K × dof values (row-major, angles unwrapped).
    values: Vec<f64>,
    /// K × dof second derivatives at the knots.
    second: Vec<f64>,
}

impl SplinePath {
    /// The spline through `waypoints` (K × dof, row-major) of a robot of `motion`. Errors: a
    /// NaN or infinite entry, fewer than 2 waypoints, two consecutive waypoints that coincide
    /// (the knots would not increase), more than [`MAX_WAYPOINTS`].
    pub fn new(motion: Motion, waypoints: &[f64]) -> Result<SplinePath> {
        let dof = motion.dof();
        if !waypoints.len().is_multiple_of(dof) {
            return Err(CdprError::invalid(
                "path",
                format!("expected (K, {dof}) waypoints, got {} values", waypoints.len()),
            ));
        }
        let count = waypoints.len() / dof;
        if count < 2 {
            return Err(CdprError::invalid(
                "path",
                format!("needs at least 2 waypoints, got {count}"),
            ));
        }
        if count > MAX_WAYPOINTS {
            return Err(CdprError::invalid(
                "path",
                format!("at most {MAX_WAYPOINTS} waypoints, got {count}"),
            ));
        }
        if let Some(k) = waypoints.iter().position(|v| !v.is_finite()) {
            return Err(CdprError::invalid(
                "path",
                format!("waypoint {}, coordinate {} is {}", k / dof, k % dof, waypoints[k]),
            ));
        }
        let mut values = waypoints.to_vec();
        // Unwrap the angles: each step is taken the short way round.
        for (j, &index) in motion.coordinates().iter().enumerate() {
            if index < 3 {
                continue;
            }
            for k in 1..count {
                let previous = values[(k - 1) * dof + j];
                let step = crate::pose::wrap_angle(values[k * dof + j] - previous);
                values[k * dof + j] = previous + step;
            }
        }
        let mut knots = vec![0.0; count];
        for k in 1..count {
            let chord: f64 = (0..dof)
                .map(|j| (values[k * dof + j] - values[(k - 1) * dof + j]).powi(2))
                .sum::<f64>()
                .sqrt();
            if !(chord > 0.0) {
                return Err(CdprError::invalid(
                    "path",
                    format!(
                        "waypoints {} and {k} coincide: the path parameter would not increase",
                        k - 1
                    ),
                ));
            }
            knots[k] = knots[k - 1] + chord;
        }
        let total = knots[count - 1];
        if !total.is_finite() {
            return Err(CdprError::invalid(
                "path",
                "the path is too long (its length overflows)",
            ));
        }
        for (k, knot) in knots.iter_mut().enumerate() {
            *knot = if k + 1 == count { 1.0 } else { *knot / total };
        }
        if let Some(k) = knots.windows(2).position(|w| w[1] <= w[0]) {
            return Err(CdprError::invalid(
                "path",
                format!("waypoints {k} and {} are too close to tell apart along the path", k + 1),
            ));
        }
        let second = natural_second_derivatives(&knots, &values, dof);
        Ok(SplinePath {
            dof,
            knots,
            values,
            second,
        })
    }

    /// Pose coordinates per point.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The knots s_k (one per waypoint).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The waypoints (K × dof, angles unwrapped).
    pub fn waypoints(&self) -> &[f64] {
        &self.values
    }

    /// q(s), q′(s) = dq/ds and q″(s) = d²q/ds² (each of length dof) at s, clamped to [0, 1].
    pub fn evaluate(&self, s: f64, q: &mut [f64], dq: &mut [f64], ddq: &mut [f64]) {
        let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
        let count = self.knots.len();
        // The interval [s_k, s_{k+1}] holding s.
        let k = match self.knots.partition_point(|&knot| knot <= s) {
            0 => 0,
            p => (p - 1).min(count - 2),
        };
        let (s0, s1) = (self.knots[k], self.knots[k + 1]);
        let h = s1 - s0;
        let (a, b) = (s1 - s, s - s0);
        let dof = self.dof;
        for j in 0..dof {
            let (y0, y1) = (self.values[k * dof + j], self.values[(k + 1) * dof + j]);
            let (m0, m1) = (self.second[k * dof + j], self.second[(k + 1) * dof + j]);
            let c0 = y0 / h - m0 * h / 6.0;
            let c1 = y1 / h - m1 * h / 6.0;
            q[j] = m0 * a * a * a / (6.0 * h) + m1 * b * b * b / (6.0 * h) + c0 * a + c1 * b;
            dq[j] = -m0 * a * a / (2.0 * h) + m1 * b * b / (2.0 * h) - c0 + c1;
            ddq[j] = (m0 * a + m1 * b) / h;
        }
    }
}

/// Second derivatives of the natural cubic spline through (knots, values): the tridiagonal
/// system h_{k−1}·M_{k−1} + 2(h_{k−1} + h_k)·M_k + h_k·M_{k+1} = 6·(Δ_k − Δ_{k−1}), M_0 = M_{K−1} = 0,
/// solved by the Thomas algorithm (diagonally dominant, so stable without pivoting).
fn natural_second_derivatives(knots: &[f64], values: &[f64], dof: usize) -> Vec<f64> {
    let count = knots.len();
    let mut second = vec![0.0; count * dof];
    if count < 3 {
        return second;
    }
    let inner = count - 2;
    let mut diag = vec![0.0; inner];
    let mut upper = vec![0.0; inner];
    let mut rhs = vec![0.0; inner];
    for j in 0..dof {
        for r in 0..inner {
            let k = r + 1;
            let (h0, h1) = (knots[k] - knots[k - 1], knots[k + 1] - knots[k]);
            let slope0 = (values[k * dof + j] - values[(k - 1) * dof + j]) / h0;
            let slope1 = (values[(k + 1) * dof + j] - values[k * dof + j]) / h1;
            diag[r] = 2.0 * (h0 + h1);
            upper[r] = h1;
            rhs[r] = 6.0 * (slope1 - slope0);
            if r > 0 {
                let factor = h0 / diag[r - 1];
                diag[r] -= factor * upper[r - 1];
                rhs[r] -= factor * rhs[r - 1];
            }
        }
        for r in (0..inner).rev() {
            let next = if r + 1 < inner { second[(r + 2) * dof + j] } else { 0.0 };
            second[(r + 1) * dof + j] = (rhs[r] - upper[r] * next) / diag[r];
        }
    }
    second
}
