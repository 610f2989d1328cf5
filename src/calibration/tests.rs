use nalgebra::Vector3;

use super::geometry::{cable_jacobian, nominal_parameters, CableParameters};
use super::*;
use crate::kinematics::CableModel;
use crate::model::FramePulleys;
use crate::presets::{self, Design};
use crate::splitmix::SplitMix64;
use crate::{Motion, RobotSpec};

#[path = "../../tests/common/robots.rs"]
mod robots;

fn random_robot(motion: Motion, n: usize, rng: &mut SplitMix64) -> Robot {
    robots::random_robot(motion, n, &mut |lo, hi| rng.uniform(lo, hi))
}

fn random_pose(motion: Motion, rng: &mut SplitMix64, size: f64) -> Vec<f64> {
    motion
        .coordinates()
        .iter()
        .map(|&c| {
            if c < 3 {
                rng.uniform(-size, size)
            } else {
                rng.uniform(-1.5 * size, 1.5 * size)
            }
        })
        .collect()
}

fn pulley_robots() -> Vec<(Robot, Vec<f64>)> {
    let tilted = presets::seed_spatial_with(
        Design::Reflective,
        0.03,
        Vector3::new(0.2, 0.1, 1.0).normalize(),
        Motion::R3T3,
    )
    .unwrap();
    vec![
        (presets::seed_planar(Design::Conventional), vec![0.03, 0.28]),
        (presets::seed_planar(Design::Reflective), vec![-0.02, 0.33]),
        (
            presets::seed_spatial(Design::Conventional),
            vec![0.02, -0.03, 0.28, 0.1],
        ),
        (presets::seed_spatial(Design::Reflective), vec![0.02, -0.03, 0.28, 0.1]),
        (tilted, vec![0.02, -0.01, 0.3, 0.05, -0.04, 0.1]),
    ]
}

/// The analytic derivatives against central finite differences of the length, and the
/// length against the core's own inverse kinematics.
#[test]
fn jacobians_match_finite_differences() {
    let mut rng = SplitMix64(5);
    let mut cases: Vec<(Robot, Vec<f64>, CableModel)> = Vec::new();
    for motion in Motion::ALL {
        let robot = random_robot(motion, motion.dof() + 2, &mut rng);
        let q = random_pose(motion, &mut rng, 0.2);
        cases.push((robot, q, CableModel::Point));
    }
    for (robot, q) in pulley_robots() {
        cases.push((robot.clone(), q.clone(), CableModel::Point));
        cases.push((robot, q, CableModel::Pulley));
    }
    let h = 1e-6;
    let mut radius_checked = 0;
    for (robot, q, model) in &cases {
        let motion = robot.motion();
        let mut data = robot.data();
        robot.inverse_kinematics_mut(q, *model, &mut data).unwrap();
        let pose = Pose::from_coordinates(motion, q).unwrap();
        for i in 0..robot.n_cables() {
            let base = nominal_parameters(robot, i);
            let jac = cable_jacobian(robot, *model, i, &base, &pose).unwrap();
            assert!(
                (jac.length - data.lengths()[i]).abs() < 1e-12,
                "{:?} {model:?} cable {i}: length differs from IK",
                motion
            );
            let length = |p: &CableParameters, q: &[f64]| {
                let pose = Pose::from_coordinates(motion, q).unwrap();
                cable_jacobian(robot, *model, i, p, &pose).unwrap().length
            };
            let dims = motion.position_dim();
            for a in 0..dims {
                let mut plus = base;
                let mut minus = base;
                plus.frame[a] += h;
                minus.frame[a] -= h;
                let fd = (length(&plus, q) - length(&minus, q)) / (2.0 * h);
                assert!(
                    (fd - jac.d_frame[a]).abs() < 1e-7,
                    "{motion:?} {model:?} da[{i}][{a}]: {fd} vs {}",
                    jac.d_frame[a]
                );
                let mut plus = base;
                let mut minus = base;
                plus.platform[a] += h;
                minus.platform[a] -= h;
                let fd = (length(&plus, q) - length(&minus, q)) / (2.0 * h);
                assert!(
                    (fd - jac.d_platform[a]).abs() < 1e-7,
                    "{motion:?} {model:?} db[{i}][{a}]: {fd} vs {}",
                    jac.d_platform[a]
                );
            }
            if geometry::uses_pulleys(robot, *model) {
                let mut plus = base;
                let mut minus = base;
                plus.radius += h;
                minus.radius -= h;
                let fd = (length(&plus, q) - length(&minus, q)) / (2.0 * h);
                assert!(
                    (fd - jac.d_radius).abs() < 1e-7,
                    "{motion:?} dr[{i}]: {fd} vs {}",
                    jac.d_radius
                );
                assert!(jac.d_radius.abs() > 1e-3, "a vacuous radius derivative");
                radius_checked += 1;
            } else {
                assert_eq!(jac.d_radius, 0.0);
            }
            for j in 0..robot.dof() {
                let mut plus = q.clone();
                let mut minus = q.clone();
                plus[j] += h;
                minus[j] -= h;
                let fd = (length(&base, &plus) - length(&base, &minus)) / (2.0 * h);
                assert!(
                    (fd - jac.d_pose[j]).abs() < 1e-7,
                    "{motion:?} {model:?} dq[{i}][{j}]: {fd} vs {}",
                    jac.d_pose[j]
                );
            }
        }
    }
    assert!(radius_checked >= 20);
}

