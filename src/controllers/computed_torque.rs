//! Computed torque: q̈_cmd = q̈_ref + Kd·(q̇_ref − q̇̂) + Kp·(q_ref − q̂) (angle errors wrapped),
//! the wrench of inverse dynamics at the estimate, w = required_wrench(q̂, q̇̂, q̈_cmd), and the
//! tensions of the exact distribution (or the controller's method) for w at q̂. When no tensions
//! within [t_min, t_max] exert w, the tensions of the feasible wrench closest to it
//! ([`super::projection`], weights [`super::projection::wrench_weights`]) are commanded and the
//! step is flagged `feasible = false, saturated = true`.

use std::sync::Arc;

use super::base::{difference, CommonOptions, Core, WrenchTensions};
use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::signals::{Command, Controller, DriveMode, Measurement, Reference};

/// The computed-torque controller (module doc).
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    core: Core,
    kp: Vec<f64>,
    kd: Vec<f64>,
    acceleration: Vec<f64>,
    solve: WrenchTensions,
}

/// Gains: one value for every coordinate, or one per coordinate; each finite and ≥ 0.
pub(crate) fn gains(argument: &'static str, values: &[f64], dof: usize) -> Result<Vec<f64>> {
    let gains = match values.len() {
        1 => vec![values[0]; dof],
        len if len == dof => values.to_vec(),
        got => {
            return Err(CdprError::WrongLength {
                argument,
                expected: dof,
                got,
            })
        }
    };
    if let Some(i) = gains.iter().position(|g| !(g.is_finite() && *g >= 0.0)) {
        return Err(CdprError::entry(
            argument,
            i,
            format!("must be finite and >= 0, got {}", gains[i]),
        ));
    }
    Ok(gains)
}

impl ComputedTorque {
    /// `kp` (1/s²) and `kd` (1/s): one value or one per coordinate. The estimate starts at the
    /// home pose (options.home or the robot's).
    pub fn new(robot: Arc<Robot>, kp: &[f64], kd: &[f64], options: &CommonOptions) -> Result<ComputedTorque> {
        let dof = robot.dof();
        let kp = gains("kp", kp, dof)?;
        let kd = gains("kd", kd, dof)?;
        let solve = WrenchTensions::new(&robot);
        Ok(ComputedTorque {
            core: Core::new(robot, options, None)?,
            kp,
            kd,
            acceleration: vec![0.0; dof],
            solve,
        })
    }

    estimate_accessors!();
    /// The projection's wrench-row weights.
    pub fn weights(&self) -> &[f64] {
        &self.solve.weights
    }
    /// The wrench of the last step's control law (dof).
    pub fn wrench(&self) -> &[f64] {
        &self.solve.wrench
    }
    pub fn kp(&self) -> &[f64] {
        &self.kp
    }
    pub fn kd(&self) -> &[f64] {
        &self.kd
    }

    /// The control law after the estimate; false: the step must fall to the safe stop.
    fn law(&mut self, reference: &Reference, command: &mut Command) -> bool {
        let core = &mut self.core;
        let robot = &*core.robot;
        let coordinates = robot.motion().coordinates();
        for (k, &index) in coordinates.iter().enumerate() {
            let e = difference(index, reference.pose[k], core.pose[k]);
            let de = reference.velocity[k] - core.velocity[k];
            self.acceleration[k] = reference.acceleration[k] + self.kd[k] * de + self.kp[k] * e;
        }
        if robot
            .required_wrench_mut(
                &core.pose,
                &core.velocity,
                &self.acceleration,
                None,
                &mut self.solve.wrench,
            )
            .is_err()
        {
            return false;
        }
        self.solve.command(core, None, command)
    }
}

impl Controller for ComputedTorque {
    core_accessors!();
    task_space_step!();
}
