//! One fused control-loop step: estimate the pose from the measured lengths (warm FK), find the
//! tensions for the target's wrench, and command the target's lengths and actuator angles.
//!
//! [`ControlLoop`] owns its scratch and outputs, so a step allocates nothing. A missed FK or
//! infeasible tensions are flagged in the outputs, not returned as errors, so the loop keeps its
//! rate; bad input (wrong lengths, NaN, a target where the cable geometry is undefined) is an
//! error.

use std::sync::Arc;

use crate::cables::{CableKind, CableWorkspace, EquilibriumOptions};
use crate::data::Data;
use crate::error::{check_vector, CdprError, Result};
use crate::kinematics::forward::{FkOptions, FkReport};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::tensions::{Method, TensionReport};

/// How a [`ControlLoop`] computes each step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LoopSettings {
    /// Cable model of FK, of the structure matrix and of the commanded lengths.
    pub model: CableModel,
    pub method: Method,
    pub fk: FkOptions,
    /// Start FK from the constant-velocity extrapolation 2·q_k − q_(k−1) of the last two
    /// converged estimates, instead of the last one.
    pub extrapolate: bool,
}

impl Default for LoopSettings {
    fn default() -> Self {
        LoopSettings {
            model: CableModel::Point,
            method: Method::Exact,
            fk: FkOptions::default(),
            extrapolate: true,
        }
    }
}

/// The outputs of the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct StepOutput {
    /// FK's estimate of the pose (dof).
    pub pose: Vec<f64>,
    pub fk: FkReport,
    /// Tensions (n) for the target's wrench.
    pub tensions: Vec<f64>,
    pub tension_report: TensionReport,
    /// Commanded cable lengths (n) at the target, model `settings.model`.
    pub lengths: Vec<f64>,
    /// Commanded actuator angles (n), α = −(l − l_home)/r_w; NaN without a winch radius.
    pub angles: Vec<f64>,
}

/// A control loop for one robot: its own [`Data`], settings and warm start.
#[derive(Clone, Debug)]
pub struct ControlLoop {
    robot: Arc<Robot>,
    settings: LoopSettings,
    data: Data,
    /// Last converged estimate and the one before it (for extrapolation).
    estimate: Vec<f64>,
    previous: Vec<f64>,
    has_previous: bool,
    guess: Vec<f64>,
    wrench: Vec<f64>,
    home_lengths: Vec<f64>,
    output: StepOutput,
    /// Elastic or sagging cables ([`ControlLoop::with_cables`]); None: rigid.
    cables: Option<LoopCables>,
}

/// The scratch of a loop with cable mechanics.
#[derive(Clone, Debug)]
struct LoopCables {
    kind: CableKind,
    ws: CableWorkspace,
    options: EquilibriumOptions,
}

impl ControlLoop {
    /// A loop that starts FK from `start` (dof); actuator angles are measured from the lengths
    /// at `home` (dof), when the robot has a winch radius.
    pub fn new(robot: Arc<Robot>, settings: LoopSettings, start: &[f64], home: &[f64]) -> Result<ControlLoop> {
        let (n, dof) = (robot.n_cables(), robot.dof());
        check_vector("start", start, dof)?;
        check_vector("home", home, dof)?;
        if !(settings.fk.tolerance.is_finite() && settings.fk.tolerance > 0.0) {
            return Err(CdprError::invalid("tol", "must be finite and > 0"));
        }
        let mut data = robot.data();
        robot.inverse_kinematics_mut(home, settings.model, &mut data)?;
        let home_lengths = data.lengths.clone();
        let output = StepOutput {
            pose: start.to_vec(),
            fk: FkReport {
                converged: false,
                iterations: 0,
                residual: f64::NAN,
            },
            tensions: vec![f64::NAN; n],
            tension_report: TensionReport {
                feasible: false,
                method: settings.method,
                iterations: 0,
                residual: f64::NAN,
            },
            lengths: vec![f64::NAN; n],
            angles: vec![f64::NAN; n],
        };
        Ok(ControlLoop {
            settings,
            data,
            estimate: start.to_vec(),
            previous: start.to_vec(),
            has_previous: false,
            guess: vec![0.0; dof],
            wrench: vec![0.0; dof],
            home_lengths,
            output,
            robot,
            cables: None,
        })
    }

