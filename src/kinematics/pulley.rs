//! Real geometry of one cable over a frame pulley and an optional platform ("reflective") pulley.
//!
//! Contract: `design/conventions.md`, section "Pulley models". Real-time safe: stack values only,
//! no allocation, no panics, every iteration bounded.
//!
//! Supported combinations: planar `Fixed` frame pulley with no platform pulley or a `Fixed` one;
//! spatial `Swivel` frame pulley with no platform pulley or a `Swivel` one.

use core::f64::consts::{FRAC_PI_2, PI, TAU};
use nalgebra::{Matrix4, Vector2, Vector3, Vector4};

pub use crate::error::PulleyError;
pub use crate::model::Sense;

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
/// Newton residual tolerance in metres, per metre of anchor distance (at least 1 m).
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

// ---------------------------------------------------------------------------------------------
// Planar (Fixed) pulleys
// ---------------------------------------------------------------------------------------------

struct PlanarCircle {
    centre: Vector3<f64>,
    radius: f64,
    sign: f64,
}

fn solve_planar(
    frame: &PlanarCircle,
    platform_point: &Vector3<f64>,
    platform: Option<(PlanarCircle, f64)>,
) -> Result<CableGeometry, PulleyError> {
    if frame.centre.z.abs() > PLANAR_Z_TOLERANCE || platform_point.z.abs() > PLANAR_Z_TOLERANCE {
        return Err(PulleyError::Degenerate(
            "planar (Fixed) pulleys need the frame centre and the platform point at z = 0",
        ));
    }
    let (platform_radius, platform_sign) = match &platform {
        Some((circle, _)) => (circle.radius, circle.sign),
        None => (0.0, 0.0),
    };
    let delta = Vector2::new(platform_point.x - frame.centre.x, platform_point.y - frame.centre.y);
    let rho = platform_radius * platform_sign - frame.radius * frame.sign;
    let (free_length, travel) = common_tangent(&delta, rho)?;
    let left_normal = perp(&travel);

    let frame_normal = left_normal * frame.sign;
    let frame_angle = frame_normal.y.atan2(frame_normal.x);
    // The tangent point must not lie before the top, where the cable reaches the pulley: the
    // cable would leave the pulley before touching it (and its length would be negative).
    let frame_wrap = non_negative_wrap(wrap_planar(frame.sign * (FRAC_PI_2 - frame_angle)), LEAVES_BEFORE_ENTRY)?;
    let frame_exit = Vector3::new(
        frame.centre.x + frame.radius * frame_normal.x,
        frame.centre.y + frame.radius * frame_normal.y,
        0.0,
    );

    let (platform_exit, platform_wrap) = match &platform {
        None => (Vector3::new(platform_point.x, platform_point.y, 0.0), 0.0),
        Some((circle, end_angle)) => {
            let normal = left_normal * circle.sign;
            let angle = normal.y.atan2(normal.x);
            let exit = Vector3::new(
                platform_point.x + circle.radius * normal.x,
                platform_point.y + circle.radius * normal.y,
                0.0,
            );
            (
                exit,
                non_negative_wrap(wrap_planar(circle.sign * (angle - end_angle)), REACHES_PAST_END)?,
            )
        }
    };

    Ok(CableGeometry {
        total_length: frame.radius * frame_wrap + free_length + platform_radius * platform_wrap,
        free_length,
        frame_wrap,
        frame_swivel: 0.0,
        platform_wrap,
        platform_swivel: 0.0,
        frame_exit,
        platform_exit,
        direction: Vector3::new(-travel.x, -travel.y, 0.0),
    })
}

// ---------------------------------------------------------------------------------------------
// Swivel pulleys
// ---------------------------------------------------------------------------------------------

/// A swivel pulley: anchor on its axis, radius, unit axis and a fixed azimuth reference.
#[derive(Clone, Copy)]
struct SwivelAxis {
    anchor: Vector3<f64>,
    radius: f64,
    axis: Vector3<f64>,
    /// r1 = unit(x̂ − (x̂·k)k), or the same with ŷ when k is (nearly) along x̂.
    reference: Vector3<f64>,
    /// r2 = k × r1.
    reference_normal: Vector3<f64>,
}

/// Where the cable touches one swivel pulley.
#[derive(Clone, Copy)]
struct SwivelContact {
    /// Unit radial direction û (anchor → centre), orthogonal to the axis.
    radial: Vector3<f64>,
    /// Unit outward normal of the pulley circle at the tangent point.
    normal: Vector3<f64>,
}

impl SwivelAxis {
    fn new(anchor: Vector3<f64>, radius: f64, axis: Vector3<f64>) -> Self {
        let x_hat = Vector3::x();
        let reference = if axis.cross(&x_hat).norm() > REFERENCE_SWITCH {
            x_hat - axis * axis.dot(&x_hat)
        } else {
            let y_hat = Vector3::y();
            y_hat - axis * axis.dot(&y_hat)
        };
        // Norm ≥ REFERENCE_SWITCH (x̂ case) or ≈ 1 (ŷ case): safe to normalise.
        let reference = reference / reference.norm();
        SwivelAxis {
            anchor,
            radius,
            axis,
            reference,
            reference_normal: axis.cross(&reference),
        }
    }

    fn azimuth(&self, radial: &Vector3<f64>) -> f64 {
        radial.dot(&self.reference_normal).atan2(radial.dot(&self.reference))
    }

    fn radial_at(&self, swivel: f64) -> Vector3<f64> {
        let (sin, cos) = swivel.sin_cos();
        self.reference * cos + self.reference_normal * sin
    }

    /// Unit component of `v` orthogonal to the axis; None when `v` is (nearly) along the axis.
    fn radial_toward(&self, v: &Vector3<f64>) -> Option<Vector3<f64>> {
        let orthogonal = v - self.axis * self.axis.dot(v);
        let norm = orthogonal.norm();
        if norm > ON_AXIS_TOLERANCE * v.norm() && norm.is_finite() {
            Some(orthogonal / norm)
        } else {
            None
        }
    }

    /// Polar angle of the contact normal in the pulley plane (x' along û, y' along k).
    fn contact_angle(&self, contact: &SwivelContact) -> f64 {
        contact
            .normal
            .dot(&self.axis)
            .atan2(contact.normal.dot(&contact.radial))
    }

    fn exit_point(&self, contact: &SwivelContact) -> Vector3<f64> {
        self.anchor + (contact.radial + contact.normal) * self.radius
    }
}

/// Frame swivel pulley alone: the cable runs from the tangent point straight to e.
fn solve_swivel_single(frame: &SwivelAxis, platform_point: &Vector3<f64>) -> Result<CableGeometry, PulleyError> {
    let relative = platform_point - frame.anchor;
    let radial = frame
        .radial_toward(&relative)
        .ok_or(PulleyError::Degenerate(ON_FRAME_AXIS))?;
    let in_plane = Vector2::new(relative.dot(&radial), relative.dot(&frame.axis));
    let tangent = coplanar_tangent(frame.radius, &in_plane, None)?;
    let to_world = |v: &Vector2<f64>| radial * v.x + frame.axis * v.y;
    let frame_contact = SwivelContact {
        radial,
        normal: to_world(&tangent.frame_normal),
    };
    Ok(assemble_swivel(
        frame,
        &frame_contact,
        None,
        tangent.free_length,
        -to_world(&tangent.travel),
    ))
}

/// Common tangent in the plane of one or two coplanar swivel pulleys, in 2-D coordinates
/// (x' along û, y' along the frame axis k_f, origin at a). The frame pulley has its centre at
/// (r_f, 0) and runs "cw" (it enters at a travelling +k_f). `platform` = (r_p, alignment): its
/// centre is (e' + r_p x̂'); alignment +1 (k_p = k_f) ⇒ cw, −1 (k_p = −k_f) ⇒ ccw.
struct CoplanarTangent {
    free_length: f64,
    travel: Vector2<f64>,
    frame_normal: Vector2<f64>,
    platform_normal: Vector2<f64>,
}

fn coplanar_tangent(
    frame_radius: f64,
    platform_in_plane: &Vector2<f64>,
    platform: Option<(f64, f64)>,
) -> Result<CoplanarTangent, PulleyError> {
    let (platform_radius, alignment) = platform.unwrap_or((0.0, 1.0));
    let delta = Vector2::new(
        platform_in_plane.x + platform_radius - frame_radius,
        platform_in_plane.y,
    );
    let rho = platform_radius * alignment - frame_radius;
    let (free_length, travel) = common_tangent(&delta, rho)?;
    let left_normal = perp(&travel);
    Ok(CoplanarTangent {
        free_length,
        travel,
        frame_normal: left_normal,
        platform_normal: left_normal * alignment,
    })
}

