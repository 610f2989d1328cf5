//! What every controller shares: the pose estimate from the measured winch angles (the control
//! loop's warm-started FK), the velocity estimate, the reference's winch angles and rates, the
//! command in the drive's unit, and the safety layer (FK misses, safe stop, the NaN guard).
#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use nalgebra::{Matrix6, Vector3, Vector6};

use crate::cables::{CableKind, EquilibriumOptions};
use crate::control::{ControlLoop, LoopSettings};
use crate::data::Data;
use crate::error::{check_vector, CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::{Motion, Robot};
use crate::pose::{angular_velocity_map, wrap_angle};
use crate::signals::{Command, DriveMode, Measurement, Reference};
use crate::tensions::{distribute, Method};
use crate::winches::Winches;

use super::projection::{project, wrench_weights, ProjectionWorkspace};

/// Default number of FK misses in a row that trigger the safe stop.
pub const DEFAULT_MAX_FK_MISSES: usize = 5;

/// Time step (s) of the central differences that give the reference's winch rates and
/// accelerations along the reference's second-order Taylor curve q + s·q̇ + s²/2·q̈.
const REFERENCE_STEP: f64 = 1e-3;

/// The options every controller takes.
#[derive(Clone, Debug, PartialEq)]
pub struct CommonOptions {
    /// Cable model of the controller's FK, structure matrix and inverse kinematics.
    pub model: CableModel,
    /// Tension distribution method.
    pub method: Method,
    /// The drive mode of the commands.
    pub drive: DriveMode,
    /// The controller's model of the winches: drum radii (else the robot's winch radius) and,
    /// in torque, position and velocity modes, the inertia and friction feed-forward and the
    /// torque limit.
    pub winches: Option<Winches>,
    /// `Rigid`, or `Elastic`: the pose estimate is the equilibrium of the unstrained lengths
    /// the winches have paid out, and position commands pay out the unstrained lengths of the
    /// intended tensions.
    pub cable: CableKind,
    pub fk: FkOptions,
    /// FK misses in a row that trigger the safe stop (≥ 1).
    pub max_fk_misses: usize,
    /// The pose at which the winch angles are zero (None: the robot's home).
    pub home: Option<Vec<f64>>,
}

impl Default for CommonOptions {
    fn default() -> Self {
        CommonOptions {
            model: CableModel::Point,
            method: Method::Exact,
            drive: DriveMode::Tension,
            winches: None,
            cable: CableKind::Rigid,
            fk: FkOptions::default(),
            max_fk_misses: DEFAULT_MAX_FK_MISSES,
            home: None,
        }
    }
}

/// The shared state of a controller (see the module doc).
#[derive(Clone, Debug)]
pub(crate) struct Core {
    pub robot: Arc<Robot>,
    pub lp: ControlLoop,
    pub mode: DriveMode,
    pub model: CableModel,
    pub method: Method,
    pub cable: CableKind,
    pub winches: Option<Winches>,
    pub radius: Vec<f64>,
    pub axial_stiffness: Vec<f64>,
    pub t_min: Vec<f64>,
    pub t_max: Vec<f64>,
    max_misses: usize,
    /// Measured lengths (unstrained lengths when elastic), scratch.
    pub lengths: Vec<f64>,
    /// The pose estimate of this step: FK's when it converged, else the last converged one.
    pub pose: Vec<f64>,
    /// The velocity estimate (time derivatives of the pose coordinates).
    pub velocity: Vec<f64>,
    history: [Vec<f64>; 2],
    history_len: usize,
    pub misses: usize,
    pub stopped: bool,
    hold: Vec<f64>,
    holding: bool,
    pub data: Data,
    /// `data.structure` is the structure matrix at `pose` (the rates' velocity estimate built it).
    pub structure_at_pose: bool,
    /// The reference's cable lengths (the model's) and winch angles, rates and accelerations.
    pub ref_lengths: Vec<f64>,
    pub ref_angles: Vec<f64>,
    pub ref_rates: Vec<f64>,
    pub ref_accelerations: Vec<f64>,
    scratch: Vec<f64>,
    angles_minus: Vec<f64>,
    angles_plus: Vec<f64>,
}

impl Core {
    pub fn new(robot: Arc<Robot>, options: &CommonOptions, start: Option<&[f64]>) -> Result<Core> {
        let (n, dof) = (robot.n_cables(), robot.dof());
        let home = match (&options.home, robot.home()) {
            (Some(h), _) => h.clone(),
            (None, Some(h)) => h.to_vec(),
            (None, None) => {
                return Err(CdprError::invalid(
                    "home",
                    "pass a home pose for the winch angles (this robot has no default home)",
                ))
            }
        };
        check_vector("home", &home, dof)?;
        let start = start.map_or_else(|| home.clone(), <[f64]>::to_vec);
        check_vector("start", &start, dof)?;
        if let Some(w) = &options.winches {
            w.check(n)?;
        }
        let radius = match (&options.winches, robot.winch_radius()) {
            (Some(w), _) => w.radius.clone(),
            (None, Some(r)) => vec![r; n],
            (None, None) => {
                return Err(CdprError::invalid(
                    "winches",
                    "pass winches= (or give the robot a winch radius): the angles need drum radii",
                ))
            }
        };
        if options.max_fk_misses == 0 {
            return Err(CdprError::invalid("max_fk_misses", "must be at least 1"));
        }
        if let Some(i) = robot.tension_min().iter().position(|t| !t.is_finite()) {
            return Err(CdprError::entry("t_min", i, "must be finite for a controller"));
        }
        match options.cable {
            CableKind::Rigid => {}
            CableKind::Elastic => {
                if robot.cables().is_none() {
                    return Err(CdprError::invalid(
                        "cable",
                        "'elastic' needs the robot's cables (axial_stiffness)",
                    ));
                }
            }
            CableKind::Sagging => {
                return Err(CdprError::invalid(
                    "cable",
                    "the controllers support 'rigid' and 'elastic' cables",
                ))
            }
        }
        let settings = LoopSettings {
            model: options.model,
            method: options.method,
            fk: options.fk,
            extrapolate: true,
        };
        let lp = ControlLoop::new(Arc::clone(&robot), settings, &start, &home)?.with_cables(
            options.cable,
            &home,
            EquilibriumOptions::default(),
        )?;
        let axial_stiffness = (0..n).map(|i| robot.axial_stiffness(i)).collect();
        let mut core = Core {
            lp,
            mode: options.drive,
            model: options.model,
            method: options.method,
            cable: options.cable,
            winches: options.winches.clone(),
            radius,
            axial_stiffness,
            t_min: robot.tension_min().to_vec(),
            t_max: robot.tension_max().to_vec(),
            max_misses: options.max_fk_misses,
            lengths: vec![0.0; n],
            pose: start.clone(),
            velocity: vec![0.0; dof],
            history: [start.clone(), start.clone()],
            history_len: 1,
            misses: 0,
            stopped: false,
            hold: vec![0.0; n],
            holding: false,
            data: robot.data(),
            structure_at_pose: false,
            ref_lengths: vec![0.0; n],
            ref_angles: vec![0.0; n],
            ref_rates: vec![0.0; n],
            ref_accelerations: vec![0.0; n],
            scratch: vec![0.0; dof],
            angles_minus: vec![0.0; n],
            angles_plus: vec![0.0; n],
            robot,
        };
        core.reset(&start)?;
        Ok(core)
    }

    pub fn n(&self) -> usize {
        self.robot.n_cables()
    }

    pub fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// Forgets the history and seeds the estimate at `pose` (at rest).
    pub fn reset(&mut self, pose: &[f64]) -> Result<()> {
        self.lp.reset(pose)?;
        self.pose.copy_from_slice(pose);
        self.velocity.fill(0.0);
        self.history[0].copy_from_slice(pose);
        self.history[1].copy_from_slice(pose);
        self.history_len = 1;
        self.misses = 0;
        self.stopped = false;
        self.holding = false;
        Ok(())
    }

    /// The inputs of a step: sizes, finite values, dt finite and > 0.
    pub fn check(&self, measurement: &Measurement, reference: &Reference, dt: f64) -> Result<()> {
        measurement.check(self.n())?;
        reference.check(self.dof(), self.n())?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(CdprError::invalid("dt", "must be finite and > 0 (seconds)"));
        }
        Ok(())
    }

    /// The start of every step: checks the inputs (an error changes nothing), the reference's
    /// winch angles, then the estimate. None: the controller is (now) in its safe stop, and
    /// `command` holds it; Some(converged) otherwise.
    pub fn begin(
        &mut self,
        measurement: &Measurement,
        reference: &Reference,
        dt: f64,
        command: &mut Command,
    ) -> Result<Option<bool>> {
        self.check(measurement, reference, dt)?;
        check_command(command, self.n())?;
        self.reference_angles(reference)?;
        command.fk_converged = false;
        if self.stopped {
            self.safe_stop(measurement, command);
            return Ok(None);
        }
        let converged = self.estimate(measurement, dt);
        command.fk_converged = converged;
        if self.stopped {
            self.safe_stop(measurement, command);
            return Ok(None);
        }
        command.safe_stop = false;
        Ok(Some(converged))
    }

    /// Estimates the pose and velocity from `measurement`; returns whether FK converged. A
    /// miss holds the last converged estimate and its velocity; `max_fk_misses` misses in a
    /// row set `stopped`.
    pub fn estimate(&mut self, measurement: &Measurement, dt: f64) -> bool {
        let n = self.n();
        self.structure_at_pose = false;
        let home = self.lp.home_lengths();
        for i in 0..n {
            self.lengths[i] = home[i] - self.radius[i] * measurement.angles[i];
        }
        // Any failure of the FK on finite readings (lengths that no pose or equilibrium explains,
        // a length ≤ 0) is a miss, not an error of the step.
        let positive = self.lengths.iter().all(|&l| l > 0.0);
        let converged = positive
            && match self.lp.estimate_pose(&self.lengths, None) {
                Ok(fk) => fk.converged && self.lp.output().pose.iter().all(|v| v.is_finite()),
                Err(_) => false,
            };
        if !converged {
            self.misses += 1;
            self.pose.copy_from_slice(self.lp.estimate());
            // The differences restart after the miss; the velocity is held meanwhile.
            self.history_len = 0;
            if self.misses >= self.max_misses {
                self.stopped = true;
            }
            return false;
        }
        self.misses = 0;
        self.pose.copy_from_slice(&self.lp.output().pose);
        let motion = self.robot.motion();
        if measurement.has_rates && self.rates_to_velocity(measurement) {
            // The velocity came from the winch rates.
        } else {
            // Second-order backward differences of the estimates (first order after a reset).
            for (k, &index) in motion.coordinates().iter().enumerate() {
                let d1 = difference(index, self.pose[k], self.history[0][k]);
                let d2 = difference(index, self.pose[k], self.history[1][k]);
                self.velocity[k] = match self.history_len {
                    0 => self.velocity[k],
                    1 => d1 / dt,
                    _ => (4.0 * d1 - d2) / (2.0 * dt),
                };
            }
        }
        let [h0, h1] = &mut self.history;
        h1.copy_from_slice(h0);
        h0.copy_from_slice(&self.pose);
        self.history_len = (self.history_len + 1).min(2);
        true
    }

    /// The velocity from measured winch rates: l̇ = −r·α̇ = −Aᵀ·(ṗ; ω) at the estimate, solved in
    /// least squares; Euler rates from ω. False (and nothing written) where it cannot be solved.
    fn rates_to_velocity(&mut self, measurement: &Measurement) -> bool {
        let (n, dof) = (self.n(), self.dof());
        let motion = self.robot.motion();
        if self
            .robot
            .structure_matrix_mut(&self.pose, self.model, &mut self.data)
            .is_err()
        {
            return false;
        }
        let a = &self.data.structure;
        let mut normal = Matrix6::identity();
        let mut rhs = Vector6::zeros();
        for r in 0..dof {
            for c in 0..dof {
                normal[(r, c)] = (0..n).map(|j| a[(r, j)] * a[(c, j)]).sum();
            }
            // A·l̇ with l̇ = −r·α̇ gives −A·Aᵀ·twist.
            rhs[r] = (0..n).map(|j| a[(r, j)] * self.radius[j] * measurement.rates[j]).sum();
        }
        let Some(twist) = normal.lu().solve(&rhs) else {
            return false;
        };
        if motion == Motion::R3T3 {
            let angles = Vector3::new(self.pose[3], self.pose[4], self.pose[5]);
            let Some(e_inv) = angular_velocity_map(&angles).try_inverse() else {
                return false;
            };
            let rates = e_inv * Vector3::new(twist[3], twist[4], twist[5]);
            self.velocity[..3].copy_from_slice(&twist.as_slice()[..3]);
            self.velocity[3..].copy_from_slice(rates.as_slice());
        } else {
            // The other motions turn about z only, where ω_z = φ̇.
            self.velocity.copy_from_slice(&twist.as_slice()[..dof]);
        }
        self.structure_at_pose = true;
        self.velocity.iter().all(|v| v.is_finite())
    }

    /// The reference's cable lengths and winch angles, and the winch rates and accelerations
    /// by central differences along the reference's Taylor curve (exact to O(h²)).
    pub fn reference_angles(&mut self, reference: &Reference) -> Result<()> {
        let n = self.n();
        let h = REFERENCE_STEP;
        for (sign, which) in [(-1.0, 0), (1.0, 1), (0.0, 2)] {
            let s = sign * h;
            for k in 0..self.dof() {
                self.scratch[k] =
                    reference.pose[k] + s * reference.velocity[k] + 0.5 * s * s * reference.acceleration[k];
            }
            self.robot
                .inverse_kinematics_mut(&self.scratch, self.model, &mut self.data)?;
            let home = self.lp.home_lengths();
            let out = match which {
                0 => &mut self.angles_minus,
                1 => &mut self.angles_plus,
                _ => &mut self.ref_angles,
            };
            for i in 0..n {
                out[i] = -(self.data.lengths[i] - home[i]) / self.radius[i];
            }
        }
        self.ref_lengths.copy_from_slice(&self.data.lengths);
        for i in 0..n {
            self.ref_rates[i] = (self.angles_plus[i] - self.angles_minus[i]) / (2.0 * h);
            self.ref_accelerations[i] =
                (self.angles_plus[i] - 2.0 * self.ref_angles[i] + self.angles_minus[i]) / (h * h);
        }
        // Rigid angles are relative to the rigid home lengths; elastic homes hold unstrained
        // lengths, so the rigid angles of the reference are recomputed in `command` (position).
        Ok(())
    }

    /// The motor torque, beyond r·T, that the winch model asks for at the reference:
    /// J·α̈_ref + b·α̇_ref + τc·tanh(α̇_ref/ω) (0 without winches).
    pub fn winch_feedforward(&self, i: usize) -> f64 {
        self.winches.as_ref().map_or(0.0, |w| {
            w.inertia[i] * self.ref_accelerations[i] + w.friction(i, self.ref_rates[i])
        })
    }

    fn torque_limit(&self, i: usize) -> f64 {
        self.winches.as_ref().map_or(f64::INFINITY, |w| w.torque_limit[i])
    }

    /// Writes the command of the intended `tensions` (each within [t_min, t_max]) in the drive
    /// mode, after [`Core::reference_angles`]. Returns whether a torque limit clipped it.
    pub fn command(&self, tensions: &[f64], command: &mut Command) -> bool {
        let n = self.n();
        let mut saturated = false;
        command.mode = self.mode;
        command.tensions.copy_from_slice(tensions);
        for i in 0..n {
            let wanted = self.radius[i] * tensions[i] + self.winch_feedforward(i);
            let limit = self.torque_limit(i);
            let torque = wanted.clamp(-limit, limit);
            saturated |= torque != wanted;
            match self.mode {
                DriveMode::Tension => {
                    command.values[i] = tensions[i];
                    command.feedforward[i] = 0.0;
                }
                DriveMode::Torque => {
                    command.values[i] = torque;
                    command.feedforward[i] = 0.0;
                }
                DriveMode::Position => {
                    command.values[i] = self.position_angle(i, tensions[i]);
                    command.feedforward[i] = torque;
                }
                DriveMode::Velocity => {
                    command.values[i] = self.ref_rates[i];
                    command.feedforward[i] = torque;
                }
            }
        }
        saturated && self.mode != DriveMode::Tension
    }

    /// The winch angle of cable i at the reference: rigid, from its length; elastic, from the
    /// unstrained length L0 = EA·l/(EA + T) that carries the tension T at the reference's
    /// length l.
    pub fn position_angle(&self, i: usize, tension: f64) -> f64 {
        match self.cable {
            CableKind::Elastic => {
                let ea = self.axial_stiffness[i];
                let l0 = if ea.is_finite() {
                    ea * self.ref_lengths[i] / (ea + tension)
                } else {
                    self.ref_lengths[i]
                };
                -(l0 - self.lp.home_lengths()[i]) / self.radius[i]
            }
            _ => self.ref_angles[i],
        }
    }

    /// The safe stop: minimum tensions, the winches held (position: the angles measured when
    /// the stop began; velocity: zero rate; torque: r·t_min). Latched until `reset`.
    pub fn safe_stop(&mut self, measurement: &Measurement, command: &mut Command) {
        self.stopped = true;
        if !self.holding {
            self.hold.copy_from_slice(&measurement.angles);
            self.holding = true;
        }
        let n = self.n();
        command.mode = self.mode;
        for i in 0..n {
            let limit = self.torque_limit(i);
            let torque = (self.radius[i] * self.t_min[i]).clamp(-limit, limit);
            command.tensions[i] = self.t_min[i];
            let (value, feedforward) = match self.mode {
                DriveMode::Tension => (self.t_min[i], 0.0),
                DriveMode::Torque => (torque, 0.0),
                DriveMode::Position => (self.hold[i], torque),
                DriveMode::Velocity => (0.0, torque),
            };
            command.values[i] = value;
            command.feedforward[i] = feedforward;
        }
        command.feasible = false;
        command.saturated = false;
        command.safe_stop = true;
    }

    /// The NaN guard: a command with a non-finite value becomes the safe stop.
    pub fn guard(&mut self, measurement: &Measurement, command: &mut Command) {
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        if !(finite(&command.values) && finite(&command.feedforward) && finite(&command.tensions)) {
            self.safe_stop(measurement, command);
        }
    }
}