    /// The same loop with elastic or sagging cables (the robot's `cables`): each step's FK is
    /// the equilibrium of the measured lengths, read as the unstrained lengths L0 that the
    /// winches have paid out, and its commands are the unstrained lengths that hold the target
    /// with the tensions of `settings.method` for the required wrench. Angles are measured from
    /// the unstrained lengths that hold `home`. `fk.converged` is the equilibrium's, and
    /// `fk.residual` its wrench balance in newtons. Sagging cables need `model` point. Each
    /// equilibrium stops at the tolerance (no polishing step: `options.polish` is ignored).
    pub fn with_cables(mut self, kind: CableKind, home: &[f64], options: EquilibriumOptions) -> Result<ControlLoop> {
        if kind == CableKind::Rigid {
            self.cables = None;
            return Ok(self);
        }
        let robot = &*self.robot;
        let dof = robot.dof();
        check_vector("home", home, dof)?;
        let mut ws = CableWorkspace::new(robot);
        let report =
            robot.unstrained_lengths_mut(home, kind, self.settings.model, self.settings.method, None, &mut ws)?;
        if !report.feasible {
            return Err(CdprError::invalid(
                "home",
                "no feasible tensions hold the platform at home, so the angles have no reference",
            ));
        }
        self.home_lengths.copy_from_slice(&ws.unstrained);
        self.cables = Some(LoopCables {
            kind,
            ws,
            options: EquilibriumOptions {
                polish: false,
                ..options
            },
        });
        Ok(self)
    }

    /// The cable mechanics of the loop (rigid without [`ControlLoop::with_cables`]).
    pub fn cable_kind(&self) -> CableKind {
        self.cables.as_ref().map_or(CableKind::Rigid, |c| c.kind)
    }

    /// The robot the loop runs.
    pub fn robot(&self) -> &Arc<Robot> {
        &self.robot
    }
    /// The loop's settings.
    pub fn settings(&self) -> &LoopSettings {
        &self.settings
    }
    /// The outputs of the last step.
    pub fn output(&self) -> &StepOutput {
        &self.output
    }
    /// The warm start of the next step (the last converged estimate).
    pub fn estimate(&self) -> &[f64] {
        &self.estimate
    }

    /// Re-seeds the warm start at `pose` and forgets the velocity.
    pub fn reset(&mut self, pose: &[f64]) -> Result<()> {
        check_vector("pose", pose, self.robot.dof())?;
        self.estimate.copy_from_slice(pose);
        self.previous.copy_from_slice(pose);
        self.has_previous = false;
        Ok(())
    }

    /// One step. `measured` (n): the cable lengths read from the robot; `target` (dof): the
    /// desired pose; `velocity`, `acceleration` (dof): its rates, for inverse dynamics (both or
    /// neither; without them the wrench is static); `external` (dof): an external wrench on the
    /// platform. Allocates nothing.
    pub fn step(
        &mut self,
        measured: &[f64],
        target: &[f64],
        velocity: Option<&[f64]>,
        acceleration: Option<&[f64]>,
        external: Option<&[f64]>,
    ) -> Result<&StepOutput> {
        let robot = &*self.robot;
        let dof = robot.dof();
        check_vector("target", target, dof)?;
        let rest = &[0.0; 6][..dof];
        robot.required_wrench_mut(
            target,
            velocity.unwrap_or(rest),
            acceleration.unwrap_or(rest),
            external,
            &mut self.wrench,
        )?;

        if self.cables.is_some() {
            return self.step_cables(measured, target, external);
        }
        self.estimate_pose(measured, external)?;
        let robot = &*self.robot;

        // Tensions at the target; its inverse kinematics are the commanded lengths.
        self.output.tension_report = robot.tensions_for_wrench_mut(
            target,
            self.settings.model,
            &self.wrench,
            self.settings.method,
            &mut self.data,
            &mut self.output.tensions,
        )?;
        self.output.lengths.copy_from_slice(&self.data.lengths);
        actuator_angles(
            robot.winch_radius(),
            &self.data.lengths,
            &self.home_lengths,
            &mut self.output.angles,
        );
        Ok(&self.output)
    }

