//! The continuous check along a path: the first contact, by conservative advancement.
//!
//! The path is linear in pose coordinates between samples: q(t) = q_k + t·(q_{k+1} − q_k),
//! t ∈ [0, 1]. Per unit t the position moves |Δp| and, since every factor of
//! R = Rz·Ry·Rx turns about a unit axis, |d(R·x)/dt| ≤ ω·|x| with ω = Σ|Δφ| (the same for Rᵀ).
//! At each evaluated pose the exact per-pose check decides (contact where the clearance is at
//! most [`CONTACT_TOLERANCE`], which includes a span inside the body over more than
//! [`super::INSIDE_LENGTH`]); the bounds below only choose the next step, so that no
//! contact can start before it.
//!
//! **Span ends (world).** Point model: the frame end is fixed, the platform end e_i = p + R·b_i
//! moves at most s_i = |Δp| + |b_i|·ω. Pulley model ([`exit_rates`]): the exit points move at
//! most v_f (frame) and s_i + v_p (platform). Every distance term of the clearance (cable–cable,
//! cable–obstacle, body–obstacle) is 1-Lipschitz in its end points, so with V the largest end
//! speed a clearance c cannot vanish before dt = c/(2V).
//!
//! **Cable–platform (platform frame, [`body_step`]).** The body is ∩_k {x : n_k·x ≤ h_k}, fixed;
//! the span runs from b' = Rᵀ(platform exit − p) to a' = Rᵀ(frame exit − p), which move at most
//! β and α per unit t. f_k(x) = n_k·x − h_k. Three certificates, each a time before which the
//! span cannot run inside the body over more than INSIDE_LENGTH:
//! - F = max_k min(f_k(a'), f_k(b')) > 0: a face plane separates span and body. F is
//!   1-Lipschitz in each end, so F > 0 holds for dt < F / max(α, β).
//! - b' fixed (β = 0, no platform pulley): G = max_k (n_k·u − 2·max(0, −f_k(b'))/INSIDE_LENGTH),
//!   u = (a' − b')/ℓ, ℓ = |a' − b'|. If G > 0 for face k, then f_k(b' + s·ℓ·u) ≥ f_k(b') + s·ℓ·n_k·u
//!   is negative only for s·ℓ < max(0, −f_k(b'))/(n_k·u) ≤ INSIDE_LENGTH/2: the span is inside
//!   the half-space, hence the body, over at most INSIDE_LENGTH/2 (exactly 0 for b' on or
//!   outside plane k). Only u moves: |du| ≤ |da'|/ℓ ≤ α/(ℓ − α·t), so G loses at most
//!   ln(ℓ/(ℓ − α·t)) by time t and stays > 0 for t < (ℓ/α)(1 − e^(−G)), which is at least
//!   G·ℓ/(α·(1 + G)).
//! - Else the Euclidean span–body distance d (parry, less a 1e-9 relative allowance for its
//!   tolerance), 1-Lipschitz in the ends: dt < d / max(α, β).
//!
//! α ≤ |Δp| + ω·|a_exit − p| + v_f and β ≤ v_p + ω·|t_p − e| with |t_p − e| ≤ 2 r_p, where
//! |a_exit − p| is bounded over the step by its value now plus (v_f + |Δp|)·(the step).
//!
//! **Motion tolerance.** Where a span enters the body, it does so through the boundary of the
//! tangent cone (it lies along a face): G → 0 there and the certified steps shrink
//! geometrically towards the entry. So a step is never shorter than the time in which no span
//! end moves more than [`CONTACT_TOLERANCE`] (1e-9 m); the evaluation after it decides with the
//! exact criterion. The check thus finds every penetration except one that begins and ends
//! while the span's ends move less than 1e-9 m (a graze; the distance terms are conservative
//! by the same 1e-9 m: contact is declared at clearance ≤ 1e-9 m). A span that runs along a
//! face for long is stepped 1e-9 m at a time and ends in the [`MAX_STEPS_PER_INTERVAL`] error.

use parry3d_f64::math::Pose as ParryPose;
use parry3d_f64::query;
use parry3d_f64::shape::Segment;

use super::{Body, Detail, Interference, InterferenceData, INSIDE_LENGTH};
use crate::data::Data;
use crate::error::{CdprError, Result};
use crate::kinematics::pulley::PARALLEL_AXES_TOLERANCE;
use crate::kinematics::CableModel;
use crate::model::{FramePulleys, Motion, PlatformPulleys, Robot};
use crate::pose::Pose;
use crate::shapes::glam;
use nalgebra::Vector3;

