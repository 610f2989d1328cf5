//! The continuous (path) interference check against dense sampling: cable–platform contacts
//! planted between two samples (point and pulley models), and random robots and paths.

#[path = "../src/splitmix.rs"]
mod splitmix;

use cdpr::interference::{Detail, Interference, ShapeKind, CONTACT_TOLERANCE};
use cdpr::{CableModel, Cables, FramePulleys, Motion, PlatformPulleys, Robot, RobotSpec, Sense};
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use splitmix::SplitMix64;

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

fn cube(half: f64) -> ShapeKind {
    ShapeKind::Box {
        size: v(2.0 * half, 2.0 * half, 2.0 * half),
        centre: Vector3::zeros(),
        rotation: Matrix3::identity(),
    }
}

/// A 3T robot with the body [−0.1, 0.1]³. Cable 0 runs from the frame anchor at the origin to
/// the body's vertical edge (0.1, 0.1, 0); cables 1–3 go up from the top face. With
/// a' = −p the frame anchor in the platform frame, cable 0 runs inside the body exactly when
/// a'_x < 0.1 and a'_y < 0.1 (it points into the corner's tangent cone).
fn corner_robot(pulley_radius: Option<f64>) -> Robot {
    let mut spec = RobotSpec::point(
        Motion::T3,
        vec![v(0., 0., 0.), v(-1., -1., 5.), v(1., -1., 5.), v(0., 1., 5.)],
        vec![
            v(0.1, 0.1, 0.),
            v(-0.05, -0.05, 0.1),
            v(0.05, -0.05, 0.1),
            v(0., 0.05, 0.1),
        ],
    );
    spec.platform_body = Some(cube(0.1));
    if let Some(r) = pulley_radius {
        // Cable 0 reaches its swivel pulley travelling along (1, −1, 0)/√2: the platform point
        // stays 0.74 m from that axis, and the exit point leaves the line from the anchor to
        // the platform point. The others come down from above.
        let k = v(1., -1., 0.).normalize();
        spec.frame_pulleys = Some(FramePulleys::Swivel {
            radius: vec![r, 0.02, 0.02, 0.02],
            axis: vec![k, v(0., 0., -1.), v(0., 0., -1.), v(0., 0., -1.)],
        });
    }
    Robot::new(spec).unwrap()
}

/// The path of `corner_robot`: p from (−0.15, 1, 0) to (1, −0.15, 0), so that
/// a'(t) = (0.15 − 1.15 t, −1 + 1.15 t, 0).
const CORNER_PATH: [f64; 6] = [-0.15, 1.0, 0.0, 1.0, -0.15, 0.0];

/// The pose of path parameter s: sample ⌊s⌋ itself at an integer s, else the interpolation.
fn lerp(path: &[f64], dof: usize, s: f64) -> Vec<f64> {
    let k = s.floor() as usize;
    if s == k as f64 {
        return path[k * dof..(k + 1) * dof].to_vec();
    }
    let f = s - k as f64;
    (0..dof)
        .map(|c| path[k * dof + c] + f * (path[(k + 1) * dof + c] - path[k * dof + c]))
        .collect()
}

