//! Sampling a plan at an output rate, with a verification pass and local refinement.
//!
//! Between grid points s̈ is constant, so s(t) = s_i + ṡ_i·θ + u_i·θ²/2 on [t_i, t_{i+1}]. Every
//! sample is checked: the exact tension distribution must be feasible, and the velocity,
//! acceleration and cable-speed limits must hold. A time-optimal profile rides its limits, so
//! between grid points it may cross them by a second-order amount. Where a sample fails, the two
//! grid points around it are tightened: their tension boxes shrink and their limits lower by a
//! margin (a fraction of each range: first 10⁻⁶, then doubled at each further failure, or twice
//! a limit's relative excess), the passes run again, and the new plan is sampled, at most
//! [`super::MAX_ROUNDS`] times.

use rayon::prelude::*;

use super::{cable_rates, plan_on_grid, Plan, PlanError, Scratch};
use crate::error::CdprError;
use crate::model::Robot;
use crate::tensions::{distribute, Method};
use crate::trajectory::MAX_SAMPLES;

/// Samples of a plan, row-major.
#[derive(Clone, Debug, Default)]
pub struct PlannedSamples {
    pub time: Vec<f64>,
    /// s, ṡ and s̈ per sample.
    pub s: Vec<f64>,
    pub speed: Vec<f64>,
    pub path_acceleration: Vec<f64>,
    /// N × dof.
    pub poses: Vec<f64>,
    pub velocities: Vec<f64>,
    pub accelerations: Vec<f64>,
    /// N × n: tensions by the requested method, cable lengths (of the plan's model), l̇.
    pub tensions: Vec<f64>,
    pub lengths: Vec<f64>,
    pub cable_speeds: Vec<f64>,
    /// Per sample: the exact distribution is feasible and every limit holds.
    pub feasible: Vec<bool>,
    /// Per sample: how far it fails (relative to the tension range or the limit; 0 when it passes).
    pub violation: Vec<f64>,
    /// Tightening rounds it took.
    pub refinements: usize,
}

/// The first tightening of a grid point next to a failing sample (a fraction of each range);
/// each further failure doubles it (or sets it to twice a limit's relative excess).
const FIRST_MARGIN: f64 = 1e-6;

/// Relative slack of the velocity, acceleration and cable-speed checks.
const LIMIT_RTOL: f64 = 1e-9;

impl Plan {
    /// (s, ṡ, s̈) at time `t` (clamped to [0, duration]).
    pub fn state_at(&self, t: f64) -> (f64, f64, f64) {
        let count = self.grid.len();
        let t = t.clamp(0.0, self.duration());
        let i = self
            .times
            .partition_point(|&ti| ti <= t)
            .saturating_sub(1)
            .min(count - 2);
        let u = self.acceleration[i];
        let theta = t - self.times[i];
        let sd = (self.speed[i] + u * theta).max(0.0);
        let s = (self.grid[i] + self.speed[i] * theta + 0.5 * u * theta * theta).clamp(self.grid[i], self.grid[i + 1]);
        if t >= self.duration() {
            return (1.0, self.speed[count - 1], u);
        }
        (s, sd, u)
    }

    /// Sample times at `rate` Hz from 0 to the duration, both included (the last interval may be
    /// shorter).
    pub fn sample_times(&self, rate: f64) -> Result<Vec<f64>, PlanError> {
        if !(rate.is_finite() && rate > 0.0) {
            return Err(CdprError::invalid("rate", format!("must be finite and > 0, got {rate}")).into());
        }
        let duration = self.duration();
        let steps = (duration * rate * (1.0 + 1e-12)).floor();
        if !(steps + 2.0 <= MAX_SAMPLES as f64) {
            return Err(CdprError::invalid(
                "rate",
                format!("{duration} s at {rate} Hz is more than {MAX_SAMPLES} samples"),
            )
            .into());
        }
        let steps = steps as usize;
        let mut times: Vec<f64> = (0..=steps).map(|k| (k as f64 / rate).min(duration)).collect();
        if duration - times[steps] > 1e-9 / rate {
            times.push(duration);
        } else {
            times[steps] = duration;
        }
        Ok(times)
    }

    /// Samples at `rate` Hz with tensions by `method`, verified as the module says. Returns the
    /// plan actually sampled (this one, or this one refined) and its samples.
    pub fn sample(&self, robot: &Robot, rate: f64, method: Method) -> Result<(Plan, PlannedSamples), PlanError> {
        let mut plan = self.clone();
        for round in 0..super::MAX_ROUNDS {
            let times = plan.sample_times(rate)?;
            let mut out = evaluate(robot, &plan, &times, method)?;
            if out.feasible.iter().all(|&ok| ok) {
                out.refinements = round;
                return Ok((plan, out));
            }
            let count = plan.grid.len();
            let mut margins = plan.margins.clone();
            let mut raise = vec![0.0f64; count];
            for (k, &ok) in out.feasible.iter().enumerate() {
                if ok {
                    continue;
                }
                let s = out.s[k];
                let i = plan.grid.partition_point(|&g| g <= s).saturating_sub(1).min(count - 2);
                for p in [i, i + 1] {
                    let step = (2.0 * plan.margins[p]).max(2.0 * out.violation[k]).max(FIRST_MARGIN);
                    raise[p] = raise[p].max(step);
                }
            }
            for (m, r) in margins.iter_mut().zip(&raise) {
                *m = m.max(*r).min(0.5);
            }
            plan = plan_on_grid(robot, plan.path.clone(), &plan.options, plan.grid.clone(), margins)?;
        }
        Err(PlanError::NotConverged {
            what: "the tightening around the samples that fail the verification",
            rounds: super::MAX_ROUNDS,
        })
    }
}

