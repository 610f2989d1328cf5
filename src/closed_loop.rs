//! The closed loop: a controller at its control rate, a plant at its (integer multiple) plant
//! rate, a zero-order hold between them (conventions, "Plant and closed loop").
//!
//! At each control instant t_k = k/control_rate the plant is measured, the controller writes a
//! command from the measurement and the reference at t_k, and the plant runs one control period
//! under it. Sample k of the result is the state at t_k and the command issued there.
// `!(x > y)` is meant: it holds for NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::time::Instant;

use nalgebra::Vector3;

use crate::error::{check_vector, try_filled, CdprError, Result};
use crate::plant::Plant;
use crate::pose::{rotation_matrix, wrap_angle};
use crate::signals::{Command, Controller, Measurement, Reference};

/// A reference sampled at its own times (row-major, N × dof each): a `Trajectory`.
#[derive(Clone, Copy, Debug)]
pub struct ReferenceSamples<'a> {
    /// Strictly increasing sample times (s), N ≥ 2.
    pub time: &'a [f64],
    pub poses: &'a [f64],
    pub velocities: &'a [f64],
    pub accelerations: &'a [f64],
}

/// Settings of [`simulate_loop`].
#[derive(Clone, Debug, PartialEq)]
pub struct LoopOptions {
    /// Controller rate (Hz); it must divide the plant rate.
    pub control_rate: f64,
    /// Overrides the plant's rate (Hz).
    pub plant_rate: Option<f64>,
    /// Start pose and velocity of the plant (default: the reference's first sample).
    pub start: Option<(Vec<f64>, Vec<f64>)>,
}

impl Default for LoopOptions {
    fn default() -> Self {
        LoopOptions {
            control_rate: 1000.0,
            plant_rate: None,
            start: None,
        }
    }
}

/// Time series at the control rate (row-major, one row per control instant) and their metrics.
#[derive(Clone, Debug, PartialEq)]
pub struct ClosedLoopRun {
    pub samples: usize,
    pub dof: usize,
    pub n: usize,
    /// t_k (s), N.
    pub time: Vec<f64>,
    /// True poses, N × dof.
    pub poses: Vec<f64>,
    /// The controller's pose estimates (NaN when it reports none), N × dof.
    pub estimates: Vec<f64>,
    /// Reference poses, N × dof.
    pub references: Vec<f64>,
    /// Plant tensions, N × n.
    pub tensions: Vec<f64>,
    /// Plant unstrained lengths, N × n.
    pub unstrained_lengths: Vec<f64>,
    /// Command values (the drive's unit), N × n.
    pub commands: Vec<f64>,
    /// Motor torques after their limits (torque, position and velocity drives; the applied
    /// tensions times the drum radius for tension drives), N × n.
    pub torques: Vec<f64>,
    /// Slack at t_k or at any plant step of the period ending there, N × n.
    pub slack: Vec<bool>,
    /// The command's flags, N each.
    pub saturated: Vec<bool>,
    pub fk_missed: Vec<bool>,
    pub feasible: Vec<bool>,
    pub safe_stop: Vec<bool>,
    /// Controller time per step (s), N.
    pub controller_time: Vec<f64>,
    /// Translational error ‖p − p_ref‖ (m), N.
    pub position_error: Vec<f64>,
    /// Orientation error (rad): the rotation angle between R and R_ref, N (0 without angles).
    pub orientation_error: Vec<f64>,
    /// Taut-to-slack transitions over the plant steps.
    pub slack_events: u64,
}

