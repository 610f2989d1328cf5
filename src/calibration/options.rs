//! Calibration settings and the solver's report.

use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::names::named_enum;

named_enum! {
    /// Robust loss ρ(z), z = (r/s)²; the objective is s²·Σρ(z) (Σr² for the linear loss).
    #[derive(Clone, Copy, Debug, PartialEq, Eq)]
    pub enum Loss {
        Linear => "linear",
        /// ρ = z for z ≤ 1, else 2√z − 1.
        Huber => "huber",
        /// ρ = 2(√(1 + z) − 1).
        SoftL1 => "soft_l1",
    }
}

impl Loss {
    /// (s²·ρ(r²/s²), IRLS weight ρ'(r²/s²)).
    #[inline]
    pub(super) fn eval(self, r: f64, scale: f64) -> (f64, f64) {
        let r2 = r * r;
        match self {
            Loss::Linear => (r2, 1.0),
            Loss::Huber => {
                let z = r2 / (scale * scale);
                if z <= 1.0 {
                    (r2, 1.0)
                } else {
                    let root = z.sqrt();
                    (scale * scale * (2.0 * root - 1.0), 1.0 / root)
                }
            }
            Loss::SoftL1 => {
                let z = r2 / (scale * scale);
                let root = (1.0 + z).sqrt();
                (scale * scale * 2.0 * (root - 1.0), 1.0 / root)
            }
        }
    }
}

/// Which parameter groups are free.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Free {
    pub frame_anchors: bool,
    pub platform_anchors: bool,
    pub offsets: bool,
    pub gains: bool,
    pub pulley_radii: bool,
}

impl Free {
    /// Parses the group names `frame_anchors`, `platform_anchors`, `offsets`, `gains`,
    /// `pulley_radii`.
    pub fn from_names<S: AsRef<str>>(names: &[S]) -> Result<Free> {
        let mut free = Free::default();
        for name in names {
            match name.as_ref() {
                "frame_anchors" => free.frame_anchors = true,
                "platform_anchors" => free.platform_anchors = true,
                "offsets" => free.offsets = true,
                "gains" => free.gains = true,
                "pulley_radii" => free.pulley_radii = true,
                other => {
                    return Err(CdprError::invalid(
                        "free",
                        format!(
                            "unknown group '{other}': expected any of 'frame_anchors', 'platform_anchors', \
                             'offsets', 'gains', 'pulley_radii'"
                        ),
                    ))
                }
            }
        }
        Ok(free)
    }
}

/// Solver settings.
#[derive(Clone, Debug, PartialEq)]
pub struct CalibrationOptions {
    pub model: CableModel,
    pub free: Free,
    /// Coordinates held at their nominal value, named like `frame_anchors[3].y`.
    pub fixed: Vec<String>,
    pub loss: Loss,
    /// Residual (m) at which a robust loss starts to discount a reading. Default 1e-3.
    pub loss_scale: f64,
    /// Start values of free parameters, by name (the rest start at the nominal values).
    pub guess: Vec<(String, f64)>,
    /// Bound on the Levenberg–Marquardt iterations (each one linear solve). Default 200.
    pub max_iterations: usize,
    /// Stopping tolerance (relative), see [`CalibrationReport::converged`]. Default 1e-12.
    pub tol: f64,
}

impl Default for CalibrationOptions {
    fn default() -> Self {
        CalibrationOptions {
            model: CableModel::Point,
            free: Free {
                frame_anchors: true,
                offsets: true,
                ..Free::default()
            },
            fixed: Vec::new(),
            loss: Loss::Linear,
            loss_scale: 1e-3,
            guess: Vec::new(),
            max_iterations: 200,
            tol: 1e-12,
        }
    }
}

/// Why the iteration stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// ‖Jᵀr‖ scaled by the column norms and ‖r‖ fell to `tol` (a stationary point).
    Gradient,
    /// An accepted step lowered the objective by at most `tol` relative, and the model
    /// predicted no more.
    Cost,
    /// The scaled step fell to `tol` relative to the scaled parameters.
    Step,
    /// The residuals are at the rounding level of the readings (an exact fit).
    ExactFit,
    /// `max_iterations` ran out.
    MaxIterations,
    /// No step lowered the objective even with the largest damping.
    NoProgress,
}

impl Stop {
    pub fn converged(self) -> bool {
        matches!(self, Stop::Gradient | Stop::Cost | Stop::Step | Stop::ExactFit)
    }
    pub fn message(self) -> &'static str {
        match self {
            Stop::Gradient => "the scaled gradient is below tol",
            Stop::Cost => "the relative decrease of the objective is below tol",
            Stop::Step => "the scaled step is below tol",
            Stop::ExactFit => "the residuals are at the rounding level of the readings",
            Stop::MaxIterations => "max_iterations reached",
            Stop::NoProgress => "no step lowered the objective (damping at its bound)",
        }
    }
}

/// Outcome of [`Calibrator::solve`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CalibrationReport {
    /// True only when one of the stopping tests of [`Stop`] (gradient, cost, step, exact fit)
    /// was met within `max_iterations`.
    pub converged: bool,
    pub stop: Stop,
    pub iterations: usize,
    /// Σ r² (m², not halved).
    pub cost: f64,
    /// s²·Σρ(r²/s²): what the loss minimised (equal to `cost` for the linear loss).
    pub objective: f64,
}
