//! The pulley model's stiffness and equilibrium against independent references: central finite
//! differences of the cable wrench (every motion, frame and platform pulleys, fixed and swivel),
//! and Newton's convergence along the seed's trajectories.

use cdpr::presets::{self, Design};
use cdpr::study::Tracking;
use cdpr::tensions::Method;
use cdpr::trajectory::{self, Path, Plane, Shape};
use cdpr::{CableKind, CableModel, CableWorkspace, Cables, EquilibriumOptions, Motion, Robot};
use nalgebra::{Matrix3, Rotation3, Vector3, Vector6};

fn with_cables(robot: &Robot, ea: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), ea, 0.0));
    Robot::new(spec).unwrap()
}

/// Cable wrench (motion rows) of the pulley model at pose q with unstrained lengths l0.
fn wrench(robot: &Robot, q: &[f64], l0: &[f64], ws: &mut CableWorkspace) -> Vec<f64> {
    robot
        .cable_state_mut(q, l0, CableKind::Elastic, CableModel::Pulley, ws)
        .unwrap();
    let mut w = vec![0.0; robot.dof()];
    robot.cable_wrench_of(ws, &mut w).unwrap();
    w
}

/// The pose moved by δx = [δp; δθ] (δθ a world rotation vector, applied as exp([δθ]×)·R).
fn moved(robot: &Robot, q: &[f64], delta: &Vector6<f64>) -> Vec<f64> {
    let full = cdpr::pose::expand_coordinates(robot.motion(), q);
    let rotation = cdpr::pose::rotation_matrix(&Vector3::new(full[3], full[4], full[5]));
    let r = Rotation3::new(delta.fixed_rows::<3>(3).into_owned()).into_inner() * rotation;
    let (rx, ry, rz) = Rotation3::from_matrix_unchecked(r).euler_angles();
    let m = [full[0] + delta[0], full[1] + delta[1], full[2] + delta[2], rx, ry, rz];
    robot.motion().coordinates().iter().map(|&i| m[i]).collect()
}

/// max |K − K_fd| / max |K| for the pulley model at pose q with tensions t; K_fd by central
/// differences of step h, or less: a step must not slacken a cable (a stiff cable stretches
/// only micrometres).
fn stiffness_error(robot: &Robot, q: &[f64], t: &[f64], h: f64) -> (f64, f64) {
    let dof = robot.dof();
    let mut ws = CableWorkspace::new(robot);
    let mut k = vec![0.0; dof * dof];
    robot
        .stiffness_matrix_mut(q, t, CableKind::Elastic, CableModel::Pulley, &mut ws, &mut k)
        .unwrap();
    // The unstrained lengths that give t at q.
    let mut data = robot.data();
    robot.inverse_kinematics_mut(q, CableModel::Pulley, &mut data).unwrap();
    let l0: Vec<f64> = (0..robot.n_cables())
        .map(|i| data.lengths()[i] / (1.0 + t[i] / robot.axial_stiffness(i)))
        .collect();
    let stretch = (0..l0.len())
        .map(|i| data.lengths()[i] - l0[i])
        .fold(f64::INFINITY, f64::min);
    let h = h.min(0.05 * stretch);
    let w0 = wrench(robot, q, &l0, &mut ws);
    for (i, ti) in ws.tensions.iter().enumerate() {
        assert!((ti - t[i]).abs() <= 1e-9 * t[i], "tension {i}: {ti} vs {}", t[i]);
    }
    assert!(w0.iter().all(|v| v.is_finite()));
    let scale = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let mut worst = 0.0f64;
    for (col, &j) in robot.motion().coordinates().iter().enumerate() {
        let mut delta = Vector6::zeros();
        delta[j] = h;
        let plus = wrench(robot, &moved(robot, q, &delta), &l0, &mut ws);
        let minus = wrench(robot, &moved(robot, q, &(-delta)), &l0, &mut ws);
        for row in 0..dof {
            let fd = -(plus[row] - minus[row]) / (2.0 * h);
            worst = worst.max((fd - k[row * dof + col]).abs());
        }
    }
    (worst / scale, scale)
}

