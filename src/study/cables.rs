//! The tracking-error study with real cables (conventions, "Tracking-error study"): the
//! controller, calibrated at home, commands Δl = l_ctrl(q_d) − l_ctrl(home) on top of the
//! unstrained lengths that hold home (or, tension-aware, `unstrained_lengths(q_d)`); the
//! platform settles at the equilibrium of those lengths, warm-started from the previous samples.

#![allow(clippy::needless_range_loop)]

use super::Tracking;
use crate::cables::{CableKind, CableWorkspace, EquilibriumOptions};
use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::tensions::Method;
use crate::trajectory::Path;

impl Robot {
    /// Tracking with elastic or sagging cables on `desired` (N × dof row-major) into `out`
    /// (`Tracking::with_capacity(N, dof)`); `out.residual` is the wrench balance (N) and
    /// `out.iterations` the Newton iterations per sample. The real robot uses the pulley model
    /// (sagging cables: the point model, the only one they have). A sample whose equilibrium
    /// does not converge is reported (`converged` false) and the next starts from its pose.
    #[allow(clippy::too_many_arguments)]
    pub fn track_cables_mut(
        &self,
        desired: &[f64],
        home: &[f64],
        controller: CableModel,
        kind: CableKind,
        tension_aware: bool,
        path: Option<&Path>,
        options: &EquilibriumOptions,
        ws: &mut CableWorkspace,
        out: &mut Tracking,
    ) -> Result<()> {
        let (n, dof) = (self.n_cables(), self.dof());
        if kind == CableKind::Rigid {
            return Err(CdprError::invalid("cable", "expected 'elastic' or 'sagging'"));
        }
        let samples = out.check_inputs(self, desired, home)?;
        let real = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            CableModel::Pulley
        };
        ws.reset_warm_start();
        let home_report = self.unstrained_lengths_mut(home, kind, real, Method::Exact, None, ws)?;
        if !home_report.feasible {
            return Err(CdprError::invalid(
                "home",
                "no feasible tensions hold the platform at the calibration pose",
            ));
        }
        let mut scratch = vec![0.0; 3 * n];
        let (base, rest) = scratch.split_at_mut(n);
        let (controller_home, l0) = rest.split_at_mut(n);
        base.copy_from_slice(&ws.unstrained);
        self.inverse_kinematics_mut(home, controller, &mut ws.data)?;
        controller_home.copy_from_slice(&ws.data.lengths);
        let mut guess = [0.0; 6];
        for k in 0..samples {
            let q_d = &desired[k * dof..(k + 1) * dof];
            if tension_aware {
                self.unstrained_lengths_mut(q_d, kind, real, Method::Exact, None, ws)?;
                l0.copy_from_slice(&ws.unstrained);
            } else {
                self.inverse_kinematics_mut(q_d, controller, &mut ws.data)?;
                for i in 0..n {
                    l0[i] = base[i] + ws.data.lengths[i] - controller_home[i];
                }
            }
            // Warm start: the previous pose moved on by its last step (a command changes by far
            // more than stiff cables stretch, so the previous pose alone leaves cables slack or
            // overloaded, and Newton pays for each kink).
            match k {
                0 => guess[..dof].copy_from_slice(q_d),
                1 => guess[..dof].copy_from_slice(&out.actual[..dof]),
                _ => {
                    for j in 0..dof {
                        guess[j] = 2.0 * out.actual[(k - 1) * dof + j] - out.actual[(k - 2) * dof + j];
                    }
                }
            }
            let q_a = &mut out.actual[k * dof..(k + 1) * dof];
            let report = self.equilibrium_mut(l0, kind, real, Some(&guess[..dof]), None, options, ws, q_a)?;
            let solved = (report.converged, report.residual, report.iterations);
            out.record(self, k, q_d, path, solved);
        }
        Ok(())
    }
}