/// Where cable 0's span of `corner_robot` starts to point into the corner's tangent cone:
/// the frame exit's x in the platform frame (the IK's exit point, not the interference check)
/// falls to 0.1. Bisection on t ∈ [0, 0.5].
fn cone_entry(robot: &Robot, model: CableModel) -> f64 {
    let mut data = robot.data();
    let mut x = |t: f64| {
        let q = lerp(&CORNER_PATH, 3, t);
        robot.inverse_kinematics_mut(&q, model, &mut data).unwrap();
        data.frame_exits()[0].x - q[0] - 0.1
    };
    let (mut lo, mut hi) = (0.0, 0.5);
    assert!(x(lo) > 0.0 && x(hi) < 0.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if x(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

fn planted(model: CableModel, radius: Option<f64>) -> f64 {
    let robot = corner_robot(radius);
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    // Both samples are free: the sampled check misses the contact.
    let sampled = checker.check_batch(&robot, &CORNER_PATH, model, Detail::Free).unwrap();
    assert!(sampled.iter().all(|s| s.free), "{sampled:?}");
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let contact = checker
        .first_contact_model(&robot, &CORNER_PATH, model, &mut data, &mut scratch)
        .unwrap();
    let s = contact.parameter.expect("a contact");
    let entry = cone_entry(&robot, model);
    // The contact is at the cone entry, found within the 1e-9 m motion tolerance (the frame
    // anchor moves 1.63 m per unit t in the platform frame).
    // At the entry the span runs along the +x face from the corner: the exact criterion
    // (over 1e-9 m inside) then turns on the last bits of the exit point. The pulley model's
    // exit point carries ~1e-16 m of rounding, which tilts the decision by ~1e-16/1e-9 rad,
    // ~1e-7 in t here; the point model's anchor is exact. Either way the check must not be
    // later than the entry by more than its 1e-9 m motion tolerance (6e-10 in t).
    let early = if model == CableModel::Point { 1e-12 } else { 1e-6 };
    assert!(
        s >= entry - early && s <= entry + 1e-9,
        "contact at {s}, entry at {entry}"
    );
    let mut full = checker.data();
    let at = |t: f64, data: &mut cdpr::Data, full: &mut cdpr::interference::InterferenceData| {
        let q = lerp(&CORNER_PATH, 3, t);
        checker.check_mut(&robot, &q, model, Detail::Full, data, full).unwrap()
    };
    // In contact there through the platform body, free everywhere before it.
    let there = at(s, &mut data, &mut full);
    assert!(!there.free && full.platform == vec![0], "{there:?} {:?}", full.platform);
    for k in 0..2000 {
        let t = s * k as f64 / 2000.0;
        assert!(at(t, &mut data, &mut full).free, "contact at {t} before {s}");
    }
    s
}

#[test]
fn continuous_check_finds_a_cable_through_the_platform_between_samples() {
    let s = planted(CableModel::Point, None);
    // Point model: a'_x = 0.15 − 1.15 t = 0.1.
    assert!((s - 0.05 / 1.15).abs() < 1e-8, "{s}");
}

#[test]
fn continuous_check_finds_the_pulley_models_contact_between_samples() {
    // The frame exit is off the line from the anchor to the platform point: the pulley
    // model's span enters the body at another parameter.
    let point = planted(CableModel::Point, None);
    let pulley = planted(CableModel::Pulley, Some(0.05));
    assert!((pulley - point).abs() > 1e-3, "pulley {pulley} vs point {point}");
    // A robot with pulleys checked with model="point" keeps the point model's contact.
    let robot = corner_robot(Some(0.05));
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let s = checker
        .first_contact_model(&robot, &CORNER_PATH, CableModel::Point, &mut data, &mut scratch)
        .unwrap()
        .parameter
        .unwrap();
    assert!((s - point).abs() < 1e-8, "{s} vs {point}");
}

#[test]
fn continuous_check_refuses_platform_swivel_axes_that_turn() {
    // 3R3T: the platform swivel axis turns with the platform, out of parallel with the frame's.
    let mut spec = RobotSpec::point(
        Motion::R3T3,
        vec![
            v(-2., -2., 2.),
            v(2., -2., 2.),
            v(2., 2., 2.),
            v(-2., 2., 2.),
            v(1., 0.5, -2.),
            v(0., 3., 0.5),
        ],
        vec![
            v(-0.1, -0.1, 0.),
            v(0.1, -0.1, 0.),
            v(0.1, 0.1, 0.),
            v(-0.1, 0.1, 0.),
            v(0., 0., -0.1),
            v(0., 0.1, 0.),
        ],
    );
    spec.frame_pulleys = Some(FramePulleys::Swivel {
        radius: vec![0.03; 6],
        axis: vec![v(0., 0., -1.); 6],
    });
    spec.platform_pulleys = Some(PlatformPulleys::Swivel {
        radius: vec![0.02; 6],
        axis: vec![v(0., 0., -1.); 6],
    });
    let robot = Robot::new(spec).unwrap();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let path = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.2, 0.0, 0.0];
    let err = checker
        .first_contact_model(&robot, &path, CableModel::Pulley, &mut data, &mut scratch)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("platform swivel axis") && err.contains("samples 0 and 1"),
        "{err}"
    );
    // Translations keep the axes parallel: supported.
    let path = [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0];
    checker
        .first_contact_model(&robot, &path, CableModel::Pulley, &mut data, &mut scratch)
        .unwrap();
}

/// Kinds of random robot.
#[derive(Clone, Copy, Debug)]
enum Kind {
    /// Spatial, no pulleys.
    Point,
    /// Spatial, swivel frame pulleys.
    Swivel,
    /// 1R3T, swivel frame and platform pulleys with vertical axes (kept parallel).
    SwivelPair,
    /// 1R2T, fixed planar frame and platform pulleys.
    Planar,
}

/// A random robot of `kind`: a box body, platform anchors on its corners, frame anchors on a
/// larger box, cable diameters of a few mm.
fn random_robot(rng: &mut SplitMix64, kind: Kind) -> Robot {
    let planar = matches!(kind, Kind::Planar);
    let motion = match kind {
        Kind::Planar => Motion::R1T2,
        Kind::SwivelPair => Motion::R1T3,
        _ => [Motion::T3, Motion::R1T3, Motion::R3T3][rng.below(3)],
    };
    let n = motion.dof() + 1 + rng.below(3);
    let half = v(
        rng.uniform(0.05, 0.2),
        rng.uniform(0.05, 0.2),
        if planar { 0.0 } else { rng.uniform(0.05, 0.2) },
    );
    let mut frame = Vec::new();
    let mut platform = Vec::new();
    for _ in 0..n {
        let sign = |rng: &mut SplitMix64| if rng.chance(0.5) { 1.0 } else { -1.0 };
        let corner = v(sign(rng) * half.x, sign(rng) * half.y, sign(rng) * half.z);
        platform.push(corner);
        let z = if planar { 0.0 } else { sign(rng) * rng.uniform(1.0, 2.0) };
        frame.push(v(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), z));
    }
    if planar {
        // Frame pulleys on the upper part of a ring 1.5–2 m out, clear of the workspace: the
        // cables reach them over their top and leave towards the platform.
        for a in frame.iter_mut() {
            let angle = rng.uniform(0.15, 0.85) * std::f64::consts::PI;
            let r = rng.uniform(1.5, 2.0);
            *a = v(r * angle.cos(), r * angle.sin(), 0.0);
        }
    }
    let mut spec = RobotSpec::point(motion, frame.clone(), platform);
    spec.platform_body = Some(ShapeKind::Box {
        size: if planar {
            v(2.0 * half.x, 2.0 * half.y, 0.1)
        } else {
            half * 2.0
        },
        centre: Vector3::zeros(),
        rotation: Matrix3::identity(),
    });
    let mut cables = Cables::uniform(n, f64::INFINITY, 0.0);
    cables.diameter = (0..n).map(|_| rng.uniform(0.0, 0.01)).collect();
    spec.cables = Some(cables);
    match kind {
        Kind::Point => {}
        Kind::Swivel | Kind::SwivelPair => {
            // The cable reaches the pulley from outside the frame: down from above, up from below.
            let axis: Vec<_> = frame.iter().map(|a| v(0., 0., -a.z.signum())).collect();
            spec.frame_pulleys = Some(FramePulleys::Swivel {
                radius: (0..n).map(|_| rng.uniform(0.01, 0.08)).collect(),
                axis: axis.clone(),
            });
            if matches!(kind, Kind::SwivelPair) {
                // Platform pulleys outside the body: each anchor moved out from its corner by
                // more than the pulley's reach (2 r).
                let radius: Vec<f64> = (0..n).map(|_| rng.uniform(0.01, 0.04)).collect();
                for (b, r) in spec.platform_anchors.iter_mut().zip(&radius) {
                    *b += b.normalize() * (2.0 * r + 0.01);
                }
                spec.platform_pulleys = Some(PlatformPulleys::Swivel { radius, axis });
            }
        }
        Kind::Planar => {
            spec.frame_pulleys = Some(FramePulleys::Fixed {
                radius: (0..n).map(|_| rng.uniform(0.01, 0.08)).collect(),
                sense: frame
                    .iter()
                    .map(|a| if a.x < 0.0 { Sense::Cw } else { Sense::Ccw })
                    .collect(),
            });
            spec.platform_pulleys = Some(PlatformPulleys::Fixed {
                radius: (0..n).map(|_| rng.uniform(0.01, 0.03)).collect(),
                sense: (0..n)
                    .map(|_| if rng.chance(0.5) { Sense::Cw } else { Sense::Ccw })
                    .collect(),
                end_angle: vec![-std::f64::consts::FRAC_PI_2; n],
            });
        }
    }
    Robot::new(spec).unwrap()
}