impl ClosedLoopRun {
    pub fn position_error_max(&self) -> f64 {
        self.position_error.iter().fold(0.0, |a, &b| a.max(b))
    }
    pub fn position_error_rms(&self) -> f64 {
        (self.position_error.iter().map(|e| e * e).sum::<f64>() / self.samples as f64).sqrt()
    }
    pub fn orientation_error_max(&self) -> f64 {
        self.orientation_error.iter().fold(0.0, |a, &b| a.max(b))
    }
    pub fn tension_max(&self) -> f64 {
        self.tensions.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
    }
    pub fn tension_min(&self) -> f64 {
        self.tensions.iter().fold(f64::INFINITY, |a, &b| a.min(b))
    }
    pub fn infeasible_steps(&self) -> usize {
        self.feasible.iter().filter(|f| !**f).count()
    }
    pub fn saturated_steps(&self) -> usize {
        self.saturated.iter().filter(|f| **f).count()
    }
}

/// Quintic Hermite interpolation of one coordinate on [0, h] from its value, rate and
/// acceleration at both ends: position, velocity and acceleration at `s` ∈ [0, h] are those of
/// one polynomial, so they stay consistent.
#[allow(clippy::too_many_arguments)]
fn quintic(p0: f64, v0: f64, a0: f64, p1: f64, v1: f64, a1: f64, h: f64, s: f64) -> (f64, f64, f64) {
    let u = s / h;
    let (u2, u3) = (u * u, u * u * u);
    let (u4, u5) = (u3 * u, u3 * u2);
    let h00 = 1.0 - 10.0 * u3 + 15.0 * u4 - 6.0 * u5;
    let h10 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5;
    let h20 = 0.5 * (u2 - 3.0 * u3 + 3.0 * u4 - u5);
    let h01 = 10.0 * u3 - 15.0 * u4 + 6.0 * u5;
    let h11 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5;
    let h21 = 0.5 * (u3 - 2.0 * u4 + u5);
    let d00 = -30.0 * u2 + 60.0 * u3 - 30.0 * u4;
    let d10 = 1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u4;
    let d20 = 0.5 * (2.0 * u - 9.0 * u2 + 12.0 * u3 - 5.0 * u4);
    let d11 = -12.0 * u2 + 28.0 * u3 - 15.0 * u4;
    let d21 = 0.5 * (3.0 * u2 - 8.0 * u3 + 5.0 * u4);
    let e00 = -60.0 * u + 180.0 * u2 - 120.0 * u3;
    let e10 = -36.0 * u + 96.0 * u2 - 60.0 * u3;
    let e20 = 0.5 * (2.0 - 18.0 * u + 36.0 * u2 - 20.0 * u3);
    let e11 = -24.0 * u + 84.0 * u2 - 60.0 * u3;
    let e21 = 0.5 * (6.0 * u - 24.0 * u2 + 20.0 * u3);
    let p = h00 * p0 + h10 * h * v0 + h20 * h * h * a0 + h01 * p1 + h11 * h * v1 + h21 * h * h * a1;
    let v = (d00 * p0 + d10 * h * v0 + d20 * h * h * a0 - d00 * p1 + d11 * h * v1 + d21 * h * h * a1) / h;
    let a = (e00 * p0 + e10 * h * v0 + e20 * h * h * a0 - e00 * p1 + e11 * h * v1 + e21 * h * h * a1) / (h * h);
    (p, v, a)
}

