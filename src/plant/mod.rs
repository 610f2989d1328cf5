//! The plant: the robot as it really is, integrated in time (conventions, "Plant and closed
//! loop"). The platform obeys the rigid-body dynamics of `Robot::simulate` under the cable
//! wrench A(q)·T of the plant's cable model, gravity and an external wrench; the cables are
//! rigid (the commanded tensions act, clipped to [0, t_max]) or elastic (pull-only
//! spring–dampers paid out by winches); the sensors quantise, add seeded noise and delay.
//!
//! [`Plant::new`] allocates every buffer; [`Plant::step`] and [`Plant::measure`] allocate nothing.
//!
//! **Reset.** [`Plant::reset`] puts the platform at a pose and velocity. With rigid cables the
//! angles are kinematic: α = (L0,0 − l)/r with L0,0 = l_home (the conventions' α = −(l − l_home)/r_w,
//! l_home the lengths at the robot's home, or at the reset pose without one), or L0,0 = l + r·α for
//! given angles. With elastic cables the cables are taut at the static tensions of the robot's
//! tension distribution (method "exact"): L0 = the robot's `unstrained_lengths` at the pose, the
//! default angles are α = −(L0 − L0_home)/r (L0_home those lengths at home: the winches pay out
//! unstrained cable), so L0,0 = L0 + r·α = L0_home for every reset pose. Given angles then move
//! the winches from there (L0 = L0,0 − r·α_given). The rates are α̇ = −l̇/r, so no cable stretches at reset.
// `!(x > 0.0)` is meant: it holds for NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod integrator;
mod sensors;
mod spec;
mod state;

use std::sync::Arc;

use nalgebra::{DMatrix, Vector3};

pub use integrator::{largest_stable_step, RK4_DAMPED_LIMIT, RK4_UNDAMPED_LIMIT};
pub use sensors::{encoder_reading, Encoders, Noise, TensionSensors};
pub use spec::{PlantSpec, DEFAULT_PLANT_RATE, MAX_DELAY};
pub use state::PlantState;

use crate::cables::{CableKind, CableWorkspace};
use crate::data::Data;
use crate::error::{check_vector, CdprError, Result};
use crate::model::Robot;
use crate::pose::{angular_velocity_map, expand_coordinates};
use crate::signals::{Command, DriveMode, Measurement};
use crate::tensions::Method;
use integrator::{eigenvalue_bound, Rk4};
use sensors::{copy_measurement, encoder_reading as read_encoder, DelayLine};

/// The most plant steps one `step` call takes.
pub const MAX_SUBSTEPS: f64 = 1e9;

/// The robot as it really is; see the module documentation.
#[derive(Clone, Debug)]
pub struct Plant {
    model: Model,
    scratch: Scratch,
    /// (q, q̇) and, elastic, (α, α̇).
    y: Vec<f64>,
    rk: Rk4,
    state: PlantState,
    h: f64,
    stable_step: f64,
    time_base: f64,
    steps: u64,
    ready: bool,
    noise: Noise,
    delay: DelayLine,
    reading: Measurement,
    slack_events: u64,
    slack_in_step: Vec<bool>,
    external: [f64; 6],
    has_external: bool,
}

/// What stays fixed between resets.
#[derive(Clone, Debug)]
struct Model {
    robot: Arc<Robot>,
    spec: PlantSpec,
    dof: usize,
    n: usize,
    elastic: bool,
    radius: Vec<f64>,
    stiffness: Vec<f64>,
    damping: Vec<f64>,
    /// L0,0: the unstrained length at α = 0 (rigid: the length at α = 0).
    l00: Vec<f64>,
}

/// Per-evaluation scratch.
#[derive(Clone, Debug)]
struct Scratch {
    data: Data,
    lengths: Vec<f64>,
    length_rates: Vec<f64>,
    tensions: Vec<f64>,
    slack: Vec<bool>,
    /// Rigid cables: the applied clip(t_cmd, 0, t_max) of the current command.
    applied: Vec<f64>,
}

