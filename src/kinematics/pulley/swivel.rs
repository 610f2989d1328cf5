//! Swivel pulleys: closed form for (anti)parallel axes, damped Newton otherwise.

use super::*;

/// A swivel pulley: anchor on its axis, radius, unit axis and a fixed azimuth reference.
#[derive(Clone, Copy)]
pub(super) struct SwivelAxis {
    pub(super) anchor: Vector3<f64>,
    pub(super) radius: f64,
    pub(super) axis: Vector3<f64>,
    /// r1 = unit(x̂ − (x̂·k)k), or the same with ŷ when k is (nearly) along x̂.
    pub(super) reference: Vector3<f64>,
    /// r2 = k × r1.
    pub(super) reference_normal: Vector3<f64>,
}

/// Where the cable touches one swivel pulley.
#[derive(Clone, Copy)]
pub(super) struct SwivelContact {
    /// Unit radial direction û (anchor → centre), orthogonal to the axis.
    pub(super) radial: Vector3<f64>,
    /// Unit outward normal of the pulley circle at the tangent point.
    pub(super) normal: Vector3<f64>,
}

impl SwivelAxis {
    pub(super) fn new(anchor: Vector3<f64>, radius: f64, axis: Vector3<f64>) -> Self {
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

    pub(super) fn azimuth(&self, radial: &Vector3<f64>) -> f64 {
        radial.dot(&self.reference_normal).atan2(radial.dot(&self.reference))
    }

    pub(super) fn radial_at(&self, swivel: f64) -> Vector3<f64> {
        let (sin, cos) = swivel.sin_cos();
        self.reference * cos + self.reference_normal * sin
    }

    /// Unit component of `v` orthogonal to the axis; None when `v` is (nearly) along the axis.
    pub(super) fn radial_toward(&self, v: &Vector3<f64>) -> Option<Vector3<f64>> {
        let orthogonal = v - self.axis * self.axis.dot(v);
        let norm = orthogonal.norm();
        if norm > ON_AXIS_TOLERANCE * v.norm() && norm.is_finite() {
            Some(orthogonal / norm)
        } else {
            None
        }
    }

    /// Polar angle of the contact normal in the pulley plane (x' along û, y' along k).
    pub(super) fn contact_angle(&self, contact: &SwivelContact) -> f64 {
        contact
            .normal
            .dot(&self.axis)
            .atan2(contact.normal.dot(&contact.radial))
    }

    pub(super) fn exit_point(&self, contact: &SwivelContact) -> Vector3<f64> {
        self.anchor + (contact.radial + contact.normal) * self.radius
    }
}

/// Frame swivel pulley alone: the cable runs from the tangent point straight to e.
pub(super) fn solve_swivel_single(
    frame: &SwivelAxis,
    platform_point: &Vector3<f64>,
) -> Result<CableGeometry, PulleyError> {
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
pub(super) struct CoplanarTangent {
    pub(super) free_length: f64,
    pub(super) travel: Vector2<f64>,
    pub(super) frame_normal: Vector2<f64>,
    pub(super) platform_normal: Vector2<f64>,
}

pub(super) fn coplanar_tangent(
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
pub(super) fn assemble_swivel(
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
pub(super) struct CoplanarPair {
    pub(super) frame_contact: SwivelContact,
    /// Platform normal in the common plane (its radial direction is the frame's û).
    pub(super) platform_normal: Vector3<f64>,
    pub(super) free_length: f64,
    pub(super) direction: Vector3<f64>,
}

pub(super) fn solve_pair_coplanar(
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
pub(super) fn solve_swivel_pair(frame: &SwivelAxis, platform: &SwivelAxis) -> Result<CableGeometry, PulleyError> {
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
pub(super) fn newton_start(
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
pub(super) struct PulleyState {
    pub(super) contact: SwivelContact,
    /// k × û: normal of the pulley plane.
    pub(super) plane_normal: Vector3<f64>,
    /// ∂normal/∂angle: tangent of the circle in the direction of increasing angle.
    pub(super) tangent: Vector3<f64>,
    /// r (1 + cos θ): |∂t/∂swivel|, the exit point's moment arm about the axis.
    pub(super) swivel_arm: f64,
    pub(super) cos_angle: f64,
}

impl PulleyState {
    pub(super) fn new(pulley: &SwivelAxis, swivel: f64, angle: f64) -> Self {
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

pub(super) struct PairState {
    pub(super) frame: PulleyState,
    pub(super) platform: PulleyState,
    pub(super) frame_exit: Vector3<f64>,
    pub(super) platform_exit: Vector3<f64>,
}

impl PairState {
    pub(super) fn new(frame: &SwivelAxis, platform: &SwivelAxis, unknowns: &Vector4<f64>) -> Self {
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
pub(super) fn pair_residual(
    frame: &SwivelAxis,
    platform: &SwivelAxis,
    unknowns: &Vector4<f64>,
) -> (Vector4<f64>, Matrix4<f64>) {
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
pub(super) fn solve_pair_newton(
    frame: &SwivelAxis,
    platform: &SwivelAxis,
    start: Vector4<f64>,
    max_iterations: usize,
) -> Result<(Vector4<f64>, usize), PulleyError> {
    // Relative to the geometry's size (where its coordinates round), so that a scaled robot
    // converges alike.
    let size = [
        frame.anchor.norm(),
        platform.anchor.norm(),
        frame.radius,
        platform.radius,
    ]
    .into_iter()
    .fold((platform.anchor - frame.anchor).norm(), f64::max);
    let tolerance = NEWTON_TOLERANCE * size;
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
pub(super) fn check_pair_branch(
    frame: &SwivelAxis,
    platform: &SwivelAxis,
    state: &PairState,
) -> Result<(), PulleyError> {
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