impl ReferenceSamples<'_> {
    fn check(&self, dof: usize) -> Result<usize> {
        let n = self.time.len();
        if n < 2 {
            return Err(CdprError::invalid("reference", "needs at least 2 samples"));
        }
        check_vector("reference.time", self.time, n)?;
        if let Some(k) = self.time.windows(2).position(|w| !(w[1] > w[0])) {
            return Err(CdprError::invalid(
                "reference.time",
                format!(
                    "must be strictly increasing: time[{k}] = {}, time[{}] = {}",
                    self.time[k],
                    k + 1,
                    self.time[k + 1]
                ),
            ));
        }
        for (argument, values) in [
            ("reference.poses", self.poses),
            ("reference.velocities", self.velocities),
            ("reference.accelerations", self.accelerations),
        ] {
            if values.len() != n * dof {
                return Err(CdprError::invalid(
                    argument,
                    format!(
                        "expected {n} rows of {dof} coordinates (the plant's motion), got {} values",
                        values.len()
                    ),
                ));
            }
            check_vector(argument, values, n * dof)?;
        }
        Ok(n)
    }

    /// The reference at time `t` (within the samples): the sample itself when `t` is on one
    /// (within 1e-9 of the spacing), else the quintic Hermite interpolation between its
    /// neighbours. `hint` is the interval of the last call (the search starts there).
    fn at(&self, t: f64, dof: usize, hint: &mut usize, out: &mut Reference) {
        let n = self.time.len();
        let mut k = (*hint).min(n - 2);
        while k + 2 < n && self.time[k + 1] <= t {
            k += 1;
        }
        *hint = k;
        let (t0, t1) = (self.time[k], self.time[k + 1]);
        let h = t1 - t0;
        let row = |values: &[f64], r: usize, i: usize| values[r * dof + i];
        for i in 0..dof {
            let s = (t - t0).clamp(0.0, h);
            if s <= 1e-9 * h || s >= h * (1.0 - 1e-9) {
                let r = if s <= 1e-9 * h { k } else { k + 1 };
                out.pose[i] = row(self.poses, r, i);
                out.velocity[i] = row(self.velocities, r, i);
                out.acceleration[i] = row(self.accelerations, r, i);
            } else {
                let (p, v, a) = quintic(
                    row(self.poses, k, i),
                    row(self.velocities, k, i),
                    row(self.accelerations, k, i),
                    row(self.poses, k + 1, i),
                    row(self.velocities, k + 1, i),
                    row(self.accelerations, k + 1, i),
                    h,
                    s,
                );
                out.pose[i] = p;
                out.velocity[i] = v;
                out.acceleration[i] = a;
            }
        }
    }
}