impl Plant {
    /// A plant of `robot` described by `spec`. It must be [`Plant::reset`] before it steps.
    pub fn new(robot: Arc<Robot>, spec: PlantSpec) -> Result<Plant> {
        spec.check(&robot)?;
        let (dof, n) = (robot.dof(), robot.n_cables());
        let elastic = spec.cable == CableKind::Elastic;
        let radius = match &spec.winches {
            Some(w) => w.radius.clone(),
            None => vec![robot.winch_radius().unwrap_or(1.0); n],
        };
        let stiffness = (0..n).map(|i| robot.axial_stiffness(i)).collect();
        let damping = (0..n).map(|i| robot.cables().map_or(0.0, |c| c.damping[i])).collect();
        let len = if elastic { 2 * dof + 2 * n } else { 2 * dof };
        let mut reading = Measurement::new(n);
        reading.has_rates = spec.encoders.is_none();
        reading.has_tensions = spec.tension_sensors.is_some();
        Ok(Plant {
            scratch: Scratch {
                data: robot.data(),
                lengths: vec![0.0; n],
                length_rates: vec![0.0; n],
                tensions: vec![0.0; n],
                slack: vec![false; n],
                applied: vec![0.0; n],
            },
            y: vec![0.0; len],
            rk: Rk4::new(len),
            state: PlantState::new(dof, n),
            h: 1.0 / spec.plant_rate,
            stable_step: f64::INFINITY,
            time_base: 0.0,
            steps: 0,
            ready: false,
            noise: Noise::new(spec.seed),
            delay: DelayLine::new(n, spec.delay),
            reading,
            slack_events: 0,
            slack_in_step: vec![false; n],
            external: [0.0; 6],
            has_external: false,
            model: Model {
                robot,
                spec,
                dof,
                n,
                elastic,
                radius,
                stiffness,
                damping,
                l00: vec![0.0; n],
            },
        })
    }

    pub fn robot(&self) -> &Arc<Robot> {
        &self.model.robot
    }

    pub fn spec(&self) -> &PlantSpec {
        &self.model.spec
    }

    pub fn n_cables(&self) -> usize {
        self.model.n
    }

    pub fn dof(&self) -> usize {
        self.model.dof
    }

    /// The drum radii the plant uses (the winches', or the robot's winch radius).
    pub fn radius(&self) -> &[f64] {
        &self.model.radius
    }

    /// The plant step h = 1/plant_rate (s).
    pub fn plant_step(&self) -> f64 {
        self.h
    }

    pub fn plant_rate(&self) -> f64 {
        self.model.spec.plant_rate
    }

    /// The largest stable RK4 step of the elastic cables at the reset pose (s; inf for rigid
    /// cables and before the first reset). See [`Plant::reset`].
    pub fn stable_step(&self) -> f64 {
        self.stable_step
    }

    /// The state after the last reset or step.
    pub fn state(&self) -> &PlantState {
        &self.state
    }

    /// Transitions of a cable from taut to slack over the plant steps since the reset.
    pub fn slack_events(&self) -> u64 {
        self.slack_events
    }

    /// Per cable: slack at the end of any plant step of the last [`Plant::step`].
    pub fn slack_in_last_step(&self) -> &[bool] {
        &self.slack_in_step
    }

    /// Changes the plant rate (the stable-step check applies once the plant is reset).
    pub fn set_plant_rate(&mut self, rate: f64) -> Result<()> {
        spec::check_rate(rate)?;
        let h = 1.0 / rate;
        self.check_step_size(h)?;
        self.time_base = self.state.time;
        self.steps = 0;
        self.h = h;
        self.model.spec.plant_rate = rate;
        Ok(())
    }

    /// The external wrench on the platform (dof, motion rows, moments about the platform
    /// origin), held until changed; `None` removes it. Allocates nothing.
    pub fn set_external(&mut self, wrench: Option<&[f64]>) -> Result<()> {
        match wrench {
            Some(w) => {
                check_vector("external", w, self.model.dof)?;
                self.external[..w.len()].copy_from_slice(w);
                self.has_external = true;
            }
            None => self.has_external = false,
        }
        Ok(())
    }

    fn check_step_size(&self, h: f64) -> Result<()> {
        if h > self.stable_step {
            return Err(CdprError::invalid(
                "plant_rate",
                format!(
                    "the plant step 1/plant_rate = {h:.6e} s exceeds the largest stable RK4 step of these elastic cables, {:.6e} s (plant_rate >= {:.6e} Hz)",
                    self.stable_step,
                    1.0 / self.stable_step
                ),
            ));
        }
        Ok(())
    }

