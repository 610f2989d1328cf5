//! Observability before solving: the null space of the Jacobian (through the reduced system,
//! after the poses are eliminated) at the start, named in words a user can act on.
//!
//! Every direction of θ that the free pose coordinates can compensate exactly leaves every
//! residual unchanged. Such directions come in families (a rigid motion of the whole robot,
//! a rigid change of the platform frame, an anchor sliding along a cable that never turns,
//! a scale against the gains); each family's admissible span (its generators with every
//! fixed coordinate held) is tested against the reduced information matrix, and the null
//! directions that no family explains are named by their largest parameters.

use nalgebra::{DMatrix, DVector, SymmetricEigen};

use super::{parameter_name, Calibrator, GAIN, NONE, OFFSET, RADIUS, SLOTS};
use crate::error::{CdprError, Result};

/// Eigenvalue ratio (reduced information, scaled to a unit diagonal) below which a direction
/// is unobservable: a singular value ratio of 1e-6.
pub(crate) const NULL_RATIO: f64 = 1e-12;
/// Largest eigenvalue ratio that counts as rounding (a singular value ratio of 1e-4).
const NULL_CAP: f64 = 1e-8;
/// Safety factor on the rounding level of the Schur complement (see `check`).
const ROUNDING: f64 = 100.0;
/// Smallest share of a parameter's information that the column scaling keeps after the
/// poses took theirs.
const ABSORBED: f64 = 1e-12;
/// Smallest share of a null direction (its norm in the scaled free coordinates) that a
/// generator must move itself to give the direction its name.
const NAME_SHARE: f64 = 1e-3;
/// Condition number (ratio of the scaled singular values) above which the data count as
/// near-degenerate.
pub(crate) const WARN_CONDITION: f64 = 1e5;

struct Family {
    /// Generators in the full slot space (n·SLOTS each), in the order they are named.
    generators: Vec<DVector<f64>>,
    /// What each generator is, for the message.
    names: Vec<String>,
    /// What the user can do, with `{}` for a coordinate that the direction moves.
    action: Vec<String>,
}