/// Readings of `truth` at `poses` plus offsets and gains (g·m = l + o ⇒ m = (l + o)/g).
fn simulate(truth: &Robot, model: CableModel, poses: &[Vec<f64>], offsets: &[f64], gains: &[f64]) -> Vec<f64> {
    let mut data = truth.data();
    let mut out = Vec::new();
    for q in poses {
        truth.inverse_kinematics_mut(q, model, &mut data).unwrap();
        for i in 0..truth.n_cables() {
            out.push((data.lengths()[i] + offsets[i]) / gains[i]);
        }
    }
    out
}

fn perturbed(robot: &Robot, rng: &mut SplitMix64, size: f64, keep: &[(usize, usize)]) -> Robot {
    let mut spec = robot.spec().clone();
    let pd = robot.motion().position_dim();
    for i in 0..robot.n_cables() {
        for a in 0..pd {
            if !keep.contains(&(i, a)) {
                spec.frame_anchors[i][a] += rng.uniform(-size, size);
            }
        }
    }
    Robot::new(spec).unwrap()
}

fn gauge(motion: Motion) -> (Vec<String>, Vec<(usize, usize)>) {
    let coords: Vec<(usize, usize)> = if motion.is_planar() {
        vec![(0, 0), (0, 1), (1, 1)]
    } else {
        vec![(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)]
    };
    let names = coords
        .iter()
        .map(|&(i, a)| parameter_name(i, Slot::from_index(a)))
        .collect();
    (names, coords)
}

#[test]
fn noise_free_readings_give_the_truth_back_for_every_motion() {
    let mut rng = SplitMix64(11);
    for motion in Motion::ALL {
        for n in [motion.dof() + 2, 12] {
            let nominal = random_robot(motion, n, &mut rng);
            let (fixed, keep) = gauge(motion);
            let truth = perturbed(&nominal, &mut rng, 0.01, &keep);
            let poses: Vec<Vec<f64>> = (0..40).map(|_| random_pose(motion, &mut rng, 0.25)).collect();
            let offsets: Vec<f64> = (0..n).map(|_| rng.uniform(-0.005, 0.005)).collect();
            let lengths = simulate(&truth, CableModel::Point, &poses, &offsets, &vec![1.0; n]);
            let options = CalibrationOptions {
                fixed,
                ..CalibrationOptions::default()
            };
            let mut calibrator = Calibrator::new(&nominal, &lengths, None, None, options).unwrap();
            let report = calibrator.solve();
            assert!(report.converged, "{motion:?} n={n}: {report:?}");
            assert!(report.cost < 1e-20, "{motion:?} n={n}: {report:?}");
            let robot = calibrator.calibrated_robot().unwrap();
            for i in 0..n {
                let error = (robot.frame_anchors()[i] - truth.frame_anchors()[i]).norm();
                assert!(error < 1e-8, "{motion:?} n={n} anchor {i}: {error}");
                assert!((calibrator.offsets()[i] - offsets[i]).abs() < 1e-8);
            }
            let estimated = calibrator.poses();
            for (k, q) in poses.iter().enumerate() {
                for j in 0..motion.dof() {
                    assert!((estimated[k * motion.dof() + j] - q[j]).abs() < 1e-7);
                }
            }
            // The start was off by centimetres: the solver did the work.
            assert!(report.iterations >= 2);
        }
    }
}

