//! Building a calibration problem: validation, the free parameters, the start values and
//! the starting poses.

use nalgebra::{DMatrix, Vector3};

use super::geometry::nominal_parameters;
use super::geometry::uses_pulleys;
use super::parameters::{build_robot, parse_parameter, parse_parameter_of, scaled_robot, Slot, Values};
use super::{CalibrationOptions, Calibrator, Evaluation, GAIN, NONE, OFFSET, RADIUS, SLOTS};
use crate::error::{CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::pose::Pose;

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
        probe_memory(samples, n, dof)?;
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
        let group_free = |slot: Slot| match slot {
            Slot::Frame(axis) => free_groups.frame_anchors && axis < pd,
            Slot::Platform(axis) => free_groups.platform_anchors && axis < pd,
            Slot::Offset => free_groups.offsets,
            Slot::Gain => free_groups.gains,
            Slot::Radius => free_groups.pulley_radii,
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
            fixed[cable][slot.index()] = true;
        }
        let mut free = Vec::new();
        let mut slot_index = vec![[NONE; SLOTS]; n];
        for group in [0..3, 3..6, OFFSET..OFFSET + 1, GAIN..GAIN + 1, RADIUS..RADIUS + 1] {
            for (cable, cable_fixed) in fixed.iter().enumerate() {
                for slot in group.clone().map(Slot::from_index) {
                    if group_free(slot) && !cable_fixed[slot.index()] {
                        slot_index[cable][slot.index()] = free.len();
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
            let (cable, slot) = parse_parameter_of("guess", name, n, pd)?;
            if slot_index[cable][slot.index()] == NONE {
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
            .any(|(name, _)| matches!(parse_parameter(name, n, pd), Ok((_, Slot::Offset))));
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
    // A start whose FK residual stays far above the rounding level of the robot's size (FK's
    // tolerances are in metres: a robot in nanometres) is redone in units of its size, and
    // kept when that halves the residual.
    let size = robot_size(&start_robot);
    let unit_robot = scaled_robot(robot, values, size)?;
    let mut unit_data = unit_robot.data();
    let coordinates = robot.motion().coordinates();
    let mut unit_target = vec![0.0; n];
    let mut unit_q = vec![0.0; dof];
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
        let no_start = |e: CdprError| {
            CdprError::invalid(
                "lengths",
                format!(
                    "sample {k}: no starting pose from the nominal robot ({e}); give its pose, \
                     offsets in guess, or a reference"
                ),
            )
        };
        let mut residual = start_robot
            .forward_kinematics_mut(&target, model, None, fk_options, &mut data, &mut q)
            .map_err(no_start)?
            .residual;
        if residual > UNIT_START * size {
            target
                .iter()
                .zip(unit_target.iter_mut())
                .for_each(|(t, u)| *u = t / size);
            let unit = unit_robot
                .forward_kinematics_mut(&unit_target, model, None, fk_options, &mut unit_data, &mut unit_q)
                .map_err(no_start)?;
            // Only a clear improvement replaces the start (both reach the same least-squares
            // pose where FK's tolerances are not the limit).
            if unit.residual * size < 0.5 * residual {
                residual = unit.residual * size;
                for j in 0..dof {
                    q[j] = if coordinates[j] < 3 {
                        unit_q[j] * size
                    } else {
                        unit_q[j]
                    };
                }
            }
        }
        total += residual * residual;
        residuals.push(residual);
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

/// FK residual, relative to the robot's size, above which a pose start is redone in units of
/// the robot's size (far above the rounding level, far below a real misfit).
const UNIT_START: f64 = 1e-9;

/// Fails with `OutOfMemory` unless the address space for the calibrator's per-sample buffers
/// (two evaluations and a copy of each, the pose blocks, the readings) can be reserved now, so
/// that a problem too large for the memory is refused before any work instead of aborting.
fn probe_memory(samples: usize, n: usize, dof: usize) -> Result<()> {
    let per_sample = 8 * (3 * (dof + n * (8 + SLOTS)) + 56 + n);
    let bytes = samples.saturating_mul(per_sample);
    let mut probe: Vec<u8> = Vec::new();
    probe.try_reserve_exact(bytes).map_err(|_| CdprError::OutOfMemory {
        what: "calibrate",
        bytes,
    })
}

/// The robot's size (m): the largest distance between two frame anchors, or 1 for a robot
/// whose anchors coincide.
pub(super) fn robot_size(robot: &Robot) -> f64 {
    let anchors = robot.frame_anchors();
    let size = anchors
        .iter()
        .flat_map(|a| anchors.iter().map(move |b| (a - b).norm()))
        .fold(0.0f64, f64::max);
    if size > 0.0 && size.is_finite() {
        size
    } else {
        1.0
    }
}