/// The robots of the test: every motion, frame pulleys fixed (planar) and swivel (spatial),
/// with and without platform pulleys, equal and unequal radii, crossed winding.
fn cases() -> Vec<(String, Robot, Vec<f64>)> {
    let mut out = Vec::new();
    for design in [Design::Conventional, Design::Reflective] {
        let d = design.name();
        out.push((format!("planar {d}"), presets::seed_planar(design), vec![0.03, 0.27]));
        for motion in [Motion::T3, Motion::R1T3, Motion::R3T3] {
            let robot = if motion == Motion::T3 {
                let mut spec = presets::seed_spatial(design).spec().clone();
                spec.motion = Motion::T3;
                spec.home = Some(vec![0.0, 0.0, 0.3]);
                Robot::new(spec).unwrap()
            } else {
                presets::seed_spatial_with(design, 0.030, Vector3::z(), motion).unwrap()
            };
            let q = match motion {
                Motion::T3 => vec![0.03, -0.02, 0.32],
                Motion::R1T3 => vec![0.03, -0.02, 0.32, 0.2],
                _ => vec![0.03, -0.02, 0.32, 0.06, -0.05, 0.2],
            };
            out.push((format!("spatial {d} {}", motion.name()), robot, q));
        }
    }
    let unequal = presets::seed_spatial_with(Design::Reflective, 0.022, Vector3::z(), Motion::R3T3).unwrap();
    out.push((
        "spatial r_p = 22 mm 3R3T".into(),
        unequal,
        vec![-0.04, 0.03, 0.28, -0.04, 0.07, -0.3],
    ));
    let crossed = presets::seed_spatial_with(Design::Reflective, 0.030, -Vector3::z(), Motion::R1T3).unwrap();
    out.push(("spatial crossed 1R3T".into(), crossed, vec![0.02, 0.04, 0.30, -0.1]));
    let crossed_planar =
        presets::seed_planar_with(Design::Reflective, 0.025, [cdpr::Sense::Ccw, cdpr::Sense::Cw]).unwrap();
    out.push(("planar crossed r_p = 25 mm".into(), crossed_planar, vec![-0.05, 0.33]));
    out.push((
        "planar 1R2T reflective".into(),
        planar_1r2t(true),
        vec![0.02, 0.31, 0.1],
    ));
    out.push((
        "planar 1R2T conventional".into(),
        planar_1r2t(false),
        vec![-0.03, 0.28, -0.15],
    ));
    out
}

/// A four-cable planar robot that turns (1R2T), over frame and platform fixed pulleys.
fn planar_1r2t(platform: bool) -> Robot {
    let mut spec = presets::seed_planar(Design::Reflective).spec().clone();
    spec.motion = Motion::R1T2;
    spec.frame_anchors = vec![
        Vector3::new(-0.3, 0.6, 0.0),
        Vector3::new(0.3, 0.6, 0.0),
        Vector3::new(0.3, 0.0, 0.0),
        Vector3::new(-0.3, 0.0, 0.0),
    ];
    spec.platform_anchors = vec![
        Vector3::new(-0.04, 0.03, 0.0),
        Vector3::new(0.04, 0.03, 0.0),
        Vector3::new(0.04, -0.03, 0.0),
        Vector3::new(-0.04, -0.03, 0.0),
    ];
    use cdpr::Sense::{Ccw, Cw};
    spec.frame_pulleys = Some(cdpr::FramePulleys::Fixed {
        radius: vec![0.03; 4],
        sense: vec![Cw, Ccw, Cw, Ccw],
    });
    spec.platform_pulleys = platform.then(|| cdpr::PlatformPulleys::Fixed {
        radius: vec![0.02; 4],
        sense: vec![Cw, Ccw, Cw, Ccw],
        end_angle: vec![
            -std::f64::consts::FRAC_PI_2,
            -std::f64::consts::FRAC_PI_2,
            0.0,
            std::f64::consts::PI,
        ],
    });
    spec.inertia = Matrix3::from_diagonal(&Vector3::new(0.0, 0.0, 1e-4));
    spec.t_min = vec![0.05; 4];
    spec.t_max = vec![13.0; 4];
    spec.home = Some(vec![0.0, 0.3, 0.0]);
    Robot::new(spec).unwrap()
}

