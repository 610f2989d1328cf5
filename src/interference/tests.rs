use super::*;
use crate::model::{Motion, RobotSpec};
use nalgebra::{Matrix3, Vector3};

fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z)
}

/// The full check of the point model at `q`.
fn full(checker: &Interference, robot: &Robot, q: &[f64], data: &mut Data, scratch: &mut InterferenceData) -> Summary {
    checker
        .check_mut(robot, q, CableModel::Point, Detail::Full, data, scratch)
        .unwrap()
}

/// A 3T robot whose two cables cross near the origin when the platform sits there.
fn crossing_robot(body: Option<ShapeKind>) -> Robot {
    let mut spec = RobotSpec::point(
        Motion::T3,
        vec![v(-1., 0., 1.), v(1., 0., 1.), v(0., -1., 1.), v(0., 1., 1.)],
        vec![v(0.1, 0., 0.), v(-0.1, 0., 0.), v(0., 0.1, 0.), v(0., -0.1, 0.)],
    );
    spec.platform_body = body;
    let mut cables = crate::cables::Cables::uniform(4, f64::INFINITY, 0.0);
    cables.diameter = vec![1e-3; 4];
    spec.cables = Some(cables);
    Robot::new(spec).unwrap()
}

/// Two cables that pass over each other as the platform moves along z: 0 runs along x at
/// y = 1, 1 along y at x = 0, both near z = 0; the vertical gap where they cross is
/// about 0.128·z. Cables 2 and 3 stay far away.
fn passing_robot() -> Robot {
    let mut spec = RobotSpec::point(
        Motion::T3,
        vec![v(-5., 1., 0.), v(0., 5., 0.), v(-3., -3., 3.), v(3., -3., 3.)],
        vec![v(0.2, 1., 0.), v(0., 0.2, 0.), v(-0.2, -0.2, 0.), v(0.2, -0.2, 0.)],
    );
    let mut cables = crate::cables::Cables::uniform(4, f64::INFINITY, 0.0);
    cables.diameter = vec![0.005; 4];
    spec.cables = Some(cables);
    Robot::new(spec).unwrap()
}

#[test]
fn crossing_cables_interfere_and_their_distance_is_exact() {
    let robot = crossing_robot(None);
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let mut data = robot.data();
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    // Cables 0 and 1 run in the plane y = 0 from (∓1, 0, 1) to (±0.1, 0, 0): they cross.
    assert!(!s.free);
    assert!(scratch.cable_pairs.contains(&[0, 1]));
    assert!(scratch.cable_pairs.contains(&[2, 3]));
    assert!(scratch.distances[1] < 1e-12);
    // All four spans pass through (0, 0, 1/11) (x = 0 at s = 1/1.1 on each).
    assert!(scratch.distances[2] < 1e-12 && scratch.distances[3 * 4 + 1] < 1e-12);
    assert_eq!(scratch.cable_pairs.len(), 6);
    // The passing robot at z = 0.1: cables 0 and 1 about 0.0128 apart, every pair free.
    let robot = passing_robot();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let s = full(&checker, &robot, &[0., 0., 0.1], &mut data, &mut scratch);
    assert!(s.free, "{s:?}");
    assert!(scratch.cable_pairs.is_empty());
    let d01 = scratch.distances[1];
    // At most the vertical gap where they cross, 0.1·(5/5.2 − 5/6) = 0.0128205.
    let gap = 0.1 * (5.0 / 5.2 - 5.0 / 6.0);
    assert!(d01 > 0.99 * gap && d01 <= gap, "{d01}");
    assert!((s.clearance - (d01 - 0.005)).abs() < 1e-15);
}

#[test]
fn shared_end_points_are_not_checked() {
    let spec = RobotSpec::point(
        Motion::T3,
        vec![v(-1., 0., 1.), v(-1., 0., 1.), v(1., 0.5, 1.)],
        vec![v(0., 0., 0.), v(0.1, 0., 0.), v(0., 0., 0.)],
    );
    let robot = Robot::new(spec).unwrap();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert_eq!(scratch.unchecked, vec![[0, 1], [0, 2]]);
    assert!(scratch.distances[1].is_infinite());
    assert!(s.free, "{s:?}: cables 1 and 2 are apart");
}

