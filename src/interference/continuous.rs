//! The continuous check along a path: the first contact, by conservative advancement.

use super::{Detail, Interference, InterferenceData};
use crate::data::Data;
use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;

/// First contact along a path, by conservative advancement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathContact {
    /// The path parameter of the first contact: sample index plus the fraction of the step
    /// (s ∈ [0, N − 1]); None when the whole path is free.
    pub parameter: Option<f64>,
    /// Clearance evaluations spent.
    pub evaluations: usize,
}

/// Contact is declared where the clearance falls to this (m).
pub const CONTACT_TOLERANCE: f64 = 1e-9;
/// Bound on the clearance evaluations per path step.
pub const MAX_STEPS_PER_INTERVAL: usize = 10_000;

impl Interference {
    /// The first contact along the path through the (N, dof) `poses`, linearly interpolated
    /// in pose coordinates, point model. Between samples each span end moves at most
    /// |Δp| + |b_i|·Σ|Δφ| per step, so the distance of two spans changes at most by the sum of
    /// their bounds: the advancement never steps over a contact. Cable–platform penetration
    /// is checked where the clearance is evaluated (it is not a distance).
    pub fn first_contact(
        &self,
        robot: &Robot,
        poses: &[f64],
        data: &mut Data,
        scratch: &mut InterferenceData,
    ) -> Result<PathContact> {
        let dof = robot.dof();
        if dof == 0 || !poses.len().is_multiple_of(dof) || poses.is_empty() {
            return Err(CdprError::invalid(
                "poses",
                format!("expected a non-empty (N, {dof}) path"),
            ));
        }
        self.check_sizes(robot, scratch)?;
        let rows = poses.len() / dof;
        let coords = robot.motion().coordinates();
        let reach_b = robot
            .platform_anchors()
            .iter()
            .map(|b| b.norm())
            .fold(0.0, f64::max)
            .max(self.body.as_ref().map_or(0.0, |b| b.reach));
        let mut q = [0.0; 6];
        let mut evaluations = 0;
        for k in 0..rows {
            let q0 = &poses[k * dof..(k + 1) * dof];
            if k + 1 == rows {
                evaluations += 1;
                let s = self.check_mut(robot, q0, CableModel::Point, Detail::Clearance, data, scratch)?;
                if s.clearance <= CONTACT_TOLERANCE {
                    return Ok(PathContact {
                        parameter: Some(k as f64),
                        evaluations,
                    });
                }
                break;
            }
            let q1 = &poses[(k + 1) * dof..(k + 2) * dof];
            let (mut dp, mut dphi) = (0.0f64, 0.0f64);
            for (c, &index) in coords.iter().enumerate() {
                let delta = q1[c] - q0[c];
                if index < 3 {
                    dp += delta * delta;
                } else {
                    dphi += delta.abs();
                }
            }
            // Largest motion of any span end (or body point) over the whole step.
            let speed = dp.sqrt() + reach_b * dphi;
            let mut t = 0.0f64;
            let mut steps = 0;
            loop {
                for c in 0..dof {
                    q[c] = q0[c] + t * (q1[c] - q0[c]);
                }
                evaluations += 1;
                let s = self.check_mut(robot, &q[..dof], CableModel::Point, Detail::Clearance, data, scratch)?;
                if s.clearance <= CONTACT_TOLERANCE {
                    return Ok(PathContact {
                        parameter: Some(k as f64 + t),
                        evaluations,
                    });
                }
                if t >= 1.0 {
                    break;
                }
                // Two spans close by at most 2·speed per unit t.
                let dt = if speed > 0.0 { s.clearance / (2.0 * speed) } else { 1.0 };
                t = (t + dt).min(1.0);
                steps += 1;
                if steps > MAX_STEPS_PER_INTERVAL {
                    return Err(CdprError::invalid(
                        "poses",
                        format!("continuous check: no decision within {MAX_STEPS_PER_INTERVAL} steps between samples {k} and {}", k + 1),
                    ));
                }
            }
        }
        Ok(PathContact {
            parameter: None,
            evaluations,
        })
    }
}