/// Outputs for swivel pulleys from the contacts, the free length and the direction.
fn assemble_swivel(
    frame: &SwivelAxis,
    frame_contact: &SwivelContact,
    platform: Option<(&SwivelAxis, &SwivelContact)>,
    free_length: f64,
    direction: Vector3<f64>,
) -> CableGeometry {
    // Frame: the cable enters at a (polar angle π) and runs with the angle decreasing.
    let frame_wrap = wrap_full_turn(PI - frame.contact_angle(frame_contact));
    let (platform_exit, platform_wrap, platform_swivel, platform_radius) = match platform {
        // Without a platform pulley the force acts at e, the end of the free segment.
        None => (frame.exit_point(frame_contact) - direction * free_length, 0.0, 0.0, 0.0),
        Some((pulley, contact)) => (
            pulley.exit_point(contact),
            // Platform: the cable runs with the angle decreasing down to e at polar angle π.
            wrap_full_turn(pulley.contact_angle(contact) - PI),
            pulley.azimuth(&contact.radial),
            pulley.radius,
        ),
    };
    CableGeometry {
        total_length: frame.radius * frame_wrap + free_length + platform_radius * platform_wrap,
        free_length,
        frame_wrap,
        frame_swivel: frame.azimuth(&frame_contact.radial),
        platform_wrap,
        platform_swivel,
        frame_exit: frame.exit_point(frame_contact),
        platform_exit,
        direction,
    }
}

/// Closed-form solution for (anti)parallel swivel axes: both pulleys lie in the plane through
/// the frame axis and e.
struct CoplanarPair {
    frame_contact: SwivelContact,
    /// Platform normal in the common plane (its radial direction is the frame's û).
    platform_normal: Vector3<f64>,
    free_length: f64,
    direction: Vector3<f64>,
}

fn solve_pair_coplanar(
    frame: &SwivelAxis,
    platform_point: &Vector3<f64>,
    platform_radius: f64,
    alignment: f64,
) -> Result<CoplanarPair, PulleyError> {
    let relative = platform_point - frame.anchor;
    let radial = frame
        .radial_toward(&relative)
        .ok_or(PulleyError::Degenerate(ON_FRAME_AXIS))?;
    let in_plane = Vector2::new(relative.dot(&radial), relative.dot(&frame.axis));
    let tangent = coplanar_tangent(frame.radius, &in_plane, Some((platform_radius, alignment)))?;
    // The platform pulley sits on the far side of its axis only if the frame exit is on the
    // near side: (e − t_f)·û > 0.
    let frame_exit_offset = frame.radius * (1.0 + tangent.frame_normal.x);
    if !is_greater(in_plane.x - frame_exit_offset, ON_AXIS_TOLERANCE * relative.norm()) {
        return Err(PulleyError::Degenerate(
            "frame exit point lies on or beyond the platform swivel axis",
        ));
    }
    let to_world = |v: &Vector2<f64>| radial * v.x + frame.axis * v.y;
    Ok(CoplanarPair {
        frame_contact: SwivelContact {
            radial,
            normal: to_world(&tangent.frame_normal),
        },
        platform_normal: to_world(&tangent.platform_normal),
        free_length: tangent.free_length,
        direction: -to_world(&tangent.travel),
    })
}

/// Frame and platform swivel pulleys.
fn solve_swivel_pair(frame: &SwivelAxis, platform: &SwivelAxis) -> Result<CableGeometry, PulleyError> {
    let alignment = if frame.axis.dot(&platform.axis) >= 0.0 {
        1.0
    } else {
        -1.0
    };
    let coplanar = solve_pair_coplanar(frame, &platform.anchor, platform.radius, alignment)?;
    if frame.axis.cross(&platform.axis).norm() <= PARALLEL_AXES_TOLERANCE {
        let platform_contact = SwivelContact {
            radial: coplanar.frame_contact.radial,
            normal: coplanar.platform_normal,
        };
        return Ok(assemble_swivel(
            frame,
            &coplanar.frame_contact,
            Some((platform, &platform_contact)),
            coplanar.free_length,
            coplanar.direction,
        ));
    }
    let start = newton_start(frame, platform, &coplanar)?;
    let (unknowns, _) = solve_pair_newton(frame, platform, start, NEWTON_MAX_ITERATIONS)?;
    let state = PairState::new(frame, platform, &unknowns);
    check_pair_branch(frame, platform, &state)?;
    let free = state.platform_exit - state.frame_exit;
    let free_length = free.norm();
    Ok(assemble_swivel(
        frame,
        &state.frame.contact,
        Some((platform, &state.platform.contact)),
        free_length,
        -free / free_length,
    ))
}

/// Newton unknowns (frame swivel, frame tangent angle, platform swivel, platform tangent angle)
/// from the coplanar solution computed with ±k_f as the platform axis.
fn newton_start(
    frame: &SwivelAxis,
    platform: &SwivelAxis,
    coplanar: &CoplanarPair,
) -> Result<Vector4<f64>, PulleyError> {
    let frame_radial = coplanar.frame_contact.radial;
    let platform_radial = platform.radial_toward(&frame_radial).ok_or(PulleyError::Degenerate(
        "platform swivel axis is perpendicular to the cable plane",
    ))?;
    let normal = coplanar.platform_normal;
    Ok(Vector4::new(
        frame.azimuth(&frame_radial),
        frame.contact_angle(&coplanar.frame_contact),
        platform.azimuth(&platform_radial),
        normal.dot(&platform.axis).atan2(normal.dot(&platform_radial)),
    ))
}

/// One swivel pulley at given (swivel, tangent angle), with the vectors Newton needs.
struct PulleyState {
    contact: SwivelContact,
    /// k × û: normal of the pulley plane.
    plane_normal: Vector3<f64>,
    /// ∂normal/∂angle: tangent of the circle in the direction of increasing angle.
    tangent: Vector3<f64>,
    /// r (1 + cos θ): |∂t/∂swivel|, the exit point's moment arm about the axis.
    swivel_arm: f64,
    cos_angle: f64,
}

impl PulleyState {
    fn new(pulley: &SwivelAxis, swivel: f64, angle: f64) -> Self {
        let radial = pulley.radial_at(swivel);
        let (sin, cos) = angle.sin_cos();
        PulleyState {
            contact: SwivelContact {
                radial,
                normal: radial * cos + pulley.axis * sin,
            },
            plane_normal: pulley.axis.cross(&radial),
            tangent: pulley.axis * cos - radial * sin,
            swivel_arm: pulley.radius * (1.0 + cos),
            cos_angle: cos,
        }
    }
}

struct PairState {
    frame: PulleyState,
    platform: PulleyState,
    frame_exit: Vector3<f64>,
    platform_exit: Vector3<f64>,
}

impl PairState {
    fn new(frame: &SwivelAxis, platform: &SwivelAxis, unknowns: &Vector4<f64>) -> Self {
        let frame_state = PulleyState::new(frame, unknowns.x, unknowns.y);
        let platform_state = PulleyState::new(platform, unknowns.z, unknowns.w);
        PairState {
            frame_exit: frame.exit_point(&frame_state.contact),
            platform_exit: platform.exit_point(&platform_state.contact),
            frame: frame_state,
            platform: platform_state,
        }
    }
}

/// Residual (metres) and its analytic Jacobian. With w = t_p − t_f the conditions are
/// w·m_f = 0 (in frame plane), w·n_f = 0 (tangent to frame circle), w·m_p = 0, w·n_p = 0.
fn pair_residual(frame: &SwivelAxis, platform: &SwivelAxis, unknowns: &Vector4<f64>) -> (Vector4<f64>, Matrix4<f64>) {
    let state = PairState::new(frame, platform, unknowns);
    let (f, p) = (&state.frame, &state.platform);
    let w = state.platform_exit - state.frame_exit;
    // ∂w/∂unknowns: −A m_f, −r_f τ_f, B m_p, r_p τ_p (A, B the swivel arms).
    let dw_frame_swivel = -f.plane_normal * f.swivel_arm;
    let dw_frame_angle = -f.tangent * frame.radius;
    let dw_platform_swivel = p.plane_normal * p.swivel_arm;
    let dw_platform_angle = p.tangent * platform.radius;
    let residual = Vector4::new(
        w.dot(&f.plane_normal),
        w.dot(&f.contact.normal),
        w.dot(&p.plane_normal),
        w.dot(&p.contact.normal),
    );
    // Row i: ∂(w·row_i) = ∂w·row_i + w·∂row_i, with ∂m/∂swivel = −û, ∂n/∂swivel = cos θ m,
    // ∂n/∂θ = τ; the other derivatives of the rows vanish.
    let (mf, nf, mp, np) = (&f.plane_normal, &f.contact.normal, &p.plane_normal, &p.contact.normal);
    let jacobian = Matrix4::new(
        dw_frame_swivel.dot(mf) - w.dot(&f.contact.radial),
        dw_frame_angle.dot(mf),
        dw_platform_swivel.dot(mf),
        dw_platform_angle.dot(mf),
        dw_frame_swivel.dot(nf) + f.cos_angle * residual.x,
        dw_frame_angle.dot(nf) + w.dot(&f.tangent),
        dw_platform_swivel.dot(nf),
        dw_platform_angle.dot(nf),
        dw_frame_swivel.dot(mp),
        dw_frame_angle.dot(mp),
        dw_platform_swivel.dot(mp) - w.dot(&p.contact.radial),
        dw_platform_angle.dot(mp),
        dw_frame_swivel.dot(np),
        dw_frame_angle.dot(np),
        dw_platform_swivel.dot(np) + p.cos_angle * residual.z,
        dw_platform_angle.dot(np) + w.dot(&p.tangent),
    );
    (residual, jacobian)
}