#[test]
fn a_span_through_the_body_interferes_and_one_leaving_it_does_not() {
    let body = ShapeKind::Box {
        size: v(0.2, 0.2, 0.1),
        centre: v(0., 0., 0.),
        rotation: Matrix3::identity(),
    };
    // Anchors on the body's faces: cable 0 leaves the +x face outwards (towards x = -1?
    // no: its frame anchor is at x = -1, so it runs back through the body).
    let mut spec = RobotSpec::point(
        Motion::T3,
        vec![v(-1., 0., 1.), v(1., 0., 1.), v(0., -1., 1.), v(0., 1., 1.)],
        vec![v(0.1, 0., 0.), v(0.1, 0., 0.05), v(0., -0.1, 0.05), v(0., 0.1, 0.05)],
    );
    spec.platform_body = Some(body);
    let robot = Robot::new(spec).unwrap();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap().with_cable_pairs(false);
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert_eq!(scratch.platform, vec![0]);
    // Cable 0 from (0.1, 0, 0) towards (-1, 0, 1): inside for x from 0.1 down to where z hits
    // 0.05: t = 0.05 (z = t), x = 0.1 - 1.1 t; length = t·|d| = 0.05·sqrt(1.1² + 1).
    let expected = 0.05 * (1.1f64.powi(2) + 1.0).sqrt();
    assert!(
        (s.clearance + expected).abs() < 1e-12,
        "{} vs {}",
        s.clearance,
        -expected
    );
    assert!(!s.free);
}

#[test]
fn obstacles_and_the_body_against_them() {
    let robot = crossing_robot(Some(ShapeKind::Box {
        size: v(0.2, 0.2, 0.1),
        centre: v(0., 0., -0.05),
        rotation: Matrix3::identity(),
    }));
    let sphere = Obstacle::new(ShapeKind::Sphere {
        radius: 0.1,
        centre: v(0., 0., 2.0),
    })
    .unwrap();
    let floor = Obstacle::new(ShapeKind::Box {
        size: v(4., 4., 0.1),
        centre: v(0., 0., -0.05),
        rotation: Matrix3::identity(),
    })
    .unwrap();
    let checker = Interference::new(&robot, vec![sphere, floor], 0.0)
        .unwrap()
        .with_cable_pairs(false);
    let (mut data, mut scratch) = (robot.data(), checker.data());
    // At z = 0.5 the body's bottom is at 0.4 above the floor's top (0); the sphere is far.
    let s = full(&checker, &robot, &[0., 0., 0.5], &mut data, &mut scratch);
    assert!(s.free);
    assert!((s.clearance - 0.4).abs() < 1e-9, "{}", s.clearance);
    // At z = -0.02 the body sinks 0.02 into the floor, and so do the cables' platform ends: each
    // span runs 0.02·|d|/1.02 inside the solid floor (d = (−1.1, 0, 1.02) for cable 0), and its
    // term is −(length inside) − diameter/2.
    let s = full(&checker, &robot, &[0., 0., -0.02], &mut data, &mut scratch);
    assert!(!s.free);
    assert_eq!(scratch.body_obstacles, vec![1]);
    assert_eq!(scratch.obstacles, vec![[0, 1], [1, 1], [2, 1], [3, 1]]);
    let inside = 0.02 * v(-1.1, 0., 1.02).norm() / 1.02;
    assert!((s.clearance + inside + 0.5e-3).abs() < 1e-9, "{}", s.clearance);
    // A sphere on cable 0's span (from (-1,0,1) to (0.1,0,0.5)).
    let mid = (v(-1., 0., 1.) + v(0.1, 0., 0.5)) * 0.5;
    let ball = Obstacle::new(ShapeKind::Sphere {
        radius: 0.05,
        centre: mid + v(0., 0.08, 0.),
    })
    .unwrap();
    let checker = Interference::new(&robot, vec![ball], 0.0)
        .unwrap()
        .with_cable_pairs(false);
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.5], &mut data, &mut scratch);
    assert!(s.free && (s.clearance - 0.0295).abs() < 1e-9, "{s:?}");
    let checker = Interference::new(&robot, checker.obstacles().to_vec(), 0.04)
        .unwrap()
        .with_cable_pairs(false);
    let s = full(&checker, &robot, &[0., 0., 0.5], &mut data, &mut scratch);
    assert!(!s.free && (s.clearance + 0.0105).abs() < 1e-9, "{s:?}");
    assert_eq!(scratch.obstacles, vec![[0, 0]]);
}

