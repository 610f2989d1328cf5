//! Real geometry of one cable over a frame pulley and an optional platform ("reflective") pulley.
//!
//! Contract: `docs/conventions.md`, section "Pulley models". Real-time safe: stack values only,
//! no allocation, no panics, every iteration bounded.
//!
//! Supported combinations: planar `Fixed` frame pulley with no platform pulley or a `Fixed` one;
//! spatial `Swivel` frame pulley with no platform pulley or a `Swivel` one.

use core::f64::consts::{FRAC_PI_2, PI, TAU};
use nalgebra::{Matrix4, Vector2, Vector3, Vector4};

pub use crate::error::PulleyError;
pub use crate::model::Sense;

mod planar;
mod swivel;
#[cfg(test)]
mod tests;

use planar::*;
use swivel::*;

/// The frame pulley of one cable, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FramePulley {
    /// Planar pulley in the x-y plane (all z = 0); `centre` is the frame anchor a_i.
    Fixed {
        centre: Vector3<f64>,
        radius: f64,
        sense: Sense,
    },
    /// Swivel pulley; `anchor` a_i lies on the swivel axis; `axis` k_i is a unit vector: the
    /// direction in which the incoming cable travels along the axis as it reaches a_i.
    Swivel {
        anchor: Vector3<f64>,
        radius: f64,
        axis: Vector3<f64>,
    },
}

/// Platform pulley, already expressed in WORLD coordinates for the current pose by the caller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PlatformPulley {
    /// Planar pulley centred at the platform anchor e_i (world). `end_angle` is the world angle
    /// (about +z, from +x) of the fixed point on the pulley circle where the cable ends; the
    /// caller passes (platform-frame end angle + platform rotation φ). The default
    /// platform-frame end angle is -π/2 (bottom).
    Fixed { radius: f64, sense: Sense, end_angle: f64 },
    /// Swivel pulley whose axis passes through the platform anchor e_i; `axis` (unit, world) is
    /// the direction in which the cable travels along the swivel axis at its end, e_i.
    Swivel { radius: f64, axis: Vector3<f64> },
}

/// The real geometry of one cable over its pulleys at a pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CableGeometry {
    /// r_f·frame_wrap + free_length + r_p·platform_wrap (no other constant).
    pub total_length: f64,
    /// Straight segment between the two tangent points.
    pub free_length: f64,
    /// Planar: from the top point of the frame pulley (where the cable reaches it), in the sense
    /// of travel, in [0, 3π/2): a tangent point before the top is `Degenerate`.
    /// Swivel: from the anchor a_i (where the cable enters), in [0, 2π).
    pub frame_wrap: f64,
    /// Azimuth of the frame pulley's radial direction about its axis (0 for Fixed).
    pub frame_swivel: f64,
    /// Planar: from the tangent point to the end point, in [0, 3π/2). Swivel: from the
    /// tangent point to e_i, in [0, 2π). 0 without a platform pulley.
    pub platform_wrap: f64,
    /// Azimuth of the platform pulley's radial direction about its axis (0 unless Swivel).
    pub platform_swivel: f64,
    /// Tangent point where the cable leaves the frame pulley.
    pub frame_exit: Vector3<f64>,
    /// Where the cable force acts on the platform: e_i without platform pulley, else the
    /// tangent point on the platform pulley.
    pub platform_exit: Vector3<f64>,
    /// Unit vector from platform_exit towards frame_exit.
    pub direction: Vector3<f64>,
}

/// Allowed deviation of an axis norm from 1.
const AXIS_UNIT_TOLERANCE: f64 = 1e-9;
/// Largest |z| accepted for planar (Fixed) geometry.
const PLANAR_Z_TOLERANCE: f64 = 1e-12;
/// |k_f × k_p| at or below which swivel axes count as (anti)parallel: closed form.
pub(crate) const PARALLEL_AXES_TOLERANCE: f64 = 1e-12;
/// Relative distance from a swivel axis below which the swivel angle is undefined.
const ON_AXIS_TOLERANCE: f64 = 1e-12;
/// |k × x̂| below which the azimuth reference switches from x̂ to ŷ.
const REFERENCE_SWITCH: f64 = 1e-3;
const NEWTON_MAX_ITERATIONS: usize = 50;
const NEWTON_MAX_HALVINGS: usize = 12;
/// Newton residual tolerance in metres, per metre of the pair's size (the largest of the anchor
/// distance, the anchors' distances from the origin and the radii).
const NEWTON_TOLERANCE: f64 = 1e-13;

/// Negative planar wraps down to this (rad) are rounding, and count as 0.
const WRAP_ROUNDING: f64 = 1e-12;
const ON_FRAME_AXIS: &str = "platform point lies on the frame swivel axis";
const LEAVES_BEFORE_ENTRY: &str =
    "the cable would leave the frame pulley before its top, where it reaches the pulley (wrap < 0)";
const REACHES_PAST_END: &str = "the cable would meet the platform pulley past the point where it ends (wrap < 0)";