    /// Puts the platform at `pose` with `velocity` (zeros when `None`) and the winches as the
    /// module documentation says (or at `angles`); time 0, sensors and noise re-seeded, the
    /// delay line filled with the reading at reset. Elastic cables: computes the largest stable
    /// RK4 step at this state and refuses a plant step beyond it.
    pub fn reset(&mut self, pose: &[f64], velocity: Option<&[f64]>, angles: Option<&[f64]>) -> Result<()> {
        let (dof, n) = (self.model.dof, self.model.n);
        check_vector("pose", pose, dof)?;
        if let Some(v) = velocity {
            check_vector("velocity", v, dof)?;
        }
        if let Some(a) = angles {
            check_vector("angles", a, n)?;
        }
        self.ready = false;
        let robot = Arc::clone(&self.model.robot);
        let model = self.model.spec.model;
        let zeros = [0.0; 6];
        let velocity = velocity.unwrap_or(&zeros[..dof]);
        self.y[..dof].copy_from_slice(pose);
        self.y[dof..2 * dof].copy_from_slice(velocity);

        // The geometric lengths at home and at the pose, and their rates.
        let home = robot.home().map(|h| h.to_vec()).unwrap_or_else(|| pose.to_vec());
        robot.inverse_kinematics_mut(&home, model, &mut self.scratch.data)?;
        let l_home = self.scratch.data.lengths.clone();
        lengths_and_rates(&self.model, &mut self.scratch, &self.y)?;
        let r = self.model.radius.clone();
        let mut ws = CableWorkspace::new(&robot);
        let kind = self.model.spec.cable;
        // The winches pay out unstrained cable: elastic angles count it from the unstrained
        // lengths that hold home at its static tensions, α = −(L0 − L0_home)/r, so that
        // L0,0 = L0_home whatever the reset pose (rigid cables: L0 = l).
        let zero_lengths = if self.model.elastic {
            let report = robot.unstrained_lengths_mut(&home, kind, model, Method::Exact, None, &mut ws)?;
            if !report.feasible {
                return Err(CdprError::invalid(
                    "pose",
                    "no feasible tensions hold the platform at home, so the winch angles have no zero",
                ));
            }
            ws.unstrained.clone()
        } else {
            l_home
        };
        let report = robot.unstrained_lengths_mut(pose, kind, model, Method::Exact, None, &mut ws)?;
        let reset_lengths = if self.model.elastic {
            &ws.unstrained
        } else {
            &self.scratch.lengths
        };
        let default_angles: Vec<f64> = (0..n).map(|i| -(reset_lengths[i] - zero_lengths[i]) / r[i]).collect();
        let alpha = angles.map(|a| a.to_vec()).unwrap_or_else(|| default_angles.clone());
        if !report.feasible {
            return Err(CdprError::invalid(
                "pose",
                format!(
                    "the cables cannot hold this pose statically within [t_min, t_max] (wrench residual {:.3e}): the plant starts taut at the static tensions",
                    report.residual
                ),
            ));
        }
        if self.model.elastic {
            for i in 0..n {
                self.model.l00[i] = ws.unstrained[i] + r[i] * default_angles[i];
                self.y[2 * dof + i] = alpha[i];
                self.y[2 * dof + n + i] = -self.scratch.length_rates[i] / r[i];
            }
        } else {
            for i in 0..n {
                self.model.l00[i] = self.scratch.lengths[i] + r[i] * alpha[i];
            }
            self.scratch.applied.copy_from_slice(&ws.tensions);
        }
        geometry(&self.model, &mut self.scratch, &self.y)?;
        self.stable_step = if self.model.elastic {
            stable_step(&self.model, &mut self.scratch, &self.y)?
        } else {
            f64::INFINITY
        };
        self.check_step_size(self.h)?;
        self.time_base = 0.0;
        self.steps = 0;
        self.slack_events = 0;
        self.slack_in_step.copy_from_slice(&self.scratch.slack);
        self.publish();
        self.noise = Noise::new(self.model.spec.seed);
        self.take_reading();
        self.delay.fill(&self.reading);
        self.ready = true;
        Ok(())
    }

