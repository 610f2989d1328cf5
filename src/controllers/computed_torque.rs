//! Computed torque: q̈_cmd = q̈_ref + Kd·(q̇_ref − q̇̂) + Kp·(q_ref − q̂) (angle errors wrapped),
//! the wrench of inverse dynamics at the estimate, w = required_wrench(q̂, q̇̂, q̈_cmd), and the
//! tensions of the exact distribution (or the controller's method) for w at q̂. When no tensions
//! within [t_min, t_max] exert w, the tensions of the feasible wrench closest to it
//! ([`super::projection`], weights [`super::projection::wrench_weights`]) are commanded and the
//! step is flagged `feasible = false, saturated = true`.

use std::sync::Arc;

use super::base::{difference, CommonOptions, Core};
use super::projection::{project, wrench_weights, ProjectionWorkspace};
use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::signals::{Command, Controller, DriveMode, Measurement, Reference};
use crate::tensions::distribute;

/// The computed-torque controller (module doc).
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    core: Core,
    kp: Vec<f64>,
    kd: Vec<f64>,
    weights: Vec<f64>,
    acceleration: Vec<f64>,
    wrench: Vec<f64>,
    tensions: Vec<f64>,
    projection: ProjectionWorkspace,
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
        let (n, dof) = (robot.n_cables(), robot.dof());
        let kp = gains("kp", kp, dof)?;
        let kd = gains("kd", kd, dof)?;
        let mut weights = vec![0.0; dof];
        wrench_weights(&robot, &mut weights);
        let core = Core::new(robot, options, None)?;
        Ok(ComputedTorque {
            core,
            kp,
            kd,
            weights,
            acceleration: vec![0.0; dof],
            wrench: vec![0.0; dof],
            tensions: vec![0.0; n],
            projection: ProjectionWorkspace::new(dof, n),
        })
    }

    estimate_accessors!();
    /// The projection's wrench-row weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
    /// The wrench of the last step's control law (dof).
    pub fn wrench(&self) -> &[f64] {
        &self.wrench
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
            .required_wrench_mut(&core.pose, &core.velocity, &self.acceleration, None, &mut self.wrench)
            .is_err()
        {
            return false;
        }
        if !core.structure_at_pose
            && robot
                .structure_matrix_mut(&core.pose, core.model, &mut core.data)
                .is_err()
        {
            return false;
        }
        let data = &mut core.data;
        let Ok(report) = distribute(
            &data.structure,
            &self.wrench,
            &core.t_min,
            &core.t_max,
            core.method,
            None,
            &mut data.tension_workspace,
            &mut self.tensions,
        ) else {
            return false;
        };
        let (mut feasible, mut saturated) = (report.feasible, false);
        if !feasible {
            let m = robot.dof();
            project(
                core.data.structure.as_slice(),
                m,
                &self.wrench,
                &self.weights,
                &core.t_min,
                &core.t_max,
                &mut self.projection,
                &mut self.tensions,
            );
            feasible = false;
            saturated = true;
        }
        saturated |= core.command(&self.tensions, command);
        command.feasible = feasible;
        command.saturated = saturated;
        true
    }
}

impl Controller for ComputedTorque {
    core_accessors!();
    task_space_step!();
}