/// Solve the cable from the frame pulley to the platform point e_i = p + R b_i (world).
pub fn solve_cable(
    frame: &FramePulley,
    platform_point: &Vector3<f64>,
    platform: Option<&PlatformPulley>,
) -> Result<CableGeometry, PulleyError> {
    check_point(platform_point, "platform point is not finite")?;
    match (frame, platform) {
        (FramePulley::Fixed { centre, radius, sense }, platform) => {
            check_point(centre, "frame pulley centre is not finite")?;
            check_radius(*radius, "frame pulley radius must be finite and positive")?;
            let frame = PlanarCircle {
                centre: *centre,
                radius: *radius,
                sign: sense.sign(),
            };
            let platform = match platform {
                None => None,
                Some(PlatformPulley::Fixed {
                    radius,
                    sense,
                    end_angle,
                }) => {
                    check_radius(*radius, "platform pulley radius must be finite and positive")?;
                    if !end_angle.is_finite() {
                        return Err(PulleyError::InvalidInput("platform pulley end angle is not finite"));
                    }
                    Some((
                        PlanarCircle {
                            centre: *platform_point,
                            radius: *radius,
                            sign: sense.sign(),
                        },
                        *end_angle,
                    ))
                }
                Some(PlatformPulley::Swivel { .. }) => return Err(MIXED_PULLEYS),
            };
            solve_planar(&frame, platform_point, platform)
        }
        (FramePulley::Swivel { anchor, radius, axis }, platform) => {
            check_point(anchor, "frame pulley anchor is not finite")?;
            check_radius(*radius, "frame pulley radius must be finite and positive")?;
            let axis = unit_axis(axis, "frame swivel axis must be a finite unit vector")?;
            let frame = SwivelAxis::new(*anchor, *radius, axis);
            match platform {
                None => solve_swivel_single(&frame, platform_point),
                Some(PlatformPulley::Swivel { radius, axis }) => {
                    check_radius(*radius, "platform pulley radius must be finite and positive")?;
                    let axis = unit_axis(axis, "platform swivel axis must be a finite unit vector")?;
                    let platform = SwivelAxis::new(*platform_point, *radius, axis);
                    solve_swivel_pair(&frame, &platform)
                }
                Some(PlatformPulley::Fixed { .. }) => Err(MIXED_PULLEYS),
            }
        }
    }
}

/// The unit radial direction û (anchor → centre) of a swivel pulley with unit `axis` at the
/// azimuth `swivel`, the `frame_swivel` / `platform_swivel` output of [`solve_cable`].
pub fn swivel_radial(axis: &Vector3<f64>, swivel: f64) -> Vector3<f64> {
    SwivelAxis::new(Vector3::zeros(), 1.0, *axis).radial_at(swivel)
}

const MIXED_PULLEYS: PulleyError =
    PulleyError::InvalidInput("Fixed (planar) and Swivel (spatial) pulleys cannot be combined in one cable");

fn check_point(point: &Vector3<f64>, what: &'static str) -> Result<(), PulleyError> {
    if point.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(PulleyError::InvalidInput(what))
    }
}

fn check_radius(radius: f64, what: &'static str) -> Result<(), PulleyError> {
    if radius.is_finite() && radius > 0.0 {
        Ok(())
    } else {
        Err(PulleyError::InvalidInput(what))
    }
}

/// Validated axis, renormalised to remove the tolerated norm error.
fn unit_axis(axis: &Vector3<f64>, what: &'static str) -> Result<Vector3<f64>, PulleyError> {
    let norm = axis.norm();
    if norm.is_finite() && (norm - 1.0).abs() <= AXIS_UNIT_TOLERANCE {
        Ok(axis / norm)
    } else {
        Err(PulleyError::InvalidInput(what))
    }
}

/// Angle mapped into [0, 2π).
fn wrap_full_turn(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU);
    if wrapped >= TAU {
        0.0
    } else {
        wrapped
    }
}

/// Angle mapped into [−π/2, 3π/2).
fn wrap_planar(angle: f64) -> f64 {
    wrap_full_turn(angle + FRAC_PI_2) - FRAC_PI_2
}

/// A planar wrap that must be ≥ 0: rounding below 0 (a cable leaving exactly where it
/// arrives) becomes 0; more is `Degenerate(what)`.
fn non_negative_wrap(wrap: f64, what: &'static str) -> Result<f64, PulleyError> {
    if wrap >= 0.0 {
        Ok(wrap)
    } else if wrap >= -WRAP_ROUNDING {
        Ok(0.0)
    } else {
        Err(PulleyError::Degenerate(what))
    }
}

/// a > b, false when either is NaN.
fn is_greater(a: f64, b: f64) -> bool {
    a.partial_cmp(&b) == Some(core::cmp::Ordering::Greater)
}

/// ẑ × v in 2-D: v turned by +90°.
fn perp(v: &Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// Common tangent of two circles whose centres differ by `delta` (second − first), with
/// ρ = r₂σ₂ − r₁σ₁. Returns the free length L and the unit travel direction v (first → second):
/// L = √(|Δ|² − ρ²), v = (LΔ + ρ ẑ×Δ)/|Δ|².
fn common_tangent(delta: &Vector2<f64>, rho: f64) -> Result<(f64, Vector2<f64>), PulleyError> {
    let distance_squared = delta.norm_squared();
    let distance = distance_squared.sqrt();
    let effective_radius = rho.abs();
    if !is_greater(distance, effective_radius) {
        return Err(PulleyError::InsidePulley {
            distance,
            radius: effective_radius,
        });
    }
    let free_length = ((distance - effective_radius) * (distance + effective_radius)).sqrt();
    let travel = (delta * free_length + perp(delta) * rho) / distance_squared;
    Ok((free_length, travel))
}