    /// The number of plant steps in `dt`, or the error of a `dt` that is not a whole number of
    /// them.
    pub fn substeps(&self, dt: f64) -> Result<usize> {
        let steps = dt * self.model.spec.plant_rate;
        let k = steps.round();
        if !(dt.is_finite() && dt > 0.0 && (1.0..=MAX_SUBSTEPS).contains(&k)) || (steps - k).abs() > 1e-9 * k {
            return Err(CdprError::invalid(
                "dt",
                format!(
                    "must be a whole number (1 to 1e9) of plant steps 1/plant_rate = {:.6e} s, got {dt} s",
                    self.h
                ),
            ));
        }
        Ok(k as usize)
    }

    /// Advances the plant by `dt` (a whole number of plant steps) under `command`, held constant
    /// (zero-order hold). The command's mode must be the plant's drive and its values finite. On
    /// an error the state is left as it was. Allocates nothing.
    pub fn step(&mut self, command: &Command, dt: f64) -> Result<()> {
        if !self.ready {
            return Err(CdprError::invalid("plant", "reset the plant before stepping it"));
        }
        let n = self.model.n;
        command.check(n)?;
        if command.mode != self.model.spec.drive {
            return Err(CdprError::invalid(
                "command",
                format!(
                    "a '{}' command for a plant with drive '{}' (in {})",
                    command.mode.name(),
                    self.model.spec.drive.name(),
                    self.model.spec.drive.unit()
                ),
            ));
        }
        let substeps = self.substeps(dt)?;
        if !self.model.elastic {
            let t_max = self.model.robot.tension_max();
            for ((applied, value), limit) in self.scratch.applied.iter_mut().zip(&command.values).zip(t_max) {
                *applied = value.clamp(0.0, *limit);
            }
        }
        self.rk.backup.copy_from_slice(&self.y);
        let events = self.slack_events;
        self.slack_in_step.iter_mut().for_each(|s| *s = false);
        match self.integrate(command, substeps) {
            Ok(()) => {
                self.publish();
                Ok(())
            }
            Err(e) => {
                self.y.copy_from_slice(&self.rk.backup);
                self.slack_events = events;
                let _ = geometry(&self.model, &mut self.scratch, &self.y);
                self.state.slack.copy_from_slice(&self.scratch.slack);
                self.slack_in_step.copy_from_slice(&self.scratch.slack);
                Err(e)
            }
        }
    }

    fn integrate(&mut self, command: &Command, substeps: usize) -> Result<()> {
        let h = self.h;
        let external = self.has_external.then_some(&self.external[..self.model.dof]);
        for _ in 0..substeps {
            let Rk4 { k, stage, .. } = &mut self.rk;
            // The geometry of y is in the scratch (from the reset or the last step).
            derivative(&self.model, &mut self.scratch, &self.y, command, external, &mut k[0])?;
            for s in 1..4 {
                let c = integrator::STAGE_OFFSET[s] * h;
                let (done, rest) = k.split_at_mut(s);
                for ((out, &yi), &ki) in stage.iter_mut().zip(&self.y).zip(&done[s - 1]) {
                    *out = yi + c * ki;
                }
                geometry(&self.model, &mut self.scratch, stage)?;
                derivative(&self.model, &mut self.scratch, stage, command, external, &mut rest[0])?;
            }
            self.rk.advance(&mut self.y, h);
            if let Some(i) = self.y.iter().position(|v| !v.is_finite()) {
                return Err(CdprError::invalid(
                    "dt",
                    format!("the plant state became non-finite (entry {i}): the motion left the model"),
                ));
            }
            geometry(&self.model, &mut self.scratch, &self.y)?;
            for i in 0..self.model.n {
                let slack = self.scratch.slack[i];
                if slack && !self.state.slack[i] {
                    self.slack_events += 1;
                }
                self.state.slack[i] = slack;
                self.slack_in_step[i] |= slack;
            }
            self.steps += 1;
        }
        Ok(())
    }