/// The sizes of a command buffer for `n` cables.
fn check_command(command: &Command, n: usize) -> Result<()> {
    for (argument, values) in [
        ("command.values", &command.values),
        ("command.feedforward", &command.feedforward),
        ("command.tensions", &command.tensions),
    ] {
        if values.len() != n {
            return Err(CdprError::WrongLength {
                argument,
                expected: n,
                got: values.len(),
            });
        }
    }
    Ok(())
}

/// The error `reference − estimate` of coordinate `index` (angles wrapped to (−π, π]).
pub(crate) fn difference(index: usize, reference: f64, estimate: f64) -> f64 {
    if index >= 3 {
        wrap_angle(reference - estimate)
    } else {
        reference - estimate
    }
}

/// The wrench of a task-space law and the tensions that exert it: those of the core's method,
/// or, when no tensions within [t_min, t_max] exert it, those of the feasible wrench closest to
/// it ([`project`], weights [`wrench_weights`]).
#[derive(Clone, Debug)]
pub(crate) struct WrenchTensions {
    /// The projection's wrench-row weights.
    pub weights: Vec<f64>,
    /// The wrench the law asks for (dof).
    pub wrench: Vec<f64>,
    pub tensions: Vec<f64>,
    projection: ProjectionWorkspace,
}

