//! The rigid tracking-error study: the real robot (pulley model) reaches the q_a with
//! l_real(q_a) = l_real(home) + Δl by forward kinematics, warm-started sample to sample.

use super::{position, Tracking};
use crate::data::Data;
use crate::error::Result;
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::trajectory::Path;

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
            let solved = (report.converged, report.residual, report.iterations);
            out.record(self, k, q_d, path, solved);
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