    /// Copies the state vector and the last geometry into `state`.
    fn publish(&mut self) {
        let Model { dof, n, elastic, .. } = self.model;
        let s = &mut self.state;
        s.time = self.time_base + self.steps as f64 * self.h;
        s.pose.copy_from_slice(&self.y[..dof]);
        s.velocity.copy_from_slice(&self.y[dof..2 * dof]);
        s.lengths.copy_from_slice(&self.scratch.lengths);
        s.length_rates.copy_from_slice(&self.scratch.length_rates);
        s.slack.copy_from_slice(&self.scratch.slack);
        for i in 0..n {
            let r = self.model.radius[i];
            if elastic {
                s.angles[i] = self.y[2 * dof + i];
                s.rates[i] = self.y[2 * dof + n + i];
                s.unstrained_lengths[i] = self.model.l00[i] - r * s.angles[i];
                s.tensions[i] = self.scratch.tensions[i];
            } else {
                s.angles[i] = (self.model.l00[i] - s.lengths[i]) / r;
                s.rates[i] = -s.length_rates[i] / r;
                s.unstrained_lengths[i] = s.lengths[i];
                s.tensions[i] = self.scratch.applied[i];
            }
        }
    }

    /// What the sensors read now, into `self.reading`.
    fn take_reading(&mut self) {
        let s = &self.state;
        let spec = &self.model.spec;
        let m = &mut self.reading;
        m.time = s.time;
        for i in 0..self.model.n {
            m.angles[i] = match &spec.encoders {
                Some(e) => read_encoder(e, s.angles[i], self.noise.scaled(e.noise)),
                None => s.angles[i],
            };
            m.rates[i] = if m.has_rates { s.rates[i] } else { 0.0 };
        }
        for i in 0..self.model.n {
            m.tensions[i] = match &spec.tension_sensors {
                Some(t) => s.tensions[i] + self.noise.scaled(t.noise),
                None => 0.0,
            };
        }
    }

    /// Reads the sensors now and writes into `out` the reading taken `delay` calls earlier (the
    /// reading at reset before that many calls). `out` must be sized for this plant's cables.
    /// Allocates nothing.
    pub fn measure(&mut self, out: &mut Measurement) -> Result<()> {
        if !self.ready {
            return Err(CdprError::invalid("plant", "reset the plant before measuring it"));
        }
        let n = self.model.n;
        for (argument, len) in [
            ("measurement.angles", out.angles.len()),
            ("measurement.rates", out.rates.len()),
            ("measurement.tensions", out.tensions.len()),
        ] {
            if len != n {
                return Err(CdprError::WrongLength {
                    argument,
                    expected: n,
                    got: len,
                });
            }
        }
        self.take_reading();
        copy_measurement(&self.reading, self.delay.advance());
        copy_measurement(self.delay.oldest(), out);
        Ok(())
    }

    /// The motor torque (after its limit) that `command` makes winch `i` apply at the current
    /// state; tension drives: the applied tension times the drum radius.
    pub fn drive_torque(&self, command: &Command, i: usize) -> f64 {
        let (dof, n) = (self.model.dof, self.model.n);
        match &self.model.spec.winches {
            Some(w) if self.model.elastic => {
                let (alpha, rate) = (self.y[2 * dof + i], self.y[2 * dof + n + i]);
                w.limit_torque(i, drive_torque(&self.model, w, command, i, alpha, rate))
            }
            _ => self.model.radius[i] * command.values[i].clamp(0.0, self.model.robot.tension_max()[i]),
        }
    }

    /// A measurement sized for this plant (what [`Plant::measure`] writes into).
    pub fn new_measurement(&self) -> Measurement {
        self.reading.clone()
    }
}

/// Inverse kinematics, structure matrix, lengths and their exact rates at the state `y`:
/// l̇_i = −a_iᵀ·(ṗ; ω), a_i the structure matrix's column (the cable's unit vector towards the
/// frame and its moment about the platform origin), ω = E(φ)·φ̇.
fn lengths_and_rates(model: &Model, scratch: &mut Scratch, y: &[f64]) -> Result<()> {
    let robot = &model.robot;
    let dof = model.dof;
    robot.structure_matrix_mut(&y[..dof], model.spec.model, &mut scratch.data)?;
    let twist = twist_of(robot, &scratch.data, &y[dof..2 * dof]);
    let coordinates = robot.motion().coordinates();
    // Column-major: column i of the dof × n structure matrix.
    let columns = scratch.data.structure.as_slice().chunks_exact(dof);
    for (i, column) in columns.enumerate() {
        let mut rate = 0.0;
        for (a, &index) in column.iter().zip(coordinates) {
            rate -= a * twist[index];
        }
        scratch.length_rates[i] = rate;
    }
    scratch.lengths.copy_from_slice(&scratch.data.lengths);
    Ok(())
}