/// Runs `controller` against `plant` along `reference`; see the module documentation.
/// `disturbance` is an external wrench on the platform (motion rows): dof values held for the
/// whole run, or N × dof, one row per control instant. The plant is reset at the start (the
/// reference's first pose and velocity, or `options.start`) and so is the controller.
pub fn simulate_loop<C: Controller + ?Sized>(
    plant: &mut Plant,
    controller: &mut C,
    reference: &ReferenceSamples<'_>,
    disturbance: Option<&[f64]>,
    options: &LoopOptions,
) -> Result<ClosedLoopRun> {
    let (dof, n) = (plant.dof(), plant.n_cables());
    if controller.dof() != dof || controller.n_cables() != n {
        return Err(CdprError::invalid(
            "controller",
            format!(
                "made for {} coordinates and {} cables, the plant has {dof} and {n}",
                controller.dof(),
                controller.n_cables()
            ),
        ));
    }
    if controller.mode() != plant.spec().drive {
        return Err(CdprError::invalid(
            "controller",
            format!(
                "writes '{}' commands, the plant's drive is '{}'",
                controller.mode().name(),
                plant.spec().drive.name()
            ),
        ));
    }
    let rate = options.control_rate;
    if !(rate.is_finite() && rate > 0.0) {
        return Err(CdprError::invalid(
            "control_rate",
            format!("must be finite and > 0, got {rate}"),
        ));
    }
    let references = reference.check(dof)?;
    if let Some(plant_rate) = options.plant_rate {
        plant.set_plant_rate(plant_rate)?;
    }
    let dt = 1.0 / rate;
    plant.substeps(dt).map_err(|_| {
        CdprError::invalid(
            "control_rate",
            format!(
                "must divide the plant rate {} Hz (a whole number of plant steps per control period), got {rate} Hz",
                plant.plant_rate()
            ),
        )
    })?;
    let (t_start, t_end) = (reference.time[0], reference.time[references - 1]);
    let periods = ((t_end - t_start) * rate * (1.0 + 1e-12)).floor();
    if !(periods >= 1.0 && periods < crate::trajectory::MAX_SAMPLES as f64) {
        return Err(CdprError::invalid(
            "reference",
            format!(
                "lasts {} s: between one control period and {} periods",
                t_end - t_start,
                crate::trajectory::MAX_SAMPLES
            ),
        ));
    }
    let samples = periods as usize + 1;
    let constant_disturbance = match disturbance {
        None => None,
        Some(d) if d.len() == dof => {
            check_vector("disturbance", d, dof)?;
            Some(true)
        }
        Some(d) if d.len() == samples * dof => {
            check_vector("disturbance", d, samples * dof)?;
            Some(false)
        }
        Some(d) => {
            return Err(CdprError::invalid(
                "disturbance",
                format!(
                    "expected {dof} values or {samples} rows of {dof} (one per control instant), got {} values",
                    d.len()
                ),
            ))
        }
    };

    let mut sample = Reference::at_rest(&reference.poses[..dof], n);
    let mut hint = 0;
    reference.at(t_start, dof, &mut hint, &mut sample);
    let (start_pose, start_velocity) = match &options.start {
        Some((p, v)) => (p.clone(), v.clone()),
        None => (sample.pose.clone(), sample.velocity.clone()),
    };
    plant.reset(&start_pose, Some(&start_velocity), None)?;
    controller.reset(&start_pose)?;

    let mut run = ClosedLoopRun {
        samples,
        dof,
        n,
        time: try_filled("time", 0.0, samples)?,
        poses: try_filled("poses", 0.0, samples.saturating_mul(dof))?,
        estimates: try_filled("estimates", f64::NAN, samples.saturating_mul(dof))?,
        references: try_filled("references", 0.0, samples.saturating_mul(dof))?,
        tensions: try_filled("tensions", 0.0, samples.saturating_mul(n))?,
        unstrained_lengths: try_filled("unstrained_lengths", 0.0, samples.saturating_mul(n))?,
        commands: try_filled("commands", 0.0, samples.saturating_mul(n))?,
        torques: try_filled("torques", 0.0, samples.saturating_mul(n))?,
        slack: try_filled("slack", false, samples.saturating_mul(n))?,
        saturated: try_filled("saturated", false, samples)?,
        fk_missed: try_filled("fk_missed", false, samples)?,
        feasible: try_filled("feasible", false, samples)?,
        safe_stop: try_filled("safe_stop", false, samples)?,
        controller_time: try_filled("controller_time", 0.0, samples)?,
        position_error: try_filled("position_error", 0.0, samples)?,
        orientation_error: try_filled("orientation_error", 0.0, samples)?,
        slack_events: 0,
    };
    let mut measurement: Measurement = plant.new_measurement();
    let mut command = Command::new(controller.mode(), n);
    let motion = plant.robot().motion();
    for k in 0..samples {
        let t = t_start + k as f64 * dt;
        reference.at(t.min(t_end), dof, &mut hint, &mut sample);
        plant.measure(&mut measurement)?;
        let clock = Instant::now();
        controller.step(&measurement, &sample, dt, &mut command)?;
        run.controller_time[k] = clock.elapsed().as_secs_f64();
        command
            .check(n)
            .map_err(|e| CdprError::invalid("controller", format!("wrote a bad command at t = {t} s: {e}")))?;
        let state = plant.state();
        run.time[k] = state.time;
        let rows = k * dof..(k + 1) * dof;
        let cables = k * n..(k + 1) * n;
        run.poses[rows.clone()].copy_from_slice(&state.pose);
        run.references[rows.clone()].copy_from_slice(&sample.pose);
        if let Some(estimate) = controller.estimate() {
            run.estimates[rows.clone()].copy_from_slice(estimate);
        }
        run.tensions[cables.clone()].copy_from_slice(&state.tensions);
        run.unstrained_lengths[cables.clone()].copy_from_slice(&state.unstrained_lengths);
        run.commands[cables.clone()].copy_from_slice(&command.values);
        for (slot, &s) in run.slack[cables.clone()].iter_mut().zip(if k == 0 {
            &state.slack[..]
        } else {
            plant.slack_in_last_step()
        }) {
            *slot = s;
        }
        run.saturated[k] = command.saturated;
        run.fk_missed[k] = !command.fk_converged;
        run.feasible[k] = command.feasible;
        run.safe_stop[k] = command.safe_stop;
        let (p_err, o_err) = pose_error(motion, &state.pose, &sample.pose);
        run.position_error[k] = p_err;
        run.orientation_error[k] = o_err;
        for (i, slot) in run.torques[cables].iter_mut().enumerate() {
            *slot = plant.drive_torque(&command, i);
        }
        if k + 1 < samples {
            match constant_disturbance {
                None => {}
                Some(true) => plant.set_external(disturbance)?,
                Some(false) => plant.set_external(disturbance.map(|d| &d[k * dof..(k + 1) * dof]))?,
            }
            plant.step(&command, dt)?;
        }
    }
    run.slack_events = plant.slack_events();
    Ok(run)
}

