//! Pose restarts: a sample whose pose sits in the wrong basin of its own cable lengths (FK's
//! other assembly mode, or a local minimum in the orientation of a small platform) keeps a
//! large residual that no joint step removes, and drags the geometry to a wrong local minimum.
//!
//! After the start (FK of the nominal robot) and after each Levenberg–Marquardt run, every
//! sample whose objective is far above the median sample's is re-solved in its own pose
//! coordinates, with the geometry held, from a fixed set of starts (its neighbours' poses, the
//! orientation turned by ±0.5 rad about each axis and to the corners of a ±0.4 rad box, the
//! position shifted by a quarter of the frame along each axis). A pose that lowers the
//! sample's objective replaces it, which lowers the whole objective, so the joint iteration
//! resumes from a strictly better point: the restarts cannot cycle. No allocation.

use super::Calibrator;
use crate::calibration::geometry::cable_jacobian;
use crate::calibration::linalg;
use crate::pose::{expand_coordinates, Pose};

/// A sample is re-solved when its objective exceeds this multiple of the median sample's.
/// With r = n − dof redundant readings a sample's cost is σ²·χ²(r); the median of χ²(2) is
/// 1.39, and P(χ²(2) > 10·1.39) < 0.1 %, so a well-placed sample is rarely searched.
const SUSPICIOUS: f64 = 10.0;
/// Bound on the restarts of one solve (each one strictly lowers the objective).
pub(super) const MAX_RESTARTS: usize = 20;
/// Iterations of the per-sample pose solve.
const POSE_ITERATIONS: usize = 40;
/// Relative decrease of a sample's objective that counts as an improvement.
const IMPROVEMENT: f64 = 1e-6;

impl Calibrator {
    /// Objective s²·Σρ of sample k at the full pose `q` (dof coordinates) with the current
    /// geometry, and, when `jacobian`, the IRLS normal matrix and gradient in the sample's
    /// unknown coordinates. None when the geometry is undefined there.
    fn sample_model(&self, k: usize, q: &[f64; 6], normal: Option<(&mut [f64; 36], &mut [f64; 6])>) -> Option<f64> {
        let n = self.n;
        let dof = self.dof;
        let values = &self.current.values;
        let pose = Pose::from_full(&expand_coordinates(self.robot.motion(), &q[..dof]));
        let mut objective = 0.0;
        let mut system = normal;
        if let Some((v, g)) = system.as_mut() {
            v.fill(0.0);
            g.fill(0.0);
        }
        for i in 0..n {
            let jac = cable_jacobian(&self.robot, self.options.model, i, &values.cable(i), &pose).ok()?;
            let reading = self.readings[k * n + i];
            let r = match self.reference {
                Some(_) => values.gains[i] * reading - jac.length + self.current.reference_lengths[i],
                None => values.gains[i] * reading - jac.length - values.offsets[i],
            };
            let (rho, w) = self.options.loss.eval(r, self.options.loss_scale);
            objective += rho;
            if let Some((v, g)) = system.as_mut() {
                let mut row = [0.0; 6];
                let mut d = 0;
                for j in 0..dof {
                    if self.pose_free[k][j] {
                        row[d] = -jac.d_pose[j];
                        d += 1;
                    }
                }
                for a in 0..d {
                    g[a] += w * row[a] * r;
                    for b in 0..d {
                        v[a * 6 + b] += w * row[a] * row[b];
                    }
                }
            }
        }
        objective.is_finite().then_some(objective)
    }

    /// Levenberg–Marquardt in sample k's unknown coordinates from `q` (updated in place);
    /// returns the objective there.
    fn refine_pose(&self, k: usize, q: &mut [f64; 6]) -> Option<f64> {
        let d = self.pose_dim[k];
        let mut v = [0.0; 36];
        let mut g = [0.0; 6];
        let mut objective = self.sample_model(k, q, Some((&mut v, &mut g)))?;
        let mut damping = 1e-4;
        for _ in 0..POSE_ITERATIONS {
            let mut system = v;
            let vmax = (0..d).fold(0.0f64, |m, a| m.max(v[a * 6 + a]));
            for a in 0..d {
                system[a * 6 + a] += damping * v[a * 6 + a].max(1e-12 * vmax);
            }
            if !linalg::cholesky_small(&mut system, d) {
                damping *= 4.0;
                continue;
            }
            let mut step = g;
            linalg::cholesky_solve_small(&system, d, &mut step);
            let mut trial = *q;
            let mut a = 0;
            for j in 0..self.dof {
                if self.pose_free[k][j] {
                    trial[j] -= step[a];
                    a += 1;
                }
            }
            match self.sample_model(k, &trial, None) {
                Some(value) if value < objective => {
                    let decrease = objective - value;
                    *q = trial;
                    objective = self.sample_model(k, q, Some((&mut v, &mut g)))?;
                    damping = (damping / 3.0).max(1e-12);
                    if decrease <= 1e-14 * objective {
                        break;
                    }
                }
                _ => {
                    damping *= 4.0;
                    if damping > 1e12 {
                        break;
                    }
                }
            }
        }
        Some(objective)
    }