/// The platform's twist (ṗ; ω) in the full six rows for pose rates `velocity` at the pose in
/// `data`.
fn twist_of(robot: &Robot, data: &Data, velocity: &[f64]) -> [f64; 6] {
    let full = expand_coordinates(robot.motion(), velocity);
    let omega = angular_velocity_map(&data.pose.angles) * Vector3::new(full[3], full[4], full[5]);
    [full[0], full[1], full[2], omega.x, omega.y, omega.z]
}

/// [`lengths_and_rates`] and, elastic, the spring–damper tensions
/// T = max(0, (EA·(l − L0) + η·(l̇ − L̇0))/L0) with L0 = L0,0 − r·α, L̇0 = −r·α̇.
fn geometry(model: &Model, scratch: &mut Scratch, y: &[f64]) -> Result<()> {
    lengths_and_rates(model, scratch, y)?;
    let (dof, n) = (model.dof, model.n);
    if model.elastic {
        for i in 0..n {
            let r = model.radius[i];
            let (alpha, rate) = (y[2 * dof + i], y[2 * dof + n + i]);
            let l0 = model.l00[i] - r * alpha;
            if !(l0 > 0.0) {
                return Err(CdprError::invalid(
                    "plant",
                    format!("cable {i}: the winch wound in the whole cable (unstrained length {l0:.6e} m)"),
                ));
            }
            let force = (model.stiffness[i] * (scratch.lengths[i] - l0)
                + model.damping[i] * (scratch.length_rates[i] + r * rate))
                / l0;
            scratch.tensions[i] = force.max(0.0);
            scratch.slack[i] = !(force > 0.0);
        }
    } else {
        for i in 0..n {
            scratch.slack[i] = !(scratch.applied[i] > 0.0);
        }
    }
    Ok(())
}

/// dy/dt at `y`, whose geometry is in `scratch`: q̇; q̈ from the forward dynamics; elastic,
/// α̇ and J·α̈ = τ − r·T − b·α̇ − τc·tanh(α̇/ω) with τ the limited drive torque.
fn derivative(
    model: &Model,
    scratch: &mut Scratch,
    y: &[f64],
    command: &Command,
    external: Option<&[f64]>,
    dy: &mut [f64],
) -> Result<()> {
    let (dof, n) = (model.dof, model.n);
    let tensions = if model.elastic {
        &scratch.tensions
    } else {
        &scratch.applied
    };
    dy[..dof].copy_from_slice(&y[dof..2 * dof]);
    let (_, acceleration) = dy.split_at_mut(dof);
    model.robot.acceleration_from_structure(
        &y[dof..2 * dof],
        tensions,
        external,
        &scratch.data,
        &mut acceleration[..dof],
    )?;
    if model.elastic {
        let winches = model.spec.winches.as_ref().expect("checked by PlantSpec::check");
        for i in 0..n {
            let (alpha, rate) = (y[2 * dof + i], y[2 * dof + n + i]);
            let torque = winches.limit_torque(i, drive_torque(model, winches, command, i, alpha, rate));
            dy[2 * dof + i] = rate;
            dy[2 * dof + n + i] =
                (torque - model.radius[i] * scratch.tensions[i] - winches.friction(i, rate)) / winches.inertia[i];
        }
    }
    Ok(())
}

/// τ_cmd of the drive: torque, the command; position, kp·(α_cmd − α) − kd·α̇ + τ_ff; velocity,
/// kv·(α̇_cmd − α̇) + τ_ff.
#[inline]
fn drive_torque(
    model: &Model,
    winches: &crate::winches::Winches,
    command: &Command,
    i: usize,
    alpha: f64,
    rate: f64,
) -> f64 {
    let gain = |g: &Option<Vec<f64>>| g.as_ref().map_or(0.0, |g| g[i]);
    match model.spec.drive {
        DriveMode::Torque => command.values[i],
        DriveMode::Position => {
            gain(&winches.kp) * (command.values[i] - alpha) - gain(&winches.kd) * rate + command.feedforward[i]
        }
        DriveMode::Velocity => gain(&winches.kv) * (command.values[i] - rate) + command.feedforward[i],
        DriveMode::Tension => 0.0,
    }
}