/// (‖p − p_ref‖, rotation angle between R(φ) and R(φ_ref)) in the motion's coordinates.
pub fn pose_error(motion: crate::model::Motion, q: &[f64], reference: &[f64]) -> (f64, f64) {
    let mut position = 0.0;
    let (mut angles, mut angles_ref) = (Vector3::zeros(), Vector3::zeros());
    let mut rotations = 0;
    for (row, &index) in motion.coordinates().iter().enumerate() {
        if index < 3 {
            position += (q[row] - reference[row]).powi(2);
        } else {
            angles[index - 3] = q[row];
            angles_ref[index - 3] = reference[row];
            rotations += 1;
        }
    }
    let orientation = match rotations {
        0 => 0.0,
        1 => wrap_angle(angles.z - angles_ref.z).abs(),
        _ => {
            let relative = rotation_matrix(&angles_ref).transpose() * rotation_matrix(&angles);
            // The angle from the skew part is accurate for small rotations, the trace's for large.
            let skew = Vector3::new(
                relative[(2, 1)] - relative[(1, 2)],
                relative[(0, 2)] - relative[(2, 0)],
                relative[(1, 0)] - relative[(0, 1)],
            );
            (0.5 * skew.norm()).atan2(0.5 * (relative.trace() - 1.0))
        }
    };
    (position.sqrt(), orientation)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_quintic_matches_a_quintic_polynomial() {
        let f = |t: f64| {
            (
                1.0 + 0.5 * t - 0.3 * t * t + 0.2 * t.powi(3) - 0.7 * t.powi(4) + 0.1 * t.powi(5),
                0.5 - 0.6 * t + 0.6 * t * t - 2.8 * t.powi(3) + 0.5 * t.powi(4),
                -0.6 + 1.2 * t - 8.4 * t * t + 2.0 * t.powi(3),
            )
        };
        let (t0, h) = (0.3, 0.7);
        let (p0, v0, a0) = f(t0);
        let (p1, v1, a1) = f(t0 + h);
        for s in [0.0, 0.1, 0.35, 0.69, 0.7] {
            let (p, v, a) = quintic(p0, v0, a0, p1, v1, a1, h, s);
            let (pe, ve, ae) = f(t0 + s);
            assert!(
                (p - pe).abs() < 1e-12 && (v - ve).abs() < 1e-11 && (a - ae).abs() < 1e-10,
                "{s}: {p} {pe} {v} {ve} {a} {ae}"
            );
        }
    }

    #[test]
    fn orientation_error_is_the_rotation_angle() {
        use crate::model::Motion;
        let q = [0.0, 0.0, 0.0, 0.0, 0.0, 0.1];
        let r = [0.0, 0.0, 0.0, 0.0, 0.0, -0.2];
        let (_, o) = pose_error(Motion::R3T3, &q, &r);
        assert!((o - 0.3).abs() < 1e-14);
        let (p, o) = pose_error(Motion::R1T2, &[3.0, 4.0, 3.1], &[0.0, 0.0, -3.1]);
        assert_eq!(p, 5.0);
        assert!((o - (2.0 * std::f64::consts::PI - 6.2)).abs() < 1e-12);
    }
}