/// First contact along a path, by conservative advancement.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathContact {
    /// The path parameter of the first contact: sample index plus the fraction of the step
    /// (s ∈ [0, N − 1]); None when the whole path is free.
    pub parameter: Option<f64>,
    /// Clearance evaluations spent.
    pub evaluations: usize,
}

/// Contact is declared where the clearance falls to this (m).
pub const CONTACT_TOLERANCE: f64 = 1e-9;
/// Bound on the clearance evaluations per path step.
pub const MAX_STEPS_PER_INTERVAL: usize = 10_000;
/// |k × ẑ| at or below which a swivel axis counts as vertical (1R3T paths turn about ẑ):
/// two such axes stay within the pulley IK's parallel tolerance at every φz, since
/// |k_f × R·k_p| ≤ √2·(|k_f × ẑ| + |k_p × ẑ|) + 2·|k_f × ẑ|·|k_p × ẑ| < 1e-12.
const VERTICAL_AXIS: f64 = 3e-13;
/// Relative allowance on parry's span–body distance (its GJK tolerance).
const DISTANCE_ALLOWANCE: f64 = 1e-9;

/// Motion of one path step per unit t: |Δp| and ω = Σ|Δφ|; the step's first sample index.
#[derive(Clone, Copy)]
struct Step {
    dp: f64,
    omega: f64,
    sample: usize,
}

/// Motion bounds of one cable's exit points over the next step (per unit t).
#[derive(Clone, Copy)]
struct ExitRates {
    /// The step must not exceed this (the bounds hold only within it).
    cap: f64,
    /// Speed of the frame exit point (world).
    frame: f64,
    /// Speed of the platform exit relative to the platform point e_i (world).
    platform: f64,
    /// The platform pulley's radius (0 without one): |t_p − e_i| ≤ 2·r_p.
    platform_radius: f64,
}

const STILL: ExitRates = ExitRates {
    cap: f64::INFINITY,
    frame: 0.0,
    platform: 0.0,
    platform_radius: 0.0,
};

/// The common tangent of a frame pulley circle (radius r_f) and a platform circle (radius
/// r_p, 0 for a point) in the pulley plane, with ρ = ±r_p − r_f, centres Δ apart (D = |Δ|):
/// the tangent direction has angle arg(Δ) + asin(ρ/D), so the tangent points turn at most
/// |dΔ|·(1 + |ρ|/L)/D with L = √(D² − ρ²) (|d arg Δ| ≤ |dΔ|/D, |d asin(ρ/D)| = |ρ|·|dD|/(D·L)).
/// Over a step in which Δ moves at most δ = (D − |ρ|)/2, that rate is at most
/// K = (1 + |ρ|/L_min)/D_min, D_min = D − δ, L_min = √(D_min² − ρ²). Returns (δ, K).
fn tangent_rate(distance: f64, rho: f64) -> (f64, f64) {
    let rho = rho.abs();
    let delta = 0.5 * (distance - rho);
    let d_min = distance - delta;
    let l_min = ((d_min - rho) * (d_min + rho)).sqrt();
    (delta, (1.0 + rho / l_min) / d_min)
}

