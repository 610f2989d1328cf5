//! Robot-level statics: feasible tensions for a wrench at a pose, the static (gravity and
//! external) wrench, and tensions of a batch of states (parallel).

use rayon::prelude::*;

use crate::data::Data;
use crate::error::{check_rows, check_vector, try_filled, CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::tensions::{distribute, Method, TensionReport};

impl Robot {
    /// Cable tensions for the cable wrench `wrench` (A·t = w) at pose `q`, within the robot's
    /// tension limits, by `method`. Leaves the structure matrix in `data`; writes `t_out` (n).
    pub fn tensions_for_wrench_mut(
        &self,
        q: &[f64],
        model: CableModel,
        wrench: &[f64],
        method: Method,
        data: &mut Data,
        t_out: &mut [f64],
    ) -> Result<TensionReport> {
        check_vector("wrench", wrench, self.dof())?;
        self.structure_matrix_mut(q, model, data)?;
        let Data {
            structure,
            tension_workspace,
            ..
        } = data;
        Ok(distribute(
            structure,
            wrench,
            self.tension_min(),
            self.tension_max(),
            method,
            None,
            tension_workspace,
            t_out,
        )?)
    }

    /// The static cable wrench w = −F_g − F_ext into `out` (dof) at pose `q`: the inverse
    /// dynamics of a platform at rest. Gravity's wrench at the origin is [m·g; (R·c) × m·g], so
    /// it depends on the orientation when the centre of mass c is off the origin.
    pub fn static_wrench(&self, q: &[f64], external: Option<&[f64]>, out: &mut [f64]) -> Result<()> {
        let rest = &[0.0; 6][..self.dof()];
        self.required_wrench_mut(q, rest, rest, external, out)
    }
}

/// Tensions of a batch of states, row-major, from [`Robot::tensions_batch`].
#[derive(Clone, Debug, Default)]
pub struct TensionBatch {
    /// N × n.
    pub tensions: Vec<f64>,
    pub feasible: Vec<bool>,
    pub iterations: Vec<usize>,
    pub residual: Vec<f64>,
}

impl Robot {
    /// Tensions for N states (poses, velocities and accelerations, each N × dof row-major; the
    /// last two may be `None` for statics) by inverse dynamics, in parallel. Infeasible states
    /// are flagged, not errors; an undefined cable geometry is an error.
    #[allow(clippy::too_many_arguments)]
    pub fn tensions_batch(
        &self,
        poses: &[f64],
        velocities: Option<&[f64]>,
        accelerations: Option<&[f64]>,
        external: Option<&[f64]>,
        model: CableModel,
        method: Method,
    ) -> Result<TensionBatch> {
        let (dof, n) = (self.dof(), self.n_cables());
        check_rows("poses", poses, dof)?;
        let count = poses.len() / dof;
        for (argument, rates) in [("velocities", velocities), ("accelerations", accelerations)] {
            if let Some(r) = rates {
                if r.len() != poses.len() {
                    return Err(CdprError::WrongLength {
                        argument,
                        expected: count * dof,
                        got: r.len(),
                    });
                }
            }
        }
        let mut batch = TensionBatch {
            tensions: try_filled("tensions", 0.0, count.saturating_mul(n))?,
            feasible: try_filled("feasible", false, count)?,
            iterations: try_filled("iterations", 0, count)?,
            residual: try_filled("residual", 0.0, count)?,
        };
        let zeros = vec![0.0; dof];
        batch
            .tensions
            .par_chunks_mut(n.max(1))
            .zip(
                batch
                    .feasible
                    .par_iter_mut()
                    .zip(batch.iterations.par_iter_mut().zip(batch.residual.par_iter_mut())),
            )
            .enumerate()
            .try_for_each_init(
                || (self.data(), vec![0.0; dof]),
                |(data, wrench), (k, (t, (feasible, (iterations, residual))))| {
                    let span = k * dof..(k + 1) * dof;
                    let q = &poses[span.clone()];
                    let v = velocities.map_or(&zeros[..], |r| &r[span.clone()]);
                    let a = accelerations.map_or(&zeros[..], |r| &r[span]);
                    self.required_wrench_mut(q, v, a, external, wrench)?;
                    let report = self.tensions_for_wrench_mut(q, model, wrench, method, data, t)?;
                    *feasible = report.feasible;
                    *iterations = report.iterations;
                    *residual = report.residual;
                    Ok::<(), CdprError>(())
                },
            )?;
        Ok(batch)
    }
}