/// Damped Newton on the four pair conditions. Returns the unknowns and the iterations used.
fn solve_pair_newton(
    frame: &SwivelAxis,
    platform: &SwivelAxis,
    start: Vector4<f64>,
    max_iterations: usize,
) -> Result<(Vector4<f64>, usize), PulleyError> {
    let tolerance = NEWTON_TOLERANCE * (platform.anchor - frame.anchor).norm().max(1.0);
    let mut unknowns = start;
    let (mut residual, mut jacobian) = pair_residual(frame, platform, &unknowns);
    for iteration in 0..max_iterations {
        let size = residual.amax();
        if size <= tolerance {
            return Ok((unknowns, iteration));
        }
        let not_converged = PulleyError::NotConverged {
            iterations: iteration,
            residual: size,
        };
        let step = jacobian.lu().solve(&(-residual)).ok_or(not_converged)?;
        if !step.iter().all(|s| s.is_finite()) {
            return Err(not_converged);
        }
        // Backtracking: halve the step until the residual norm decreases.
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..NEWTON_MAX_HALVINGS {
            let trial = unknowns + step * scale;
            let (trial_residual, trial_jacobian) = pair_residual(frame, platform, &trial);
            if trial_residual.norm() < residual.norm() {
                unknowns = trial;
                residual = trial_residual;
                jacobian = trial_jacobian;
                accepted = true;
                break;
            }
            scale *= 0.5;
        }
        if !accepted {
            return Err(not_converged);
        }
    }
    let size = residual.amax();
    if size <= tolerance {
        Ok((unknowns, max_iterations))
    } else {
        Err(PulleyError::NotConverged {
            iterations: max_iterations,
            residual: size,
        })
    }
}

