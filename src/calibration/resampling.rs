//! Resampling estimates of the parameters' spread, for data too few for the linearised
//! covariance to be trusted: the jackknife (every sample left out once) and the bootstrap
//! (the samples drawn with replacement, seeded). Each replicate is a full fit in the core
//! that starts from the fit of every sample; replicates run in parallel.

use rayon::prelude::*;

use super::splitmix::SplitMix64;
use super::starts::{one, MAX_STARTS};
use super::{CalibrationOptions, Calibrator};
use crate::error::{CdprError, Result};
use crate::model::Robot;

/// Which replicates to fit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resampling {
    /// K replicates, replicate k without sample k.
    Jackknife,
    /// This many replicates of K samples drawn with replacement.
    Bootstrap(usize),
}

/// The replicates' free parameters (R × p, row-major; NaN where a replicate failed or did
/// not converge) and whether each converged.
#[derive(Clone, Debug, PartialEq)]
pub struct Replicates {
    pub values: Vec<f64>,
    pub converged: Vec<bool>,
}

/// The samples of every replicate.
fn draws(method: Resampling, samples: usize, seed: u64) -> Result<Vec<Vec<usize>>> {
    match method {
        Resampling::Jackknife => {
            if samples < 2 {
                return Err(CdprError::invalid("jackknife", "needs at least 2 samples"));
            }
            Ok((0..samples)
                .map(|left| (0..samples).filter(|&k| k != left).collect())
                .collect())
        }
        Resampling::Bootstrap(count) => {
            if count == 0 || count > MAX_STARTS {
                return Err(CdprError::invalid(
                    "bootstrap",
                    format!("expected 1 to {MAX_STARTS} replicates, got {count}"),
                ));
            }
            let mut rng = SplitMix64(seed);
            Ok((0..count)
                .map(|_| {
                    (0..samples)
                        .map(|_| ((rng.uniform(0.0, 1.0) * samples as f64) as usize).min(samples - 1))
                        .collect()
                })
                .collect())
        }
    }
}

/// Fits every replicate of `method`, each starting from `fitted`'s parameters.
#[allow(clippy::too_many_arguments)]
pub fn replicates(
    robot: &Robot,
    lengths: &[f64],
    poses: Option<&[f64]>,
    reference: Option<&[f64]>,
    options: &CalibrationOptions,
    fitted: &Calibrator,
    method: Resampling,
    seed: u64,
) -> Result<Replicates> {
    let n = robot.n_cables();
    let dof = robot.dof();
    let samples = fitted.n_samples();
    let p = fitted.n_parameters();
    let sets = draws(method, samples, seed)?;
    let mut start = options.clone();
    start.guess = fitted.parameter_names().into_iter().zip(fitted.values()).collect();
    let fits: Vec<Option<Vec<f64>>> = sets
        .par_iter()
        .map(|set| {
            let sub_lengths: Vec<f64> = set
                .iter()
                .flat_map(|&k| lengths[k * n..(k + 1) * n].iter().copied())
                .collect();
            let sub_poses: Option<Vec<f64>> = poses.map(|q| {
                set.iter()
                    .flat_map(|&k| q[k * dof..(k + 1) * dof].iter().copied())
                    .collect()
            });
            match one(robot, &sub_lengths, sub_poses.as_deref(), reference, start.clone()) {
                Ok((calibrator, report)) if report.converged => Some(calibrator.values()),
                _ => None,
            }
        })
        .collect();
    let mut values = Vec::with_capacity(fits.len() * p);
    let mut converged = Vec::with_capacity(fits.len());
    for fit in fits {
        converged.push(fit.is_some());
        match fit {
            Some(v) => values.extend(v),
            None => values.extend(std::iter::repeat_n(f64::NAN, p)),
        }
    }
    Ok(Replicates { values, converged })
}