#[test]
fn pulley_radii_gains_and_platform_anchors_come_back() {
    let mut rng = SplitMix64(3);
    let nominal = presets::seed_spatial(Design::Conventional);
    let n = nominal.n_cables();
    let mut spec = nominal.spec().clone();
    for i in 0..n {
        for a in 0..3 {
            spec.frame_anchors[i][a] += rng.uniform(-0.004, 0.004);
        }
    }
    if let Some(FramePulleys::Swivel { radius, .. }) = &mut spec.frame_pulleys {
        for r in radius.iter_mut() {
            *r += rng.uniform(-0.003, 0.003);
        }
    }
    let truth = Robot::new(spec).unwrap();
    let poses: Vec<Vec<f64>> = (0..60)
        .map(|_| {
            vec![
                rng.uniform(-0.12, 0.12),
                rng.uniform(-0.12, 0.12),
                rng.uniform(0.15, 0.42),
                rng.uniform(-0.5, 0.5),
            ]
        })
        .collect();
    let gains: Vec<f64> = (0..n).map(|_| 1.0 + rng.uniform(-0.01, 0.01)).collect();
    let lengths = simulate(&truth, CableModel::Pulley, &poses, &vec![0.0; n], &gains);
    // Known poses pin every gauge direction.
    let known: Vec<f64> = poses.iter().flatten().copied().collect();
    let options = CalibrationOptions {
        model: CableModel::Pulley,
        free: Free {
            frame_anchors: true,
            offsets: true,
            gains: true,
            pulley_radii: true,
            platform_anchors: false,
        },
        ..CalibrationOptions::default()
    };
    let mut calibrator = Calibrator::new(&nominal, &lengths, Some(&known), None, options).unwrap();
    let report = calibrator.solve();
    assert!(report.converged, "{report:?}");
    let robot = calibrator.calibrated_robot().unwrap();
    for i in 0..n {
        assert!((robot.frame_anchors()[i] - truth.frame_anchors()[i]).norm() < 1e-8);
        assert!((calibrator.gains()[i] - gains[i]).abs() < 1e-9);
    }
    match (robot.frame_pulleys(), truth.frame_pulleys()) {
        (Some(FramePulleys::Swivel { radius: a, .. }), Some(FramePulleys::Swivel { radius: b, .. })) => {
            for i in 0..n {
                assert!((a[i] - b[i]).abs() < 1e-8, "radius {i}: {} vs {}", a[i], b[i]);
            }
        }
        _ => panic!("the calibrated robot lost its pulleys"),
    }
}

