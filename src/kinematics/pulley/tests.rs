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

/// One swivel pulley's arc: its plane holds `axis` and `centre_side`, whose part normal to the
/// axis points from `contact` to the centre; the cable leaves the pulley at `exit`.
struct SwivelArc {
    contact: Vector3<f64>,
    centre_side: Vector3<f64>,
    exit: Vector3<f64>,
    axis: Vector3<f64>,
    radius: f64,
    wrap: f64,
    swivel: f64,
}

impl SwivelArc {
    /// Checks the exit point, the tangency of the free segment `w`, its sense of travel, the
    /// wrap's range and the swivel angle; returns the in-plane direction û and the centre.
    fn check(&self, w: &Vector3<f64>, tolerance: f64, name: &str) -> (Vector3<f64>, Vector3<f64>) {
        let (k, r) = (self.axis, self.radius);
        // Centre at contact + r û.
        let d = self.centre_side;
        let u = (d - k * k.dot(&d)).normalize();
        let c = self.contact + u * r;
        let n = (self.exit - c) / r;
        assert_close(n.norm(), 1.0, tolerance / r, name);
        assert_close(n.dot(&k.cross(&u)), 0.0, tolerance, name);
        assert_close(w.dot(&n), 0.0, tolerance, name);
        // Cable travels "cw" in (û, k): −τ = sinθ û − cosθ k.
        let cw = u * n.dot(&k) - k * n.dot(&u);
        assert_close(w.dot(&cw), w.norm(), tolerance, name);
        assert!((0.0..TAU).contains(&self.wrap));
        assert_close(self.swivel, reference_azimuth(&k, &u), tolerance, name);
        (u, c)
    }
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
    let arc = SwivelArc {
        contact: a,
        centre_side: t_p - a,
        exit: t_f,
        axis: k_f,
        radius: r_f,
        wrap: g.frame_wrap,
        swivel: g.frame_swivel,
    };
    let (u_f, c_f) = arc.check(&w, tolerance, name);
    // Rotating a (polar angle π) cw by frame_wrap reaches t_f.
    let back = PI - g.frame_wrap;
    let reached = c_f + (u_f * back.cos() + k_f * back.sin()) * r_f;
    assert_vec_close(&reached, &t_f, tolerance, name);
    let mut total = r_f * g.frame_wrap + g.free_length;
    match case.platform {
        None => {
            assert_vec_close(&t_p, &e, tolerance, name);
            assert_eq!(g.platform_wrap, 0.0);
        }
        Some(PlatformPulley::Swivel { radius: r_p, axis: k_p }) => {
            let arc = SwivelArc {
                contact: e,
                centre_side: e - t_f,
                exit: t_p,
                axis: k_p,
                radius: r_p,
                wrap: g.platform_wrap,
                swivel: g.platform_swivel,
            };
            let (u_p, c_p) = arc.check(&w, tolerance, name);
            // Running cw from t_p by platform_wrap reaches e.
            let n_p = (t_p - c_p) / r_p;
            let start = n_p.dot(&k_p).atan2(n_p.dot(&u_p));
            let end = start - g.platform_wrap;
            let reached = c_p + (u_p * end.cos() + k_p * end.sin()) * r_p;
            assert_vec_close(&reached, &e, tolerance, name);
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

/// A reflective pair (frame and platform pulleys of one radius and sense): the free segment
/// runs centre to centre, and the wrapped length adds the same `offset` at both `exits`.
fn check_reflective(
    frame: &FramePulley,
    platform: &PlatformPulley,
    exits: [Vector3<f64>; 2],
    offset: f64,
) -> Result<(), TestCaseError> {
    let a = frame_centre(frame);
    let mut offsets = [0.0; 2];
    for (slot, e) in exits.iter().enumerate() {
        let g = solve(frame, e, Some(platform));
        let point = (a - e).norm();
        prop_assert!(close(g.free_length, point, 1e-12));
        prop_assert!((g.direction - (a - e) / point).amax() < 1e-12);
        offsets[slot] = g.total_length - point;
    }
    prop_assert!(close(offsets[0], offsets[1], 1e-12));
    prop_assert!(close(offsets[0], offset, 1e-12));
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { failure_persistence: None, ..ProptestConfig::default() })]
    #[test]
    fn planar_reflective_equivalence(
        x in -0.2f64..0.2, y in 0.1f64..0.5, x2 in -0.2f64..0.2, y2 in 0.1f64..0.5,
    ) {
        for (frame, b, sense) in planar_cables() {
            let platform = planar_platform(R, sense, 0.0);
            let exits = [v3(x, y, 0.0) + b, v3(x2, y2, 0.0) + b];
            check_reflective(&frame, &platform, exits, PI * R)?;
        }
    }

    #[test]
    fn spatial_reflective_equivalence(
        x in -0.1f64..0.1, y in -0.1f64..0.1, z in 0.15f64..0.45, phi in -0.6f64..0.6,
        x2 in -0.1f64..0.1, y2 in -0.1f64..0.1, z2 in 0.15f64..0.45, phi2 in -0.6f64..0.6,
    ) {
        for (frame, b) in spatial_cables() {
            let platform = swivel_platform(R, Vector3::z());
            let exit = |p: Vector3<f64>, angle: f64| p + rotation(&Vector3::z(), angle) * b;
            let exits = [exit(v3(x, y, z), phi), exit(v3(x2, y2, z2), phi2)];
            check_reflective(&frame, &platform, exits, TAU * R)?;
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
                let start =
                    newton_start(&frame_axis, &platform, &coplanar).unwrap() + Vector4::new(0.05, -0.04, 0.03, 0.06);
                let (x, iterations) = solve_pair_newton(&frame_axis, &platform, start, NEWTON_MAX_ITERATIONS).unwrap();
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