    /// Re-solves every suspicious sample's pose from the fixed starts; returns how many
    /// samples moved (each to a pose with a lower objective, the geometry held).
    pub(super) fn repose(&mut self) -> usize {
        let n = self.n;
        let dof = self.dof;
        let motion = self.robot.motion();
        let redundant = n > dof;
        if self.samples == 0 {
            return 0;
        }
        // Per-sample objectives and their median.
        for k in 0..self.samples {
            let mut c = 0.0;
            for i in 0..n {
                let r = self.current.residuals[k * n + i];
                c += self.options.loss.eval(r, self.options.loss_scale).0;
            }
            self.sample_cost[k] = c;
            self.sample_order[k] = c;
        }
        let middle = self.samples / 2;
        let median = *self.sample_order.select_nth_unstable_by(middle, f64::total_cmp).1;
        let scale = self.length_scale();
        let floor = (1e3 * f64::EPSILON * scale).powi(2) * n as f64;
        let threshold = (SUSPICIOUS * median).max(floor);
        // Start offsets: a quarter of the frame's extent along each axis.
        let pd = motion.position_dim();
        let mut extent = [0.0f64; 3];
        for a in 0..pd {
            let (lo, hi) = self
                .current
                .values
                .frame
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                    (l.min(p[a]), h.max(p[a]))
                });
            extent[a] = 0.25 * (hi - lo);
        }
        let coordinates = motion.coordinates();
        let mut moved = 0;
        for k in 0..self.samples {
            if self.pose_dim[k] == 0 || !redundant && self.sample_cost[k] <= floor {
                continue;
            }
            if self.sample_cost[k] <= threshold {
                continue;
            }
            let mut current = [0.0; 6];
            current[..dof].copy_from_slice(&self.current.poses[k * dof..(k + 1) * dof]);
            let mut best = current;
            let Some(mut best_objective) = self.refine_pose(k, &mut best) else {
                continue;
            };
            let reference_objective = self.sample_cost[k];
            let mut try_start = |calibrator: &Calibrator, mut start: [f64; 6]| {
                // Known coordinates stay as given.
                for j in 0..dof {
                    if !calibrator.pose_free[k][j] {
                        start[j] = current[j];
                    }
                }
                if let Some(value) = calibrator.refine_pose(k, &mut start) {
                    if value < best_objective {
                        best_objective = value;
                        best = start;
                    }
                }
            };
            // The neighbours' poses (samples taken along a path).
            for other in [k.wrapping_sub(1), k + 1] {
                if other < self.samples {
                    let mut start = [0.0; 6];
                    start[..dof].copy_from_slice(&self.current.poses[other * dof..(other + 1) * dof]);
                    try_start(self, start);
                }
            }
            // Turned orientations and shifted positions.
            let mut rotation_count = 0;
            let mut rotation_slots = [0usize; 3];
            for (slot, &index) in coordinates.iter().enumerate() {
                if index >= 3 {
                    rotation_slots[rotation_count] = slot;
                    rotation_count += 1;
                }
            }
            for r in 0..rotation_count {
                for sign in [-1.0, 1.0] {
                    let mut start = current;
                    start[rotation_slots[r]] += sign * 0.5;
                    try_start(self, start);
                }
            }
            if rotation_count > 1 {
                for corner in 0..(1usize << rotation_count) {
                    let mut start = current;
                    for r in 0..rotation_count {
                        start[rotation_slots[r]] = if corner >> r & 1 == 1 { 0.4 } else { -0.4 };
                    }
                    try_start(self, start);
                }
            }
            for (slot, &index) in coordinates.iter().enumerate() {
                if index < 3 {
                    for sign in [-1.0, 1.0] {
                        let mut start = current;
                        start[slot] += sign * extent[index];
                        try_start(self, start);
                    }
                }
            }
            if best_objective < reference_objective * (1.0 - IMPROVEMENT) {
                self.current.poses[k * dof..(k + 1) * dof].copy_from_slice(&best[..dof]);
                moved += 1;
            }
        }
        moved
    }
}
