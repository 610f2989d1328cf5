//! Self-calibration: the robot's geometry from its own cable readings.
//!
//! Contract: `design/conventions.md`, section "Calibration". At sample k the readings are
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
mod restart;

use nalgebra::{DMatrix, Vector3};

use crate::error::{CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::{FramePulleys, Robot};
use crate::pose::{expand_coordinates, wrap_pose_angles, Pose};
use geometry::{cable_jacobian, nominal_parameters, uses_pulleys, CableParameters};

/// Parameter slots of one cable: a (x, y, z), b (x, y, z), offset, gain, radius.
pub(crate) const SLOTS: usize = 9;
const OFFSET: usize = 6;
const GAIN: usize = 7;
const RADIUS: usize = 8;
const NONE: usize = usize::MAX;

/// Robust loss ρ(z), z = (r/s)²; the objective is s²·Σρ(z) (Σr² for the linear loss).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Loss {
    Linear,
    /// ρ = z for z ≤ 1, else 2√z − 1.
    Huber,
    /// ρ = 2(√(1 + z) − 1).
    SoftL1,
}

impl Loss {
    pub fn from_name(name: &str) -> Option<Loss> {
        match name {
            "linear" => Some(Loss::Linear),
            "huber" => Some(Loss::Huber),
            "soft_l1" => Some(Loss::SoftL1),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Loss::Linear => "linear",
            Loss::Huber => "huber",
            Loss::SoftL1 => "soft_l1",
        }
    }
    /// (s²·ρ(r²/s²), IRLS weight ρ'(r²/s²)).
    #[inline]
    fn eval(self, r: f64, scale: f64) -> (f64, f64) {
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

/// Parameter values of every cable (free or not).
#[derive(Clone, Debug)]
struct Values {
    frame: Vec<Vector3<f64>>,
    platform: Vec<Vector3<f64>>,
    offsets: Vec<f64>,
    gains: Vec<f64>,
    radii: Vec<f64>,
}

impl Values {
    fn get(&self, cable: usize, slot: usize) -> f64 {
        match slot {
            0..=2 => self.frame[cable][slot],
            3..=5 => self.platform[cable][slot - 3],
            OFFSET => self.offsets[cable],
            GAIN => self.gains[cable],
            _ => self.radii[cable],
        }
    }
    fn set(&mut self, cable: usize, slot: usize, value: f64) {
        match slot {
            0..=2 => self.frame[cable][slot] = value,
            3..=5 => self.platform[cable][slot - 3] = value,
            OFFSET => self.offsets[cable] = value,
            GAIN => self.gains[cable] = value,
            _ => self.radii[cable] = value,
        }
    }
    fn cable(&self, i: usize) -> CableParameters {
        CableParameters {
            frame: self.frame[i],
            platform: self.platform[i],
            radius: self.radii[i],
        }
    }
    fn copy_from(&mut self, other: &Values) {
        self.frame.copy_from_slice(&other.frame);
        self.platform.copy_from_slice(&other.platform);
        self.offsets.copy_from_slice(&other.offsets);
        self.gains.copy_from_slice(&other.gains);
        self.radii.copy_from_slice(&other.radii);
    }
}

/// The name of parameter `slot` of cable `i` (`frame_anchors[3].y`, `offsets[2]`, …).
pub fn parameter_name(cable: usize, slot: usize) -> String {
    const AXES: [&str; 3] = ["x", "y", "z"];
    match slot {
        0..=2 => format!("frame_anchors[{cable}].{}", AXES[slot]),
        3..=5 => format!("platform_anchors[{cable}].{}", AXES[slot - 3]),
        OFFSET => format!("offsets[{cable}]"),
        GAIN => format!("gains[{cable}]"),
        _ => format!("pulley_radii[{cable}]"),
    }
}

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
    free: Vec<(usize, usize)>,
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

/// Minimum damping and its bound.
const DAMPING_START: f64 = 1e-6;
const DAMPING_MAX: f64 = 1e16;
/// Largest damping at which the cost test may stop the iteration.
const COST_TEST_DAMPING: f64 = 1e-3;
/// Relative floor of the damping's diagonal.
const DIAGONAL_FLOOR: f64 = 1e-12;

impl Calibrator {
    /// Validates the problem, allocates every buffer, starts each unknown pose at FK of the
    /// nominal robot and checks observability (an error names each unobservable direction).
    ///
    /// `lengths`: K × n readings (row-major); `poses`: K × dof with NaN for unknown
    /// coordinates, or None (all unknown); `reference`: the pose where every reading is zero.
    pub fn new(
        robot: &Robot,
        lengths: &[f64],
        poses: Option<&[f64]>,
        reference: Option<&[f64]>,
        options: CalibrationOptions,
    ) -> Result<Calibrator> {
        Calibrator::new_inner(robot, lengths, poses, reference, options, None)
    }

    /// A problem for pose planning: the readings that the nominal robot gives at `poses`
    /// (K × dof), every pose unknown and started there, no observability check.
    pub fn for_design(
        robot: &Robot,
        poses: &[f64],
        reference: Option<&[f64]>,
        options: CalibrationOptions,
    ) -> Result<Calibrator> {
        let dof = robot.dof();
        if poses.is_empty() || !poses.len().is_multiple_of(dof) {
            return Err(CdprError::invalid(
                "poses",
                format!("expected shape (K, {dof}) with K ≥ 1"),
            ));
        }
        let mut data = robot.data();
        let mut lengths = Vec::with_capacity(poses.len() / dof * robot.n_cables());
        let mut reference_lengths = vec![0.0; robot.n_cables()];
        if let Some(q) = reference {
            robot.inverse_kinematics_mut(q, options.model, &mut data)?;
            reference_lengths.copy_from_slice(data.lengths());
        }
        for q in poses.chunks(dof) {
            robot.inverse_kinematics_mut(q, options.model, &mut data)?;
            lengths.extend(data.lengths().iter().zip(&reference_lengths).map(|(l, r)| l - r));
        }
        Calibrator::new_inner(robot, &lengths, None, reference, options, Some(poses))
    }

    fn new_inner(
        robot: &Robot,
        lengths: &[f64],
        poses: Option<&[f64]>,
        reference: Option<&[f64]>,
        options: CalibrationOptions,
        design: Option<&[f64]>,
    ) -> Result<Calibrator> {
        let n = robot.n_cables();
        let dof = robot.dof();
        let motion = robot.motion();
        if lengths.is_empty() || !lengths.len().is_multiple_of(n) {
            return Err(CdprError::invalid(
                "lengths",
                format!("expected shape (K, {n}) with K ≥ 1, got {} values", lengths.len()),
            ));
        }
        let samples = lengths.len() / n;
        if let Some(index) = lengths.iter().position(|v| !v.is_finite()) {
            return Err(CdprError::invalid(
                "lengths",
                format!("sample {}, cable {}: reading is not finite", index / n, index % n),
            ));
        }
        if !(options.tol.is_finite() && options.tol > 0.0) {
            return Err(CdprError::invalid("tol", "must be finite and > 0"));
        }
        if !(options.loss_scale.is_finite() && options.loss_scale > 0.0) {
            return Err(CdprError::invalid("loss_scale", "must be finite and > 0 (metres)"));
        }
        let free_groups = options.free;
        if reference.is_some() && free_groups.offsets {
            return Err(CdprError::invalid(
                "free",
                "'offsets' cannot be free with a reference pose: the readings are zero there by definition",
            ));
        }
        if free_groups.pulley_radii && !uses_pulleys(robot, options.model) {
            return Err(CdprError::invalid(
                "free",
                "'pulley_radii' needs model='pulley' and a robot with frame pulleys",
            ));
        }
        let reference_pose = match reference {
            Some(q) => Some(
                Pose::from_coordinates(motion, q)
                    .map_err(|_| CdprError::invalid("reference", format!("expected a finite pose of length {dof}")))?,
            ),
            None => None,
        };
        // Which slots exist and are free.
        let pd = motion.position_dim();
        let group_free = |slot: usize| match slot {
            0..=2 => free_groups.frame_anchors && slot < pd,
            3..=5 => free_groups.platform_anchors && slot - 3 < pd,
            OFFSET => free_groups.offsets,
            GAIN => free_groups.gains,
            _ => free_groups.pulley_radii,
        };
        let mut fixed = vec![[false; SLOTS]; n];
        for name in &options.fixed {
            let (cable, slot) = parse_parameter(name, n, pd)?;
            if !group_free(slot) {
                return Err(CdprError::invalid(
                    "fixed",
                    format!("'{name}' is not free (its group is not in free), so it cannot be fixed"),
                ));
            }
            fixed[cable][slot] = true;
        }
        let mut free = Vec::new();
        let mut slot_index = vec![[NONE; SLOTS]; n];
        for group in [0..3, 3..6, 6..7, 7..8, 8..9] {
            for (cable, cable_fixed) in fixed.iter().enumerate() {
                for slot in group.clone() {
                    if group_free(slot) && !cable_fixed[slot] {
                        slot_index[cable][slot] = free.len();
                        free.push((cable, slot));
                    }
                }
            }
        }
        // Start values.
        let mut nominal = Values {
            frame: robot.frame_anchors().to_vec(),
            platform: robot.platform_anchors().to_vec(),
            offsets: vec![0.0; n],
            gains: vec![1.0; n],
            radii: (0..n).map(|i| nominal_parameters(robot, i).radius).collect(),
        };
        // Poses.
        let mut pose_values = vec![0.0; samples * dof];
        let mut pose_free = vec![[false; 6]; samples];
        let mut pose_dim = vec![0; samples];
        match poses {
            Some(p) => {
                if p.len() != samples * dof {
                    return Err(CdprError::invalid(
                        "poses",
                        format!("expected shape ({samples}, {dof}), got {} values", p.len()),
                    ));
                }
                for k in 0..samples {
                    for j in 0..dof {
                        let v = p[k * dof + j];
                        if v.is_nan() {
                            pose_free[k][j] = true;
                        } else if !v.is_finite() {
                            return Err(CdprError::invalid(
                                "poses",
                                format!("sample {k}, coordinate {j}: inf (use NaN for unknown)"),
                            ));
                        } else {
                            pose_values[k * dof + j] = v;
                        }
                    }
                }
            }
            None => pose_free.iter_mut().for_each(|f| f[..dof].fill(true)),
        }
        for k in 0..samples {
            pose_dim[k] = pose_free[k][..dof].iter().filter(|&&f| f).count();
        }
        // Offsets start at the mean reading minus length over the fully known poses.
        if free_groups.offsets {
            let mut data = robot.data();
            let mut sum = vec![0.0; n];
            let mut count = 0usize;
            for k in 0..samples {
                if pose_dim[k] == 0 {
                    robot.inverse_kinematics_mut(&pose_values[k * dof..(k + 1) * dof], options.model, &mut data)?;
                    for i in 0..n {
                        sum[i] += lengths[k * n + i] - data.lengths()[i];
                    }
                    count += 1;
                }
            }
            if count > 0 {
                for i in 0..n {
                    nominal.offsets[i] = sum[i] / count as f64;
                }
            }
        }
        let mut start = nominal.clone();
        for (name, value) in &options.guess {
            let (cable, slot) = parse_parameter(name, n, pd)?;
            if slot_index[cable][slot] == NONE {
                return Err(CdprError::invalid("guess", format!("'{name}' is not a free parameter")));
            }
            if !value.is_finite() {
                return Err(CdprError::invalid("guess", format!("'{name}' is not finite")));
            }
            start.set(cable, slot, *value);
        }
        // FK from the starting robot for the unknown poses.
        let fk_options = FkOptions {
            max_residual: f64::INFINITY,
            ..FkOptions::default()
        };
        let guessed_offsets = options
            .guess
            .iter()
            .any(|(name, _)| matches!(parse_parameter(name, n, pd), Ok((_, OFFSET))));
        let known_count = pose_dim.iter().filter(|&&d| d == 0).count();
        // Unknown offsets, every pose unknown and no guess: the readings may be far from
        // lengths (encoders zeroed anywhere). A second start takes the offsets that make the
        // mean reading the lengths at the frame's centre; the start whose FK fits better wins.
        let try_centre =
            design.is_none() && free_groups.offsets && reference.is_none() && known_count == 0 && !guessed_offsets;
        let mut candidates = vec![start.clone()];
        if try_centre {
            let mut centre = vec![0.0; dof];
            match robot.home() {
                Some(home) => centre.copy_from_slice(home),
                None => {
                    let mean = robot.frame_anchors().iter().sum::<Vector3<f64>>() / n as f64;
                    for (slot, &index) in motion.coordinates().iter().enumerate() {
                        if index < 3 {
                            centre[slot] = mean[index];
                        }
                    }
                }
            }
            let mut data = robot.data();
            if robot.inverse_kinematics_mut(&centre, options.model, &mut data).is_ok() {
                let mut alternative = start.clone();
                for i in 0..n {
                    let mean: f64 =
                        (0..samples).map(|k| start.gains[i] * lengths[k * n + i]).sum::<f64>() / samples as f64;
                    alternative.offsets[i] = mean - data.lengths()[i];
                }
                candidates.push(alternative);
            }
        }
        let mut best: Option<(f64, Values, Vec<f64>, f64)> = None;
        let mut first_error = None;
        for (index, candidate) in candidates.into_iter().enumerate() {
            let mut poses_try = pose_values.clone();
            match fk_starts(
                robot,
                &candidate,
                lengths,
                reference,
                design,
                &pose_free,
                &pose_dim,
                options.model,
                &fk_options,
                &mut poses_try,
            ) {
                Ok((total, median)) => {
                    if best.as_ref().is_none_or(|b| total < b.0) {
                        best = Some((total, candidate, poses_try, median));
                    }
                }
                Err(e) => {
                    if index == 0 {
                        first_error = Some(e);
                    }
                }
            }
        }
        let Some((_, start, pose_values, median_residual)) = best else {
            return Err(first_error.unwrap_or_else(|| CdprError::invalid("lengths", "no starting poses")));
        };
        let mut start_warnings = Vec::new();
        let extent = robot
            .frame_anchors()
            .iter()
            .flat_map(|a| robot.frame_anchors().iter().map(move |b| (a - b).norm()))
            .fold(0.0f64, f64::max);
        if design.is_none() && median_residual > START_WARNING * extent {
            start_warnings.push(format!(
                "the start (FK of the nominal robot) misses the readings by {:.1} mm per sample (median): \
                 the offsets or the geometry are far from the nominal ones, and the fit may stop far from the \
                 truth; give the offsets in guess=, or zero the encoders at a known pose and pass reference=",
                median_residual * 1e3
            ));
        }
        let p = free.len();
        let evaluation = Evaluation {
            values: start,
            poses: pose_values,
            residuals: vec![0.0; samples * n],
            weights: vec![1.0; samples * n],
            d_theta: vec![0.0; samples * n * SLOTS],
            d_pose: vec![0.0; samples * n * 6],
            reference_lengths: vec![0.0; n],
            reference_d: vec![0.0; n * SLOTS],
            cost: 0.0,
            objective: 0.0,
        };
        let mut calibrator = Calibrator {
            robot: robot.clone(),
            options,
            n,
            dof,
            samples,
            readings: lengths.to_vec(),
            reference: reference_pose,
            free,
            compact: slot_index
                .iter()
                .map(|slots| {
                    let mut pairs = [(0, 0); SLOTS];
                    let mut count = 0;
                    for (slot, &global) in slots.iter().enumerate() {
                        if global != NONE {
                            pairs[count] = (slot, global);
                            count += 1;
                        }
                    }
                    (count, pairs)
                })
                .collect(),
            slot_index,
            pose_free,
            pose_dim,
            nominal,
            trial: evaluation.clone(),
            current: evaluation,
            reduced: DMatrix::zeros(p, p),
            factor: DMatrix::zeros(p, p),
            gradient: vec![0.0; p],
            reduced_gradient: vec![0.0; p],
            theta_diag: vec![0.0; p],
            step_theta: vec![0.0; p],
            pose_factor: vec![[0.0; 36]; samples],
            pose_gradient: vec![[0.0; 6]; samples],
            pose_diag: vec![[0.0; 6]; samples],
            step_pose: vec![[0.0; 6]; samples],
            projector: vec![0.0; n * n],
            hat: vec![0.0; n],
            covariance: DMatrix::zeros(p, p),
            sample_cost: vec![0.0; samples],
            sample_order: vec![0.0; samples],
            warnings: start_warnings,
            report: None,
        };
        calibrator.evaluate_current()?;
        if design.is_none() {
            // Samples that FK left in the wrong basin start again from other poses.
            if calibrator.repose() > 0 {
                calibrator.evaluate_current()?;
            }
            calibrator.check_observability()?;
        }
        Ok(calibrator)
    }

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

    /// Runs Levenberg–Marquardt from the current point; when it stops, samples whose pose
    /// sits in a wrong basin are re-solved (see `restart`) and the iteration resumes from the
    /// lower objective. Allocates nothing.
    pub fn solve(&mut self) -> CalibrationReport {
        let mut iterations = 0;
        let mut restarts = 0;
        let stop = loop {
            let stop = self.iterate(&mut iterations);
            if stop == Stop::MaxIterations || stop == Stop::ExactFit || restarts == restart::MAX_RESTARTS {
                break stop;
            }
            if self.repose() == 0 || self.evaluate_current().is_err() {
                break stop;
            }
            restarts += 1;
        };
        // Covariance at the final point from the undamped Schur complement.
        self.finish_covariance();
        let report = CalibrationReport {
            converged: stop.converged(),
            stop,
            iterations,
            cost: self.current.cost,
            objective: self.current.objective,
        };
        self.report = Some(report);
        report
    }

    /// One Levenberg–Marquardt run from the current point, counting into `iterations` (bounded
    /// by `max_iterations` over every run).
    fn iterate(&mut self, iterations: &mut usize) -> Stop {
        let tol = self.options.tol;
        let rounding = {
            let scale = self.readings.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            let level = 16.0 * f64::EPSILON * scale;
            level * level * self.n_residuals() as f64
        };
        let mut damping = DAMPING_START;
        let mut factor_up = 2.0;
        let stop;
        let mut fresh = true;
        loop {
            if self.current.cost <= rounding {
                stop = Stop::ExactFit;
                break;
            }
            if damping > DAMPING_MAX {
                stop = Stop::NoProgress;
                break;
            }
            // The gradient and the column norms do not depend on the damping.
            let built = self.build(damping).is_ok();
            if fresh && built && self.scaled_gradient() <= tol {
                stop = Stop::Gradient;
                break;
            }
            fresh = false;
            if *iterations == self.options.max_iterations {
                stop = Stop::MaxIterations;
                break;
            }
            if !built || self.solve_step().is_err() {
                damping *= factor_up;
                factor_up *= 2.0;
                *iterations += 1;
                continue;
            }
            *iterations += 1;
            let (step_norm, x_norm) = self.step_norms();
            let predicted = self.predicted_decrease();
            self.apply_step();
            let evaluated = {
                let Calibrator {
                    robot,
                    options,
                    readings,
                    reference,
                    trial,
                    n,
                    dof,
                    ..
                } = self;
                evaluate(robot, options, *n, *dof, readings, reference.as_ref(), trial, true)
            };
            let actual = if evaluated.is_ok() {
                self.current.objective - self.trial.objective
            } else {
                f64::NEG_INFINITY
            };
            let objective = self.current.objective;
            let ratio = if predicted > 0.0 { actual / predicted } else { -1.0 };
            if ratio > 1e-4 && actual > 0.0 {
                let nearly_gauss_newton = damping <= COST_TEST_DAMPING;
                std::mem::swap(&mut self.current, &mut self.trial);
                fresh = true;
                damping *= (1.0 / 3.0f64).max(1.0 - (2.0 * ratio - 1.0).powi(3));
                damping = damping.max(1e-15);
                factor_up = 2.0;
                // A heavily damped step is short whatever the slope: only a (nearly)
                // Gauss–Newton step's small decrease means a minimum.
                if nearly_gauss_newton && actual <= tol * objective && predicted <= tol * objective {
                    stop = Stop::Cost;
                    break;
                }
            } else {
                damping *= factor_up;
                factor_up *= 2.0;
            }
            if step_norm <= tol * (x_norm + tol) {
                stop = Stop::Step;
                break;
            }
        }
        stop
    }

    /// max_j |g_j| / (‖J_j‖·‖r‖) over every unknown (the cosine between r and column j).
    fn scaled_gradient(&self) -> f64 {
        let r_norm = self.weighted_cost(&self.current).sqrt();
        if r_norm == 0.0 {
            return 0.0;
        }
        let mut worst = 0.0f64;
        for (g, d) in self.gradient.iter().zip(&self.theta_diag) {
            if *d > 0.0 {
                worst = worst.max(g.abs() / (d.sqrt() * r_norm));
            }
        }
        for k in 0..self.samples {
            for j in 0..self.pose_dim[k] {
                let d = self.pose_diag[k][j];
                if d > 0.0 {
                    worst = worst.max(self.pose_gradient[k][j].abs() / (d.sqrt() * r_norm));
                }
            }
        }
        worst
    }

    /// Weighted Jacobian row of sample k, cable i, in the sample's unknown pose coordinates.
    #[inline]
    fn pose_row(&self, evaluation: &Evaluation, k: usize, i: usize, out: &mut [f64; 6]) -> usize {
        let sw = evaluation.weights[k * self.n + i].sqrt();
        let row = &evaluation.d_pose[(k * self.n + i) * 6..(k * self.n + i) * 6 + 6];
        let mut d = 0;
        for j in 0..self.dof {
            if self.pose_free[k][j] {
                out[d] = row[j] * sw;
                d += 1;
            }
        }
        d
    }

    /// Builds the damped reduced system: `reduced` = S + λ·D_θ − Σ W V⁻¹ Wᵀ and
    /// `reduced_gradient`, with the pose blocks' Cholesky factors. Err when a pose block is
    /// singular (cannot happen with λ > 0 unless a pose has no information at all).
    fn build(&mut self, damping: f64) -> std::result::Result<(), usize> {
        let n = self.n;
        let p = self.free.len();
        let evaluation = &self.current;
        self.reduced.fill(0.0);
        self.gradient.fill(0.0);
        // Block-diagonal part JθᵀJθ and the gradient Jθᵀr.
        for k in 0..self.samples {
            for i in 0..n {
                let index = k * n + i;
                let w = evaluation.weights[index];
                let r = evaluation.residuals[index];
                let row = &evaluation.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let (count, pairs) = &self.compact[i];
                for &(a, ga) in &pairs[..*count] {
                    self.gradient[ga] += w * row[a] * r;
                    for &(b, gb) in &pairs[..*count] {
                        self.reduced[(ga, gb)] += w * row[a] * row[b];
                    }
                }
            }
        }
        let diag_max = (0..p).fold(0.0f64, |m, j| m.max(self.reduced[(j, j)]));
        for j in 0..p {
            self.theta_diag[j] = self.reduced[(j, j)];
            self.reduced[(j, j)] += damping * self.theta_diag[j].max(DIAGONAL_FLOOR * diag_max);
        }
        self.reduced_gradient.copy_from_slice(&self.gradient);
        // Eliminate each pose block.
        let mut row = [0.0; 6];
        for k in 0..self.samples {
            let d = self.pose_dim[k];
            if d == 0 {
                continue;
            }
            let mut v = [0.0; 36];
            let mut gq = [0.0; 6];
            for i in 0..n {
                let index = k * n + i;
                self.pose_row(&self.current, k, i, &mut row);
                let rw = self.current.residuals[index] * self.current.weights[index].sqrt();
                for a in 0..d {
                    gq[a] += row[a] * rw;
                    for b in 0..d {
                        v[a * 6 + b] += row[a] * row[b];
                    }
                }
            }
            let vmax = (0..d).fold(0.0f64, |m, a| m.max(v[a * 6 + a]));
            for a in 0..d {
                self.pose_diag[k][a] = v[a * 6 + a];
                v[a * 6 + a] += damping * v[a * 6 + a].max(DIAGONAL_FLOOR * vmax);
            }
            self.pose_gradient[k] = gq;
            if !linalg::cholesky_small(&mut v, d) {
                return Err(k);
            }
            self.pose_factor[k] = v;
            // y = V⁻¹ gq; hat = Jq·y; projector P = Jq V⁻¹ Jqᵀ = ZᵀZ with Z = L⁻¹Jqᵀ.
            let mut y = gq;
            linalg::cholesky_solve_small(&v, d, &mut y);
            let mut z = [[0.0; 6]; 64];
            let use_stack = n <= 64;
            for i in 0..n {
                self.pose_row(&self.current, k, i, &mut row);
                self.hat[i] = (0..d).map(|a| row[a] * y[a]).sum();
                if use_stack {
                    let mut column = row;
                    linalg::forward_substitute_small(&v, d, &mut column);
                    z[i] = column;
                }
            }
            if use_stack {
                for i in 0..n {
                    for j in i..n {
                        let value: f64 = (0..d).map(|a| z[i][a] * z[j][a]).sum();
                        self.projector[i * n + j] = value;
                        self.projector[j * n + i] = value;
                    }
                }
            } else {
                for i in 0..n {
                    for j in i..n {
                        let mut ri = [0.0; 6];
                        let mut rj = [0.0; 6];
                        self.pose_row(&self.current, k, i, &mut ri);
                        self.pose_row(&self.current, k, j, &mut rj);
                        linalg::cholesky_solve_small(&v, d, &mut rj);
                        let value: f64 = (0..d).map(|a| ri[a] * rj[a]).sum();
                        self.projector[i * n + j] = value;
                        self.projector[j * n + i] = value;
                    }
                }
            }
            for i in 0..n {
                let index_i = k * n + i;
                let swi = self.current.weights[index_i].sqrt();
                let row_i = &self.current.d_theta[index_i * SLOTS..index_i * SLOTS + SLOTS];
                let (count_i, pairs_i) = &self.compact[i];
                for &(a, ga) in &pairs_i[..*count_i] {
                    self.reduced_gradient[ga] -= row_i[a] * swi * self.hat[i];
                }
                for j in 0..n {
                    let pij = self.projector[i * n + j];
                    if pij == 0.0 {
                        continue;
                    }
                    let index_j = k * n + j;
                    let swj = self.current.weights[index_j].sqrt();
                    let row_j = &self.current.d_theta[index_j * SLOTS..index_j * SLOTS + SLOTS];
                    let (count_j, pairs_j) = &self.compact[j];
                    for &(a, ga) in &pairs_i[..*count_i] {
                        let left = pij * row_i[a] * swi;
                        for &(b, gb) in &pairs_j[..*count_j] {
                            self.reduced[(ga, gb)] -= left * row_j[b] * swj;
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Solves the reduced system and back-substitutes the pose steps.
    fn solve_step(&mut self) -> std::result::Result<(), ()> {
        let p = self.free.len();
        self.factor.copy_from(&self.reduced);
        if !linalg::cholesky(&mut self.factor) {
            return Err(());
        }
        for j in 0..p {
            self.step_theta[j] = -self.reduced_gradient[j];
        }
        linalg::cholesky_solve(&self.factor, &mut self.step_theta);
        let n = self.n;
        let mut row = [0.0; 6];
        for k in 0..self.samples {
            let d = self.pose_dim[k];
            if d == 0 {
                continue;
            }
            // δq = −V⁻¹ (gq + Wᵀδθ), Wᵀδθ = Σ_i Jq_iᵀ (j_i·δθ).
            let mut rhs = self.pose_gradient[k];
            for i in 0..n {
                let index = k * n + i;
                let sw = self.current.weights[index].sqrt();
                let dtheta = &self.current.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let mut s = 0.0;
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        s += dtheta[a] * sw * self.step_theta[g];
                    }
                }
                self.pose_row(&self.current, k, i, &mut row);
                for a in 0..d {
                    rhs[a] += row[a] * s;
                }
            }
            linalg::cholesky_solve_small(&self.pose_factor[k], d, &mut rhs);
            for value in rhs.iter_mut().take(d) {
                *value = -*value;
            }
            self.step_pose[k] = rhs;
        }
        if self.step_theta.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(())
        }
    }

    /// (‖D·δ‖, ‖D·x‖) with D the column norms of the Jacobian.
    fn step_norms(&self) -> (f64, f64) {
        let mut step = 0.0;
        let mut x = 0.0;
        for (j, &(c, s)) in self.free.iter().enumerate() {
            let d = self.theta_diag[j];
            step += d * self.step_theta[j] * self.step_theta[j];
            let value = self.current.values.get(c, s);
            x += d * value * value;
        }
        for k in 0..self.samples {
            let mut a = 0;
            for j in 0..self.dof {
                if self.pose_free[k][j] {
                    let d = self.pose_diag[k][a];
                    step += d * self.step_pose[k][a] * self.step_pose[k][a];
                    let value = self.current.poses[k * self.dof + j];
                    x += d * value * value;
                    a += 1;
                }
            }
        }
        (step.sqrt(), x.sqrt())
    }

    /// Σ w r² − Σ w (r + Jδ)²: the decrease that the IRLS model predicts.
    fn predicted_decrease(&self) -> f64 {
        let n = self.n;
        let mut decrease = 0.0;
        for k in 0..self.samples {
            for i in 0..n {
                let index = k * n + i;
                let w = self.current.weights[index];
                let r = self.current.residuals[index];
                let dtheta = &self.current.d_theta[index * SLOTS..index * SLOTS + SLOTS];
                let mut change = 0.0;
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        change += dtheta[a] * self.step_theta[g];
                    }
                }
                let dpose = &self.current.d_pose[index * 6..index * 6 + 6];
                let mut a = 0;
                for j in 0..self.dof {
                    if self.pose_free[k][j] {
                        change += dpose[j] * self.step_pose[k][a];
                        a += 1;
                    }
                }
                let linear = r + change;
                decrease += w * (r * r - linear * linear);
            }
        }
        decrease
    }

    /// trial = current + step (values and poses; the trial's Jacobians are evaluated next).
    fn apply_step(&mut self) {
        self.trial.values.copy_from(&self.current.values);
        self.trial.poses.copy_from_slice(&self.current.poses);
        for (j, &(c, s)) in self.free.iter().enumerate() {
            let value = self.current.values.get(c, s) + self.step_theta[j];
            self.trial.values.set(c, s, value);
        }
        for k in 0..self.samples {
            let mut a = 0;
            for j in 0..self.dof {
                if self.pose_free[k][j] {
                    self.trial.poses[k * self.dof + j] += self.step_pose[k][a];
                    a += 1;
                }
            }
        }
    }

    fn finish_covariance(&mut self) {
        let p = self.free.len();
        let variance = self.variance();
        let ok = self.build(0.0).is_ok() && {
            self.factor.copy_from(&self.reduced);
            linalg::cholesky(&mut self.factor)
        };
        if !ok {
            self.covariance.fill(f64::NAN);
            return;
        }
        let mut column = [0.0; 1];
        let _ = &mut column;
        for j in 0..p {
            // Column j of S⁻¹, written into the covariance matrix in place.
            for i in 0..p {
                self.covariance[(i, j)] = if i == j { 1.0 } else { 0.0 };
            }
            let mut col = self.covariance.column_mut(j);
            linalg::cholesky_solve(&self.factor, col.as_mut_slice());
        }
        self.covariance *= variance;
    }

    /// The reduced information matrix S = JθᵀJθ − Σ W V⁻¹ Wᵀ at the current point (λ = 0),
    /// or None when a pose block is singular.
    pub(crate) fn reduced_information(&mut self) -> std::result::Result<DMatrix<f64>, usize> {
        self.build(0.0)?;
        Ok(self.reduced.clone())
    }

    /// Per sample k, (I − P_k)·√w·Jθ_k (n × p, P_k the projector onto the pose block's range):
    /// the factor whose Gram matrix is the sample's contribution to the reduced information.
    pub fn projected_jacobians(&mut self) -> Result<Vec<f64>> {
        let n = self.n;
        let p = self.free.len();
        let mut out = vec![0.0; self.samples * n * p];
        let mut row = [0.0; 6];
        let mut dense = vec![0.0; n * p];
        for k in 0..self.samples {
            dense.fill(0.0);
            for i in 0..n {
                let index = k * n + i;
                let sw = self.current.weights[index].sqrt();
                for (a, &g) in self.slot_index[i].iter().enumerate() {
                    if g != NONE {
                        dense[i * p + g] = self.current.d_theta[index * SLOTS + a] * sw;
                    }
                }
            }
            let d = self.pose_dim[k];
            let target = &mut out[k * n * p..(k + 1) * n * p];
            target.copy_from_slice(&dense);
            if d > 0 {
                let mut v = [0.0; 36];
                let mut rows = vec![[0.0; 6]; n];
                for (i, r) in rows.iter_mut().enumerate() {
                    self.pose_row(&self.current, k, i, &mut row);
                    *r = row;
                    for a in 0..d {
                        for b in 0..d {
                            v[a * 6 + b] += row[a] * row[b];
                        }
                    }
                }
                if !linalg::cholesky_small(&mut v, d) {
                    return Err(CdprError::invalid(
                        "poses",
                        format!("sample {k}: the cables do not determine this pose (a singular pose)"),
                    ));
                }
                // target -= Jq V⁻¹ Jqᵀ dense.
                for j in 0..p {
                    let mut t = [0.0; 6];
                    for i in 0..n {
                        for a in 0..d {
                            t[a] += rows[i][a] * dense[i * p + j];
                        }
                    }
                    linalg::cholesky_solve_small(&v, d, &mut t);
                    for i in 0..n {
                        let s: f64 = (0..d).map(|a| rows[i][a] * t[a]).sum();
                        target[i * p + j] -= s;
                    }
                }
            }
        }
        Ok(out)
    }

    fn check_observability(&mut self) -> Result<()> {
        observability::check(self)
    }
}

/// Residuals, weights and Jacobians of `evaluation` at its own values and poses.
#[allow(clippy::too_many_arguments)]
fn evaluate(
    robot: &Robot,
    options: &CalibrationOptions,
    n: usize,
    dof: usize,
    readings: &[f64],
    reference: Option<&Pose>,
    evaluation: &mut Evaluation,
    _jacobian: bool,
) -> Result<()> {
    let motion = robot.motion();
    let model = options.model;
    if let Some(pose) = reference {
        for i in 0..n {
            let jac = cable_jacobian(robot, model, i, &evaluation.values.cable(i), pose)?;
            evaluation.reference_lengths[i] = jac.length;
            let d = &mut evaluation.reference_d[i * SLOTS..(i + 1) * SLOTS];
            d[..3].copy_from_slice(jac.d_frame.as_slice());
            d[3..6].copy_from_slice(jac.d_platform.as_slice());
            d[OFFSET] = 0.0;
            d[GAIN] = 0.0;
            d[RADIUS] = jac.d_radius;
        }
    }
    let mut cost = 0.0;
    let mut objective = 0.0;
    let samples = readings.len() / n;
    for k in 0..samples {
        let pose = Pose::from_full(&expand_coordinates(motion, &evaluation.poses[k * dof..(k + 1) * dof]));
        for i in 0..n {
            let index = k * n + i;
            let jac = cable_jacobian(robot, model, i, &evaluation.values.cable(i), &pose)?;
            let reading = readings[index];
            let gain = evaluation.values.gains[i];
            let r = match reference {
                Some(_) => gain * reading - jac.length + evaluation.reference_lengths[i],
                None => gain * reading - jac.length - evaluation.values.offsets[i],
            };
            let (rho, weight) = options.loss.eval(r, options.loss_scale);
            evaluation.residuals[index] = r;
            evaluation.weights[index] = weight;
            cost += r * r;
            objective += rho;
            let d = &mut evaluation.d_theta[index * SLOTS..(index + 1) * SLOTS];
            for a in 0..3 {
                d[a] = -jac.d_frame[a];
                d[3 + a] = -jac.d_platform[a];
            }
            d[OFFSET] = -1.0;
            d[GAIN] = reading;
            d[RADIUS] = -jac.d_radius;
            if reference.is_some() {
                let reference_d = &evaluation.reference_d[i * SLOTS..(i + 1) * SLOTS];
                for a in 0..SLOTS {
                    d[a] += reference_d[a];
                }
                d[OFFSET] = 0.0;
            }
            let dq = &mut evaluation.d_pose[index * 6..index * 6 + 6];
            for j in 0..dof {
                dq[j] = -jac.d_pose[j];
            }
        }
    }
    if !(cost.is_finite() && objective.is_finite()) {
        return Err(CdprError::invalid("lengths", "the residuals are not finite"));
    }
    evaluation.cost = cost;
    evaluation.objective = objective;
    Ok(())
}

/// Median share of the frame's size by which the start may miss the readings before a warning.
const START_WARNING: f64 = 0.01;

/// FK of the robot with `values` for every unknown pose (written to `poses`); returns the sum
/// over samples of the squared FK residuals and the median residual norm.
#[allow(clippy::too_many_arguments)]
fn fk_starts(
    robot: &Robot,
    values: &Values,
    lengths: &[f64],
    reference: Option<&[f64]>,
    design: Option<&[f64]>,
    pose_free: &[[bool; 6]],
    pose_dim: &[usize],
    model: CableModel,
    fk_options: &FkOptions,
    poses: &mut [f64],
) -> Result<(f64, f64)> {
    let n = robot.n_cables();
    let dof = robot.dof();
    let samples = lengths.len() / n;
    let start_robot = build_robot(robot, values)?;
    let mut data = start_robot.data();
    let reference_lengths = match reference {
        Some(q) => {
            start_robot.inverse_kinematics_mut(q, model, &mut data)?;
            Some(data.lengths().to_vec())
        }
        None => None,
    };
    let mut target = vec![0.0; n];
    let mut q = vec![0.0; dof];
    let mut total = 0.0;
    let mut residuals = Vec::with_capacity(samples);
    for k in 0..samples {
        if pose_dim[k] == 0 {
            continue;
        }
        if let Some(start) = design {
            poses[k * dof..(k + 1) * dof].copy_from_slice(&start[k * dof..(k + 1) * dof]);
            continue;
        }
        for i in 0..n {
            let reading = values.gains[i] * lengths[k * n + i];
            target[i] = match &reference_lengths {
                Some(l_ref) => reading + l_ref[i],
                None => reading - values.offsets[i],
            };
        }
        let report = start_robot
            .forward_kinematics_mut(&target, model, None, fk_options, &mut data, &mut q)
            .map_err(|e| {
                CdprError::invalid(
                    "lengths",
                    format!(
                        "sample {k}: no starting pose from the nominal robot ({e}); give its pose, \
                         offsets in guess, or a reference"
                    ),
                )
            })?;
        total += report.residual * report.residual;
        residuals.push(report.residual);
        for j in 0..dof {
            if pose_free[k][j] {
                poses[k * dof + j] = q[j];
            }
        }
    }
    let median = if residuals.is_empty() {
        0.0
    } else {
        let middle = residuals.len() / 2;
        *residuals.select_nth_unstable_by(middle, f64::total_cmp).1
    };
    Ok((total, median))
}

/// Parses `frame_anchors[3].y`, `platform_anchors[0].z`, `offsets[2]`, `gains[1]`,
/// `pulley_radii[4]` into (cable, slot).
pub fn parse_parameter(name: &str, n: usize, position_dim: usize) -> Result<(usize, usize)> {
    let bad = || {
        CdprError::invalid(
            "fixed",
            format!(
                "'{name}' is not a parameter name: expected e.g. 'frame_anchors[0].x', \
                 'platform_anchors[1].y', 'offsets[2]', 'gains[0]' or 'pulley_radii[3]'"
            ),
        )
    };
    let open = name.find('[').ok_or_else(bad)?;
    let close = name.find(']').ok_or_else(bad)?;
    if close < open {
        return Err(bad());
    }
    let group = &name[..open];
    let cable: usize = name[open + 1..close].trim().parse().map_err(|_| bad())?;
    let rest = &name[close + 1..];
    if cable >= n {
        return Err(CdprError::invalid(
            "fixed",
            format!("'{name}': the robot has cables 0 to {}", n - 1),
        ));
    }
    let axis = |rest: &str| -> Result<usize> {
        let axis = match rest {
            ".x" => 0,
            ".y" => 1,
            ".z" => 2,
            _ => return Err(bad()),
        };
        if axis >= position_dim {
            return Err(CdprError::invalid(
                "fixed",
                format!("'{name}': a planar robot's anchors have x and y only"),
            ));
        }
        Ok(axis)
    };
    let slot = match group {
        "frame_anchors" => axis(rest)?,
        "platform_anchors" => 3 + axis(rest)?,
        "offsets" if rest.is_empty() => OFFSET,
        "gains" if rest.is_empty() => GAIN,
        "pulley_radii" if rest.is_empty() => RADIUS,
        _ => return Err(bad()),
    };
    Ok((cable, slot))
}

/// The robot's description with the anchors and frame pulley radii of `values`.
fn build_robot(robot: &Robot, values: &Values) -> Result<Robot> {
    let mut spec = robot.spec().clone();
    spec.frame_anchors.clone_from(&values.frame);
    spec.platform_anchors.clone_from(&values.platform);
    match &mut spec.frame_pulleys {
        Some(FramePulleys::Fixed { radius, .. }) | Some(FramePulleys::Swivel { radius, .. }) => {
            radius.clone_from(&values.radii);
        }
        None => {}
    }
    Robot::new(spec)
}

#[cfg(test)]
mod tests;