#[test]
fn every_unobservable_case_is_named() {
    let mut rng = SplitMix64(23);
    // Spatial 3R3T, no gauge fixed, poses unknown: the whole robot's rigid motion.
    let nominal = random_robot(Motion::R3T3, 8, &mut rng);
    let poses: Vec<Vec<f64>> = (0..30).map(|_| random_pose(Motion::R3T3, &mut rng, 0.2)).collect();
    let lengths = simulate(&nominal, CableModel::Point, &poses, &[0.0; 8], &[1.0; 8]);
    let err = Calibrator::new(&nominal, &lengths, None, None, CalibrationOptions::default())
        .unwrap_err()
        .to_string();
    for words in [
        "rotation about z of the whole robot is unobservable",
        "rotation about x of the whole robot",
        "rotation about y of the whole robot",
        "translation along x of the whole robot",
        "translation along y of the whole robot",
        "translation along z of the whole robot",
        "frame_anchors[",
        "or give a known pose",
    ] {
        assert!(err.contains(words), "missing '{words}' in: {err}");
    }
    // Fixing the gauge makes it observable.
    let (fixed, _) = gauge(Motion::R3T3);
    let options = CalibrationOptions {
        fixed: fixed.clone(),
        ..CalibrationOptions::default()
    };
    assert!(Calibrator::new(&nominal, &lengths, None, None, options).is_ok());
    // Fixing only x of anchor 0 leaves the rest.
    let options = CalibrationOptions {
        fixed: vec!["frame_anchors[0].x".into()],
        ..CalibrationOptions::default()
    };
    let err = Calibrator::new(&nominal, &lengths, None, None, options)
        .unwrap_err()
        .to_string();
    assert!(err.contains("rotation about z"), "{err}");
    assert!(!err.contains("translation along x"), "{err}");

    // Platform frame: platform anchors free, gauge of the frame fixed.
    let options = CalibrationOptions {
        fixed: fixed.clone(),
        free: Free {
            frame_anchors: true,
            platform_anchors: true,
            offsets: true,
            ..Free::default()
        },
        ..CalibrationOptions::default()
    };
    let err = Calibrator::new(&nominal, &lengths, None, None, options)
        .unwrap_err()
        .to_string();
    for words in [
        "a rotation about z of the platform frame",
        "a rotation about x of the platform frame",
        "a shift along x of the platform frame",
        "a shift along z of the platform frame",
        "platform_anchors[",
    ] {
        assert!(err.contains(words), "missing '{words}' in: {err}");
    }
    assert!(!err.contains("whole robot"), "{err}");

    // A cable that never changes direction: a 2T robot moved along cable 0's line only.
    let planar = random_robot(Motion::T2, 4, &mut rng);
    let a0 = planar.frame_anchors()[0];
    let b0 = planar.platform_anchors()[0];
    let direction = (a0 - b0).normalize();
    let line: Vec<Vec<f64>> = (0..30)
        .map(|k| {
            let s = -0.2 + 0.4 * k as f64 / 29.0;
            vec![direction.x * s, direction.y * s]
        })
        .collect();
    let lengths = simulate(&planar, CableModel::Point, &line, &[0.0; 4], &[1.0; 4]);
    let known: Vec<f64> = line.iter().flatten().copied().collect();
    let err = Calibrator::new(&planar, &lengths, Some(&known), None, CalibrationOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("frame anchor 0 sliding along cable 0 against its offset (cable 0 never changes direction)"),
        "{err}"
    );
    assert!(!err.contains("cable 1 never"), "{err}");

    // Gains with unknown poses and one effector point: a common scale (with the rotation
    // that keeps the fixed coordinates).
    let robot = random_robot(Motion::T3, 6, &mut rng);
    let mut spec = robot.spec().clone();
    spec.platform_anchors = vec![Vector3::zeros(); 6];
    let point = Robot::new(spec).unwrap();
    let (fixed, _) = gauge(Motion::T3);
    let options = CalibrationOptions {
        fixed,
        free: Free {
            frame_anchors: true,
            offsets: true,
            gains: true,
            ..Free::default()
        },
        ..CalibrationOptions::default()
    };
    let poses: Vec<Vec<f64>> = (0..40).map(|_| random_pose(Motion::T3, &mut rng, 0.2)).collect();
    let lengths = simulate(&point, CableModel::Point, &poses, &[0.0; 6], &[1.0; 6]);
    let err = Calibrator::new(&point, &lengths, None, None, options)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("a common scale of the whole robot against the gains is unobservable"),
        "{err}"
    );
    assert!(!err.contains("rotation"), "{err}");
}

#[test]
fn names_parse_and_bad_options_are_errors() {
    assert_eq!(
        parse_parameter("frame_anchors[3].y", 4, 3).unwrap(),
        (3, Slot::Frame(1))
    );
    assert_eq!(
        parse_parameter("platform_anchors[0].z", 4, 3).unwrap(),
        (0, Slot::Platform(2))
    );
    assert_eq!(parse_parameter("offsets[2]", 4, 3).unwrap(), (2, Slot::Offset));
    assert!(parse_parameter("offsets[4]", 4, 3).is_err());
    assert!(parse_parameter("frame_anchors[0].z", 4, 2).is_err());
    assert!(parse_parameter("anchors[0].x", 4, 3).is_err());
    assert_eq!(parameter_name(3, Slot::Frame(1)), "frame_anchors[3].y");
    let robot = presets::seed_spatial(Design::Conventional);
    let lengths = vec![0.5; 8 * 10];
    let reference = [0.0, 0.0, 0.3, 0.0];
    let err = Calibrator::new(&robot, &lengths, None, Some(&reference), CalibrationOptions::default()).unwrap_err();
    assert!(err.to_string().contains("'offsets' cannot be free"), "{err}");
    let options = CalibrationOptions {
        free: Free {
            pulley_radii: true,
            ..Free::default()
        },
        ..CalibrationOptions::default()
    };
    assert!(Calibrator::new(&robot, &lengths, None, None, options)
        .unwrap_err()
        .to_string()
        .contains("model='pulley'"));
    assert!(Free::from_names(&["anchors"]).is_err());
    assert!(Calibrator::new(&robot, &[0.5; 7], None, None, CalibrationOptions::default()).is_err());
}