pub(super) fn check(calibrator: &mut Calibrator) -> Result<()> {
    let p = calibrator.free.len();
    let samples = calibrator.samples;
    if samples < p + 4 {
        calibrator.warnings.push(format!(
            "only {samples} samples for {p} free parameters: fewer than parameters + 4, so the \
             estimates are weakly determined; measure more poses"
        ));
    }
    let information = match calibrator.reduced_information() {
        Ok(s) => s,
        Err(k) => {
            return Err(CdprError::invalid(
                "calibrate",
                format!(
                    "sample {k}: its cables do not determine its pose (a singular pose): give that \
                     pose or drop the sample"
                ),
            ))
        }
    };
    if p == 0 {
        return Ok(());
    }
    let names: Vec<String> = calibrator.free.iter().map(|&(c, s)| parameter_name(c, s)).collect();
    // Column scaling by the reduced information's own diagonal (what is left of each
    // parameter's information once the poses have taken theirs), so that the test does not
    // depend on units or on how much the poses absorb. A parameter whose information the
    // poses absorb entirely keeps a floor, so its direction shows up as a null eigenvalue.
    let mut scale = DVector::zeros(p);
    let mut absorbed = 1.0f64;
    for j in 0..p {
        let d = calibrator.theta_diag[j];
        if !(d > 0.0) {
            return Err(CdprError::invalid(
                "calibrate",
                format!(
                    "{} changes no reading, so it is unobservable: fix it (fixed=[\"{}\"]) or add samples \
                     that move it",
                    names[j], names[j]
                ),
            ));
        }
        let reduced = information[(j, j)].max(ABSORBED * d);
        absorbed = absorbed.max(d / reduced);
        scale[j] = reduced.sqrt();
    }
    let scaled = DMatrix::from_fn(p, p, |i, j| information[(i, j)] / (scale[i] * scale[j]));
    let eigen = SymmetricEigen::new(scaled.clone());
    let largest = eigen.eigenvalues.max();
    let smallest = eigen.eigenvalues.min();
    // The Schur complement JθᵀJθ − W V⁻¹ Wᵀ is exact to about ε·JθᵀJθ per entry: relative to
    // the scaled matrix, ε times the largest ratio of a parameter's information before and
    // after the poses took theirs. Below that, an eigenvalue is rounding.
    // Capped, so that one parameter that the poses absorb entirely does not hide the others.
    let threshold = largest
        * NULL_RATIO
            .max(ROUNDING * f64::EPSILON * p as f64 * absorbed)
            .min(NULL_CAP);
    let null_indices: Vec<usize> = (0..p).filter(|&j| eigen.eigenvalues[j] < threshold).collect();
    if null_indices.is_empty() {
        let condition = (largest / smallest.max(f64::MIN_POSITIVE)).sqrt();
        if condition > WARN_CONDITION {
            let weakest = eigen.eigenvalues.imin();
            let direction = eigen.eigenvectors.column(weakest).into_owned();
            calibrator.warnings.push(format!(
                "the data are near-degenerate (condition number {condition:.1e} of the scaled Jacobian): \
                 the weakest direction is mostly {}; expect large standard deviations there",
                top_names(&direction, &names, 3)
            ));
        }
        return Ok(());
    }
    let null_dim = null_indices.len();
    // One span of every generator, so that combinations across families (a scale with a
    // rotation that keeps the fixed coordinates) are found; named with the most specific
    // generators first (a gain, the scale, a sliding anchor, the platform frame, the frame).
    let mut all = Family {
        generators: Vec::new(),
        names: Vec::new(),
        action: Vec::new(),
    };
    for family in families(calibrator).into_iter().rev() {
        all.generators.extend(family.generators);
        all.names.extend(family.names);
        all.action.extend(family.action);
    }
    let mut messages = Vec::new();
    let mut named: Vec<DVector<f64>> = Vec::new();
    for (message, direction) in name_family(calibrator, &all, &scaled, &scale, threshold, &names) {
        if named.len() < null_dim && add_independent(&mut named, &direction) {
            messages.push(message);
        }
    }
    if named.len() < null_dim {
        for &j in &null_indices {
            let v = eigen.eigenvectors.column(j).into_owned();
            let mut rest = v.clone();
            for u in &named {
                rest -= u * u.dot(&v);
            }
            if rest.norm() > 0.5 && add_independent(&mut named, &rest) {
                messages.push(format!(
                    "a combination of {} is unobservable: fix one of them, or add samples that move it",
                    top_names(&rest, &names, 3)
                ));
            }
        }
    }
    if let Some(few) = too_few_distinct(calibrator) {
        messages.insert(0, few);
    }
    Err(CdprError::invalid("calibrate", messages.join(";\n  ")))
}

/// The message when the distinct samples carry fewer equations than there are free
/// parameters (each distinct sample gives n readings less its unknown pose coordinates):
/// then too few samples, not the geometry, leave directions unobservable.
fn too_few_distinct(calibrator: &Calibrator) -> Option<String> {
    let n = calibrator.n;
    let dof = calibrator.dof;
    let p = calibrator.free.len();
    let mut distinct: Vec<usize> = Vec::new();
    let mut equations = 0usize;
    for k in 0..calibrator.samples {
        let row = &calibrator.readings[k * n..(k + 1) * n];
        let pose = &calibrator.current.poses[k * dof..(k + 1) * dof];
        let repeat = distinct.iter().any(|&j| {
            calibrator.readings[j * n..(j + 1) * n] == *row
                && (calibrator.pose_dim[k] > 0 || calibrator.current.poses[j * dof..(j + 1) * dof] == *pose)
        });
        if !repeat {
            distinct.push(k);
            equations += n.saturating_sub(calibrator.pose_dim[k]);
        }
    }
    (equations < p).then(|| {
        let per = n
            .saturating_sub(calibrator.pose_dim.iter().copied().max().unwrap_or(0))
            .max(1);
        format!(
            "too few distinct samples: {} distinct of {} samples give {equations} equations beyond their \
             unknown pose coordinates, fewer than the {p} free parameters; measure at least {} more \
             distinct poses",
            distinct.len(),
            calibrator.samples,
            (p - equations).div_ceil(per)
        )
    })
}