/// Motion bounds of cable i's exit points over the next step, at the pose in `data`, for a
/// platform point moving at most `s` per unit t (pulley model; conventions.md, "Pulley models").
///
/// - Fixed planar frame pulley (centre a, r_f), optional Fixed platform pulley centred at e
///   (r_p): the exits are a + r_f·n_f and e + r_p·n_p, with n_f, n_p ⟂ the tangent direction,
///   which turns at most K·s ([`tangent_rate`], Δ = e − a): v_f = r_f·K·s, v_p = r_p·K·s.
/// - Swivel frame pulley (anchor a, axis k, r_f), no platform pulley or a swivel one whose axis
///   stays parallel to k: both pulleys lie in the plane through k and e, radial û. In it
///   e − a = (h, z) with h the distance of e from the axis; the frame circle is centred at
///   (r_f, 0), the platform circle at (h + r_p, z): Δ = (h + r_p − r_f, z), |dΔ| ≤ s. The plane
///   turns by |dû| ≤ s/h. An exit a + r_f·(û + n_f) moves at most r_f·(|dn_f|in-plane + 2|dû|)
///   (|1 + û·n_f| ≤ 2), so v_f = r_f·(K + 2/h_min)·s and v_p = r_p·(K + 2/h_min)·s, with
///   h_min = h − δ and δ = min((D − |ρ|)/2, h/2): the step is capped at δ/s, where D ≥ D − δ
///   and h ≥ h/2 hold. The cap shrinks as e nears the swivel axis (h → 0) or its pulley
///   (D → |ρ|): the advancement steps finely there, up to [`MAX_STEPS_PER_INTERVAL`].
/// - A platform swivel pulley whose axis may turn out of parallel with the frame axis over the
///   step (the IK's Newton branch) has no bound here: an error says so.
fn exit_rates(robot: &Robot, pose: &Pose, i: usize, s: f64, step: Step) -> Result<ExitRates> {
    let sample = step.sample;
    let Some(frame) = robot.frame_pulleys() else {
        return Ok(STILL);
    };
    if s == 0.0 {
        return Ok(STILL);
    }
    let a = robot.frame_anchors()[i];
    let e = robot.platform_point(pose, i);
    match frame {
        FramePulleys::Fixed { radius, sense } => {
            let (r_f, sigma_f) = (radius[i], sense[i].sign());
            let (r_p, sigma_p) = match robot.platform_pulleys() {
                Some(PlatformPulleys::Fixed { radius, sense, .. }) => (radius[i], sense[i].sign()),
                _ => (0.0, 0.0),
            };
            let distance = (e.xy() - a.xy()).norm();
            let (delta, k) = tangent_rate(distance, r_p * sigma_p - r_f * sigma_f);
            Ok(ExitRates {
                cap: delta / s,
                frame: r_f * k * s,
                platform: r_p * k * s,
                platform_radius: r_p,
            })
        }
        FramePulleys::Swivel { radius, axis } => {
            let r_f = radius[i];
            let k_f = axis[i].normalize();
            let (r_p, alignment) = match robot.platform_pulleys() {
                Some(PlatformPulleys::Swivel { radius, axis }) => {
                    let k_p = (pose.rotation * axis[i]).normalize();
                    let fixed_axis = step.omega == 0.0
                        || (robot.motion() == Motion::R1T3
                            && k_f.cross(&Vector3::z()).norm() <= VERTICAL_AXIS
                            && axis[i].normalize().cross(&Vector3::z()).norm() <= VERTICAL_AXIS);
                    if !(fixed_axis && k_f.cross(&k_p).norm() <= PARALLEL_AXES_TOLERANCE) {
                        return Err(CdprError::invalid(
                            "model",
                            format!(
                                "continuous check with model='pulley': cable {i}'s platform swivel axis is not held \
                                 parallel to its frame swivel axis between samples {sample} and {} (only parallel \
                                 axes, kept parallel by the motion, have a motion bound); use model='point'",
                                sample + 1
                            ),
                        ));
                    }
                    (radius[i], if k_f.dot(&k_p) >= 0.0 { 1.0 } else { -1.0 })
                }
                _ => (0.0, 1.0),
            };
            let rel = e - a;
            let z = rel.dot(&k_f);
            let h = (rel - k_f * z).norm();
            let distance = (h + r_p - r_f).hypot(z);
            let (delta, k) = tangent_rate(distance, r_p * alignment - r_f);
            let delta = delta.min(0.5 * h);
            let turn = k + 2.0 / (h - delta);
            Ok(ExitRates {
                cap: delta / s,
                frame: r_f * turn * s,
                platform: r_p * turn * s,
                platform_radius: r_p,
            })
        }
    }
}

