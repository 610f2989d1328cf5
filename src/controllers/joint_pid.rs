//! Joint-space (per-cable length) PID, the default of commercial machines. Per cable i, with
//! l_i the measured length (l_home − r·α; elastic: the unstrained length) and l_ref,i the
//! reference's (its inverse kinematics; elastic: the unstrained length carrying the feed-forward
//! tension), the error e_i = l_i − l_ref,i (> 0: the cable is too long) drives
//!
//!   u_i = kp·e_i + I_i + kd·ė_i,   İ_i = ki·e_i (with anti-windup),
//!
//! ė from the winch rates when measured (ė = −r·(α̇ − α̇_ref)), else a backward difference. u is
//! clipped to ±`output_limit` and its change to ±`rate_limit`·dt.
//! - Tension and torque drives: u is a tension correction (N; kp in N/m, ki in N/(m·s), kd in
//!   N·s/m): T = clip(t_ff + u, t_min, t_max), τ = r·T + J·α̈_ref + friction(α̇_ref).
//! - Position drives: u is a length correction (m; kp dimensionless, ki in 1/s, kd in s): the
//!   angle commanded pays out l_ref − u, the feed-forward torque is r·t_ff + J·α̈_ref + friction.
//!
//! t_ff is the reference's planned tensions when it has them, else the tension distribution of
//! the reference's inverse dynamics at the reference pose (`feedforward = false`: none).
//!
//! Anti-windup acts on the output that is actually applied, u_eff, after the output, rate,
//! tension and torque limits:
//! - `Clamp` (conditional integration): I holds while the output is saturated in the direction
//!   in which the error drives it;
//! - `BackCalculation`: İ = ki·e + (u_eff − u)/T_t, T_t = `tracking_time` (default √(T_i·T_d)
//!   with T_i = kp/ki, T_d = kd/kp, or T_i when kd = 0).
//!
//! Overshoot bound on a saturating step (the one the tests check): with anti-windup, the
//! overshoot of a step that saturates the output, relative to the step, stays within the
//! relative overshoot of the same loop on a step small enough not to saturate, plus 2 % of the
//! step. Without anti-windup the integrator charges during the saturated phase and the overshoot
//! exceeds that bound.

use std::sync::Arc;

use super::base::{CommonOptions, Core};
use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::signals::{Command, Controller, DriveMode, Measurement, Reference};

/// The anti-windup scheme of a [`JointPid`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AntiWindup {
    None,
    /// Conditional integration.
    Clamp,
    /// Back-calculation with the tracking time T_t (s); None: the default of the module doc.
    BackCalculation {
        tracking_time: Option<f64>,
    },
}

impl AntiWindup {
    pub fn name(self) -> &'static str {
        match self {
            AntiWindup::None => "none",
            AntiWindup::Clamp => "clamp",
            AntiWindup::BackCalculation { .. } => "back_calculation",
        }
    }
}

/// The JointPID-specific options.
#[derive(Clone, Debug, PartialEq)]
pub struct JointPidOptions {
    pub feedforward: bool,
    pub anti_windup: AntiWindup,
    /// |u| limit per cable (N or m by drive; inf: none).
    pub output_limit: Vec<f64>,
    /// |du/dt| limit per cable (N/s or m/s; inf: none).
    pub rate_limit: Vec<f64>,
}

impl Default for JointPidOptions {
    fn default() -> Self {
        JointPidOptions {
            feedforward: true,
            anti_windup: AntiWindup::Clamp,
            output_limit: vec![f64::INFINITY],
            rate_limit: vec![f64::INFINITY],
        }
    }
}

/// The per-cable PID controller (module doc).
#[derive(Clone, Debug)]
pub struct JointPid {
    core: Core,
    kp: Vec<f64>,
    ki: Vec<f64>,
    kd: Vec<f64>,
    tracking: Vec<f64>,
    options: JointPidOptions,
    output_limit: Vec<f64>,
    rate_limit: Vec<f64>,
    integral: Vec<f64>,
    previous_error: Vec<f64>,
    previous_output: Vec<f64>,
    has_previous: bool,
    feedforward: Vec<f64>,
    wrench: Vec<f64>,
    tensions: Vec<f64>,
    error: Vec<f64>,
    raw: Vec<f64>,
    limited: Vec<f64>,
}