/// Adds `v` (unit-normalised, Gram–Schmidt) when it is independent of `basis`.
fn add_independent(basis: &mut Vec<DVector<f64>>, v: &DVector<f64>) -> bool {
    let mut rest = v.clone();
    for u in basis.iter() {
        rest -= u * u.dot(v);
    }
    let norm = rest.norm();
    if norm > 1e-3 * v.norm() {
        basis.push(rest / norm);
        true
    } else {
        false
    }
}

/// "a, b and c": the parameters with the largest components of `v`.
fn top_names(v: &DVector<f64>, names: &[String], count: usize) -> String {
    let mut order: Vec<usize> = (0..v.len()).collect();
    order.sort_by(|&a, &b| v[b].abs().total_cmp(&v[a].abs()));
    let max = v[order[0]].abs();
    let picked: Vec<&str> = order
        .iter()
        .take(count)
        .filter(|&&j| v[j].abs() > 0.1 * max)
        .map(|&j| names[j].as_str())
        .collect();
    match picked.len() {
        1 => picked[0].to_string(),
        _ => format!(
            "{} and {}",
            picked[..picked.len() - 1].join(", "),
            picked[picked.len() - 1]
        ),
    }
}

/// The null directions inside one family's admissible span, each with its message; the
/// direction is returned in the scaled free coordinates.
fn name_family(
    calibrator: &Calibrator,
    family: &Family,
    scaled: &DMatrix<f64>,
    scale: &DVector<f64>,
    threshold: f64,
    names: &[String],
) -> Vec<(String, DVector<f64>)> {
    let p = calibrator.free.len();
    let g = family.generators.len();
    if g == 0 {
        return Vec::new();
    }
    let n = calibrator.n;
    let total = n * SLOTS;
    // Generators split into the free coordinates (scaled) and the held ones.
    let mut free_part = DMatrix::zeros(p, g);
    let mut held_rows = Vec::new();
    for cable in 0..n {
        for slot in 0..SLOTS {
            let index = cable * SLOTS + slot;
            let global = calibrator.slot_index[cable][slot];
            if global == NONE {
                let row: Vec<f64> = family.generators.iter().map(|v| v[index]).collect();
                if row.iter().any(|x| *x != 0.0) {
                    held_rows.push(row);
                }
            } else {
                for (c, v) in family.generators.iter().enumerate() {
                    free_part[(global, c)] = v[index] * scale[global];
                }
            }
        }
    }
    let _ = total;
    // Admissible coefficients: held coordinates unchanged.
    let admissible = if held_rows.is_empty() {
        DMatrix::identity(g, g)
    } else {
        let held = DMatrix::from_fn(held_rows.len(), g, |i, j| held_rows[i][j]);
        null_space(&held)
    };
    if admissible.ncols() == 0 {
        return Vec::new();
    }
    let directions = &free_part * &admissible;
    let svd = directions.clone().svd(true, true);
    let (Some(u), Some(v_t)) = (svd.u, svd.v_t) else {
        return Vec::new();
    };
    let smax = svd.singular_values.max();
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&j| svd.singular_values[j] > 1e-8 * smax)
        .collect();
    if keep.is_empty() {
        return Vec::new();
    }
    let basis = DMatrix::from_fn(p, keep.len(), |i, j| u[(i, keep[j])]);
    // Coefficients (generator space) that produce each basis direction.
    let coefficients = DMatrix::from_fn(g, keep.len(), |i, j| {
        let column = keep[j];
        let mut value = 0.0;
        for a in 0..admissible.ncols() {
            value += admissible[(i, a)] * v_t[(column, a)] / svd.singular_values[column];
        }
        value
    });
    let restricted = basis.transpose() * scaled * &basis;
    let eigen = SymmetricEigen::new(restricted);
    let mut null_coefficients: Vec<DVector<f64>> = Vec::new();
    let mut null_directions: Vec<DVector<f64>> = Vec::new();
    for j in 0..eigen.eigenvalues.len() {
        if eigen.eigenvalues[j] < threshold {
            let w = eigen.eigenvectors.column(j).into_owned();
            null_coefficients.push(&coefficients * &w);
            null_directions.push(&basis * &w);
        }
    }
    // Name them: Gaussian elimination with the generators in priority order as pivots. A
    // generator names a direction only when its own share of what moves (its free part) is
    // visible: one whose free part is tiny can still enter with a small coefficient to correct
    // the held coordinates of a nearly admissible direction (a gauge that barely pins a
    // rotation), and must not give it its name.
    let share_of = |c: &DVector<f64>, d: &DVector<f64>, j: usize| {
        c[j].abs() * free_part.column(j).norm() / d.norm().max(f64::MIN_POSITIVE)
    };
    let mut out = Vec::new();
    let mut rows: Vec<(DVector<f64>, DVector<f64>)> = null_coefficients.into_iter().zip(null_directions).collect();
    for pivot in 0..g {
        if rows.is_empty() {
            break;
        }
        let (best, value) = rows
            .iter()
            .enumerate()
            .map(|(r, (c, d))| (r, share_of(c, d, pivot)))
            .fold((0, 0.0), |acc, x| if x.1 > acc.1 { x } else { acc });
        if value < NAME_SHARE {
            continue;
        }
        let (coefficient, direction) = rows.remove(best);
        for (c, d) in rows.iter_mut() {
            let factor = c[pivot] / coefficient[pivot];
            *c -= &coefficient * factor;
            *d -= &direction * factor;
        }
        // The free coordinate that this direction moves most (unscaled), among those that the
        // naming generator itself moves: a translation along x names an x coordinate.
        let own = free_part.column(pivot).amax();
        let mut moved = 0;
        let mut moved_size = -1.0;
        for j in 0..p {
            let size = (direction[j] / scale[j]).abs();
            if free_part[(j, pivot)].abs() > 0.1 * own && size > moved_size {
                moved_size = size;
                moved = j;
            }
        }
        let action = family.action[pivot].replace("{}", &names[moved]);
        out.push((
            format!("{} is unobservable: {}", family.names[pivot], action),
            direction,
        ));
    }
    out
}