/// The four conditions also hold on unphysical branches; reject those.
fn check_pair_branch(frame: &SwivelAxis, platform: &SwivelAxis, state: &PairState) -> Result<(), PulleyError> {
    let w = state.platform_exit - state.frame_exit;
    // Both pulleys run with the polar angle decreasing: travel = −τ.
    let travels_frame_sense = -w.dot(&state.frame.tangent) > 0.0;
    let travels_platform_sense = -w.dot(&state.platform.tangent) > 0.0;
    // Frame plane holds t_p on the pulley side; platform pulley on the far side from t_f.
    let frame_side = (state.platform_exit - frame.anchor).dot(&state.frame.contact.radial) > 0.0;
    let platform_side = (platform.anchor - state.frame_exit).dot(&state.platform.contact.radial) > 0.0;
    if travels_frame_sense && travels_platform_sense && frame_side && platform_side {
        Ok(())
    } else {
        Err(PulleyError::Degenerate(
            "swivel pulley solve reached an unphysical branch",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, Unit};
    use proptest::prelude::*;

    const R: f64 = 0.030;
    const FD_STEP: f64 = 1e-6;
    const FD_TOLERANCE: f64 = 1e-7;

    fn v3(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn solve(frame: &FramePulley, e: &Vector3<f64>, platform: Option<&PlatformPulley>) -> CableGeometry {
        match solve_cable(frame, e, platform) {
            Ok(g) => g,
            Err(err) => panic!("solve failed at e = {e:?}: {err}"),
        }
    }

    fn length(frame: &FramePulley, e: &Vector3<f64>, platform: Option<&PlatformPulley>) -> f64 {
        solve(frame, e, platform).total_length
    }

    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        (a - b).abs() <= tolerance
    }

    fn assert_close(a: f64, b: f64, tolerance: f64, what: &str) {
        assert!(close(a, b, tolerance), "{what}: {a} vs {b} (diff {:e})", a - b);
    }

    fn assert_vec_close(a: &Vector3<f64>, b: &Vector3<f64>, tolerance: f64, what: &str) {
        assert!(
            (a - b).amax() <= tolerance,
            "{what}: {a:?} vs {b:?} (diff {:e})",
            (a - b).amax()
        );
    }

    fn rotation(axis: &Vector3<f64>, angle: f64) -> Rotation3<f64> {
        Rotation3::from_axis_angle(&Unit::new_normalize(*axis), angle)
    }

    // ----- seed presets -------------------------------------------------------------------

    /// Planar frame pulleys: left (x < 0) Cw, right Ccw; anchors b = (∓0.04, 0.03).
    fn planar_cables() -> [(FramePulley, Vector3<f64>, Sense); 2] {
        [
            (
                FramePulley::Fixed {
                    centre: v3(-0.283, 0.600, 0.0),
                    radius: R,
                    sense: Sense::Cw,
                },
                v3(-0.040, 0.030, 0.0),
                Sense::Cw,
            ),
            (
                FramePulley::Fixed {
                    centre: v3(0.283, 0.600, 0.0),
                    radius: R,
                    sense: Sense::Ccw,
                },
                v3(0.040, 0.030, 0.0),
                Sense::Ccw,
            ),
        ]
    }

    fn flip(sense: Sense) -> Sense {
        match sense {
            Sense::Cw => Sense::Ccw,
            Sense::Ccw => Sense::Cw,
        }
    }

    fn planar_platform(radius: f64, sense: Sense, phi: f64) -> PlatformPulley {
        PlatformPulley::Fixed {
            radius,
            sense,
            end_angle: -FRAC_PI_2 + phi,
        }
    }

    fn frame_centre(frame: &FramePulley) -> Vector3<f64> {
        match frame {
            FramePulley::Fixed { centre, .. } => *centre,
            FramePulley::Swivel { anchor, .. } => *anchor,
        }
    }

    /// Spatial frame swivel pulleys (anchor a, axis +z, r = 0.03) and platform anchors b.
    fn spatial_cables() -> [(FramePulley, Vector3<f64>); 8] {
        let corners = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)];
        let mut cables = [(
            FramePulley::Swivel {
                anchor: Vector3::zeros(),
                radius: R,
                axis: Vector3::z(),
            },
            Vector3::zeros(),
        ); 8];
        for (corner, (sx, sy)) in corners.iter().enumerate() {
            for (level, (frame_z, anchor_z)) in [(0.600, 0.030), (0.540, -0.030)].iter().enumerate() {
                cables[2 * corner + level] = (
                    FramePulley::Swivel {
                        anchor: v3(sx * 0.283, sy * 0.283, *frame_z),
                        radius: R,
                        axis: Vector3::z(),
                    },
                    v3(sx * 0.045, sy * 0.0225, *anchor_z),
                );
            }
        }
        cables
    }

    fn with_frame_radius(frame: &FramePulley, radius: f64) -> FramePulley {
        match *frame {
            FramePulley::Fixed { centre, sense, .. } => FramePulley::Fixed { centre, radius, sense },
            FramePulley::Swivel { anchor, axis, .. } => FramePulley::Swivel { anchor, radius, axis },
        }
    }

    fn swivel_platform(radius: f64, axis: Vector3<f64>) -> PlatformPulley {
        PlatformPulley::Swivel { radius, axis }
    }

    /// Every supported combination at one pose: frame, platform pulley (world), e_i.
    /// `pose` = platform position p and rotation R (the platform axis is R·(0,0,±1)).
    #[derive(Clone, Copy)]
    struct Case {
        frame: FramePulley,
        platform: Option<PlatformPulley>,
        e: Vector3<f64>,
        p: Vector3<f64>,
        name: &'static str,
    }

    /// The four cases of one cable: no platform pulley, the reflective pulley `same`, the same
    /// with a 25 mm frame pulley (radii 25/30 mm) and the crossed winding `crossed`.
    #[allow(clippy::too_many_arguments)]
    fn push_variants(
        cases: &mut Vec<Case>,
        frame: FramePulley,
        e: Vector3<f64>,
        p: Vector3<f64>,
        same: PlatformPulley,
        crossed: PlatformPulley,
        names: [&'static str; 4],
    ) {
        let variants = [
            (frame, None),
            (frame, Some(same)),
            (with_frame_radius(&frame, 0.025), Some(same)),
            (frame, Some(crossed)),
        ];
        for ((frame, platform), name) in variants.into_iter().zip(names) {
            cases.push(Case {
                frame,
                platform,
                e,
                p,
                name,
            });
        }
    }

    fn planar_cases(p: Vector3<f64>, phi: f64) -> Vec<Case> {
        let rot = rotation(&Vector3::z(), phi);
        let mut cases = Vec::new();
        for (frame, b, sense) in planar_cables() {
            push_variants(
                &mut cases,
                frame,
                p + rot * b,
                p,
                planar_platform(R, sense, phi),
                planar_platform(R, flip(sense), phi),
                [
                    "planar, no platform pulley",
                    "planar reflective",
                    "planar, radii 25/30 mm",
                    "planar, crossed winding",
                ],
            );
        }
        cases
    }

    fn spatial_cases(p: Vector3<f64>, rot: &Rotation3<f64>) -> Vec<Case> {
        let mut cases = Vec::new();
        for (frame, b) in spatial_cables() {
            let up = rot * Vector3::z();
            push_variants(
                &mut cases,
                frame,
                p + rot * b,
                p,
                swivel_platform(R, up),
                swivel_platform(R, -up),
                [
                    "swivel, no platform pulley",
                    "swivel reflective",
                    "swivel, radii 25/30 mm",
                    "swivel, crossed winding",
                ],
            );
        }
        cases
    }

    /// Poses over the preset workspaces.
    fn planar_poses() -> Vec<(Vector3<f64>, f64)> {
        let mut poses = Vec::new();
        for x in [-0.2, -0.07, 0.0, 0.11, 0.2] {
            for y in [0.1, 0.23, 0.3, 0.5] {
                for phi in [0.0, 0.3, -0.2] {
                    poses.push((v3(x, y, 0.0), phi));
                }
            }
        }
        poses
    }

    fn spatial_poses() -> Vec<(Vector3<f64>, Rotation3<f64>)> {
        let mut poses = Vec::new();
        let rotations = [
            rotation(&Vector3::z(), 0.0),
            rotation(&Vector3::z(), 0.4),
            rotation(&v3(1.0, 0.0, 0.0), 0.05),
            rotation(&v3(1.0, -2.0, 0.5), 0.05),
        ];
        for x in [-0.1, 0.0, 0.07] {
            for y in [-0.1, 0.04, 0.1] {
                for z in [0.15, 0.3, 0.45] {
                    for rot in rotations {
                        poses.push((v3(x, y, z), rot));
                    }
                }
            }
        }
        poses
    }

    fn all_cases() -> Vec<Case> {
        let mut cases = Vec::new();
        for (p, phi) in planar_poses() {
            cases.extend(planar_cases(p, phi));
        }
        for (p, rot) in spatial_poses() {
            cases.extend(spatial_cases(p, &rot));
        }
        // A planar cable that would leave a pulley before reaching it has no geometry
        // (`planar_wrap_matches_tangent_reference` checks which); the other cases must solve.
        let before = cases.len();
        cases.retain(|c| {
            !matches!(
                solve_cable(&c.frame, &c.e, c.platform.as_ref()),
                Err(PulleyError::Degenerate(LEAVES_BEFORE_ENTRY | REACHES_PAST_END))
            )
        });
        assert!(
            before - cases.len() <= 2,
            "{} of {before} cases left out",
            before - cases.len()
        );
        cases
    }

    /// The platform pulley moved rigidly with the platform by `angle` about the unit `omega`.
    fn moved_platform(platform: &PlatformPulley, omega: &Vector3<f64>, angle: f64) -> PlatformPulley {
        match *platform {
            PlatformPulley::Fixed {
                radius,
                sense,
                end_angle,
            } => PlatformPulley::Fixed {
                radius,
                sense,
                end_angle: end_angle + angle * omega.z,
            },
            PlatformPulley::Swivel { radius, axis } => PlatformPulley::Swivel {
                radius,
                axis: rotation(omega, angle) * axis,
            },
        }
    }

    /// Swivel angle as the conventions define it: azimuth of `u` about `k` from x̂ (ŷ if k ∥ x̂).
    fn reference_azimuth(k: &Vector3<f64>, u: &Vector3<f64>) -> f64 {
        let x_hat = Vector3::x();
        let r1 = if k.cross(&x_hat).norm() > 1e-9 {
            (x_hat - k * k.dot(&x_hat)).normalize()
        } else {
            Vector3::y()
        };
        let r2 = k.cross(&r1);
        u.dot(&r2).atan2(u.dot(&r1))
    }

    // ----- independent references -----------------------------------------------------------

    /// Swivel frame pulley without platform pulley, written from the conventions (acos form).
    fn reference_single_swivel(
        a: &Vector3<f64>,
        r: f64,
        k: &Vector3<f64>,
        e: &Vector3<f64>,
    ) -> (f64, f64, f64, Vector3<f64>, f64) {
        let orthogonal = (e - a) - k * k.dot(&(e - a));
        let u = orthogonal.normalize();
        let c = a + u * r;
        let d = Vector2::new((e - c).dot(&u), (e - c).dot(k));
        let distance = d.norm();
        let angle = d.y.atan2(d.x) + (r / distance).acos();
        let wrap = (PI - angle).rem_euclid(TAU);
        let free = (distance * distance - r * r).sqrt();
        let exit = c + (u * angle.cos() + k * angle.sin()) * r;
        let swivel = reference_azimuth(k, &u);
        (r * wrap + free, free, wrap, exit, swivel)
    }

    /// Checks the defining conditions of a swivel solution directly in 3-D.
    fn check_swivel_definition(case: &Case, g: &CableGeometry, tolerance: f64) {
        let FramePulley::Swivel {
            anchor: a,
            radius: r_f,
            axis: k_f,
        } = case.frame
        else {
            panic!("not a swivel case")
        };
        let e = case.e;
        let t_f = g.frame_exit;
        let t_p = g.platform_exit;
        let w = t_p - t_f;
        let name = case.name;
        assert_close(w.norm(), g.free_length, tolerance, name);
        assert_vec_close(&g.direction, &(-w / w.norm()), tolerance, name);
        // Frame plane holds k_f and t_p; centre at a + r_f û_f.
        let u_f = ((t_p - a) - k_f * k_f.dot(&(t_p - a))).normalize();
        let c_f = a + u_f * r_f;
        let n_f = (t_f - c_f) / r_f;
        assert_close(n_f.norm(), 1.0, tolerance / r_f, name);
        assert_close(n_f.dot(&k_f.cross(&u_f)), 0.0, tolerance, name);
        assert_close(w.dot(&n_f), 0.0, tolerance, name);
        // Cable travels "cw" in (û_f, k_f): −τ = sinθ û − cosθ k.
        let cw_f = u_f * n_f.dot(&k_f) - k_f * n_f.dot(&u_f);
        assert_close(w.dot(&cw_f), w.norm(), tolerance, name);
        // Rotating a (polar angle π) cw by frame_wrap reaches t_f.
        let back = PI - g.frame_wrap;
        let reached = c_f + (u_f * back.cos() + k_f * back.sin()) * r_f;
        assert_vec_close(&reached, &t_f, tolerance, name);
        assert!((0.0..TAU).contains(&g.frame_wrap));
        assert_close(g.frame_swivel, reference_azimuth(&k_f, &u_f), tolerance, name);
        let mut total = r_f * g.frame_wrap + g.free_length;
        match case.platform {
            None => {
                assert_vec_close(&t_p, &e, tolerance, name);
                assert_eq!(g.platform_wrap, 0.0);
            }
            Some(PlatformPulley::Swivel { radius: r_p, axis: k_p }) => {
                let u_p = ((e - t_f) - k_p * k_p.dot(&(e - t_f))).normalize();
                let c_p = e + u_p * r_p;
                let n_p = (t_p - c_p) / r_p;
                assert_close(n_p.norm(), 1.0, tolerance / r_p, name);
                assert_close(n_p.dot(&k_p.cross(&u_p)), 0.0, tolerance, name);
                assert_close(w.dot(&n_p), 0.0, tolerance, name);
                let cw_p = u_p * n_p.dot(&k_p) - k_p * n_p.dot(&u_p);
                assert_close(w.dot(&cw_p), w.norm(), tolerance, name);
                // Running cw from t_p by platform_wrap reaches e.
                let start = n_p.dot(&k_p).atan2(n_p.dot(&u_p));
                let end = start - g.platform_wrap;
                let reached = c_p + (u_p * end.cos() + k_p * end.sin()) * r_p;
                assert_vec_close(&reached, &e, tolerance, name);
                assert!((0.0..TAU).contains(&g.platform_wrap));
                assert_close(g.platform_swivel, reference_azimuth(&k_p, &u_p), tolerance, name);
                total += r_p * g.platform_wrap;
            }
            Some(PlatformPulley::Fixed { .. }) => panic!("mixed case"),
        }
        assert_close(g.total_length, total, tolerance, name);
    }

    /// Checks the defining conditions of a planar solution.
    fn check_planar_definition(case: &Case, g: &CableGeometry, tolerance: f64) {
        let FramePulley::Fixed {
            centre,
            radius: r_f,
            sense,
        } = case.frame
        else {
            panic!("not a planar case")
        };
        let name = case.name;
        let w = g.platform_exit - g.frame_exit;
        assert_close(w.norm(), g.free_length, tolerance, name);
        assert_vec_close(&g.direction, &(-w / w.norm()), tolerance, name);
        // Travel direction of a circle at outward normal n, sense σ: −σ ẑ×n.
        let travel = |n: &Vector3<f64>, s: Sense| -> Vector3<f64> { v3(n.y, -n.x, 0.0) * s.sign() };
        let n_f = (g.frame_exit - centre) / r_f;
        assert_close(n_f.norm(), 1.0, tolerance / r_f, name);
        assert_close(w.dot(&travel(&n_f, sense)), w.norm(), tolerance, name);
        // Running from the top point by frame_wrap in the sense of travel reaches the exit.
        let angle = FRAC_PI_2 - sense.sign() * g.frame_wrap;
        assert_vec_close(
            &(centre + v3(angle.cos(), angle.sin(), 0.0) * r_f),
            &g.frame_exit,
            tolerance,
            name,
        );
        let mut total = r_f * g.frame_wrap + g.free_length;
        match case.platform {
            None => assert_vec_close(&g.platform_exit, &case.e, tolerance, name),
            Some(PlatformPulley::Fixed {
                radius: r_p,
                sense: s_p,
                end_angle,
            }) => {
                let n_p = (g.platform_exit - case.e) / r_p;
                assert_close(n_p.norm(), 1.0, tolerance / r_p, name);
                assert_close(w.dot(&travel(&n_p, s_p)), w.norm(), tolerance, name);
                let start = n_p.y.atan2(n_p.x);
                let reached = start - s_p.sign() * g.platform_wrap;
                assert_close(
                    (reached - end_angle)
                        .rem_euclid(TAU)
                        .min((end_angle - reached).rem_euclid(TAU)),
                    0.0,
                    tolerance,
                    name,
                );
                total += r_p * g.platform_wrap;
            }
            Some(PlatformPulley::Swivel { .. }) => panic!("mixed case"),
        }
        assert!((0.0..3.0 * FRAC_PI_2).contains(&g.frame_wrap));
        assert!((0.0..3.0 * FRAC_PI_2).contains(&g.platform_wrap));
        assert!(g.total_length >= 0.0 && g.free_length >= 0.0);
        assert_close(g.total_length, total, tolerance, name);
    }

    // ----- hand-derived values --------------------------------------------------------------

    #[test]
    fn planar_cable_straight_below_pulley() {
        let (r, h) = (0.03, 0.4);
        let c = v3(-0.283, 0.6, 0.0);
        let frame = FramePulley::Fixed {
            centre: c,
            radius: r,
            sense: Sense::Cw,
        };
        let g = solve(&frame, &(c + v3(r, -h, 0.0)), None);
        assert_close(g.free_length, h, 1e-15, "free");
        assert_vec_close(&g.direction, &v3(0.0, 1.0, 0.0), 1e-15, "direction");
        assert_vec_close(&g.frame_exit, &(c + v3(r, 0.0, 0.0)), 1e-15, "exit");
        assert_close(g.frame_wrap, FRAC_PI_2, 1e-15, "wrap");
        assert_close(g.total_length, r * FRAC_PI_2 + h, 1e-15, "total");
        assert_vec_close(&g.platform_exit, &(c + v3(r, -h, 0.0)), 0.0, "platform exit");
        assert_eq!((g.platform_wrap, g.frame_swivel, g.platform_swivel), (0.0, 0.0, 0.0));
        // Mirror: Ccw pulley, cable down its left side.
        let frame = FramePulley::Fixed {
            centre: c,
            radius: r,
            sense: Sense::Ccw,
        };
        let g = solve(&frame, &(c + v3(-r, -h, 0.0)), None);
        assert_vec_close(&g.frame_exit, &(c + v3(-r, 0.0, 0.0)), 1e-15, "ccw exit");
        assert_close(g.frame_wrap, FRAC_PI_2, 1e-15, "ccw wrap");
        assert_close(g.free_length, h, 1e-15, "ccw free");
    }

    #[test]
    fn planar_cable_at_45_degrees() {
        let (r, s) = (0.03, 0.3);
        let c = v3(0.1, 0.6, 0.0);
        let travel = v3(1.0, -1.0, 0.0) / 2f64.sqrt();
        let exit = c + v3(1.0, 1.0, 0.0) * (r / 2f64.sqrt());
        let frame = FramePulley::Fixed {
            centre: c,
            radius: r,
            sense: Sense::Cw,
        };
        let g = solve(&frame, &(exit + travel * s), None);
        assert_close(g.free_length, s, 1e-15, "free");
        assert_vec_close(&g.direction, &(-travel), 1e-15, "direction");
        assert_vec_close(&g.frame_exit, &exit, 1e-15, "exit");
        assert_close(g.frame_wrap, PI / 4.0, 1e-15, "wrap");
        assert_close(g.total_length, r * PI / 4.0 + s, 1e-15, "total");
        // Cable rising at 45° to the right from a Cw pulley: the tangent point is at 135°,
        // before the top where the cable reaches the pulley (wrap −π/4): no geometry, where
        // the length r·wrap + free would be 0.03·(−π/4) + s.
        let travel = v3(1.0, 1.0, 0.0) / 2f64.sqrt();
        let exit = c + v3(-1.0, 1.0, 0.0) * (r / 2f64.sqrt());
        assert_eq!(
            solve_cable(&frame, &(exit + travel * s), None),
            Err(PulleyError::Degenerate(LEAVES_BEFORE_ENTRY))
        );
        // The seed's robot at (0.258, 0.6): the right cable's platform point (0.298, 0.63) is
        // above and right of its Ccw pulley at (0.283, 0.6); the length would be −0.0128 m.
        let right = FramePulley::Fixed {
            centre: v3(0.283, 0.6, 0.0),
            radius: r,
            sense: Sense::Ccw,
        };
        assert_eq!(
            solve_cable(&right, &v3(0.298, 0.63, 0.0), None),
            Err(PulleyError::Degenerate(LEAVES_BEFORE_ENTRY))
        );
        // Leaving exactly at the top (the platform point level with it) is a wrap of 0.
        let level = solve(&frame, &(c + v3(0.4, r, 0.0)), None);
        assert_close(level.frame_wrap, 0.0, 1e-15, "level wrap");
        assert_close(level.total_length, 0.4, 1e-15, "level length");
    }

    #[test]
    fn planar_platform_pulley_hand_cases() {
        let h = 0.35;
        let c = v3(-0.2, 0.6, 0.0);
        let frame = |radius| FramePulley::Fixed {
            centre: c,
            radius,
            sense: Sense::Cw,
        };
        // Equal radii and senses: vertical external tangent at x = c.x + r.
        let g = solve(
            &frame(R),
            &(c - v3(0.0, h, 0.0)),
            Some(&planar_platform(R, Sense::Cw, 0.0)),
        );
        assert_close(g.free_length, h, 1e-15, "free");
        assert_vec_close(&g.frame_exit, &(c + v3(R, 0.0, 0.0)), 1e-15, "frame exit");
        assert_vec_close(&g.platform_exit, &(c + v3(R, -h, 0.0)), 1e-15, "platform exit");
        assert_close(g.frame_wrap, FRAC_PI_2, 1e-15, "frame wrap");
        assert_close(g.platform_wrap, FRAC_PI_2, 1e-15, "platform wrap");
        assert_close(g.total_length, R * PI + h, 1e-15, "total");
        // Unequal radii 30/20 mm: platform centre at x = c.x + 10 mm shares the line x = c.x + r_f.
        let g = solve(
            &frame(0.03),
            &(c + v3(0.01, -h, 0.0)),
            Some(&planar_platform(0.02, Sense::Cw, 0.0)),
        );
        assert_close(g.free_length, h, 1e-15, "unequal free");
        assert_vec_close(&g.platform_exit, &(c + v3(0.03, -h, 0.0)), 1e-15, "unequal exit");
        assert_close(g.total_length, 0.05 * FRAC_PI_2 + h, 1e-15, "unequal total");
        // Crossed: Ccw platform pulley to the right, touched on its left side.
        let g = solve(
            &frame(R),
            &(c + v3(2.0 * R, -h, 0.0)),
            Some(&planar_platform(R, Sense::Ccw, 0.0)),
        );
        assert_close(g.free_length, h, 1e-15, "crossed free");
        assert_vec_close(&g.platform_exit, &(c + v3(R, -h, 0.0)), 1e-15, "crossed exit");
        assert_vec_close(&g.direction, &v3(0.0, 1.0, 0.0), 1e-15, "crossed direction");
        assert_close(g.platform_wrap, FRAC_PI_2, 1e-15, "crossed wrap");
        // Platform turned by φ = 0.3: the end point moves with it, the Cw wrap shrinks by φ.
        let g = solve(
            &frame(R),
            &(c - v3(0.0, h, 0.0)),
            Some(&planar_platform(R, Sense::Cw, 0.3)),
        );
        assert_close(g.platform_wrap, FRAC_PI_2 - 0.3, 1e-15, "turned wrap");
    }

    #[test]
    fn swivel_hand_cases() {
        let (r, h, s) = (0.03, 0.3, 0.25);
        let a = v3(0.283, -0.283, 0.6);
        for beta in [0.0, 2.0, -2.5] {
            let u = v3(f64::cos(beta), f64::sin(beta), 0.0);
            let k = Vector3::z();
            let frame = FramePulley::Swivel {
                anchor: a,
                radius: r,
                axis: k,
            };
            // Straight below the outer point of the pulley: half a turn of wrap.
            let g = solve(&frame, &(a + u * (2.0 * r) - k * h), None);
            assert_close(g.free_length, h, 1e-15, "free");
            assert_close(g.frame_wrap, PI, 1e-15, "wrap");
            assert_close(g.total_length, r * PI + h, 1e-15, "total");
            assert_vec_close(&g.frame_exit, &(a + u * (2.0 * r)), 1e-15, "exit");
            assert_vec_close(&g.direction, &k, 1e-15, "direction");
            assert_close(g.frame_swivel, beta, 1e-15, "swivel");
            // Leaving at 45° downwards: exit at polar angle π/4, wrap 3π/4.
            let exit = a + u * r + (u + k) * (r / 2f64.sqrt());
            let travel = (u - k) / 2f64.sqrt();
            let g = solve(&frame, &(exit + travel * s), None);
            assert_close(g.free_length, s, 1e-15, "45 free");
            assert_close(g.frame_wrap, 0.75 * PI, 1e-15, "45 wrap");
            assert_close(g.total_length, r * 0.75 * PI + s, 1e-15, "45 total");
            assert_vec_close(&g.frame_exit, &exit, 1e-15, "45 exit");
            assert_vec_close(&g.direction, &(-travel), 1e-15, "45 direction");
            assert_close(g.frame_swivel, beta, 1e-15, "45 swivel");
        }
        // Axis along x̂: the azimuth reference becomes ŷ; cable enters travelling +x.
        let frame = FramePulley::Swivel {
            anchor: a,
            radius: r,
            axis: Vector3::x(),
        };
        let g = solve(&frame, &(a + v3(-h, 0.0, 2.0 * r)), None);
        assert_close(g.frame_swivel, FRAC_PI_2, 1e-15, "x-axis swivel");
        assert_close(g.frame_wrap, PI, 1e-15, "x-axis wrap");
        assert_vec_close(&g.direction, &Vector3::x(), 1e-15, "x-axis direction");
    }

    #[test]
    fn swivel_pair_parallel_hand_case() {
        // Equal radii, axes +z: free segment = e − a, exits offset by r·n, wraps sum to 2π.
        let a = v3(0.0, 0.0, 0.6);
        let e = a + v3(0.2, 0.0, -0.3);
        let frame = FramePulley::Swivel {
            anchor: a,
            radius: R,
            axis: Vector3::z(),
        };
        let g = solve(&frame, &e, Some(&swivel_platform(R, Vector3::z())));
        let n = v3(0.3, 0.0, 0.2) / 0.13f64.sqrt();
        assert_close(g.free_length, 0.13f64.sqrt(), 1e-15, "free");
        assert_vec_close(&g.frame_exit, &(a + (Vector3::x() + n) * R), 1e-15, "frame exit");
        assert_vec_close(&g.platform_exit, &(e + (Vector3::x() + n) * R), 1e-15, "platform exit");
        let theta = 0.2f64.atan2(0.3);
        assert_close(g.frame_wrap, PI - theta, 1e-15, "frame wrap");
        assert_close(g.platform_wrap, PI + theta, 1e-15, "platform wrap");
        assert_close(g.total_length, 0.13f64.sqrt() + TAU * R, 1e-15, "total");
        assert_close(g.platform_swivel, 0.0, 1e-15, "platform swivel");
    }

    // ----- independent reference and definitions ------------------------------------------

    proptest! {
        #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]
        /// A planar pulley alone against the tangent construction: e at distance d and polar
        /// angle β from the centre has its tangent points at β ± acos(r/d); the cw cable leaves
        /// at θ = β + acos(r/d), the ccw one at β − acos(r/d). Its wrap from the top is
        /// σ(π/2 − θ) in [−π/2, 3π/2): ≥ 0 is the geometry, < 0 has none. Lengths are never < 0.
        #[test]
        fn planar_wrap_matches_tangent_reference(
            cx in -1.0f64..1.0, cy in -1.0f64..1.0,
            ex in -0.5f64..0.5, ey in -0.5f64..0.5,
            r in 0.005f64..0.05, cw in proptest::bool::ANY,
        ) {
            let c = v3(cx, cy, 0.0);
            let e = c + v3(ex, ey, 0.0);
            let d = (e - c).norm();
            prop_assume!(d > 1.01 * r);
            let sense = if cw { Sense::Cw } else { Sense::Ccw };
            let beta = ey.atan2(ex);
            let theta = beta + sense.sign() * (r / d).acos();
            let wrap = (sense.sign() * (FRAC_PI_2 - theta) + FRAC_PI_2).rem_euclid(TAU) - FRAC_PI_2;
            prop_assume!(wrap.abs() > 1e-9);
            let frame = FramePulley::Fixed { centre: c, radius: r, sense };
            match solve_cable(&frame, &e, None) {
                Ok(g) => {
                    prop_assert!(wrap > 0.0, "solved a cable with reference wrap {wrap}");
                    prop_assert!(close(g.frame_wrap, wrap, 1e-12));
                    prop_assert!(close(g.free_length, (d * d - r * r).sqrt(), 1e-13));
                    prop_assert!(close(g.total_length, r * wrap + (d * d - r * r).sqrt(), 1e-13));
                    prop_assert!(g.total_length >= 0.0);
                }
                Err(err) => {
                    prop_assert!(wrap < 0.0, "reference wrap {wrap}, got {err}");
                    prop_assert_eq!(err, PulleyError::Degenerate(LEAVES_BEFORE_ENTRY));
                }
            }
        }

        /// Every solved planar cable, with or without a platform pulley, has wraps ≥ 0 and a
        /// length ≥ 0 (`planar_cable_at_45_degrees` has both outcomes by hand).
        #[test]
        fn planar_lengths_are_never_negative(
            x in -0.35f64..0.35, y in -0.2f64..0.7, phi in -1.0f64..1.0,
            radius in 0.02f64..0.04, crossed in proptest::bool::ANY,
        ) {
            let rot = rotation(&Vector3::z(), phi);
            for (frame, b, sense) in planar_cables() {
                let e = v3(x, y, 0.0) + rot * b;
                let platform_sense = if crossed { flip(sense) } else { sense };
                for platform in [None, Some(planar_platform(radius, platform_sense, phi))] {
                    if let Ok(g) = solve_cable(&frame, &e, platform.as_ref()) {
                        prop_assert!(g.frame_wrap >= 0.0 && g.platform_wrap >= 0.0);
                        prop_assert!(g.free_length >= 0.0 && g.total_length >= 0.0);
                    }
                }
            }
        }

        #[test]
        fn single_swivel_matches_acos_reference(
            ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
            ex in -0.5f64..0.5, ey in -0.5f64..0.5, ez in -0.5f64..0.5,
            r in 0.005f64..0.05,
        ) {
            let k = v3(ax, ay, az);
            prop_assume!(k.norm() > 0.1);
            let k = k.normalize();
            let a = v3(0.1, -0.2, 0.6);
            let e = a + v3(ex, ey, ez);
            let orthogonal = (e - a) - k * k.dot(&(e - a));
            prop_assume!(orthogonal.norm() > 2.5 * r);
            let frame = FramePulley::Swivel { anchor: a, radius: r, axis: k };
            let g = solve(&frame, &e, None);
            let (total, free, wrap, exit, swivel) = reference_single_swivel(&a, r, &k, &e);
            prop_assert!(close(g.total_length, total, 1e-13));
            prop_assert!(close(g.free_length, free, 1e-13));
            prop_assert!(close(g.frame_wrap, wrap, 1e-11));
            prop_assert!((g.frame_exit - exit).amax() < 1e-13);
            prop_assert!(close(g.frame_swivel, swivel, 1e-12));
            let case = Case { frame, platform: None, e, p: e, name: "random single swivel" };
            check_swivel_definition(&case, &g, 1e-12);
        }
    }

    #[test]
    fn all_cases_satisfy_their_definitions() {
        for case in all_cases() {
            let g = solve(&case.frame, &case.e, case.platform.as_ref());
            match case.frame {
                FramePulley::Fixed { .. } => check_planar_definition(&case, &g, 1e-12),
                FramePulley::Swivel { .. } => check_swivel_definition(&case, &g, 1e-12),
            }
        }
    }

    // ----- derivatives ------------------------------------------------------------------------

    #[test]
    fn length_gradient_is_minus_direction() {
        for case in all_cases() {
            let g = solve(&case.frame, &case.e, case.platform.as_ref());
            let planar = matches!(case.frame, FramePulley::Fixed { .. });
            let axes: &[Vector3<f64>] = if planar {
                &[Vector3::x(), Vector3::y()]
            } else {
                &[Vector3::x(), Vector3::y(), Vector3::z()]
            };
            for axis in axes {
                let step = axis * FD_STEP;
                let plus = length(&case.frame, &(case.e + step), case.platform.as_ref());
                let minus = length(&case.frame, &(case.e - step), case.platform.as_ref());
                let derivative = (plus - minus) / (2.0 * FD_STEP);
                assert_close(derivative, -g.direction.dot(axis), FD_TOLERANCE, case.name);
            }
        }
    }

    #[test]
    fn length_moment_matches_platform_exit_moment() {
        for case in all_cases() {
            let g = solve(&case.frame, &case.e, case.platform.as_ref());
            let moment = (g.platform_exit - case.p).cross(&g.direction);
            let omegas: Vec<Vector3<f64>> = match case.platform {
                // Planar: rotation about z (the end point rotates too).
                _ if matches!(case.frame, FramePulley::Fixed { .. }) => vec![Vector3::z()],
                // Swivel: about the platform axis, and tilting rotations (Newton path).
                Some(PlatformPulley::Swivel { axis, .. }) => {
                    vec![axis, Vector3::x(), Vector3::y(), v3(0.3, -0.5, 0.8).normalize()]
                }
                _ => vec![Vector3::z(), Vector3::x()],
            };
            for omega in omegas {
                let lengths = [FD_STEP, -FD_STEP].map(|angle| {
                    let e = case.p + rotation(&omega, angle) * (case.e - case.p);
                    let platform = case.platform.map(|pl| moved_platform(&pl, &omega, angle));
                    length(&case.frame, &e, platform.as_ref())
                });
                let derivative = (lengths[0] - lengths[1]) / (2.0 * FD_STEP);
                assert_close(derivative, -moment.dot(&omega), FD_TOLERANCE, case.name);
            }
        }
    }

    #[test]
    fn newton_jacobian_matches_finite_differences() {
        let (frame, b) = spatial_cables()[3];
        let FramePulley::Swivel { anchor, radius, axis } = frame else {
            unreachable!()
        };
        let frame = SwivelAxis::new(anchor, radius, axis);
        let tilt = rotation(&v3(1.0, 0.4, 0.0), 0.3);
        let platform = SwivelAxis::new(v3(0.05, 0.02, 0.3) + tilt * b, 0.02, tilt * Vector3::z());
        let x = Vector4::new(0.7, 0.4, -2.0, -0.6);
        let (_, jacobian) = pair_residual(&frame, &platform, &x);
        let h = 1e-7;
        for column in 0..4 {
            let mut step = Vector4::zeros();
            step[column] = h;
            let (plus, _) = pair_residual(&frame, &platform, &(x + step));
            let (minus, _) = pair_residual(&frame, &platform, &(x - step));
            let numeric = (plus - minus) / (2.0 * h);
            for row in 0..4 {
                assert_close(jacobian[(row, column)], numeric[row], 1e-8, "jacobian");
            }
        }
    }

    // ----- continuity -----------------------------------------------------------------------

    /// Platform point and pulley for a platform position on a path.
    type PlatformAlongPath<'a> = dyn Fn(&Vector3<f64>) -> (Vector3<f64>, Option<PlatformPulley>) + 'a;

    /// Total length is 1-Lipschitz in e (|∂L/∂e| = 1): a 2π wrap jump (≈ 0.19 m) cannot hide.
    fn check_path_continuity(
        frame: &FramePulley,
        platform_at: &PlatformAlongPath<'_>,
        start: Vector3<f64>,
        end: Vector3<f64>,
        name: &str,
    ) {
        let steps = 400;
        let mut previous: Option<(Vector3<f64>, CableGeometry)> = None;
        for i in 0..=steps {
            let p = start + (end - start) * (i as f64 / steps as f64);
            let (e, platform) = platform_at(&p);
            let g = solve(frame, &e, platform.as_ref());
            if let Some((e0, g0)) = previous {
                let moved = (e - e0).norm();
                assert!(
                    (g.total_length - g0.total_length).abs() <= moved * (1.0 + 1e-6) + 1e-12,
                    "{name}: length jump at {p:?}"
                );
                assert!((g.frame_wrap - g0.frame_wrap).abs() < 0.05, "{name}: frame wrap jump");
                assert!(
                    (g.platform_wrap - g0.platform_wrap).abs() < 0.05,
                    "{name}: platform wrap jump"
                );
            }
            previous = Some((e, g));
        }
    }

    #[test]
    fn total_length_is_continuous_across_workspaces() {
        let planar_corners = [
            v3(-0.2, 0.1, 0.0),
            v3(0.2, 0.1, 0.0),
            v3(0.2, 0.5, 0.0),
            v3(-0.2, 0.5, 0.0),
        ];
        let spatial_corners = [
            v3(-0.1, -0.1, 0.15),
            v3(0.1, -0.1, 0.45),
            v3(0.1, 0.1, 0.15),
            v3(-0.1, 0.1, 0.45),
            v3(-0.1, -0.1, 0.45),
        ];
        for (frame, b, sense) in planar_cables() {
            for platform in [
                None,
                Some(planar_platform(R, sense, 0.0)),
                Some(planar_platform(R, flip(sense), 0.0)),
            ] {
                let at = |p: &Vector3<f64>| (p + b, platform);
                for i in 0..4 {
                    for j in i + 1..4 {
                        check_path_continuity(&frame, &at, planar_corners[i], planar_corners[j], "planar");
                    }
                }
            }
        }
        for (frame, b) in spatial_cables() {
            for (tilt, sign) in [(0.0, 1.0), (0.05, 1.0), (0.0, -1.0), (0.05, -1.0)] {
                for with_pulley in [false, true] {
                    let at = |p: &Vector3<f64>| {
                        // The platform also turns about z and tilts along the path.
                        let rot =
                            rotation(&v3(1.0, 1.0, 0.0), tilt * (p.z - 0.2) / 0.3) * rotation(&Vector3::z(), 2.0 * p.x);
                        let platform = with_pulley.then(|| swivel_platform(R, rot * Vector3::z() * sign));
                        (p + rot * b, platform)
                    };
                    for i in 0..5 {
                        for j in i + 1..5 {
                            check_path_continuity(&frame, &at, spatial_corners[i], spatial_corners[j], "spatial");
                        }
                    }
                }
            }
        }
    }

    // ----- reflective equivalence ---------------------------------------------------------

    proptest! {
        #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]
        #[test]
        fn planar_reflective_equivalence(
            x in -0.2f64..0.2, y in 0.1f64..0.5, x2 in -0.2f64..0.2, y2 in 0.1f64..0.5,
        ) {
            for (frame, b, sense) in planar_cables() {
                let a = frame_centre(&frame);
                let platform = planar_platform(R, sense, 0.0);
                let mut offsets = [0.0; 2];
                for (slot, p) in [v3(x, y, 0.0), v3(x2, y2, 0.0)].iter().enumerate() {
                    let e = p + b;
                    let g = solve(&frame, &e, Some(&platform));
                    let point = (a - e).norm();
                    prop_assert!(close(g.free_length, point, 1e-12));
                    prop_assert!((g.direction - (a - e) / point).amax() < 1e-12);
                    offsets[slot] = g.total_length - point;
                }
                prop_assert!(close(offsets[0], offsets[1], 1e-12));
                prop_assert!(close(offsets[0], PI * R, 1e-12));
            }
        }

        #[test]
        fn spatial_reflective_equivalence(
            x in -0.1f64..0.1, y in -0.1f64..0.1, z in 0.15f64..0.45, phi in -0.6f64..0.6,
            x2 in -0.1f64..0.1, y2 in -0.1f64..0.1, z2 in 0.15f64..0.45, phi2 in -0.6f64..0.6,
        ) {
            for (frame, b) in spatial_cables() {
                let a = frame_centre(&frame);
                let platform = swivel_platform(R, Vector3::z());
                let mut offsets = [0.0; 2];
                for (slot, (p, angle)) in [(v3(x, y, z), phi), (v3(x2, y2, z2), phi2)].iter().enumerate() {
                    let e = p + rotation(&Vector3::z(), *angle) * b;
                    let g = solve(&frame, &e, Some(&platform));
                    let point = (a - e).norm();
                    prop_assert!(close(g.free_length, point, 1e-12));
                    prop_assert!((g.direction - (a - e) / point).amax() < 1e-12);
                    offsets[slot] = g.total_length - point;
                }
                prop_assert!(close(offsets[0], offsets[1], 1e-12));
                prop_assert!(close(offsets[0], TAU * R, 1e-12));
            }
        }
    }

    /// Spread of total_length − |a − e| over the preset workspace.
    fn offset_spread(cases: &[Case]) -> f64 {
        let offsets: Vec<f64> = cases
            .iter()
            .map(|case| {
                let g = solve(&case.frame, &case.e, case.platform.as_ref());
                g.total_length - (frame_centre(&case.frame) - case.e).norm()
            })
            .collect();
        let max = offsets.iter().cloned().fold(f64::MIN, f64::max);
        let min = offsets.iter().cloned().fold(f64::MAX, f64::min);
        max - min
    }

    #[test]
    fn broken_reflective_conditions_break_the_constant() {
        let planar_points: Vec<Vector3<f64>> = planar_poses().iter().map(|(p, _)| *p).collect();
        let spatial_points: Vec<Vector3<f64>> = spatial_poses().iter().map(|(p, _)| *p).collect();
        let unrotated = rotation(&Vector3::z(), 0.0);
        for variant in ["planar reflective", "planar, radii 25/30 mm", "planar, crossed winding"] {
            for cable in 0..2 {
                let cases: Vec<Case> = planar_points
                    .iter()
                    .map(|p| planar_cases(*p, 0.0))
                    .map(|cases| cases.into_iter().filter(|c| c.name == variant).nth(cable).unwrap())
                    .collect();
                let spread = offset_spread(&cases);
                if variant == "planar reflective" {
                    assert!(spread < 1e-12, "{variant}: spread {spread:e}");
                } else {
                    assert!(spread > 1e-5, "{variant}: spread {spread:e}");
                }
            }
        }
        for variant in ["swivel reflective", "swivel, radii 25/30 mm", "swivel, crossed winding"] {
            for cable in 0..8 {
                let cases: Vec<Case> = spatial_points
                    .iter()
                    .map(|p| spatial_cases(*p, &unrotated))
                    .map(|cases| cases.into_iter().filter(|c| c.name == variant).nth(cable).unwrap())
                    .collect();
                let spread = offset_spread(&cases);
                if variant == "swivel reflective" {
                    assert!(spread < 1e-12, "{variant}: spread {spread:e}");
                } else {
                    assert!(spread > 1e-5, "{variant}: spread {spread:e}");
                }
            }
        }
    }

    // ----- tilted platform axis (Newton) --------------------------------------------------

    #[test]
    fn small_tilt_is_first_order_close_to_parallel() {
        let p = v3(0.03, -0.05, 0.28);
        for (frame, b) in spatial_cables() {
            for sign in [1.0, -1.0] {
                for tilt_axis in [Vector3::x(), Vector3::y(), v3(1.0, 1.0, 0.0)] {
                    let e = p + b;
                    let flat = solve(&frame, &e, Some(&swivel_platform(R, Vector3::z() * sign)));
                    let platform_moment = (flat.platform_exit - e).cross(&flat.direction);
                    for tilt in [1e-4, 1e-6] {
                        let rot = rotation(&tilt_axis, tilt);
                        let tilted = solve(&frame, &e, Some(&swivel_platform(R, rot * Vector3::z() * sign)));
                        // First-order prediction: tilting about e rotates the pulley rigidly.
                        let predicted = -platform_moment.dot(&tilt_axis.normalize()) * tilt;
                        let change = tilted.total_length - flat.total_length;
                        assert!(
                            (change - predicted).abs() <= 10.0 * R * tilt * tilt + 1e-14,
                            "tilt {tilt}: change {change:e} vs {predicted:e}"
                        );
                        assert!(predicted.abs() <= 2.0 * R * tilt);
                        assert_vec_close(&tilted.platform_exit, &flat.platform_exit, 3.0 * R * tilt, "exit");
                        assert_vec_close(&tilted.frame_exit, &flat.frame_exit, 3.0 * R * tilt, "frame exit");
                        assert_vec_close(&tilted.direction, &flat.direction, 3.0 * tilt, "direction");
                        assert_close(tilted.platform_swivel, flat.platform_swivel, 10.0 * tilt, "swivel");
                    }
                }
            }
        }
    }

    #[test]
    fn newton_agrees_with_closed_form_for_parallel_axes() {
        for (p, _) in spatial_poses().iter().step_by(4) {
            for (frame, b) in spatial_cables() {
                for (sign, platform_radius) in [(1.0, R), (1.0, 0.02), (-1.0, R)] {
                    let FramePulley::Swivel { anchor, radius, axis } = frame else {
                        unreachable!()
                    };
                    let frame_axis = SwivelAxis::new(anchor, radius, axis);
                    let e = p + b;
                    let platform = SwivelAxis::new(e, platform_radius, axis * sign);
                    let closed = solve(&frame, &e, Some(&swivel_platform(platform_radius, axis * sign)));
                    let coplanar = solve_pair_coplanar(&frame_axis, &e, platform_radius, sign).unwrap();
                    let start = newton_start(&frame_axis, &platform, &coplanar).unwrap()
                        + Vector4::new(0.05, -0.04, 0.03, 0.06);
                    let (x, iterations) =
                        solve_pair_newton(&frame_axis, &platform, start, NEWTON_MAX_ITERATIONS).unwrap();
                    assert!(iterations > 0);
                    let state = PairState::new(&frame_axis, &platform, &x);
                    assert_vec_close(&state.frame_exit, &closed.frame_exit, 1e-13, "frame exit");
                    assert_vec_close(&state.platform_exit, &closed.platform_exit, 1e-13, "platform exit");
                    assert_close(x.x, closed.frame_swivel, 1e-12, "frame swivel");
                    assert_close(
                        (x.z - closed.platform_swivel + PI).rem_euclid(TAU) - PI,
                        0.0,
                        1e-12,
                        "platform swivel",
                    );
                }
            }
        }
    }

    #[test]
    fn large_tilt_converges_in_few_iterations() {
        for (p, rot) in spatial_poses() {
            for (frame, b) in spatial_cables() {
                let FramePulley::Swivel { anchor, radius, axis } = frame else {
                    unreachable!()
                };
                let e = p + rot * b;
                let k_p = rot * Vector3::z();
                if k_p.cross(&axis).norm() <= PARALLEL_AXES_TOLERANCE {
                    continue;
                }
                let frame_axis = SwivelAxis::new(anchor, radius, axis);
                let platform = SwivelAxis::new(e, R, k_p);
                let coplanar = solve_pair_coplanar(&frame_axis, &e, R, 1.0).unwrap();
                let start = newton_start(&frame_axis, &platform, &coplanar).unwrap();
                let (_, iterations) = solve_pair_newton(&frame_axis, &platform, start, NEWTON_MAX_ITERATIONS).unwrap();
                assert!(iterations <= 6, "{iterations} iterations");
            }
        }
    }

    #[test]
    fn newton_reports_non_convergence() {
        let (frame, b) = spatial_cables()[0];
        let FramePulley::Swivel { anchor, radius, axis } = frame else {
            unreachable!()
        };
        let frame_axis = SwivelAxis::new(anchor, radius, axis);
        let e = v3(0.0, 0.0, 0.3) + b;
        let platform = SwivelAxis::new(e, R, rotation(&Vector3::x(), 0.05) * Vector3::z());
        let coplanar = solve_pair_coplanar(&frame_axis, &e, R, 1.0).unwrap();
        let start = newton_start(&frame_axis, &platform, &coplanar).unwrap() + Vector4::repeat(0.2);
        match solve_pair_newton(&frame_axis, &platform, start, 1) {
            Err(PulleyError::NotConverged {
                iterations: 1,
                residual,
            }) => assert!(residual > NEWTON_TOLERANCE),
            other => panic!("expected NotConverged, got {other:?}"),
        }
        // Non-finite iterates are reported, not propagated.
        let result = solve_pair_newton(&frame_axis, &platform, Vector4::repeat(f64::NAN), 5);
        assert!(
            matches!(result, Err(PulleyError::NotConverged { iterations: 0, .. })),
            "{result:?}"
        );
    }

    // ----- errors -----------------------------------------------------------------------------

    #[test]
    fn errors_are_reported() {
        let (planar, _, sense) = planar_cables()[0];
        let c = frame_centre(&planar);
        match solve_cable(&planar, &(c + v3(0.01, -0.02, 0.0)), None) {
            Err(PulleyError::InsidePulley { distance, radius }) => {
                assert_close(distance, 0.05f64.hypot(0.0).min(0.01f64.hypot(0.02)), 1e-15, "distance");
                assert_eq!(radius, R);
            }
            other => panic!("expected InsidePulley, got {other:?}"),
        }
        // Crossed platform pulley overlapping the frame pulley: |Δ| ≤ r_f + r_p.
        let crossed = planar_platform(R, flip(sense), 0.0);
        assert!(matches!(
            solve_cable(&planar, &(c + v3(0.05, -0.01, 0.0)), Some(&crossed)),
            Err(PulleyError::InsidePulley { .. })
        ));
        assert!(matches!(
            solve_cable(&planar, &v3(0.0, 0.3, 0.1), None),
            Err(PulleyError::Degenerate(_))
        ));
        let (spatial, _) = spatial_cables()[0];
        let a = frame_centre(&spatial);
        for platform in [None, Some(swivel_platform(R, Vector3::z()))] {
            assert!(matches!(
                solve_cable(&spatial, &(a - v3(0.0, 0.0, 0.3)), platform.as_ref()),
                Err(PulleyError::Degenerate(_))
            ));
        }
        match solve_cable(&spatial, &(a + v3(0.03, 0.0, -0.01)), None) {
            Err(PulleyError::InsidePulley { distance, radius }) => {
                assert_close(distance, 0.01, 1e-15, "distance");
                assert_eq!(radius, R);
            }
            other => panic!("expected InsidePulley, got {other:?}"),
        }
        let nan_frame = FramePulley::Swivel {
            anchor: a,
            radius: f64::NAN,
            axis: Vector3::z(),
        };
        let e = v3(0.0, 0.0, 0.3);
        assert!(matches!(
            solve_cable(&nan_frame, &e, None),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&with_frame_radius(&planar, f64::NAN), &e, None),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&with_frame_radius(&planar, -0.01), &e, None),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&spatial, &e, Some(&swivel_platform(f64::NAN, Vector3::z()))),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&spatial, &e, Some(&swivel_platform(R, v3(0.0, 0.0, 1.1)))),
            Err(PulleyError::InvalidInput(_))
        ));
        let bad_axis = FramePulley::Swivel {
            anchor: a,
            radius: R,
            axis: v3(0.0, 0.5, 0.5),
        };
        assert!(matches!(
            solve_cable(&bad_axis, &e, None),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&spatial, &v3(f64::NAN, 0.0, 0.3), None),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(
                &planar,
                &v3(0.0, 0.3, 0.0),
                Some(&planar_platform(R, sense, f64::INFINITY))
            ),
            Err(PulleyError::InvalidInput(_))
        ));
        // Mixed combinations.
        assert!(matches!(
            solve_cable(&planar, &v3(0.0, 0.3, 0.0), Some(&swivel_platform(R, Vector3::z()))),
            Err(PulleyError::InvalidInput(_))
        ));
        assert!(matches!(
            solve_cable(&spatial, &e, Some(&planar_platform(R, sense, 0.0))),
            Err(PulleyError::InvalidInput(_))
        ));
        // Frame exit beyond the platform axis (platform almost under the frame pulley).
        assert!(matches!(
            solve_cable(
                &spatial,
                &(a + v3(0.02, 0.0, -0.3)),
                Some(&swivel_platform(R, Vector3::z()))
            ),
            Err(PulleyError::Degenerate(_))
        ));
    }

    #[test]
    fn error_messages_carry_the_numbers() {
        let text = PulleyError::InsidePulley {
            distance: 0.0125,
            radius: 0.03,
        }
        .to_string();
        assert!(text.contains("0.0125") && text.contains("0.03"), "{text}");
        let text = PulleyError::NotConverged {
            iterations: 50,
            residual: 2.5e-9,
        }
        .to_string();
        assert!(text.contains("50") && text.contains("2.5e-9"), "{text}");
        assert!(PulleyError::Degenerate("on axis").to_string().contains("on axis"));
        assert!(PulleyError::InvalidInput("NaN radius")
            .to_string()
            .contains("NaN radius"));
    }
}