/// How long (in t) cable i's span certainly stays out of the body: the largest of the
/// certificates F, G and the distance of the module notes, for ends a' (frame) and b'
/// (platform) in the platform frame moving at most `alpha` and `beta` per unit t.
fn body_step(body: &Body, a: &Vector3<f64>, b: &Vector3<f64>, alpha: f64, beta: f64) -> Result<f64> {
    let speed = alpha.max(beta);
    if speed == 0.0 {
        return Ok(f64::INFINITY);
    }
    let w = a - b;
    let length = w.norm();
    let (mut f, mut g) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (n, h) in &body.planes {
        let (fa, fb) = (n.dot(a) - h, n.dot(b) - h);
        f = f.max(fa.min(fb));
        if length > 0.0 {
            g = g.max(n.dot(&w) / length - 2.0 * (-fb).max(0.0) / INSIDE_LENGTH);
        }
    }
    let mut step: f64 = if f > 0.0 { f / speed } else { 0.0 };
    if beta == 0.0 && g > 0.0 {
        step = step.max(if alpha > 0.0 {
            g * length / (alpha * (1.0 + g))
        } else {
            f64::INFINITY
        });
    }
    if step == 0.0 {
        let identity = ParryPose::IDENTITY;
        let segment = Segment::new(glam(b), glam(a));
        let d = query::distance(&identity, &segment, &identity, &*body.shape)
            .map_err(|_| CdprError::invalid("platform_body", "parry cannot measure this shape"))?
            .distance;
        let d = d - DISTANCE_ALLOWANCE * d.max(1.0);
        if d > 0.0 {
            step = d / speed;
        }
    }
    Ok(step)
}

/// The largest fraction ≤ `t` for which k + fraction is exact (Sterbenz: (k + t) − k is exact
/// for t ∈ [0, 1]), so that the reported parameter k + t names the evaluated pose.
fn exact_parameter(k: usize, t: f64) -> f64 {
    let s = k as f64 + t;
    let snapped = s - k as f64;
    if snapped > t {
        s.next_down() - k as f64
    } else {
        snapped
    }
}

impl Interference {
    /// The first contact along the path through the (N, dof) `poses`, linearly interpolated
    /// in pose coordinates, point model. See [`Interference::first_contact_model`].
    pub fn first_contact(
        &self,
        robot: &Robot,
        poses: &[f64],
        data: &mut Data,
        scratch: &mut InterferenceData,
    ) -> Result<PathContact> {
        self.first_contact_model(robot, poses, CableModel::Point, data, scratch)
    }

    /// The first contact along the path through the (N, dof) `poses`, linearly interpolated
    /// in pose coordinates, with cable `model`, by conservative advancement: each step is
    /// short enough that no distance term reaches 0 and no span can enter the platform body
    /// before the next evaluation (the bounds and their proofs: the module notes). The
    /// returned parameter is the first evaluated pose whose exact check is in contact
    /// (clearance ≤ [`CONTACT_TOLERANCE`]).
    ///
    /// Errors: a pose without cable geometry on the way, a span that runs exactly along a
    /// body face (no certificate), more than [`MAX_STEPS_PER_INTERVAL`] evaluations in one
    /// step, or (pulley model) a platform swivel pulley whose axis does not stay parallel to
    /// its frame swivel axis.
    pub fn first_contact_model(
        &self,
        robot: &Robot,
        poses: &[f64],
        model: CableModel,
        data: &mut Data,
        scratch: &mut InterferenceData,
    ) -> Result<PathContact> {
        let dof = robot.dof();
        if dof == 0 || !poses.len().is_multiple_of(dof) || poses.is_empty() {
            return Err(CdprError::invalid(
                "poses",
                format!("expected a non-empty (N, {dof}) path"),
            ));
        }
        self.check_sizes(robot, scratch)?;
        if let Some(bad) = poses.iter().position(|x| !x.is_finite()) {
            return Err(CdprError::invalid(
                "poses",
                format!("sample {} has a NaN or inf coordinate", bad / dof),
            ));
        }
        let pulleys = model == CableModel::Pulley && robot.frame_pulleys().is_some();
        let rows = poses.len() / dof;
        let coords = robot.motion().coordinates();
        let mut q = [0.0; 6];
        let mut evaluations = 0;
        for k in 0..rows {
            let q0 = &poses[k * dof..(k + 1) * dof];
            if k + 1 == rows {
                evaluations += 1;
                let s = self.check_mut(robot, q0, model, Detail::Clearance, data, scratch)?;
                if s.clearance <= CONTACT_TOLERANCE {
                    return Ok(PathContact {
                        parameter: Some(k as f64),
                        evaluations,
                    });
                }
                break;
            }
            let q1 = &poses[(k + 1) * dof..(k + 2) * dof];
            let (mut dp, mut omega) = (0.0f64, 0.0f64);
            for (c, &index) in coords.iter().enumerate() {
                let delta = q1[c] - q0[c];
                if index < 3 {
                    dp += delta * delta;
                } else {
                    omega += delta.abs();
                }
            }
            let step = Step {
                dp: dp.sqrt(),
                omega,
                sample: k,
            };
            if !(step.dp.is_finite() && step.omega.is_finite()) {
                return Err(CdprError::invalid(
                    "poses",
                    format!(
                        "the step from sample {k} to {} overflows (its length is not finite)",
                        k + 1
                    ),
                ));
            }
            let mut t = 0.0f64;
            let mut steps = 0;
            loop {
                // The pose of the path parameter k + t, as a caller recomputes it from the
                // parameter (t is kept such that k + t is exact); the next sample itself at t = 1.
                if t >= 1.0 {
                    q[..dof].copy_from_slice(q1);
                } else {
                    for c in 0..dof {
                        q[c] = q0[c] + t * (q1[c] - q0[c]);
                    }
                }
                evaluations += 1;
                let s = self.check_mut(robot, &q[..dof], model, Detail::Clearance, data, scratch)?;
                if s.clearance <= CONTACT_TOLERANCE {
                    return Ok(PathContact {
                        parameter: Some(k as f64 + t),
                        evaluations,
                    });
                }
                if t >= 1.0 {
                    break;
                }
                let dt = self.safe_step(robot, scratch, step, pulleys, s.clearance, 1.0 - t)?;
                t = exact_parameter(k, (t + dt).min(1.0));
                steps += 1;
                if steps > MAX_STEPS_PER_INTERVAL {
                    return Err(CdprError::invalid(
                        "poses",
                        format!("continuous check: no decision within {MAX_STEPS_PER_INTERVAL} steps between samples {k} and {}", k + 1),
                    ));
                }
            }
        }
        Ok(PathContact {
            parameter: None,
            evaluations,
        })
    }

