//! Forward kinematics: what `converged` promises (the conventions' FK section), angle
//! wrapping, and FK∘IK = id. References are independent of the solver: bounds that hold for
//! every pose, residuals recomputed by inverse kinematics, and finite-difference Jacobians.

mod common;

use std::f64::consts::{PI, TAU};

use cdpr::presets::{self, Design};
use cdpr::{CableModel, CdprError, FkOptions, Motion, Robot, RobotSpec};
use common::{fk, random_pose, random_robot, Lcg};
use nalgebra::{DMatrix, Vector3};
use proptest::prelude::*;

fn lengths(robot: &Robot, q: &[f64], model: CableModel) -> Vec<f64> {
    let mut data = robot.data();
    robot.inverse_kinematics_mut(q, model, &mut data).unwrap();
    data.lengths().to_vec()
}

/// ‖l(q) − target‖₂ by a fresh inverse kinematics.
fn residual(robot: &Robot, q: &[f64], target: &[f64], model: CableModel) -> f64 {
    lengths(robot, q, model)
        .iter()
        .zip(target)
        .map(|(l, t)| (l - t) * (l - t))
        .sum::<f64>()
        .sqrt()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

/// ∂l/∂q by central differences (n × dof).
fn fd_jacobian(robot: &Robot, q: &[f64], model: CableModel) -> DMatrix<f64> {
    let h = 1e-6;
    let mut jac = DMatrix::zeros(robot.n_cables(), robot.dof());
    for j in 0..robot.dof() {
        let (mut plus, mut minus) = (q.to_vec(), q.to_vec());
        plus[j] += h;
        minus[j] -= h;
        let (lp, lm) = (lengths(robot, &plus, model), lengths(robot, &minus, model));
        for i in 0..robot.n_cables() {
            jac[(i, j)] = (lp[i] - lm[i]) / (2.0 * h);
        }
    }
    jac
}

/// The spatial seed robot (both models) and the 6-DoF example, each with a pose off home.
fn test_beds() -> Vec<(&'static str, Robot, Vec<f64>, CableModel)> {
    let spatial = || presets::seed_spatial(Design::Conventional);
    vec![
        (
            "seed_spatial/point",
            spatial(),
            vec![0.03, -0.02, 0.31, 0.1],
            CableModel::Point,
        ),
        (
            "seed_spatial/pulley",
            spatial(),
            vec![0.03, -0.02, 0.31, 0.1],
            CableModel::Pulley,
        ),
        (
            "example_6dof",
            presets::example_6dof(),
            vec![0.4, -0.3, 1.7, 0.05, -0.04, 0.1],
            CableModel::Point,
        ),
    ]
}

/// For the point model, |l_i − l_j| ≤ |a_i − a_j| + |b_i − b_j| at every pose (triangle
/// inequality), so target lengths that break it by m miss by at least m/√2 wherever the
/// platform is.
fn triangle_lower_bound(robot: &Robot, target: &[f64]) -> f64 {
    let (a, b) = (robot.frame_anchors(), robot.platform_anchors());
    let mut bound = 0.0f64;
    for i in 0..target.len() {
        for j in 0..i {
            let gap = (target[i] - target[j]).abs() - (a[i] - a[j]).norm() - (b[i] - b[j]).norm();
            bound = bound.max(gap / 2f64.sqrt());
        }
    }
    bound
}

#[test]
fn inconsistent_lengths_are_not_converged() {
    let options = FkOptions::default();
    for (name, robot, q, model) in test_beds() {
        let n = robot.n_cables();
        let exact = lengths(&robot, &q, model);
        let doubled: Vec<f64> = exact.iter().map(|l| 2.0 * l).collect();
        // Each cable longer than the one before it by more than the robot's span: breaks the
        // triangle inequality by at least 0.5 m for each neighbouring pair.
        let span = robot.frame_anchors().iter().map(|a| a.norm()).fold(0.0, f64::max) * 2.0
            + robot.platform_anchors().iter().map(|b| b.norm()).fold(0.0, f64::max) * 2.0;
        let staggered: Vec<f64> = exact
            .iter()
            .enumerate()
            .map(|(i, l)| l + (span + 0.5) * i as f64)
            .collect();
        let mut cases = vec![
            ("all -1", vec![-1.0; n]),
            ("all 0", vec![0.0; n]),
            ("staggered", staggered),
        ];
        // Doubling is inconsistent for the 6-DoF example. It is not for the seed robot, whose
        // cables come in parallel pairs (four distinct lengths for four dof): there FK finds
        // a real pose for doubled lengths, so only the general promise below is checked.
        cases.push(("doubled", doubled));
        for (case, target) in &cases {
            for guess in [Some(q.as_slice()), None] {
                let (out, report) = fk(&robot, target, model, guess, &options);
                // The report carries the residual at the returned pose.
                let check = residual(&robot, &out, target, model);
                assert!(
                    (report.residual - check).abs() <= 1e-9 * check.max(1.0),
                    "{name} {case}: reported {} recomputed {check}",
                    report.residual
                );
                assert_eq!(
                    report.converged,
                    check <= options.max_residual,
                    "{name} {case}: {report:?}"
                );
                if *case == "doubled" && name.starts_with("seed_spatial") {
                    continue;
                }
                assert!(!report.converged, "{name} {case} guess {guess:?}: {report:?}");
                assert!(report.residual > options.max_residual, "{name} {case}: {report:?}");
                // Every cable length is ≥ 0, so every pose misses by at least 1 per cable.
                if *case == "all -1" {
                    assert!(report.residual >= (n as f64).sqrt() - 1e-12, "{name}: {report:?}");
                }
                if model == CableModel::Point {
                    let bound = triangle_lower_bound(&robot, target);
                    assert!(report.residual >= bound - 1e-12, "{name} {case}: {report:?} < {bound}");
                    if *case == "staggered" {
                        assert!(bound > 0.1, "{name}: bound {bound}");
                    }
                }
            }
        }
    }
}

/// A square robot started exactly at its symmetric point: Jᵀr = 0 there, the Jacobian is
/// singular, and the lengths are far from met. The old solver called this converged.
#[test]
fn singular_stationary_start_is_not_converged() {
    // 2T: anchors (±0.5, 0); at the origin both cables are 0.5 long and horizontal.
    let planar = Robot::new(RobotSpec::point(
        Motion::T2,
        vec![Vector3::new(-0.5, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0)],
        vec![Vector3::zeros(); 2],
    ))
    .unwrap();
    // 3T: three anchors at 120° on the unit circle in z = 0; at the origin all lie in-plane.
    let spatial = Robot::new(RobotSpec::point(
        Motion::T3,
        (0..3)
            .map(|k| {
                let a = TAU * k as f64 / 3.0;
                Vector3::new(a.cos(), a.sin(), 0.0)
            })
            .collect(),
        vec![Vector3::zeros(); 3],
    ))
    .unwrap();
    let options = FkOptions::default();
    for (robot, radius, length) in [(planar, 0.5, 0.7), (spatial, 1.0, 1.2)] {
        let n = robot.n_cables();
        let target = vec![length; n];
        let start = vec![0.0; robot.dof()];
        let (out, report) = fk(&robot, &target, CableModel::Point, Some(&start), &options);
        assert!(!report.converged, "{:?}: {report:?}", robot.motion());
        // Each cable is `radius` long at the start.
        let expected = (n as f64).sqrt() * (length - radius);
        assert!((report.residual - expected).abs() < 1e-12, "{report:?} vs {expected}");
        assert!(max_abs_diff(&out, &start) < 1e-12);
        // Off the symmetric point the solver finds an assembly (0, ±√(length² − r²)) exactly.
        let mut nudged = start.clone();
        nudged[robot.dof() - 1] = 0.1;
        let (out, report) = fk(&robot, &target, CableModel::Point, Some(&nudged), &options);
        assert!(report.converged && report.residual < 1e-12, "{report:?}");
        let height = (length * length - radius * radius).sqrt();
        assert!((out[robot.dof() - 1] - height).abs() < 1e-10, "{out:?}");
    }
}

#[test]
fn noise_within_max_residual_converges_near_the_pose() {
    let mut rng = Lcg(41);
    let options = FkOptions::default();
    for (name, robot, q, model) in test_beds() {
        for _ in 0..10 {
            let exact = lengths(&robot, &q, model);
            let noisy: Vec<f64> = exact.iter().map(|l| l + rng.uniform(-1e-4, 1e-4)).collect();
            let noise = residual(&robot, &q, &noisy, model);
            assert!(noise < 0.3 * options.max_residual);
            let guess: Vec<f64> = q.iter().map(|v| v + 1e-3).collect();
            let (out, report) = fk(&robot, &noisy, model, Some(&guess), &options);
            assert!(report.converged, "{name}: {report:?}");
            // The least-squares minimum is no worse than the true pose.
            assert!(
                report.residual <= noise * (1.0 + 1e-9),
                "{name}: {report:?} noise {noise}"
            );
            let check = residual(&robot, &out, &noisy, model);
            assert!((report.residual - check).abs() < 1e-12);
            assert!(max_abs_diff(&out, &q) < 0.02, "{name}: {out:?} vs {q:?}");
            // First-order optimality against a finite-difference Jacobian: Jᵀr ≈ 0 (about 0.5
            // of |J||r| at the start; the solver's rounding floor here is about 1e-6).
            let jac = fd_jacobian(&robot, &out, model);
            let r = nalgebra::DVector::from_iterator(
                robot.n_cables(),
                lengths(&robot, &out, model).iter().zip(&noisy).map(|(l, t)| l - t),
            );
            let gradient = jac.transpose() * &r;
            assert!(
                gradient.norm() <= 1e-5 * jac.norm() * r.norm(),
                "{name}: |J^T r| {} |J| {} |r| {}",
                gradient.norm(),
                jac.norm(),
                r.norm()
            );
        }
    }
}

#[test]
fn noise_beyond_max_residual_is_not_converged() {
    let options = FkOptions::default();
    for (name, robot, q, model) in test_beds() {
        let exact = lengths(&robot, &q, model);
        // Noise orthogonal to the Jacobian's range (a left singular vector beyond the dof):
        // no pose change removes it to first order, so the minimum misses by about its size.
        let jac = fd_jacobian(&robot, &q, model);
        let svd = nalgebra::SVD::new(jac.clone() * jac.transpose(), true, false);
        let u = svd.u.unwrap();
        let smallest = (0..robot.n_cables())
            .min_by(|&a, &b| svd.singular_values[a].total_cmp(&svd.singular_values[b]))
            .unwrap();
        let direction = u.column(smallest);
        assert!((jac.transpose() * direction).norm() < 1e-6 * jac.norm());
        let size = 5.0 * options.max_residual;
        let noisy: Vec<f64> = exact.iter().zip(direction.iter()).map(|(l, d)| l + size * d).collect();
        let guess: Vec<f64> = q.iter().map(|v| v + 1e-3).collect();
        let (out, report) = fk(&robot, &noisy, model, Some(&guess), &options);
        assert!(!report.converged, "{name}: {report:?}");
        assert!(report.residual > options.max_residual, "{name}: {report:?}");
        assert!((report.residual - size).abs() < 0.1 * size, "{name}: {report:?}");
        assert!((report.residual - residual(&robot, &out, &noisy, model)).abs() < 1e-12);
        // The same solve, with a controller that accepts the miss, is converged.
        let lenient = FkOptions {
            max_residual: 10.0 * options.max_residual,
            ..options
        };
        let (out_lenient, report) = fk(&robot, &noisy, model, Some(&guess), &lenient);
        assert!(report.converged, "{name}: {report:?}");
        assert!(max_abs_diff(&out, &out_lenient) < 1e-12);
    }
}

#[test]
fn max_residual_is_validated() {
    let robot = presets::example_6dof();
    let target = lengths(&robot, &presets::EXAMPLE_6DOF_HOME, CableModel::Point);
    let mut data = robot.data();
    let mut out = [0.0; 6];
    let mut from_home = |max_residual: f64| {
        let options = FkOptions {
            max_residual,
            ..FkOptions::default()
        };
        let home = Some(&presets::EXAMPLE_6DOF_HOME[..]);
        robot.forward_kinematics_mut(&target, CableModel::Point, home, &options, &mut data, &mut out)
    };
    for bad in [f64::NAN, f64::NEG_INFINITY, -1e-9] {
        let result = from_home(bad);
        assert!(
            matches!(
                result,
                Err(CdprError::InvalidArgument {
                    argument: "max_residual",
                    ..
                })
            ),
            "{bad}: {result:?}"
        );
    }
    // Zero is allowed: only an exact match converges.
    let report = from_home(0.0).unwrap();
    assert_eq!(report.converged, report.residual == 0.0);
    // Infinity accepts any least-squares fit: inconsistent lengths then converge.
    let options = FkOptions {
        max_residual: f64::INFINITY,
        ..FkOptions::default()
    };
    let doubled: Vec<f64> = target.iter().map(|l| 2.0 * l).collect();
    let report = robot
        .forward_kinematics_mut(&doubled, CableModel::Point, None, &options, &mut data, &mut out)
        .unwrap();
    assert!(report.converged && report.residual > 1e-3, "{report:?}");
}

#[test]
fn output_angles_are_wrapped() {
    let mut rng = Lcg(7);
    let cases: Vec<(Robot, Vec<f64>)> = vec![
        (random_robot(Motion::R1T2, 5, &mut rng), vec![0.05, -0.03, 3.5]),
        (
            presets::seed_spatial(Design::Conventional),
            vec![0.03, -0.02, 0.31, 3.5],
        ),
        (random_robot(Motion::R1T3, 7, &mut rng), vec![0.05, -0.03, 0.02, -3.5]),
        (presets::example_6dof(), vec![0.4, -0.3, 1.7, 3.5, -3.5, 3.5]),
    ];
    for (robot, q) in cases {
        let motion = robot.motion();
        let target = lengths(&robot, &q, CableModel::Point);
        let guess: Vec<f64> = q.iter().map(|v| v + 1e-3).collect();
        let mut data = robot.data();
        let mut out = vec![0.0; robot.dof()];
        let report = robot
            .forward_kinematics_mut(
                &target,
                CableModel::Point,
                Some(&guess),
                &FkOptions::default(),
                &mut data,
                &mut out,
            )
            .unwrap();
        assert!(report.converged, "{motion:?}: {report:?}");
        for (k, &index) in motion.coordinates().iter().enumerate() {
            let expected = if index < 3 {
                q[k]
            } else if q[k] > 0.0 {
                q[k] - TAU
            } else {
                q[k] + TAU
            };
            assert!((out[k] - expected).abs() < 1e-9, "{motion:?}: {out:?}");
            if index >= 3 {
                assert!(out[k] > -PI && out[k] <= PI);
                // `data` is left at the returned pose, in the same coordinates.
                assert_eq!(data.pose().full()[index], out[k]);
            }
        }
        // The wrapped pose gives the same lengths.
        assert!(residual(&robot, &out, &target, CableModel::Point) < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// FK∘IK = id from a warm start (within 1 cm and 0.01 rad) on random robots of every
    /// motion pattern, with one to three redundant cables.
    #[test]
    fn fk_inverts_ik_from_a_warm_start(
        seed in any::<u64>(),
        motion_index in 0usize..5,
        extra in 1usize..4,
        offsets in proptest::collection::vec(-0.01f64..0.01, 6),
    ) {
        let motion = Motion::ALL[motion_index];
        let mut rng = Lcg(seed);
        let robot = random_robot(motion, motion.dof() + extra, &mut rng);
        let q = random_pose(motion, &mut rng);
        let target = lengths(&robot, &q, CableModel::Point);
        let guess: Vec<f64> = q.iter().zip(&offsets).map(|(v, o)| v + o).collect();
        let (out, report) = fk(&robot, &target, CableModel::Point, Some(&guess), &FkOptions::default());
        prop_assert!(report.converged, "{:?}: {:?}", motion, report);
        prop_assert!(report.residual < 1e-11, "{:?}: {:?}", motion, report);
        prop_assert!(max_abs_diff(&out, &q) < 1e-9, "{:?}: {:?} vs {:?}", motion, out, q);
    }
}
