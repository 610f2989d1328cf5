//! The wrench-feasible workspace: the static-equilibrium test at a pose, its outcome
//! ([`Feasibility`]), and the test over a batch of poses (parallel).

use rayon::prelude::*;

use crate::data::Data;
use crate::error::{check_rows, ErrorKind, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::names::named_enum;
use crate::tensions::Method;

impl Robot {
    /// Whether tensions within the limits hold the platform in static equilibrium at `q`
    /// (with an optional external wrench): [`Robot::wrench_feasibility_mut`] is
    /// [`Feasibility::Feasible`]. Every other outcome, including an undefined cable geometry
    /// and a pulley solver that did not converge, is `false`; use
    /// [`Robot::wrench_feasibility_mut`] to tell them apart.
    pub fn wrench_feasible_mut(
        &self,
        q: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
        data: &mut Data,
    ) -> Result<bool> {
        Ok(self.wrench_feasibility_mut(q, model, external, data)? == Feasibility::Feasible)
    }

    /// The outcome of the static-equilibrium test at `q`: feasible, infeasible (no tensions
    /// within the limits), no cable geometry (a cable through its anchor or inside its pulley,
    /// or a pose too far away), or the pulley model's iterative solver did not converge (so
    /// the answer is unknown, not "infeasible"). Invalid arguments are errors.
    pub fn wrench_feasibility_mut(
        &self,
        q: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
        data: &mut Data,
    ) -> Result<Feasibility> {
        data.check(self)?;
        let mut wrench = [0.0; 6];
        let wrench = &mut wrench[..self.dof()];
        self.static_wrench(q, external, wrench)?;
        let mut t = std::mem::take(&mut data.tensions); // the slot is free while `data` is lent below
        let result = self.tensions_for_wrench_mut(q, model, wrench, Method::Exact, data, &mut t);
        data.tensions = t;
        match result {
            Ok(report) if report.feasible => Ok(Feasibility::Feasible),
            Ok(_) => Ok(Feasibility::Infeasible),
            Err(e) => match e.kind() {
                ErrorKind::Convergence => Ok(Feasibility::SolverFailed),
                ErrorKind::Geometry => Ok(Feasibility::NoGeometry),
                ErrorKind::InvalidInput | ErrorKind::Memory => Err(e),
            },
        }
    }

    /// [`Robot::wrench_feasible_mut`] for N poses (N × dof row-major), in parallel.
    pub fn wrench_feasible_batch(
        &self,
        poses: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
    ) -> Result<Vec<bool>> {
        Ok(self
            .wrench_feasibility_batch(poses, model, external)?
            .into_iter()
            .map(|f| f == Feasibility::Feasible)
            .collect())
    }

    /// [`Robot::wrench_feasibility_mut`] for N poses (N × dof row-major), in parallel.
    pub fn wrench_feasibility_batch(
        &self,
        poses: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
    ) -> Result<Vec<Feasibility>> {
        let dof = self.dof();
        check_rows("poses", poses, dof)?;
        poses
            .par_chunks(dof)
            .map_init(
                || self.data(),
                |data, q| self.wrench_feasibility_mut(q, model, external, data),
            )
            .collect()
    }
}

named_enum! {
    /// Outcome of the static-equilibrium test at one pose ([`Robot::wrench_feasibility_mut`]).
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum Feasibility {
        /// Tensions within the limits hold the platform.
        Feasible => "feasible",
        /// No tensions within the limits hold the platform.
        Infeasible => "infeasible",
        /// The cable geometry is undefined at the pose (not in the workspace).
        NoGeometry => "no_geometry",
        /// The pulley model's iterative solver did not converge: feasibility is unknown.
        SolverFailed => "solver_failed",
    }
}

impl Feasibility {
    /// A small integer code: 0 feasible, 1 infeasible, 2 no geometry, 3 solver failed.
    pub fn code(self) -> u8 {
        match self {
            Feasibility::Feasible => 0,
            Feasibility::Infeasible => 1,
            Feasibility::NoGeometry => 2,
            Feasibility::SolverFailed => 3,
        }
    }
}