    /// The FK part of [`ControlLoop::step`]: the pose of the `measured` lengths (n; unstrained
    /// lengths with cable mechanics, whose equilibrium feels `external`), warm-started from the
    /// last converged estimate (or its extrapolation), into `output().pose`. A converged pose
    /// becomes the next warm start; a miss leaves the warm start as it was (and `output().pose`
    /// at the guess). Allocates nothing.
    pub fn estimate_pose(&mut self, measured: &[f64], external: Option<&[f64]>) -> Result<FkReport> {
        let robot = &*self.robot;
        let dof = robot.dof();
        check_vector("measured", measured, robot.n_cables())?;
        warm_guess(
            self.settings.extrapolate && self.has_previous,
            &self.estimate,
            &self.previous,
            &mut self.guess[..dof],
        );
        let fk = match self.cables.as_mut() {
            None => robot.forward_kinematics_mut(
                measured,
                self.settings.model,
                Some(&self.guess),
                &self.settings.fk,
                &mut self.data,
                &mut self.output.pose,
            ),
            Some(cables) => robot
                .equilibrium_mut(
                    measured,
                    cables.kind,
                    self.settings.model,
                    Some(&self.guess),
                    external,
                    &cables.options,
                    &mut cables.ws,
                    &mut self.output.pose,
                )
                .map(|report| FkReport {
                    converged: report.converged,
                    iterations: report.iterations,
                    residual: report.residual,
                }),
        };
        let fk = settle_fk(fk, &self.guess, &mut self.output.pose)?;
        self.output.fk = fk;
        if fk.converged {
            self.previous.copy_from_slice(&self.estimate);
            self.estimate.copy_from_slice(&self.output.pose);
            self.has_previous = true;
        }
        Ok(fk)
    }

    /// The lengths (unstrained lengths with cable mechanics) at which the actuator angles are
    /// zero: those of `home`.
    pub fn home_lengths(&self) -> &[f64] {
        &self.home_lengths
    }

    /// [`ControlLoop::step`] with cable mechanics, after the required wrench is in `self.wrench`.
    fn step_cables(&mut self, measured: &[f64], target: &[f64], external: Option<&[f64]>) -> Result<&StepOutput> {
        self.estimate_pose(measured, external)?;
        let robot = &*self.robot;
        let cables = self.cables.as_mut().expect("checked by the caller");
        // The unstrained lengths whose tensions exert the required wrench at the target.
        let report = robot.unstrained_lengths_for_wrench_mut(
            target,
            &self.wrench,
            cables.kind,
            self.settings.model,
            self.settings.method,
            &mut cables.ws,
        )?;
        self.output.tension_report = TensionReport {
            feasible: report.feasible,
            method: self.settings.method,
            iterations: report.iterations,
            residual: report.residual,
        };
        self.output.tensions.copy_from_slice(&cables.ws.tensions);
        self.output.lengths.copy_from_slice(&cables.ws.unstrained);
        actuator_angles(
            robot.winch_radius(),
            &cables.ws.unstrained,
            &self.home_lengths,
            &mut self.output.angles,
        );
        Ok(&self.output)
    }
}

/// Actuator angles of eq. 1, α = −(l − l_home)/r_w, into `angles`; NaN without a winch radius.
fn actuator_angles(winch_radius: Option<f64>, lengths: &[f64], home_lengths: &[f64], angles: &mut [f64]) {
    match winch_radius {
        Some(r) => {
            for ((alpha, l), l_home) in angles.iter_mut().zip(lengths).zip(home_lengths) {
                *alpha = -(l - l_home) / r;
            }
        }
        None => angles.fill(f64::NAN),
    }
}

/// FK's warm start: the last estimate, or its linear extrapolation from the one before.
fn warm_guess(extrapolate: bool, estimate: &[f64], previous: &[f64], guess: &mut [f64]) {
    for (k, g) in guess.iter_mut().enumerate() {
        *g = if extrapolate {
            2.0 * estimate[k] - previous[k]
        } else {
            estimate[k]
        };
    }
}

/// A step's FK outcome: a warm start without a cable geometry is a miss (the pose stays at the
/// guess, not converged), not a failure of the loop; other errors pass through.
fn settle_fk(fk: Result<FkReport>, guess: &[f64], pose: &mut [f64]) -> Result<FkReport> {
    match fk {
        Ok(report) => Ok(report),
        Err(CdprError::Pulley { .. } | CdprError::ZeroLengthCable { .. } | CdprError::NonFiniteGeometry { .. }) => {
            pose.copy_from_slice(guess);
            Ok(FkReport {
                converged: false,
                iterations: 0,
                residual: f64::INFINITY,
            })
        }
        Err(e) => Err(e),
    }
}