/// One value for every cable or one per cable, each satisfying `valid`.
fn per_cable(
    argument: &'static str,
    values: &[f64],
    n: usize,
    valid: impl Fn(f64) -> bool,
    reason: &str,
) -> Result<Vec<f64>> {
    let out = match values.len() {
        1 => vec![values[0]; n],
        len if len == n => values.to_vec(),
        got => {
            return Err(CdprError::WrongLength {
                argument,
                expected: n,
                got,
            })
        }
    };
    if let Some(i) = out.iter().position(|&v| !valid(v)) {
        return Err(CdprError::entry(argument, i, format!("{reason}, got {}", out[i])));
    }
    Ok(out)
}

impl JointPid {
    /// `kp`, `ki`, `kd`: one value or one per cable (units by drive: module doc).
    pub fn new(
        robot: Arc<Robot>,
        kp: &[f64],
        ki: &[f64],
        kd: &[f64],
        options: &CommonOptions,
        pid: &JointPidOptions,
    ) -> Result<JointPid> {
        let n = robot.n_cables();
        if options.drive == DriveMode::Velocity {
            return Err(CdprError::invalid(
                "drive",
                "JointPID drives 'tension', 'torque' or 'position' winches",
            ));
        }
        let gain = |v: f64| v.is_finite() && v >= 0.0;
        let kp = per_cable("kp", kp, n, gain, "must be finite and >= 0")?;
        let ki = per_cable("ki", ki, n, gain, "must be finite and >= 0")?;
        let kd = per_cable("kd", kd, n, gain, "must be finite and >= 0")?;
        let limit = |v: f64| v > 0.0;
        let output_limit = per_cable(
            "output_limit",
            &pid.output_limit,
            n,
            limit,
            "must be > 0 (inf for none)",
        )?;
        let rate_limit = per_cable("rate_limit", &pid.rate_limit, n, limit, "must be > 0 (inf for none)")?;
        let tracking = match pid.anti_windup {
            AntiWindup::BackCalculation { tracking_time: Some(t) } => {
                if !(t.is_finite() && t > 0.0) {
                    return Err(CdprError::invalid("tracking_time", "must be finite and > 0 (s)"));
                }
                vec![t; n]
            }
            _ => (0..n)
                .map(|i| {
                    let ti = if ki[i] > 0.0 { kp[i] / ki[i] } else { f64::INFINITY };
                    let td = if kp[i] > 0.0 { kd[i] / kp[i] } else { 0.0 };
                    let t = if td > 0.0 { (ti * td).sqrt() } else { ti };
                    if t > 0.0 {
                        t
                    } else {
                        f64::INFINITY
                    }
                })
                .collect(),
        };
        let dof = robot.dof();
        let core = Core::new(robot, options, None)?;
        Ok(JointPid {
            core,
            kp,
            ki,
            kd,
            tracking,
            options: pid.clone(),
            output_limit,
            rate_limit,
            integral: vec![0.0; n],
            previous_error: vec![0.0; n],
            previous_output: vec![0.0; n],
            has_previous: false,
            feedforward: vec![0.0; n],
            wrench: vec![0.0; dof],
            tensions: vec![0.0; n],
            error: vec![0.0; n],
            raw: vec![0.0; n],
            limited: vec![0.0; n],
        })
    }

    estimate_accessors!();
    /// The integrator states I (output units).
    pub fn integral(&self) -> &[f64] {
        &self.integral
    }
    /// The length errors e = l − l_ref of the last step (m).
    pub fn error(&self) -> &[f64] {
        &self.error
    }
    pub fn options(&self) -> &JointPidOptions {
        &self.options
    }

