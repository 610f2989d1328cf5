//! Planar (Fixed) pulleys: common tangents of circles in the x-y plane.

use super::*;

pub(super) struct PlanarCircle {
    pub(super) centre: Vector3<f64>,
    pub(super) radius: f64,
    pub(super) sign: f64,
}

pub(super) fn solve_planar(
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