#[test]
fn stl_ascii_and_binary_read_the_same_mesh() {
    let dir = std::env::temp_dir().join(format!("cdpr_stl_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tris = [
        [[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
        [[0., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
    ];
    let mut ascii = String::from("solid t\n");
    let mut binary = vec![0u8; 80];
    binary.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    for t in &tris {
        ascii.push_str("facet normal 0 0 0\nouter loop\n");
        binary.extend_from_slice(&[0u8; 12]);
        for p in t {
            ascii.push_str(&format!("vertex {} {} {}\n", p[0], p[1], p[2]));
            for c in p {
                binary.extend_from_slice(&(*c as f32).to_le_bytes());
            }
        }
        ascii.push_str("endloop\nendfacet\n");
        binary.extend_from_slice(&[0u8; 2]);
    }
    ascii.push_str("endsolid t\n");
    std::fs::write(dir.join("a.stl"), ascii).unwrap();
    std::fs::write(dir.join("b.stl"), binary).unwrap();
    let a = Mesh::from_stl(dir.join("a.stl")).unwrap();
    let b = Mesh::from_stl(dir.join("b.stl")).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.vertices().len(), 4);
    assert_eq!(a.triangles().len(), 2);
    std::fs::write(dir.join("c.stl"), "hello").unwrap();
    let err = Mesh::from_stl(dir.join("c.stl")).unwrap_err().to_string();
    assert!(err.contains("c.stl"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn obstacle_files_name_the_field() {
    let ok = "[[obstacles]]\nkind = \"sphere\"\nradius = 0.1\ncentre = [0, 0, 1]\n\n[[obstacles]]\nkind = \"cylinder\"\nradius = 0.1\nheight = 2\n";
    let obstacles = files::obstacles_from_toml_str(ok, None).unwrap();
    assert_eq!(obstacles.len(), 2);
    let bad = "[[obstacles]]\nkind = \"sphere\"\nradius = -1\n";
    let err = files::obstacles_from_toml_str(bad, None).unwrap_err().to_string();
    assert!(err.contains("obstacles[0].radius"), "{err}");
    let bad = "[[obstacles]]\nkind = \"cylinder\"\nradius = 1\n";
    let err = files::obstacles_from_toml_str(bad, None).unwrap_err().to_string();
    assert!(err.contains("obstacles[0].height") && err.contains("missing"), "{err}");
    let bad = "[[obstacles]]\nkind = \"mesh\"\nfile = \"nowhere.stl\"\n";
    let err = files::obstacles_from_toml_str(bad, None).unwrap_err().to_string();
    assert!(err.contains("obstacles[0].file"), "{err}");
    let bad = "[[obstacles]]\nkind = \"cone\"\n";
    let err = files::obstacles_from_toml_str(bad, None).unwrap_err().to_string();
    assert!(err.contains("obstacles[0].kind"), "{err}");
}

#[test]
fn continuous_check_finds_a_contact_between_samples() {
    // Cables 0 and 1 cross at z = 0 only; the samples at z = ±0.1 are free, the path between
    // them is not.
    let robot = passing_robot();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let path = [0.0, 0.0, 0.1, 0.0, 0.0, -0.1];
    let sampled = checker
        .check_batch(&robot, &path, CableModel::Point, Detail::Free)
        .unwrap();
    assert!(sampled.iter().all(|s| s.free), "{sampled:?}");
    let contact = checker.first_contact(&robot, &path, &mut data, &mut scratch).unwrap();
    let s = contact.parameter.expect("a contact");
    assert!(s > 0.0 && s < 0.5, "{s}");
    let mut at = |t: f64| {
        let q = [0.0, 0.0, 0.1 - 0.2 * t];
        let mut scratch = checker.data();
        checker
            .check_mut(&robot, &q, CableModel::Point, Detail::Full, &mut data, &mut scratch)
            .unwrap()
            .clearance
    };
    // The contact is the first one: free just before it, interfering just after.
    assert!(at(s - 1e-6) > 0.0 && at(s).abs() < 1e-8 && at(s + 1e-3) < 0.0);
    for k in 0..1000 {
        assert!(at(s * k as f64 / 1000.0) > 0.0);
    }
    let free_path = [0.0, 0.0, 0.1, 0.0, 0.0, 0.5];
    let contact = checker
        .first_contact(&robot, &free_path, &mut data, &mut scratch)
        .unwrap();
    assert_eq!(contact.parameter, None);
}

#[test]
fn robot_files_round_trip_the_body_and_diameter() {
    let mut spec = crossing_robot(None).spec().clone();
    spec.platform_body = Some(ShapeKind::ConvexHull {
        points: vec![
            v(0.1, 0., 0.),
            v(-0.1, 0.3, 0.),
            v(0., -0.1, 0.),
            v(0., 0.1, 0.05),
            v(0.01, 0.02, -0.07),
        ],
    });
    let mut cables = crate::cables::Cables::uniform(4, f64::INFINITY, 0.0);
    cables.diameter = vec![0.001, 0.002, 0.003, 0.1 / 3.0];
    spec.cables = Some(cables);
    let robot = Robot::new(spec).unwrap();
    assert_eq!(Robot::from_toml_str(&robot.to_toml_string()).unwrap(), robot);
    assert_eq!(Robot::from_json_str(&robot.to_json_string()).unwrap(), robot);
    let mut spec = robot.spec().clone();
    spec.platform_body = Some(ShapeKind::Box {
        size: v(0.1, 0.2, 0.3),
        centre: v(0.0, 0.01, 1.0 / 7.0),
        rotation: Pose::from_full(&[0., 0., 0., 0.1, 0.2, 0.3]).rotation,
    });
    let robot = Robot::new(spec).unwrap();
    assert_eq!(Robot::from_toml_str(&robot.to_toml_string()).unwrap(), robot);
    assert_eq!(Robot::from_json_str(&robot.to_json_string()).unwrap(), robot);
}

/// The spans computed without the IK give the same answers, bit for bit, as the checks on the
/// IK's spans, and the same errors; with equal and with unequal diameters, and on the pulley
/// model's path.
#[test]
fn direct_spans_equal_the_checks_on_the_inverse_kinematics() {
    use proptest::prelude::*;
    use proptest::test_runner::{Config, TestRunner};
    let base = crate::presets::example_6dof();
    let mut unequal = base.spec().clone();
    let mut cables = crate::cables::Cables::uniform(8, f64::INFINITY, 0.0);
    cables.diameter = (0..8).map(|i| 0.01 + 0.004 * i as f64).collect();
    unequal.cables = Some(cables);
    let robots = [base.clone(), Robot::new(unequal).unwrap()];
    let home = base.home().unwrap().to_vec();
    let mut runner = TestRunner::new(Config::with_cases(300));
    let outcomes = std::cell::RefCell::new(std::collections::HashSet::new());
    runner
        .run(
            &(prop::collection::vec(-0.6f64..0.6, 6), 0usize..2, 0.0f64..0.2),
            |(dq, r, margin)| {
                let robot = &robots[r];
                let checker = Interference::new(robot, vec![], margin).unwrap();
                let (mut data, mut scratch) = (robot.data(), checker.data());
                let q: Vec<f64> = home.iter().zip(&dq).map(|(h, d)| h + d).collect();
                for detail in [Detail::Full, Detail::Clearance, Detail::Free] {
                    let direct = checker
                        .check_mut(robot, &q, CableModel::Point, detail, &mut data, &mut scratch)
                        .unwrap();
                    let pairs = scratch.cable_pairs.clone();
                    robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
                    let reference = checker.check_spans(&data, detail, &mut scratch).unwrap();
                    prop_assert_eq!(direct.free, reference.free);
                    prop_assert_eq!(direct.clearance.to_bits(), reference.clearance.to_bits());
                    prop_assert_eq!(&pairs, &scratch.cable_pairs);
                    outcomes.borrow_mut().insert(direct.free);
                }
                Ok(())
            },
        )
        .unwrap();
    assert_eq!(outcomes.borrow().len(), 2, "both free and interfering poses");
    // A cable through its anchor, and a pose too far to measure: the IK's errors.
    let robot = crossing_robot(None);
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let through = [-1.1, 0.0, 1.0];
    for q in [&through[..], &[1e300, 0.0, 0.0], &[f64::NAN, 0.0, 0.0]] {
        let direct = checker.check_mut(&robot, q, CableModel::Point, Detail::Clearance, &mut data, &mut scratch);
        let ik = robot.inverse_kinematics_mut(q, CableModel::Point, &mut data);
        assert_eq!(direct.unwrap_err().to_string(), ik.unwrap_err().to_string(), "{q:?}");
    }
}

/// The crossing robot with diameter-0 cables (no cable properties).
fn bare_crossing_robot() -> Robot {
    let spec = RobotSpec::point(
        Motion::T3,
        vec![v(-1., 0., 1.), v(1., 0., 1.), v(0., -1., 1.), v(0., 1., 1.)],
        vec![v(0.1, 0., 0.), v(-0.1, 0., 0.), v(0., 0.1, 0.), v(0., -0.1, 0.)],
    );
    Robot::new(spec).unwrap()
}

/// The 12 triangles of the axis-aligned cube of side `side` about `centre` (closed).
fn cube_mesh(centre: Vector3<f64>, side: f64) -> Mesh {
    let h = 0.5 * side;
    let mut vertices = Vec::new();
    for k in 0..8 {
        let s = |bit: usize| if k & bit == 0 { -h } else { h };
        vertices.push(centre + v(s(1), s(2), s(4)));
    }
    let faces = [
        [0, 1, 3, 2],
        [4, 6, 7, 5],
        [0, 4, 5, 1],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 5, 7, 3],
    ];
    let triangles = faces
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
        .collect();
    Mesh::new(vertices, triangles).unwrap()
}

#[test]
fn bare_cables_that_cross_interfere() {
    // Cables 0 and 1 lie in the plane y = 0 and cross: distance 0, diameter 0. Contact counts.
    let robot = bare_crossing_robot();
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let mut data = robot.data();
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert!(!s.free);
    assert!(scratch.cable_pairs.contains(&[0, 1]), "{:?}", scratch.cable_pairs);
    assert!(s.clearance.abs() < 1e-12);
    for detail in [Detail::Clearance, Detail::Free] {
        let s = checker
            .check_mut(
                &robot,
                &[0., 0., 0.],
                CableModel::Point,
                detail,
                &mut data,
                &mut scratch,
            )
            .unwrap();
        assert!(!s.free, "{detail:?}");
    }
}

#[test]
fn a_bare_cable_through_each_solid_interferes_by_its_length_inside() {
    // Cable 0 runs from (0.1, 0, 0) to (−1, 0, 1) at the home pose: direction (−1.1, 0, 1).
    let robot = bare_crossing_robot();
    let (p, q) = (v(0.1, 0., 0.), v(-1., 0., 1.));
    let mid = 0.5 * (p + q);
    let len = (q - p).norm();
    let lean = len / 1.1; // length per unit of x along the span
    let cases: Vec<(&str, ShapeKind, f64)> = vec![
        (
            "sphere",
            ShapeKind::Sphere {
                radius: 0.1,
                centre: mid,
            },
            0.2,
        ),
        (
            "box",
            ShapeKind::Box {
                size: v(0.2, 0.2, 0.2),
                centre: mid,
                rotation: Matrix3::identity(),
            },
            0.2 * lean,
        ),
        (
            "cylinder",
            ShapeKind::Cylinder {
                radius: 0.1,
                height: 0.4,
                centre: mid,
                axis: Vector3::z(),
            },
            0.2 * lean,
        ),
        (
            "closed mesh",
            ShapeKind::Mesh(std::sync::Arc::new(cube_mesh(mid, 0.2))),
            0.2 * lean,
        ),
    ];
    for (name, kind, inside) in cases {
        let checker = Interference::new(&robot, vec![Obstacle::new(kind).unwrap()], 0.0)
            .unwrap()
            .with_cable_pairs(false);
        let mut data = robot.data();
        let mut scratch = checker.data();
        let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
        assert!(!s.free, "{name}");
        assert!(scratch.obstacles.contains(&[0, 0]), "{name}: {:?}", scratch.obstacles);
        assert!(
            (s.clearance + inside).abs() < 1e-9,
            "{name}: {} against {}",
            s.clearance,
            -inside
        );
        let s = checker
            .check_mut(
                &robot,
                &[0., 0., 0.],
                CableModel::Point,
                Detail::Free,
                &mut data,
                &mut scratch,
            )
            .unwrap();
        assert!(!s.free, "{name}");
    }
}

#[test]
fn a_closed_mesh_is_a_solid_and_an_open_mesh_a_surface() {
    let robot = bare_crossing_robot();
    let cube = cube_mesh(v(0., 0., 0.5), 4.0);
    assert!(cube.is_closed());
    // Every span lies inside the big cube, far from its surface: each interferes by its length.
    let checker = Interference::new(
        &robot,
        vec![Obstacle::new(ShapeKind::Mesh(std::sync::Arc::new(cube))).unwrap()],
        0.0,
    )
    .unwrap()
    .with_cable_pairs(false);
    let mut data = robot.data();
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert!(!s.free);
    assert_eq!(scratch.obstacles.len(), 4);
    let longest = (v(-1., 0., 1.) - v(0.1, 0., 0.)).norm();
    assert!((s.clearance + longest).abs() < 1e-9, "{}", s.clearance);
    // The same cube without its top face is open: a surface, and no span comes near it.
    let closed = cube_mesh(v(0., 0., 0.5), 4.0);
    let mut triangles = closed.triangles().to_vec();
    triangles.truncate(10);
    let open = Mesh::new(closed.vertices().to_vec(), triangles).unwrap();
    assert!(!open.is_closed());
    let checker = Interference::new(
        &robot,
        vec![Obstacle::new(ShapeKind::Mesh(std::sync::Arc::new(open))).unwrap()],
        0.0,
    )
    .unwrap()
    .with_cable_pairs(false);
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert!(s.free && s.clearance > 0.4, "{}", s.clearance);
    // A bare cable through an open wall (x = −0.45, crossed by cable 0) touches it: interferes.
    let wall = Mesh::new(
        vec![
            v(-0.45, -0.5, 0.),
            v(-0.45, 0.5, 0.),
            v(-0.45, 0.5, 1.),
            v(-0.45, -0.5, 1.),
        ],
        vec![[0, 1, 2], [0, 2, 3]],
    )
    .unwrap();
    let checker = Interference::new(
        &robot,
        vec![Obstacle::new(ShapeKind::Mesh(std::sync::Arc::new(wall))).unwrap()],
        0.0,
    )
    .unwrap()
    .with_cable_pairs(false);
    let mut scratch = checker.data();
    let s = full(&checker, &robot, &[0., 0., 0.], &mut data, &mut scratch);
    assert!(!s.free);
    assert!(scratch.obstacles.contains(&[0, 0]));
}

/// A planar 2T robot whose lower cables 0 and 1 cross at the origin (spans along y = x and
/// y = −x) and whose upper cables 2 and 3 cross nothing, in `layer` with diameter `diameter`.
fn layered_planar_robot(layer: [f64; 4], diameter: f64) -> Robot {
    let mut spec = RobotSpec::point(
        Motion::T2,
        vec![v(-1., -1., 0.), v(1., -1., 0.), v(-1., 1., 0.), v(1., 1., 0.)],
        vec![v(0.1, 0.1, 0.), v(-0.1, 0.1, 0.), v(-0.1, 0.2, 0.), v(0.1, 0.2, 0.)],
    );
    let mut cables = crate::cables::Cables::uniform(4, f64::INFINITY, 0.0);
    cables.diameter = vec![diameter; 4];
    cables.layer = layer.to_vec();
    spec.cables = Some(cables);
    Robot::new(spec).unwrap()
}

#[test]
fn crossed_planar_cables_in_different_layers_pass_each_other() {
    // In one plane the crossed pair meets: distance 0, it interferes at any diameter.
    let flat = layered_planar_robot([0.0; 4], 0.0);
    let checker = Interference::new(&flat, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (flat.data(), checker.data());
    let s = full(&checker, &flat, &[0., 0.], &mut data, &mut scratch);
    assert!(!s.free);
    assert_eq!(scratch.cable_pairs, vec![[0, 1]]);
    assert!(scratch.distances[1] < 1e-15);
    // Layers z = ±0.01: the spans lie in the planes z = 0.01 and z = −0.01 and their projections
    // cross, so they are 0.02 apart (the common normal is ẑ); with 5 mm cables and a 1 mm margin
    // the clearance is 0.02 − 0.005 − 0.001 = 0.014.
    let robot = layered_planar_robot([0.01, -0.01, 0.0, 0.0], 0.005);
    let checker = Interference::new(&robot, vec![], 0.001).unwrap();
    let (mut data, mut scratch) = (robot.data(), checker.data());
    let s = full(&checker, &robot, &[0., 0.], &mut data, &mut scratch);
    assert!(s.free, "{s:?} {:?}", scratch.cable_pairs);
    assert!((scratch.distances[1] - 0.02).abs() < 1e-15, "{}", scratch.distances[1]);
    // Cable 0 (layer 0.01) and cable 2 (layer 0): in parallel planes 0.01 apart, so
    // d² = d_xy² + 0.01², d_xy the distance of their non-crossing projections (the least of
    // the four end-to-span distances).
    let to_span = |p: Vector3<f64>, a: Vector3<f64>, b: Vector3<f64>| {
        let t = ((p - a).dot(&(b - a)) / (b - a).norm_squared()).clamp(0.0, 1.0);
        (a + (b - a) * t - p).norm()
    };
    let (a0, b0, a2, b2) = (v(-1., -1., 0.), v(0.1, 0.1, 0.), v(-1., 1., 0.), v(-0.1, 0.2, 0.));
    let planar = [
        to_span(a0, a2, b2),
        to_span(b0, a2, b2),
        to_span(a2, a0, b0),
        to_span(b2, a0, b0),
    ]
    .into_iter()
    .fold(f64::INFINITY, f64::min);
    // (−0.1, 0.2) to the line y = x: 0.3/√2.
    assert!((planar - 0.3 / 2f64.sqrt()).abs() < 1e-15);
    assert!((scratch.distances[2] - (planar * planar + 1e-4).sqrt()).abs() < 1e-14);
    let least = scratch.distances.iter().fold(f64::INFINITY, |m, d| m.min(*d));
    assert!((s.clearance - (least - 0.006)).abs() < 1e-15 && s.clearance <= 0.014 + 1e-15);
    // The same clearance from the clearance-only and free-only checks.
    for detail in [Detail::Clearance, Detail::Free] {
        let t = checker
            .check_mut(&robot, &[0., 0.], CableModel::Point, detail, &mut data, &mut scratch)
            .unwrap();
        assert!(t.free);
        if detail == Detail::Clearance {
            assert_eq!(t.clearance, s.clearance);
        }
    }
    // 25 mm cables need 0.025 > 0.02: the pair interferes again, by 0.005.
    let thick = layered_planar_robot([0.01, -0.01, 0.0, 0.0], 0.025);
    let checker = Interference::new(&thick, vec![], 0.0).unwrap();
    let (mut data, mut scratch) = (thick.data(), checker.data());
    let s = full(&checker, &thick, &[0., 0.], &mut data, &mut scratch);
    assert!(!s.free && scratch.cable_pairs.contains(&[0, 1]));
    assert!((s.clearance - (0.02 - 0.025)).abs() < 1e-15, "{}", s.clearance);
}

#[test]
fn layers_are_a_planar_robot_file_key() {
    let robot = layered_planar_robot([0.01, -0.01, 0.0, 0.0], 0.005);
    let text = robot.to_toml_string();
    assert!(text.contains("layer"), "{text}");
    assert_eq!(Robot::from_toml_str(&text).unwrap(), robot);
    assert_eq!(Robot::from_json_str(&robot.to_json_string()).unwrap(), robot);
    // One number for all cables.
    let flat = layered_planar_robot([0.0; 4], 0.005).to_toml_string();
    let one = Robot::from_toml_str(&flat.replace("[cables]", "[cables]\nlayer = 0.02")).unwrap();
    assert_eq!(one.spec().cables.as_ref().unwrap().layer, vec![0.02; 4]);
    // A wrong count, a non-finite layer and a spatial robot's layer name the field.
    let three = flat.replace("[cables]", "[cables]\nlayer = [0.0, 0.1, 0.2]");
    let err = Robot::from_toml_str(&three).unwrap_err().to_string();
    assert!(err.contains("cables.layer") && err.contains("expected 4"), "{err}");
    let nan = flat.replace("[cables]", "[cables]\nlayer = [0.0, nan, 0.0, 0.0]");
    let err = Robot::from_toml_str(&nan).unwrap_err().to_string();
    assert!(err.contains("cables.layer[1]") && err.contains("finite"), "{err}");
    let mut spec = crossing_robot(None).spec().clone();
    spec.cables.as_mut().unwrap().layer = vec![0.0, 0.01, 0.0, 0.0];
    let err = Robot::new(spec).unwrap_err().to_string();
    assert!(err.contains("cables.layer[1]") && err.contains("spatial"), "{err}");
}
