//! Task-space impedance about the reference: the cables exert
//!
//!   w = required_wrench(q̂, q̇̂, q̈_ref) + K·(q_ref − q̂) + D·(q̇_ref − q̇̂)
//!
//! (K, D: dof × dof in the motion's coordinates and wrench rows; angle errors wrapped), with the
//! tensions of the exact distribution nearest the pretension t₀: t = t_w + N·Nᵀ(t₀ − t_w), so
//! the internal-force level (the null-space component of the tensions) is the pretension's. The
//! wrench is realised at the estimated pose with the structure matrix there, so the geometric
//! stiffness of the cable forces is compensated: a platform at rest under an external wrench F
//! settles where K·(q_ref − q) = −F, i.e. its stiffness is K whatever the pretension. An
//! infeasible wrench is projected as in computed torque (flagged).

use std::sync::Arc;

use super::base::{difference, CommonOptions, Core, WrenchTensions};
use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::signals::{Command, Controller, DriveMode, Measurement, Reference};

/// The impedance controller (module doc).
#[derive(Clone, Debug)]
pub struct Impedance {
    core: Core,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    pretension: Option<Vec<f64>>,
    error: Vec<f64>,
    rate_error: Vec<f64>,
    solve: WrenchTensions,
}

/// A dof × dof matrix (row-major) from one value (a multiple of the identity), dof values (the
/// diagonal) or dof² values; finite.
pub(crate) fn matrix(argument: &'static str, values: &[f64], dof: usize) -> Result<Vec<f64>> {
    let mut out = vec![0.0; dof * dof];
    match values.len() {
        1 => (0..dof).for_each(|k| out[k * dof + k] = values[0]),
        len if len == dof => (0..dof).for_each(|k| out[k * dof + k] = values[k]),
        len if len == dof * dof => out.copy_from_slice(values),
        got => {
            return Err(CdprError::invalid(
                argument,
                format!("expected 1, {dof} (the diagonal) or {} values, got {got}", dof * dof),
            ))
        }
    }
    if let Some(i) = out.iter().position(|v| !v.is_finite()) {
        return Err(CdprError::entry(argument, i, "must be finite"));
    }
    Ok(out)
}

impl Impedance {
    /// `stiffness` (N/m, N·m/rad) and `damping` (N·s/m, N·m·s/rad): see [`matrix`];
    /// `pretension` (N): one value or one per cable, each within [t_min, t_max] (None: the
    /// minimum-norm tensions).
    pub fn new(
        robot: Arc<Robot>,
        stiffness: &[f64],
        damping: &[f64],
        pretension: Option<&[f64]>,
        options: &CommonOptions,
    ) -> Result<Impedance> {
        let (n, dof) = (robot.n_cables(), robot.dof());
        let stiffness = matrix("stiffness", stiffness, dof)?;
        let damping = matrix("damping", damping, dof)?;
        let pretension = match pretension {
            None => None,
            Some(p) => {
                let p = match p.len() {
                    1 => vec![p[0]; n],
                    len if len == n => p.to_vec(),
                    got => {
                        return Err(CdprError::WrongLength {
                            argument: "pretension",
                            expected: n,
                            got,
                        })
                    }
                };
                let (lo, hi) = (robot.tension_min(), robot.tension_max());
                if let Some(i) = (0..n).position(|i| !(p[i].is_finite() && p[i] >= lo[i] && p[i] <= hi[i])) {
                    return Err(CdprError::entry(
                        "pretension",
                        i,
                        format!(
                            "must be finite and within [t_min, t_max] = [{}, {}], got {}",
                            lo[i], hi[i], p[i]
                        ),
                    ));
                }
                Some(p)
            }
        };
        let solve = WrenchTensions::new(&robot);
        Ok(Impedance {
            core: Core::new(robot, options, None)?,
            stiffness,
            damping,
            pretension,
            error: vec![0.0; dof],
            rate_error: vec![0.0; dof],
            solve,
        })
    }

    estimate_accessors!();
    /// K, dof × dof row-major.
    pub fn stiffness(&self) -> &[f64] {
        &self.stiffness
    }
    /// D, dof × dof row-major.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }
    pub fn pretension(&self) -> Option<&[f64]> {
        self.pretension.as_deref()
    }
    pub fn wrench(&self) -> &[f64] {
        &self.solve.wrench
    }

    fn law(&mut self, reference: &Reference, command: &mut Command) -> bool {
        let core = &mut self.core;
        let robot = &*core.robot;
        let dof = robot.dof();
        for (k, &index) in robot.motion().coordinates().iter().enumerate() {
            self.error[k] = difference(index, reference.pose[k], core.pose[k]);
            self.rate_error[k] = reference.velocity[k] - core.velocity[k];
        }
        let wrench = &mut self.solve.wrench;
        if robot
            .required_wrench_mut(&core.pose, &core.velocity, &reference.acceleration, None, wrench)
            .is_err()
        {
            return false;
        }
        for (r, w) in wrench.iter_mut().enumerate() {
            for c in 0..dof {
                *w += self.stiffness[r * dof + c] * self.error[c] + self.damping[r * dof + c] * self.rate_error[c];
            }
        }
        self.solve.command(core, self.pretension.as_deref(), command)
    }
}

impl Controller for Impedance {
    core_accessors!();
    task_space_step!();
}
