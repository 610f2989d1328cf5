//! Self-calibration: the robot's geometry from its own cable readings.
//!
//! Contract: `docs/conventions.md`, section "Calibration". At sample k the readings are
//! g_i·m_k,i = l_i(q_k; θ) + o_i, or, with a reference pose at which the encoders were zeroed,
//! g_i·m_k,i = l_i(q_k; θ) − l_i(q_ref; θ). The unknowns are the free geometry θ (frame and
//! platform anchors, offsets, gains, frame pulley radii) and every unknown pose coordinate.
//!
//! Levenberg–Marquardt on the sparse structure: each pose couples only to its own n residuals
//! and each cable's parameters only to that cable's residuals, so the pose blocks (dof × dof
//! per sample) are eliminated by their Schur complement and the reduced system in θ is solved
//! densely. Robust losses enter as IRLS weights. Every buffer is allocated in
//! [`Calibrator::new`]; [`Calibrator::solve`] allocates nothing.

// Index loops mirror the equations (several arrays per index); NaN-aware `!(x > 0)` tests.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod geometry;
mod linalg;
mod observability;
mod options;
mod parameters;
pub mod resampling;
mod restart;
mod setup;
mod solver;
/// The seeded generator of the random starts.
use crate::splitmix;
pub mod starts;

use nalgebra::DMatrix;

use crate::error::Result;
use crate::model::Robot;
use crate::pose::{wrap_pose_angles, Pose};

pub use options::{CalibrationOptions, CalibrationReport, Free, Loss, Stop};
use parameters::{build_robot, Values};
pub use parameters::{parameter_name, parse_parameter, Slot};
use solver::evaluate;

/// Parameter slots of one cable: a (x, y, z), b (x, y, z), offset, gain, radius.
pub(crate) const SLOTS: usize = Slot::COUNT;
const OFFSET: usize = Slot::Offset.index();
const GAIN: usize = Slot::Gain.index();
const RADIUS: usize = Slot::Radius.index();
/// No free index (the slot is held).
const NONE: usize = usize::MAX;

/// Residuals and Jacobians at one point (current or trial).
#[derive(Clone, Debug)]
struct Evaluation {
    values: Values,
    /// K × dof pose coordinates.
    poses: Vec<f64>,
    /// K × n residuals r = g·m − l − o (or g·m − l + l_ref).
    residuals: Vec<f64>,
    /// K × n IRLS weights.
    weights: Vec<f64>,
    /// K × n × SLOTS: ∂r/∂(cable's slots).
    d_theta: Vec<f64>,
    /// K × n × 6: ∂r/∂q (first dof entries).
    d_pose: Vec<f64>,
    /// Reference lengths l(q_ref) and their slot derivatives (n and n × SLOTS).
    reference_lengths: Vec<f64>,
    reference_d: Vec<f64>,
    cost: f64,
    objective: f64,
}

/// Preallocated state of one calibration problem.
#[derive(Clone, Debug)]
pub struct Calibrator {
    robot: Robot,
    options: CalibrationOptions,
    n: usize,
    dof: usize,
    samples: usize,
    readings: Vec<f64>,
    reference: Option<Pose>,
    /// Free parameters in order (cable, slot).
    free: Vec<(usize, Slot)>,
    /// Per cable: global free index of each slot, or NONE.
    slot_index: Vec<[usize; SLOTS]>,
    /// Per cable: its free (slot, global index) pairs and their count.
    compact: Vec<(usize, [(usize, usize); SLOTS])>,
    /// Per sample: which of its dof coordinates are unknown.
    pose_free: Vec<[bool; 6]>,
    pose_dim: Vec<usize>,
    nominal: Values,
    current: Evaluation,
    trial: Evaluation,
    // Normal-equation scratch.
    reduced: DMatrix<f64>,
    factor: DMatrix<f64>,
    gradient: Vec<f64>,
    reduced_gradient: Vec<f64>,
    theta_diag: Vec<f64>,
    step_theta: Vec<f64>,
    pose_factor: Vec<[f64; 36]>,
    pose_gradient: Vec<[f64; 6]>,
    pose_diag: Vec<[f64; 6]>,
    step_pose: Vec<[f64; 6]>,
    projector: Vec<f64>,
    hat: Vec<f64>,
    covariance: DMatrix<f64>,
    /// Per-sample objectives and a scratch copy for their median (pose restarts).
    sample_cost: Vec<f64>,
    sample_order: Vec<f64>,
    warnings: Vec<String>,
    report: Option<CalibrationReport>,
}