    /// The feed-forward tensions; returns whether they are feasible.
    fn feedforward(&mut self, reference: &Reference) -> bool {
        let core = &mut self.core;
        if !self.options.feedforward {
            self.feedforward.fill(0.0);
            return true;
        }
        if reference.has_tensions {
            let mut within = true;
            for i in 0..core.n() {
                let t = reference.tensions[i].clamp(core.t_min[i], core.t_max[i]);
                within &= t == reference.tensions[i];
                self.feedforward[i] = t;
            }
            return within;
        }
        let robot = &*core.robot;
        let solved = robot
            .required_wrench_mut(
                &reference.pose,
                &reference.velocity,
                &reference.acceleration,
                None,
                &mut self.wrench,
            )
            .and_then(|()| {
                robot.tensions_for_wrench_mut(
                    &reference.pose,
                    core.model,
                    &self.wrench,
                    core.method,
                    &mut core.data,
                    &mut self.feedforward,
                )
            });
        match solved {
            Ok(report) => report.feasible,
            Err(_) => {
                self.feedforward.copy_from_slice(&core.t_min);
                false
            }
        }
    }

    fn law(&mut self, measurement: &Measurement, reference: &Reference, dt: f64, command: &mut Command) {
        let n = self.core.n();
        let feasible = self.feedforward(reference);
        let position = self.core.mode == DriveMode::Position;
        let elastic = self.core.cable == crate::cables::CableKind::Elastic;
        for i in 0..n {
            let core = &self.core;
            let reference_length = if elastic {
                // The unstrained length that the reference's angle pays out.
                core.lp.home_lengths()[i] - core.radius[i] * core.position_angle(i, self.feedforward[i])
            } else {
                core.ref_lengths[i]
            };
            let e = core.lengths[i] - reference_length;
            let de = if measurement.has_rates {
                -core.radius[i] * (measurement.rates[i] - core.ref_rates[i])
            } else if self.has_previous {
                (e - self.previous_error[i]) / dt
            } else {
                0.0
            };
            self.error[i] = e;
            self.previous_error[i] = e;
            let raw = self.kp[i] * e + self.integral[i] + self.kd[i] * de;
            let mut u = raw.clamp(-self.output_limit[i], self.output_limit[i]);
            if self.has_previous {
                let step = self.rate_limit[i] * dt;
                u = u.clamp(self.previous_output[i] - step, self.previous_output[i] + step);
            }
            self.raw[i] = raw;
            self.limited[i] = u;
            self.tensions[i] = if position {
                self.feedforward[i]
            } else {
                (self.feedforward[i] + u).clamp(core.t_min[i], core.t_max[i])
            };
        }
        let mut saturated = self.core.command(&self.tensions, command);
        for i in 0..n {
            let core = &self.core;
            // The output actually applied, after every limit.
            let applied = if position {
                command.values[i] += self.limited[i] / core.radius[i];
                self.limited[i]
            } else {
                let t = match core.mode {
                    DriveMode::Torque => (command.values[i] - core.winch_feedforward(i)) / core.radius[i],
                    _ => command.values[i],
                };
                t - self.feedforward[i]
            };
            let (raw, e) = (self.raw[i], self.error[i]);
            saturated |= (applied - raw).abs() > 1e-12 * (1.0 + raw.abs());
            self.integral[i] += match self.options.anti_windup {
                AntiWindup::None => self.ki[i] * e * dt,
                AntiWindup::Clamp => {
                    if (raw - applied) * e > 0.0 {
                        0.0
                    } else {
                        self.ki[i] * e * dt
                    }
                }
                AntiWindup::BackCalculation { .. } => (self.ki[i] * e + (applied - raw) / self.tracking[i]) * dt,
            };
            self.previous_output[i] = applied;
        }
        self.has_previous = true;
        command.feasible = feasible;
        command.saturated = saturated;
    }
}

impl Controller for JointPid {
    core_accessors!();

    fn step(&mut self, measurement: &Measurement, reference: &Reference, dt: f64, command: &mut Command) -> Result<()> {
        if self.core.begin(measurement, reference, dt, command)?.is_none() {
            return Ok(());
        }
        self.law(measurement, reference, dt, command);
        self.core.guard(measurement, command);
        if command.safe_stop {
            self.integral.fill(0.0);
        }
        Ok(())
    }

    fn reset(&mut self, pose: &[f64]) -> Result<()> {
        self.core.reset(pose)?;
        self.integral.fill(0.0);
        self.previous_error.fill(0.0);
        self.previous_output.fill(0.0);
        self.has_previous = false;
        Ok(())
    }
}