    /// The longest step from the pose in `scratch` (clearance `clearance`, at most `rest` left in
    /// this path step) over which no contact can start.
    fn safe_step(
        &self,
        robot: &Robot,
        scratch: &InterferenceData,
        step: Step,
        pulleys: bool,
        clearance: f64,
        rest: f64,
    ) -> Result<f64> {
        let sample = step.sample;
        let mut dt = rest;
        // Largest speed of a span end or a body point (world).
        let mut speed = step.dp + self.body.as_ref().map_or(0.0, |b| b.reach) * step.omega;
        let pose = &scratch.pose;
        let rt = pose.rotation.transpose();
        for i in 0..self.n {
            let s = step.dp + robot.platform_anchors()[i].norm() * step.omega;
            let rates = if pulleys {
                exit_rates(robot, pose, i, s, step)?
            } else {
                STILL
            };
            if rates.cap.is_nan() || rates.cap <= 0.0 {
                return Err(CdprError::invalid(
                    "poses",
                    format!(
                        "continuous check with model='pulley': cable {i} is at a singular pulley geometry (its \
                         platform point on the swivel axis or at the pulley) between samples {sample} and {}",
                        sample + 1
                    ),
                ));
            }
            dt = dt.min(rates.cap);
            speed = speed.max(rates.frame).max(s + rates.platform);
            if let Some(body) = &self.body {
                let (a, b) = (scratch.frame_exits[i], scratch.platform_exits[i]);
                let span = dt.min(rates.cap);
                let arm = (a - pose.position).norm() + (rates.frame + step.dp) * span;
                let alpha = step.dp + step.omega * arm + rates.frame;
                let beta = rates.platform + step.omega * 2.0 * rates.platform_radius;
                let la = rt * (a - pose.position);
                let lb = rt * (b - pose.position);
                if beta > 0.0 && body.planes.iter().all(|(n, h)| n.dot(&lb) <= *h) {
                    return Err(CdprError::invalid(
                        "model",
                        format!(
                            "continuous check with model='pulley': cable {i}'s platform pulley exit point lies on or \
                             inside the platform body between samples {sample} and {} (an exit moving over the body \
                             has no bound); keep platform pulleys outside the body or use model='point'",
                            sample + 1
                        ),
                    ));
                }
                // Below a motion of CONTACT_TOLERANCE of the span's ends, step anyway: the
                // next evaluation decides (module notes, "motion tolerance").
                let free_for = body_step(body, &la, &lb, alpha, beta)?.max(CONTACT_TOLERANCE / alpha.max(beta));
                if free_for.is_nan() {
                    return Err(CdprError::NonFiniteGeometry { cable: i });
                }
                dt = dt.min(free_for);
            }
        }
        if speed > 0.0 {
            dt = dt.min(clearance / (2.0 * speed));
        }
        Ok(dt)
    }
}