/// Evaluates and verifies the samples at `times` (in parallel).
pub(crate) fn evaluate(robot: &Robot, plan: &Plan, times: &[f64], method: Method) -> Result<PlannedSamples, PlanError> {
    let (dof, n) = (robot.dof(), robot.n_cables());
    let count = times.len();
    let mut out = PlannedSamples {
        time: times.to_vec(),
        s: vec![0.0; count],
        speed: vec![0.0; count],
        path_acceleration: vec![0.0; count],
        poses: vec![0.0; count * dof],
        velocities: vec![0.0; count * dof],
        accelerations: vec![0.0; count * dof],
        tensions: vec![0.0; count * n],
        lengths: vec![0.0; count * n],
        cable_speeds: vec![0.0; count * n],
        feasible: vec![false; count],
        violation: vec![0.0; count],
        refinements: 0,
    };
    let options = &plan.options;
    const CHUNK: usize = 256;
    out.s
        .par_chunks_mut(CHUNK)
        .zip(out.speed.par_chunks_mut(CHUNK))
        .zip(out.path_acceleration.par_chunks_mut(CHUNK))
        .zip(out.poses.par_chunks_mut(CHUNK * dof))
        .zip(out.velocities.par_chunks_mut(CHUNK * dof))
        .zip(out.accelerations.par_chunks_mut(CHUNK * dof))
        .zip(out.tensions.par_chunks_mut(CHUNK * n))
        .zip(out.lengths.par_chunks_mut(CHUNK * n))
        .zip(out.cable_speeds.par_chunks_mut(CHUNK * n))
        .zip(
            out.feasible
                .par_chunks_mut(CHUNK)
                .zip(out.violation.par_chunks_mut(CHUNK)),
        )
        .enumerate()
        .try_for_each_init(
            || (Scratch::new(robot), vec![0.0; n]),
            |(sc, exact), (chunk, (((((((((ss, sds), sdds), qs), vs), accs), ts), ls), lds), (oks, bad)))| {
                for k in 0..ss.len() {
                    let t = times[chunk * CHUNK + k];
                    let (s, sd, sdd) = plan.state_at(t);
                    ss[k] = s;
                    sds[k] = sd;
                    sdds[k] = sdd;
                    let (q, v, a) = (
                        &mut qs[k * dof..(k + 1) * dof],
                        &mut vs[k * dof..(k + 1) * dof],
                        &mut accs[k * dof..(k + 1) * dof],
                    );
                    plan.path.evaluate(s, q, &mut sc.dq, &mut sc.ddq);
                    for j in 0..dof {
                        v[j] = sc.dq[j] * sd;
                        a[j] = sc.dq[j] * sdd + sc.ddq[j] * sd * sd;
                    }
                    let mut wrench = [0.0; 6];
                    robot.required_wrench_mut(q, v, a, options.external.as_deref(), &mut wrench[..dof])?;
                    robot.structure_matrix_mut(q, options.model, &mut sc.data)?;
                    ls[k * n..(k + 1) * n].copy_from_slice(&sc.data.lengths);
                    let ld = &mut lds[k * n..(k + 1) * n];
                    cable_rates(robot, &sc.data, q, v, ld);
                    let crate::data::Data {
                        structure,
                        tension_workspace,
                        ..
                    } = &mut sc.data;
                    let report = distribute(
                        structure,
                        &wrench[..dof],
                        robot.tension_min(),
                        robot.tension_max(),
                        Method::Exact,
                        None,
                        tension_workspace,
                        exact,
                    )
                    .map_err(CdprError::from)?;
                    let t_out = &mut ts[k * n..(k + 1) * n];
                    if method == Method::Exact {
                        t_out.copy_from_slice(exact);
                    } else {
                        distribute(
                            structure,
                            &wrench[..dof],
                            robot.tension_min(),
                            robot.tension_max(),
                            method,
                            None,
                            tension_workspace,
                            t_out,
                        )
                        .map_err(CdprError::from)?;
                    }
                    // Infeasible tensions count as the smallest violation (the margin doubles).
                    let mut worst = if report.feasible { 0.0 } else { 1e-300 };
                    let mut excess = |value: f64, limit: f64| {
                        if value.abs() > limit * (1.0 + LIMIT_RTOL) {
                            worst = f64::max(worst, value.abs() / limit - 1.0);
                        }
                    };
                    if let Some(lim) = &options.velocity_limits {
                        (0..dof).for_each(|j| excess(v[j], lim[j]));
                    }
                    if let Some(lim) = &options.acceleration_limits {
                        (0..dof).for_each(|j| excess(a[j], lim[j]));
                    }
                    if let Some(lim) = &options.cable_speed_limits {
                        (0..n).for_each(|i| excess(ld[i], lim[i]));
                    }
                    oks[k] = worst == 0.0;
                    bad[k] = worst;
                }
                Ok::<(), CdprError>(())
            },
        )?;
    Ok(out)
}