impl WrenchTensions {
    pub fn new(robot: &Robot) -> WrenchTensions {
        let (n, dof) = (robot.n_cables(), robot.dof());
        let mut weights = vec![0.0; dof];
        wrench_weights(robot, &mut weights);
        WrenchTensions {
            weights,
            wrench: vec![0.0; dof],
            tensions: vec![0.0; n],
            projection: ProjectionWorkspace::new(dof, n),
        }
    }

    /// The tensions of `wrench` at the estimate (with `pretension` for the methods that take
    /// one) into `command`, flagged `feasible = false, saturated = true` when projected. False:
    /// no structure matrix or no distribution at the estimate (the step must fall to the safe
    /// stop).
    pub fn command(&mut self, core: &mut Core, pretension: Option<&[f64]>, command: &mut Command) -> bool {
        let robot = &*core.robot;
        let dof = robot.dof();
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
            pretension,
            &mut data.tension_workspace,
            &mut self.tensions,
        ) else {
            return false;
        };
        let mut saturated = false;
        if !report.feasible {
            project(
                data.structure.as_slice(),
                dof,
                &self.wrench,
                &self.weights,
                &core.t_min,
                &core.t_max,
                &mut self.projection,
                &mut self.tensions,
            );
            saturated = true;
        }
        saturated |= core.command(&self.tensions, command);
        command.feasible = report.feasible;
        command.saturated = saturated;
        true
    }
}