/// The Schur-complement step equals the dense solve of the full damped normal equations.
#[test]
fn schur_step_equals_the_dense_damped_step() {
    let mut rng = SplitMix64(7);
    for motion in [Motion::R1T2, Motion::R1T3, Motion::R3T3] {
        let n = motion.dof() + 2;
        let nominal = random_robot(motion, n, &mut rng);
        let (fixed, keep) = gauge(motion);
        let truth = perturbed(&nominal, &mut rng, 0.01, &keep);
        let poses: Vec<Vec<f64>> = (0..12).map(|_| random_pose(motion, &mut rng, 0.25)).collect();
        let mut known: Vec<f64> = poses.iter().flatten().copied().collect();
        known[0] = f64::NAN; // one partly known pose
        for v in known.iter_mut().skip(motion.dof()) {
            *v = f64::NAN;
        }
        let lengths = simulate(&truth, CableModel::Point, &poses, &vec![0.01; n], &vec![1.0; n]);
        let options = CalibrationOptions {
            fixed,
            loss: Loss::SoftL1,
            loss_scale: 0.002,
            ..CalibrationOptions::default()
        };
        let mut c = Calibrator::new(&nominal, &lengths, Some(&known), None, options).unwrap();
        let damping = 0.3;
        c.build(damping).unwrap();
        c.solve_step().unwrap();
        // Dense J (weighted) over [θ, unknown pose coordinates].
        let p = c.free.len();
        let mut columns = vec![];
        for k in 0..c.samples {
            for j in 0..c.dof {
                if c.pose_free[k][j] {
                    columns.push((k, j));
                }
            }
        }
        let total = p + columns.len();
        let m = c.samples * n;
        let mut jac = DMatrix::zeros(m, total);
        let mut r = nalgebra::DVector::zeros(m);
        for k in 0..c.samples {
            for i in 0..n {
                let index = k * n + i;
                let sw = c.current.weights[index].sqrt();
                r[index] = c.current.residuals[index] * sw;
                for a in 0..SLOTS {
                    let g = c.slot_index[i][a];
                    if g != NONE {
                        jac[(index, g)] = c.current.d_theta[index * SLOTS + a] * sw;
                    }
                }
                for (col, &(kk, j)) in columns.iter().enumerate() {
                    if kk == k {
                        jac[(index, p + col)] = c.current.d_pose[index * 6 + j] * sw;
                    }
                }
            }
        }
        let mut normal = jac.transpose() * &jac;
        let max = (0..total).map(|j| normal[(j, j)]).fold(0.0, f64::max);
        let _ = max;
        for j in 0..total {
            let d = normal[(j, j)];
            normal[(j, j)] += damping * d;
        }
        let step = normal.cholesky().unwrap().solve(&(-(jac.transpose() * &r)));
        for j in 0..p {
            assert!(
                (step[j] - c.step_theta[j]).abs() < 1e-9 * (1.0 + step[j].abs()),
                "{motion:?} θ{j}: {} vs {}",
                step[j],
                c.step_theta[j]
            );
        }
        for (col, &(k, j)) in columns.iter().enumerate() {
            let slot = c.pose_free[k][..j].iter().filter(|&&f| f).count();
            let ours = c.step_pose[k][slot];
            assert!(
                (step[p + col] - ours).abs() < 1e-9 * (1.0 + ours.abs()),
                "{motion:?} q{k},{j}"
            );
        }
    }
}

/// The robot, the poses' positions, the offsets and the readings scaled by `s` (a change of
/// length unit).
fn scaled_problem(robot: &Robot, poses: &[Vec<f64>], offsets: &[f64], s: f64) -> (Robot, Vec<Vec<f64>>, Vec<f64>) {
    let mut spec = robot.spec().clone();
    spec.frame_anchors.iter_mut().for_each(|a| *a *= s);
    spec.platform_anchors.iter_mut().for_each(|b| *b *= s);
    let scaled = Robot::new(spec).unwrap();
    let coordinates = robot.motion().coordinates();
    let poses = poses
        .iter()
        .map(|q| {
            q.iter()
                .zip(coordinates)
                .map(|(v, &c)| if c < 3 { v * s } else { *v })
                .collect()
        })
        .collect();
    (scaled, poses, offsets.iter().map(|o| o * s).collect())
}