fn random_path(rng: &mut SplitMix64, robot: &Robot) -> Vec<f64> {
    let mut path = Vec::new();
    for _ in 0..3 {
        for &index in robot.motion().coordinates() {
            path.push(if index < 3 {
                rng.uniform(-0.5, 0.5)
            } else {
                rng.uniform(-0.6, 0.6)
            });
        }
    }
    path
}

/// Below this densely sampled clearance (m) a path is a near miss: conservative advancement
/// may then spend its `MAX_STEPS_PER_INTERVAL` evaluations and fail with its error (the
/// documented worst case) rather than decide.
const NEAR_MISS: f64 = 1e-3;

/// Outcome of one random case: None when the cable geometry is undefined somewhere on the
/// densely sampled path (the case says nothing), Some(None) for the step-limit error on a
/// near miss, else Some(Some((contact, through the body))).
fn compare(robot: &Robot, path: &[f64], model: CableModel) -> Option<Option<(bool, bool)>> {
    const DENSE: usize = 2000;
    let dof = robot.dof();
    let checker = Interference::new(robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let last = (path.len() / dof - 1) as f64;
    // The first densely sampled contact (the per-pose check, as the continuous check uses it)
    // and the least clearance before it.
    let mut dense = None;
    let mut least = f64::INFINITY;
    for k in 0..=(last as usize * DENSE) {
        let s = k as f64 / DENSE as f64;
        match checker.check_mut(
            robot,
            &lerp(path, dof, s),
            model,
            Detail::Clearance,
            &mut data,
            &mut scratch,
        ) {
            Ok(summary) => {
                if summary.clearance <= CONTACT_TOLERANCE {
                    dense = Some(s);
                    break;
                }
                least = least.min(summary.clearance);
            }
            Err(e) => {
                if std::env::var("CONTINUOUS_DEBUG").is_ok() {
                    eprintln!("undefined at {s}: {e}");
                }
                return None;
            }
        }
    }
    let contact = match checker.first_contact_model(robot, path, model, &mut data, &mut scratch) {
        Ok(contact) => contact,
        Err(e) if e.to_string().contains("no decision within") && (dense.is_some() || least < NEAR_MISS) => {
            return Some(None);
        }
        Err(e) => panic!("{model:?}: {e} (least densely sampled clearance {least})"),
    };
    match (contact.parameter, dense) {
        (None, None) => Some(Some((false, false))),
        (None, Some(d)) => panic!("{model:?}: reported free, densely sampled contact at {d}"),
        (Some(s), dense) => {
            if let Some(d) = dense {
                assert!(s <= d + 1e-6, "{model:?}: contact at {s}, densely sampled one at {d}");
            }
            let mut full = checker.data();
            let there = checker
                .check_mut(robot, &lerp(path, dof, s), model, Detail::Full, &mut data, &mut full)
                .unwrap();
            assert!(
                there.clearance <= CONTACT_TOLERANCE,
                "{model:?}: clearance {} at {s}",
                there.clearance
            );
            Some(Some((true, !full.platform.is_empty())))
        }
    }
}

#[test]
fn continuous_check_never_misses_a_densely_sampled_contact() {
    let mut rng = SplitMix64(19);
    let mut seen = std::collections::HashMap::new();
    let cases = 60;
    for case in 0..cases {
        for kind in [Kind::Point, Kind::Swivel, Kind::SwivelPair, Kind::Planar] {
            let robot = random_robot(&mut rng, kind);
            let path = random_path(&mut rng, &robot);
            let models: &[CableModel] = match kind {
                Kind::Point => &[CableModel::Point],
                _ => &[CableModel::Point, CableModel::Pulley],
            };
            for &model in models {
                match compare(&robot, &path, model) {
                    Some(Some(outcome)) => *seen.entry((format!("{kind:?}"), model, outcome)).or_insert(0) += 1,
                    Some(None) => {
                        *seen
                            .entry((format!("{kind:?} near miss"), model, (false, false)))
                            .or_insert(0) += 1
                    }
                    None => {
                        *seen
                            .entry((format!("{kind:?} undefined"), model, (false, false)))
                            .or_insert(0) += 1
                    }
                }
            }
        }
        let _ = case;
    }
    eprintln!("{seen:#?}");
    // The step-limit error is the rare worst case.
    let near: usize = seen
        .iter()
        .filter(|((k, _, _), _)| k.contains("near miss"))
        .map(|(_, c)| c)
        .sum();
    assert!(
        near * 20 <= cases * 7,
        "{near} near misses in {} checks: {seen:?}",
        cases * 7
    );
    // Free paths, contacts and contacts through the body occur, with both models.
    for model in [CableModel::Point, CableModel::Pulley] {
        for outcome in [(false, false), (true, false), (true, true)] {
            let count: usize = seen
                .iter()
                .filter(|((k, m, o), _)| !k.contains(' ') && *m == model && *o == outcome)
                .map(|(_, c)| c)
                .sum();
            assert!(count > 0, "{model:?} {outcome:?} never occurs: {seen:?}");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    /// The same comparison on proptest's seeds (shrinks to a small failing case).
    #[test]
    fn continuous_check_agrees_with_dense_sampling(seed in any::<u64>(), kind in 0usize..4) {
        let mut rng = SplitMix64(seed);
        let kind = [Kind::Point, Kind::Swivel, Kind::SwivelPair, Kind::Planar][kind];
        let robot = random_robot(&mut rng, kind);
        let path = random_path(&mut rng, &robot);
        compare(&robot, &path, CableModel::Point);
        compare(&robot, &path, CableModel::Pulley);
    }
}