/// The largest stable RK4 step at the state `y` (geometry in `scratch`), from the axial
/// frequencies of the elastic cables: in cable-stretch coordinates s = l − L0, s̈ = −Λ·K·s with
/// K = diag(EA/L0), Λ = A_ᵀ·M⁻¹·A (the platform's mobility along the cables, from the forward
/// dynamics) + diag(r²/J) (the winches' reflected mass in series); the cable damping diag(η/L0)
/// likewise; the drives' and the friction's stiffness and damping per winch (kp/J;
/// (b + τc/ω + kd or kv)/J) are added. |λ| is bounded by [`eigenvalue_bound`] and the step by
/// the RK4 limit on it.
fn stable_step(model: &Model, scratch: &mut Scratch, y: &[f64]) -> Result<f64> {
    let (dof, n) = (model.dof, model.n);
    let robot = &model.robot;
    let winches = model.spec.winches.as_ref().expect("checked by PlantSpec::check");
    let zero_v = vec![0.0; dof];
    let mut base = vec![0.0; dof];
    let mut unit = vec![0.0; n];
    robot.acceleration_from_structure(&zero_v, &unit, None, &scratch.data, &mut base)?;
    let mut mobility = DMatrix::<f64>::zeros(n, n);
    let mut response = vec![0.0; dof];
    let coordinates = robot.motion().coordinates();
    for j in 0..n {
        unit[j] = 1.0;
        robot.acceleration_from_structure(&zero_v, &unit, None, &scratch.data, &mut response)?;
        unit[j] = 0.0;
        for (r, b) in response.iter_mut().zip(&base) {
            *r -= b;
        }
        let twist = twist_of(robot, &scratch.data, &response);
        for i in 0..n {
            let mut value = 0.0;
            for (row, &index) in coordinates.iter().enumerate() {
                value += scratch.data.structure[(row, i)] * twist[index];
            }
            mobility[(i, j)] = value;
        }
    }
    let mobility = (&mobility + mobility.transpose()) * 0.5;
    let mut lambda = mobility;
    for i in 0..n {
        lambda[(i, i)] += model.radius[i] * model.radius[i] / winches.inertia[i];
    }
    let l0: Vec<f64> = (0..n)
        .map(|i| model.l00[i] - model.radius[i] * y[2 * dof + i])
        .collect();
    let largest = |weights: &[f64]| -> f64 {
        let mut m = lambda.clone();
        for i in 0..n {
            for j in 0..n {
                m[(i, j)] *= (weights[i] * weights[j]).sqrt();
            }
        }
        m.symmetric_eigenvalues().max().max(0.0)
    };
    let k: Vec<f64> = (0..n).map(|i| model.stiffness[i] / l0[i]).collect();
    let c: Vec<f64> = (0..n).map(|i| model.damping[i] / l0[i]).collect();
    let gain = |g: &Option<Vec<f64>>, i: usize| g.as_ref().map_or(0.0, |g| g[i]);
    let (mut drive_k, mut drive_c) = (0.0_f64, 0.0_f64);
    for i in 0..n {
        let j = winches.inertia[i];
        let friction = winches.viscous[i] + winches.coulomb[i] / winches.coulomb_speed[i];
        let (kp, kd) = match model.spec.drive {
            DriveMode::Position => (gain(&winches.kp, i), gain(&winches.kd, i)),
            DriveMode::Velocity => (0.0, gain(&winches.kv, i)),
            _ => (0.0, 0.0),
        };
        drive_k = drive_k.max(kp / j);
        drive_c = drive_c.max((friction + kd) / j);
    }
    let rho_k = largest(&k) + drive_k;
    let rho_c = largest(&c) + drive_c;
    Ok(largest_stable_step(eigenvalue_bound(rho_k, rho_c), rho_c > 0.0))
}