#[test]
fn pulley_stiffness_matches_finite_differences() {
    for (name, robot, q) in cases() {
        let n = robot.n_cables();
        let t: Vec<f64> = (0..n).map(|i| 2.0 + 0.7 * i as f64).collect();
        for ea in [10.0, 300.0, 1e5] {
            let robot = with_cables(&robot, ea);
            let (error, scale) = stiffness_error(&robot, &q, &t, 1e-5);
            assert!(
                error <= 1e-7,
                "{name}, EA = {ea} N: max |K − K_fd| / max |K| = {error:e} (max |K| = {scale})"
            );
        }
    }
}

/// The seed's trajectory (circle d or rhombus s about the preset's home, 10 s at 100 Hz) as
/// N × dof poses, and its path.
fn seed_trajectory(robot: &Robot, circle: bool) -> (Vec<f64>, Path) {
    let home = robot.home().unwrap().to_vec();
    let planar = robot.dof() == 2;
    let size = match (planar, circle) {
        (true, true) => 0.100,
        (true, false) => 0.050,
        (false, true) => 0.150,
        (false, false) => 0.075,
    };
    let shape = if circle {
        Shape::Circle { diameter: size }
    } else {
        Shape::Rhombus { side: size }
    };
    let centre = Vector3::new(home[0], home[1], if planar { 0.0 } else { home[2] });
    let path = Path::new(centre, Plane::XY, shape).unwrap();
    let samples = trajectory::sample_count(10.0, 100.0).unwrap();
    let (mut time, mut pos, mut vel, mut acc) = (
        vec![0.0; samples],
        vec![Vector3::zeros(); samples],
        vec![Vector3::zeros(); samples],
        vec![Vector3::zeros(); samples],
    );
    trajectory::sample(&path, 10.0, 100.0, &mut time, &mut pos, &mut vel, &mut acc).unwrap();
    let mut poses = Vec::new();
    for p in &pos {
        poses.extend_from_slice(&[p.x, p.y]);
        if !planar {
            poses.push(p.z);
            poses.extend_from_slice(&home[3..]);
        }
    }
    (poses, path)
}

/// Newton on the pose with the exact Jacobian: every sample of the seed's four trajectories, on
/// both designs, converges for EA from 10 N to 1e5 N, in a few iterations from the previous
/// sample (a contraction of 0.97 per step, as with the rigid-exit Jacobian, needs hundreds).
#[test]
fn pulley_equilibrium_converges_along_the_seed_trajectories() {
    let mut summary = Vec::new();
    let mut checks = Vec::new();
    for design in [Design::Conventional, Design::Reflective] {
        for base in [presets::seed_planar(design), presets::seed_spatial(design)] {
            for circle in [true, false] {
                let (poses, path) = seed_trajectory(&base, circle);
                let samples = poses.len() / base.dof();
                for ea in [10.0, 100.0, 1e3, 1e4, 1e5] {
                    let robot = with_cables(&base, ea);
                    let mut ws = CableWorkspace::new(&robot);
                    let mut out = Tracking::with_capacity(samples, robot.dof());
                    robot
                        .track_cables_mut(
                            &poses,
                            robot.home().unwrap(),
                            CableModel::Point,
                            CableKind::Elastic,
                            false,
                            Some(&path),
                            &EquilibriumOptions::default(),
                            &mut ws,
                            &mut out,
                        )
                        .unwrap();
                    let failed = out.converged.iter().filter(|c| !**c).count();
                    let max_it = *out.iterations.iter().max().unwrap();
                    let mean_it = out.iterations.iter().sum::<usize>() as f64 / samples as f64;
                    let name = format!(
                        "{} {} {} EA = {ea}",
                        design.name(),
                        if base.dof() == 2 { "planar" } else { "spatial" },
                        if circle { "circle" } else { "rhombus" }
                    );
                    summary.push(format!(
                        "{name}: failed {failed}, iterations max {max_it} mean {mean_it:.2}"
                    ));
                    checks.push((name, failed, max_it, mean_it));
                }
            }
        }
    }
    println!("{}", summary.join("\n"));
    for (name, failed, max_it, mean_it) in checks {
        assert_eq!(failed, 0, "{name}: {failed} samples did not converge");
        // From the extrapolated previous poses, Newton converges quadratically: the tolerance,
        // then one polishing step. Where the extrapolation overshoots (a corner of the rhombus,
        // the first sample) and leaves cables slack, the solver restarts from the rigid FK of
        // L0 after one short step (measured max 5; 17 to 31 before the restart).
        assert!(mean_it <= 3.5, "{name}: {mean_it} iterations per sample");
        assert!(max_it <= 5, "{name}: {max_it} iterations");
    }
}

