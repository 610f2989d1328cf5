//! The seed's tracking-error study (seed §4, conventions "Tracking-error study").
//!
//! The controller commands Δl = l_ctrl(q_d) − l_ctrl(home); the real robot (pulley model)
//! reaches the q_a with l_real(q_a) = l_real(home) + Δl, least squares when n > dof.

use nalgebra::Vector3;

use crate::data::Data;
use crate::error::{check_rows, CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::expand_coordinates;
use crate::trajectory::Path;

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

impl Robot {
    /// Runs the tracking-error study on `desired` (N × dof row-major) into `out`.
    ///
    /// Each FK is warm-started from the previous actual pose (the first from q_d).
    /// `out` must have been made by `Tracking::with_capacity(N, dof)`.
    #[allow(clippy::too_many_arguments)]
    pub fn track_mut(
        &self,
        desired: &[f64],
        home: &[f64],
        controller: CableModel,
        path: Option<&Path>,
        options: &FkOptions,
        data: &mut Data,
        out: &mut Tracking,
    ) -> Result<()> {
        let (n, dof) = (self.n_cables(), self.dof());
        let samples = out.check_inputs(self, desired, home)?;
        data.check(self)?;
        // Calibration at home: commanded and real lengths agree there.
        let mut scratch = vec![0.0; 3 * n];
        let (controller_home, rest) = scratch.split_at_mut(n);
        let (real_home, target) = rest.split_at_mut(n);
        self.inverse_kinematics_mut(home, controller, data)?;
        controller_home.copy_from_slice(&data.lengths);
        self.inverse_kinematics_mut(home, CableModel::Pulley, data)?;
        real_home.copy_from_slice(&data.lengths);

        let mut guess = vec![0.0; dof];
        for k in 0..samples {
            let q_d = &desired[k * dof..(k + 1) * dof];
            self.inverse_kinematics_mut(q_d, controller, data)?;
            for i in 0..n {
                target[i] = real_home[i] + data.lengths[i] - controller_home[i];
            }
            if k == 0 {
                guess.copy_from_slice(q_d);
            } else {
                guess.copy_from_slice(&out.actual[(k - 1) * dof..k * dof]);
            }
            let q_a = &mut out.actual[k * dof..(k + 1) * dof];
            let report = self.forward_kinematics_mut(target, CableModel::Pulley, Some(&guess), options, data, q_a)?;
            out.record(
                self,
                k,
                q_d,
                path,
                (report.converged, report.residual, report.iterations),
            );
        }
        Ok(())
    }
}

impl Robot {
    /// The controller's calibration at `home`: `offset = l_real(home) − l_ctrl(home)` (n), so
    /// that the commanded and the real lengths agree there (the error map's calibration).
    pub fn calibration_offset_mut(
        &self,
        home: &[f64],
        controller: CableModel,
        data: &mut Data,
        offset: &mut [f64],
    ) -> Result<()> {
        crate::error::check_length("offset", offset, self.n_cables())?;
        self.inverse_kinematics_mut(home, CableModel::Pulley, data)?;
        offset.copy_from_slice(&data.lengths);
        self.inverse_kinematics_mut(home, controller, data)?;
        for (o, l) in offset.iter_mut().zip(&data.lengths) {
            *o -= l;
        }
        Ok(())
    }

    /// Static positioning error at one desired pose `q_d` (a point of the error map): the
    /// controller commands `l_ctrl(q_d) + offset` ([`Robot::calibration_offset_mut`]); the real
    /// robot (pulley model) reaches `q_a` by FK started at `q_d` (`target`: n scratch for the
    /// lengths). Returns |position(q_a) − position(q_d)| and FK's report.
    #[allow(clippy::too_many_arguments)]
    pub fn static_error_mut(
        &self,
        q_d: &[f64],
        offset: &[f64],
        controller: CableModel,
        options: &FkOptions,
        data: &mut Data,
        target: &mut [f64],
        q_a: &mut [f64],
    ) -> Result<(f64, crate::kinematics::forward::FkReport)> {
        let n = self.n_cables();
        crate::error::check_length("offset", offset, n)?;
        crate::error::check_length("target", target, n)?;
        self.inverse_kinematics_mut(q_d, controller, data)?;
        for i in 0..n {
            target[i] = offset[i] + data.lengths[i];
        }
        let report = self.forward_kinematics_mut(target, CableModel::Pulley, Some(q_d), options, data, q_a)?;
        Ok(((position(self, q_a) - position(self, q_d)).norm(), report))
    }
}