#[test]
fn observability_and_estimates_do_not_depend_on_the_length_unit() {
    let mut rng = SplitMix64(33);
    for motion in Motion::ALL {
        for n in [motion.dof() + 2, 12] {
            let nominal = random_robot(motion, n, &mut rng);
            let (fixed, keep) = gauge(motion);
            let truth = perturbed(&nominal, &mut rng, 0.01, &keep);
            let poses: Vec<Vec<f64>> = (0..30).map(|_| random_pose(motion, &mut rng, 0.25)).collect();
            let offsets: Vec<f64> = (0..n).map(|_| rng.uniform(-0.005, 0.005)).collect();
            let noise: Vec<f64> = (0..30 * n).map(|_| rng.uniform(-1e-4, 1e-4)).collect();
            let mut reference: Option<(Vec<f64>, Vec<f64>, f64)> = None;
            let mut message: Option<Vec<String>> = None;
            for s in [1e-3, 1.0, 1e3] {
                let (nominal_s, poses_s, offsets_s) = scaled_problem(&nominal, &poses, &offsets, s);
                let (truth_s, _, _) = scaled_problem(&truth, &poses, &offsets, s);
                let mut lengths = simulate(&truth_s, CableModel::Point, &poses_s, &offsets_s, &vec![1.0; n]);
                lengths.iter_mut().zip(&noise).for_each(|(l, e)| *l += e * s);
                // Without a gauge: the same directions are named at every scale.
                let err = Calibrator::new(&nominal_s, &lengths, None, None, CalibrationOptions::default())
                    .unwrap_err()
                    .to_string();
                for words in [
                    "rotation about z of the whole robot is unobservable",
                    "translation along x of the whole robot is unobservable",
                    "translation along y of the whole robot is unobservable",
                ] {
                    assert!(err.contains(words), "{motion:?} n={n} s={s}: {err}");
                }
                // Every null direction is named by its family, none as an unexplained mix.
                assert!(!err.contains("combination"), "{motion:?} n={n} s={s}: {err}");
                // The same directions at every scale (the example coordinates may differ).
                let named: Vec<String> = err
                    .split("; ")
                    .map(|part| part.split(" is unobservable").next().unwrap().to_string())
                    .collect();
                match &message {
                    None => message = Some(named),
                    Some(m) => assert_eq!(&named, m, "{motion:?} n={n} s={s}"),
                }
                let options = CalibrationOptions {
                    fixed: fixed.clone(),
                    // The 12-cable 3T case takes about 500 iterations at every scale.
                    max_iterations: 2000,
                    ..CalibrationOptions::default()
                };
                let mut calibrator = Calibrator::new(&nominal_s, &lengths, None, None, options)
                    .unwrap_or_else(|e| panic!("{motion:?} n={n} s={s}: {e}"));
                let report = calibrator.solve();
                assert!(report.converged, "{motion:?} n={n} s={s}: {report:?}");
                let values: Vec<f64> = calibrator.values().iter().map(|v| v / s).collect();
                // The solve stops when a step lowers the objective by less than `tol` relative, so
                // it stands within about sqrt(2·tol·(m − p)) standard deviations of the minimum
                // along each parameter, and two solves within twice that: what a rounding
                // difference between units can move them by in a flat valley. Where the data fix
                // a parameter to 5 mm, that is below 1e-7 m.
                let covariance = calibrator.covariance();
                let dof_residual = (lengths.len() - (values.len() + 30 * motion.dof())) as f64;
                let reach = 2.0 * (2.0 * CalibrationOptions::default().tol * dof_residual).sqrt();
                let stds: Vec<f64> = (0..values.len()).map(|j| covariance[(j, j)].sqrt() / s).collect();
                let cost = report.cost / (s * s);
                match &reference {
                    None => reference = Some((values, stds, cost)),
                    Some((r, r_stds, r_cost)) => {
                        assert!(
                            (cost - r_cost).abs() <= 1e-9 * r_cost,
                            "{motion:?} n={n} s={s}: cost {cost} vs {r_cost}"
                        );
                        // Where the information matrix is not positive definite in floating point
                        // at either scale (no covariance), a direction is flat to rounding and the
                        // estimates along it are not determined: only the cost is compared.
                        let formed = stds.iter().chain(r_stds).all(|v| v.is_finite());
                        for ((a, b), std) in values.iter().zip(r).zip(&stds) {
                            if formed {
                                let bound = 1e-7_f64.max(reach * std);
                                assert!((a - b).abs() < bound, "{motion:?} n={n} s={s}: {a} vs {b} (std {std})");
                            }
                        }
                    }
                }
            }
        }
    }
}