/// Sagging equilibrium, joint (one Newton on the pose and every catenary's (fx, fz)) against
/// nested (each catenary solved inside every pose evaluation), along the seed's spatial circle
/// with the unstrained lengths that hold each sample, warm-started from the previous poses
/// extrapolated: both converge to the same poses (the desired ones), the joint form in fewer
/// pose iterations (measured mean 2.69, max 3, against 3.25, max 4). Wall time:
/// `cargo bench --bench cables -- sagging_track`.
#[test]
fn joint_sagging_equilibrium_converges_faster_than_nested() {
    let base = presets::seed_spatial(Design::Reflective);
    let (poses, _) = seed_trajectory(&base, true);
    let dof = base.dof();
    let samples = poses.len() / dof;
    let mut spec = base.spec().clone();
    spec.cables = Some(Cables::uniform(8, 1e3, 0.01));
    let robot = Robot::new(spec).unwrap();
    let mut ws = CableWorkspace::new(&robot);
    let l0: Vec<Vec<f64>> = poses
        .chunks(dof)
        .map(|q| {
            let report = robot
                .unstrained_lengths_mut(q, CableKind::Sagging, CableModel::Point, Method::Exact, None, &mut ws)
                .unwrap();
            assert!(report.feasible);
            ws.unstrained.clone()
        })
        .collect();
    let mut results = Vec::new();
    for joint in [false, true] {
        let mut ws = CableWorkspace::new(&robot);
        let mut actual = vec![0.0; poses.len()];
        let mut iterations = Vec::new();
        for k in 0..samples {
            let guess: Vec<f64> = match k {
                0 => poses[..dof].to_vec(),
                1 => actual[..dof].to_vec(),
                _ => (0..dof)
                    .map(|j| 2.0 * actual[(k - 1) * dof + j] - actual[(k - 2) * dof + j])
                    .collect(),
            };
            let out = &mut actual[k * dof..(k + 1) * dof];
            let options = EquilibriumOptions::default();
            let report = if joint {
                robot.equilibrium_joint_mut(&l0[k], Some(&guess), None, &options, &mut ws, out)
            } else {
                let (kind, model) = (CableKind::Sagging, CableModel::Point);
                robot.equilibrium_nested_mut(&l0[k], kind, model, Some(&guess), None, &options, &mut ws, out)
            }
            .unwrap();
            assert!(report.converged, "joint {joint}, sample {k}: {report:?}");
            // Every catenary holds the returned pose: re-solved from cold, the wrench balances.
            let mut check = CableWorkspace::new(&robot);
            assert!(robot
                .cable_state_mut(out, &l0[k], CableKind::Sagging, CableModel::Point, &mut check)
                .unwrap());
            for i in 0..8 {
                assert!((check.tensions[i] - ws.tensions[i]).abs() <= 1e-8 * (1.0 + ws.tensions[i]));
            }
            let error = (0..dof)
                .map(|j| (out[j] - poses[k * dof + j]).abs())
                .fold(0.0, f64::max);
            assert!(
                error <= 1e-8,
                "joint {joint}, sample {k}: {error} from the desired pose"
            );
            iterations.push(report.iterations);
        }
        let mean = iterations.iter().sum::<usize>() as f64 / samples as f64;
        let max = *iterations.iter().max().unwrap();
        println!("joint {joint}: pose iterations mean {mean:.2} max {max}");
        results.push((mean, max, actual));
    }
    let (nested, joint) = (&results[0], &results[1]);
    assert!(
        joint.0 <= 2.75 && joint.1 <= 3,
        "joint: mean {} max {}",
        joint.0,
        joint.1
    );
    assert!(joint.0 < nested.0 - 0.5, "joint {} vs nested {}", joint.0, nested.0);
    let gap = joint
        .2
        .iter()
        .zip(&nested.2)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(gap <= 1e-9, "joint and nested poses differ by {gap}");
}