impl Calibrator {
    /// Number of free geometry parameters.
    pub fn n_parameters(&self) -> usize {
        self.free.len()
    }
    /// Number of samples K.
    pub fn n_samples(&self) -> usize {
        self.samples
    }
    /// Residuals m = K·n.
    pub fn n_residuals(&self) -> usize {
        self.samples * self.n
    }
    /// Unknowns p: the free geometry plus every unknown pose coordinate.
    pub fn n_unknowns(&self) -> usize {
        self.free.len() + self.pose_dim.iter().sum::<usize>()
    }
    /// Names of the free parameters, ordered by group, cable, coordinate.
    pub fn parameter_names(&self) -> Vec<String> {
        self.free.iter().map(|&(c, s)| parameter_name(c, s)).collect()
    }
    /// Current values of the free parameters.
    pub fn values(&self) -> Vec<f64> {
        self.free.iter().map(|&(c, s)| self.current.values.get(c, s)).collect()
    }
    /// Nominal (start, without `guess`) values of the free parameters.
    pub fn nominal_values(&self) -> Vec<f64> {
        self.free.iter().map(|&(c, s)| self.nominal.get(c, s)).collect()
    }
    /// Poses (K × dof, angles wrapped to (−π, π]).
    pub fn poses(&self) -> Vec<f64> {
        let mut poses = self.current.poses.clone();
        for q in poses.chunks_mut(self.dof) {
            wrap_pose_angles(self.robot.motion(), q);
        }
        poses
    }
    /// Residuals (K × n), m.
    pub fn residuals(&self) -> &[f64] {
        &self.current.residuals
    }
    /// IRLS weights of the last evaluation (K × n; 1 for the linear loss).
    pub fn weights(&self) -> &[f64] {
        &self.current.weights
    }
    /// Gains (n).
    pub fn gains(&self) -> &[f64] {
        &self.current.values.gains
    }
    /// Offsets (n): the estimate, or −l(q_ref) of the calibrated geometry with a reference.
    pub fn offsets(&self) -> Vec<f64> {
        match self.reference {
            Some(_) => self.current.reference_lengths.iter().map(|l| -l).collect(),
            None => self.current.values.offsets.clone(),
        }
    }
    /// Warnings found so far (near-degenerate data, too few samples, …).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// Report of the last [`Calibrator::solve`].
    pub fn report(&self) -> Option<CalibrationReport> {
        self.report
    }
    /// σ² = Σ w r² / (m − p) (the cost for the linear loss); NaN when m ≤ p.
    pub fn variance(&self) -> f64 {
        let dof = self.n_residuals() as f64 - self.n_unknowns() as f64;
        if dof > 0.0 {
            self.weighted_cost(&self.current) / dof
        } else {
            f64::NAN
        }
    }
    /// Covariance σ²·(JᵀJ)⁻¹ of the free parameters (the θ block, from the Schur complement),
    /// computed by [`Calibrator::solve`].
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.covariance
    }
    /// The calibrated robot: the nominal description with the estimated geometry.
    pub fn calibrated_robot(&self) -> Result<Robot> {
        build_robot(&self.robot, &self.current.values)
    }

    /// The size of the lengths in this problem (m): the largest reading or the robot's size,
    /// whichever is larger. Rounding levels scale with it, so that they hold in any unit.
    fn length_scale(&self) -> f64 {
        let largest = self.readings.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        largest.max(setup::robot_size(&self.robot))
    }

    fn weighted_cost(&self, evaluation: &Evaluation) -> f64 {
        evaluation
            .residuals
            .iter()
            .zip(&evaluation.weights)
            .map(|(r, w)| w * r * r)
            .sum()
    }

    fn evaluate_current(&mut self) -> Result<()> {
        let Calibrator {
            robot,
            options,
            readings,
            reference,
            current,
            n,
            dof,
            ..
        } = self;
        evaluate(robot, options, *n, *dof, readings, reference.as_ref(), current, true)
    }

    /// Adds a warning to the ones reported.
    pub fn push_warning(&mut self, message: String) {
        self.warnings.push(message);
    }

    fn check_observability(&mut self) -> Result<()> {
        observability::check(self)
    }
}

#[cfg(test)]
mod tests;
