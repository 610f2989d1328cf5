//! The seed's tracking-error study (seed §4, conventions "Tracking-error study").
//!
//! The controller commands Δl = l_ctrl(q_d) − l_ctrl(home); the real robot (pulley model)
//! reaches the q_a with l_real(q_a) = l_real(home) + Δl, least squares when n > dof.

use nalgebra::Vector3;

use crate::error::{check_rows, try_filled, CdprError, Result};
use crate::model::Robot;
use crate::pose::expand_coordinates;
use crate::trajectory::Path;

mod cables;
mod rigid;

/// Per-sample results of [`Robot::track_mut`], preallocated for N samples.
#[derive(Clone, Debug, Default)]
pub struct Tracking {
    /// Actual poses, N × dof row-major.
    pub actual: Vec<f64>,
    /// |position(q_a) − position(q_d)|, metres.
    pub error: Vec<f64>,
    /// Distance from position(q_a) to the reference path (NaN without a path).
    pub path_error: Vec<f64>,
    pub converged: Vec<bool>,
    /// FK length residual per sample, metres (with cable mechanics: the wrench balance, N).
    pub residual: Vec<f64>,
    /// Solver iterations per sample.
    pub iterations: Vec<usize>,
}

impl Tracking {
    /// Buffers for `samples` samples of `dof` coordinates.
    pub fn with_capacity(samples: usize, dof: usize) -> Tracking {
        Tracking {
            actual: vec![0.0; samples * dof],
            error: vec![0.0; samples],
            path_error: vec![0.0; samples],
            converged: vec![false; samples],
            residual: vec![0.0; samples],
            iterations: vec![0; samples],
        }
    }

    /// [`Tracking::with_capacity`], or [`CdprError::OutOfMemory`] when the buffers do not fit
    /// (what the bindings call: a batch too large must not abort the process).
    pub fn try_with_capacity(samples: usize, dof: usize) -> Result<Tracking> {
        Ok(Tracking {
            actual: try_filled("actual", 0.0, samples.saturating_mul(dof))?,
            error: try_filled("error", 0.0, samples)?,
            path_error: try_filled("path_error", 0.0, samples)?,
            converged: try_filled("converged", false, samples)?,
            residual: try_filled("residual", 0.0, samples)?,
            iterations: try_filled("iterations", 0, samples)?,
        })
    }

    /// Errors unless the buffers hold `samples` samples of `dof` coordinates.
    pub(crate) fn check(&self, samples: usize, dof: usize) -> Result<()> {
        if self.actual.len() != samples * dof
            || self.error.len() != samples
            || self.path_error.len() != samples
            || self.converged.len() != samples
            || self.residual.len() != samples
            || self.iterations.len() != samples
        {
            return Err(CdprError::WrongLength {
                argument: "out",
                expected: samples,
                got: self.error.len(),
            });
        }
        Ok(())
    }
}

/// World position of a pose vector.
fn position(robot: &Robot, q: &[f64]) -> Vector3<f64> {
    let full = expand_coordinates(robot.motion(), q);
    Vector3::new(full[0], full[1], full[2])
}

impl Tracking {
    /// Checks a tracking call's `home` (dof) and `desired` (N × dof) against these buffers;
    /// returns N.
    pub(crate) fn check_inputs(&self, robot: &Robot, desired: &[f64], home: &[f64]) -> Result<usize> {
        let dof = robot.dof();
        if home.len() != dof {
            return Err(CdprError::WrongLength {
                argument: "home",
                expected: dof,
                got: home.len(),
            });
        }
        check_rows("desired", desired, dof)?;
        let samples = desired.len() / dof;
        self.check(samples, dof)?;
        Ok(samples)
    }

    /// Sample k, whose actual pose is in place: its errors against `q_d` and the path, and the
    /// solver's report.
    pub(crate) fn record(
        &mut self,
        robot: &Robot,
        k: usize,
        q_d: &[f64],
        path: Option<&Path>,
        (converged, residual, iterations): (bool, f64, usize),
    ) {
        let dof = robot.dof();
        let actual = position(robot, &self.actual[k * dof..(k + 1) * dof]);
        self.error[k] = (actual - position(robot, q_d)).norm();
        self.path_error[k] = path.map_or(f64::NAN, |p| p.distance(&actual));
        self.converged[k] = converged;
        self.residual[k] = residual;
        self.iterations[k] = iterations;
    }
}
