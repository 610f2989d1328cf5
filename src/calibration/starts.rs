//! Fits from several starts: a robust loss starts from the least-squares fit, and `starts`
//! seeded random starts around the nominal geometry look for a lower basin. The fit of lowest
//! objective is returned with the objective that each start reached.

use super::splitmix::SplitMix64;
use super::{CalibrationOptions, CalibrationReport, Calibrator, Loss};
use crate::error::Result;
use crate::model::Robot;

/// Half-width of the random start perturbation, as a share of the frame's size.
const START_SPREAD: f64 = 0.1;

/// Relative amount by which another start must lower the objective to count as a lower basin.
const LOWER_BASIN: f64 = 1e-6;

/// Bound on `starts` (each start is one full fit).
pub const MAX_STARTS: usize = 10_000;

/// The best fit over the starts.
#[derive(Clone, Debug)]
pub struct Fit {
    pub calibrator: Calibrator,
    pub report: CalibrationReport,
    /// Objective reached from each start (start 0: the nominal geometry or `guess`); NaN
    /// where a start failed.
    pub start_objectives: Vec<f64>,
    /// Index of the returned start.
    pub best: usize,
}

/// Fits from the nominal start and from `starts` more seeded random starts; a robust loss first
/// fits least squares and starts from that solution. Errors of the first start are returned;
/// random starts that fail are skipped.
pub fn fit(
    robot: &Robot,
    lengths: &[f64],
    poses: Option<&[f64]>,
    reference: Option<&[f64]>,
    options: CalibrationOptions,
    starts: usize,
    seed: u64,
) -> Result<Fit> {
    if starts > MAX_STARTS {
        return Err(crate::error::CdprError::invalid(
            "starts",
            format!("at most {MAX_STARTS} starts, got {starts}"),
        ));
    }
    let first = one(robot, lengths, poses, reference, options.clone())?;
    let first_converged = first.1.converged;
    let mut start_objectives = vec![first.1.objective];
    let mut best = (first.0, first.1, 0usize);
    let extent = robot
        .frame_anchors()
        .iter()
        .flat_map(|a| robot.frame_anchors().iter().map(move |b| (a - b).norm()))
        .fold(0.0f64, f64::max);
    let mut rng = SplitMix64(seed);
    let names = best.0.parameter_names();
    let nominal = best.0.nominal_values();
    let spread = START_SPREAD * extent;
    for _ in 0..starts {
        let mut trial = options.clone();
        trial.guess = names
            .iter()
            .zip(&nominal)
            .filter(|(name, _)| !name.starts_with("gains"))
            .map(|(name, value)| {
                let scale = if name.starts_with("pulley_radii") {
                    value.abs()
                } else {
                    spread
                };
                (name.clone(), value + rng.uniform(-scale, scale))
            })
            .collect();
        match one(robot, lengths, poses, reference, trial) {
            Ok((calibrator, report)) => {
                start_objectives.push(report.objective);
                let lower = report.objective < best.1.objective * (1.0 - LOWER_BASIN);
                if report.converged && (lower || !best.1.converged) {
                    let index = start_objectives.len() - 1;
                    best = (calibrator, report, index);
                }
            }
            Err(_) => start_objectives.push(f64::NAN),
        }
    }
    let (mut calibrator, report, index) = best;
    if index != 0 {
        calibrator.push_warning(format!(
            "the fit from the nominal start stopped at objective {:.6e} m^2 (converged {}), start {index} \
             found a lower one, {:.6e} m^2, which is returned: the problem has several basins",
            start_objectives[0], first_converged, report.objective
        ));
    }
    Ok(Fit {
        calibrator,
        report,
        start_objectives,
        best: index,
    })
}

/// One fit; a robust loss first solves least squares and starts from its geometry.
pub(super) fn one(
    robot: &Robot,
    lengths: &[f64],
    poses: Option<&[f64]>,
    reference: Option<&[f64]>,
    options: CalibrationOptions,
) -> Result<(Calibrator, CalibrationReport)> {
    if options.loss == Loss::Linear {
        let mut calibrator = Calibrator::new(robot, lengths, poses, reference, options)?;
        let report = calibrator.solve();
        return Ok((calibrator, report));
    }
    let linear = CalibrationOptions {
        loss: Loss::Linear,
        ..options.clone()
    };
    let mut least_squares = Calibrator::new(robot, lengths, poses, reference, linear)?;
    least_squares.solve();
    let mut robust = options;
    robust.guess = least_squares
        .parameter_names()
        .into_iter()
        .zip(least_squares.values())
        .collect();
    let mut calibrator = Calibrator::new(robot, lengths, poses, reference, robust)?;
    let report = calibrator.solve();
    Ok((calibrator, report))
}