/// Orthonormal basis of the null space of `m` (columns).
fn null_space(m: &DMatrix<f64>) -> DMatrix<f64> {
    let g = m.ncols();
    let gram = m.transpose() * m;
    let eigen = SymmetricEigen::new(gram);
    let largest = eigen.eigenvalues.max().max(f64::MIN_POSITIVE);
    let keep: Vec<usize> = (0..g).filter(|&j| eigen.eigenvalues[j] < 1e-12 * largest).collect();
    DMatrix::from_fn(g, keep.len(), |i, j| eigen.eigenvectors[(i, keep[j])])
}

fn families(calibrator: &Calibrator) -> Vec<Family> {
    let n = calibrator.n;
    let total = n * SLOTS;
    let motion = calibrator.robot.motion();
    let planar = motion.is_planar();
    let pd = motion.position_dim();
    let values = &calibrator.current.values;
    const AXES: [&str; 3] = ["x", "y", "z"];
    let rotation_axes: Vec<usize> = if planar { vec![2] } else { vec![2, 0, 1] };
    let centre = match &calibrator.reference {
        Some(pose) => pose.position,
        None => values.frame.iter().sum::<nalgebra::Vector3<f64>>() / n as f64,
    };
    let translational_motion = !motion.coordinates().iter().any(|&c| c >= 3);
    let mut families = Vec::new();

    // A rigid motion of the frame with every pose.
    let mut frame = Family {
        generators: Vec::new(),
        names: Vec::new(),
        action: Vec::new(),
    };
    let known = "fix a coordinate it moves, e.g. {}, or give a known pose";
    for &axis in &rotation_axes {
        let mut v = DVector::zeros(total);
        let mut omega = nalgebra::Vector3::zeros();
        omega[axis] = 1.0;
        for i in 0..n {
            // A platform that never turns sees each frame anchor only through a_i − b_i: the
            // whole robot then turns about the platform anchors' offsets too.
            let arm = if translational_motion {
                values.frame[i] - values.platform[i] - centre
            } else {
                values.frame[i] - centre
            };
            let d = omega.cross(&arm);
            for a in 0..pd {
                v[i * SLOTS + a] = d[a];
            }
        }
        frame.generators.push(v);
        frame
            .names
            .push(format!("rotation about {} of the whole robot", AXES[axis]));
        frame.action.push(known.to_string());
    }
    for axis in 0..pd {
        let mut v = DVector::zeros(total);
        for i in 0..n {
            v[i * SLOTS + axis] = 1.0;
        }
        frame.generators.push(v);
        frame
            .names
            .push(format!("translation along {} of the whole robot", AXES[axis]));
        frame.action.push(known.to_string());
    }
    families.push(frame);

    // A rigid change of the platform frame (its rotations as far as the motion turns).
    let mut platform = Family {
        generators: Vec::new(),
        names: Vec::new(),
        action: Vec::new(),
    };
    let known_platform = "fix a coordinate it moves, e.g. {}, or give known poses";
    let platform_rotations: Vec<usize> = motion
        .coordinates()
        .iter()
        .filter(|&&c| c >= 3)
        .map(|&c| c - 3)
        .collect();
    let mut ordered = platform_rotations.clone();
    ordered.sort_by_key(|&a| if a == 2 { 0 } else { a + 1 });
    for &axis in &ordered {
        let mut v = DVector::zeros(total);
        let mut omega = nalgebra::Vector3::zeros();
        omega[axis] = 1.0;
        for i in 0..n {
            let d = omega.cross(&values.platform[i]);
            for a in 0..pd {
                v[i * SLOTS + 3 + a] = d[a];
            }
        }
        platform.generators.push(v);
        platform
            .names
            .push(format!("a rotation about {} of the platform frame", AXES[axis]));
        platform.action.push(known_platform.to_string());
    }
    for axis in 0..pd {
        let mut v = DVector::zeros(total);
        for i in 0..n {
            v[i * SLOTS + 3 + axis] = 1.0;
        }
        platform.generators.push(v);
        platform
            .names
            .push(format!("a shift along {} of the platform frame", AXES[axis]));
        platform.action.push(known_platform.to_string());
    }
    families.push(platform);

    // Each anchor sliding along its cable against its offset.
    let mut sliding = Family {
        generators: Vec::new(),
        names: Vec::new(),
        action: Vec::new(),
    };
    let reference = calibrator.reference.is_some();
    let translational = platform_rotations.is_empty();
    for i in 0..n {
        // Mean direction of cable i (from the platform to the frame) over the samples.
        let mut u = nalgebra::Vector3::zeros();
        for k in 0..calibrator.samples {
            let index = (k * n + i) * SLOTS;
            for a in 0..3 {
                u[a] -= calibrator.current.d_theta[index + a];
            }
        }
        if reference {
            for a in 0..3 {
                u[a] += calibrator.current.reference_d[i * SLOTS + a] * calibrator.samples as f64;
            }
        }
        let norm = u.norm();
        if !(norm > 0.0) {
            continue;
        }
        u /= norm;
        let offset = if reference { "" } else { " against its offset" };
        let mut v = DVector::zeros(total);
        for a in 0..pd {
            v[i * SLOTS + a] = u[a];
        }
        if !reference {
            v[i * SLOTS + OFFSET] = -1.0;
        }
        sliding.generators.push(v);
        sliding.names.push(format!(
            "frame anchor {i} sliding along cable {i}{offset} (cable {i} never changes direction)"
        ));
        sliding.action.push(format!(
            "fix one of its coordinates, e.g. {{}}, or add samples in which cable {i} changes direction"
        ));
        if translational {
            let mut v = DVector::zeros(total);
            for a in 0..pd {
                v[i * SLOTS + 3 + a] = -u[a];
            }
            if !reference {
                v[i * SLOTS + OFFSET] = -1.0;
            }
            sliding.generators.push(v);
            sliding.names.push(format!(
                "platform anchor {i} sliding along cable {i}{offset} (cable {i} never changes direction)"
            ));
            sliding.action.push(format!(
                "fix one of its coordinates, e.g. {{}}, or add samples in which cable {i} changes direction"
            ));
        }
    }
    families.push(sliding);

    // A platform that never turns sees frame anchor i and platform anchor i only through
    // their difference: both moved together change no length.
    if translational && calibrator.options.free.frame_anchors && calibrator.options.free.platform_anchors {
        let mut together = Family {
            generators: Vec::new(),
            names: Vec::new(),
            action: Vec::new(),
        };
        for i in 0..n {
            for axis in 0..pd {
                let mut v = DVector::zeros(total);
                v[i * SLOTS + axis] = 1.0;
                v[i * SLOTS + 3 + axis] = 1.0;
                together.generators.push(v);
                together.names.push(format!(
                    "frame anchor {i} and platform anchor {i} moved together along {} (a platform that \
                     never turns sees only their difference)",
                    AXES[axis]
                ));
                together.action.push(format!(
                    "fix platform_anchors[{i}].{} or leave 'platform_anchors' out of free",
                    AXES[axis]
                ));
            }
        }
        families.push(together);
    }

    // A common scale against the gains.
    if calibrator.options.free.gains {
        let mut v = DVector::zeros(total);
        for i in 0..n {
            let a = values.frame[i] - centre;
            for axis in 0..pd {
                v[i * SLOTS + axis] = a[axis];
                v[i * SLOTS + 3 + axis] = values.platform[i][axis];
            }
            v[i * SLOTS + OFFSET] = if reference { 0.0 } else { values.offsets[i] };
            v[i * SLOTS + GAIN] = values.gains[i];
            v[i * SLOTS + RADIUS] = values.radii[i];
        }
        families.push(Family {
            generators: vec![v],
            names: vec!["a common scale of the whole robot against the gains".to_string()],
            action: vec!["fix one gain, e.g. gains[0], or give a known pose".to_string()],
        });
        // One cable's gain against its offset when its reading hardly changes.
        let mut gain = Family {
            generators: Vec::new(),
            names: Vec::new(),
            action: Vec::new(),
        };
        let samples = calibrator.samples as f64;
        for i in 0..n {
            let mean: f64 = (0..calibrator.samples)
                .map(|k| calibrator.readings[k * n + i])
                .sum::<f64>()
                / samples;
            let mut v = DVector::zeros(total);
            v[i * SLOTS + GAIN] = 1.0;
            v[i * SLOTS + OFFSET] = if reference { 0.0 } else { mean };
            gain.generators.push(v);
            gain.names
                .push(format!("gains[{i}] (cable {i}'s reading never changes)"));
            gain.action.push(format!(
                "fix gains[{i}] or add samples in which cable {i}'s length changes"
            ));
        }
        families.push(gain);
    }
    families
}
