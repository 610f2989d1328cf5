//! Point-model kinematics against hand-derived values, finite differences and FK∘IK = id.

mod common;

use cdpr::{CableModel, FkOptions, Motion, Robot, RobotSpec};
use common::{fk, random_pose, random_robot, Lcg};
use nalgebra::Vector3;

#[test]
fn hand_derived_planar_lengths() {
    // Square frame, point platform: a cable from (0, 1) to (0.3, 0.6) is a 3-4-5 triangle scaled.
    let frame = vec![Vector3::new(0.0, 1.0, 0.0), Vector3::new(1.0, 0.0, 0.0)];
    let platform = vec![Vector3::new(0.1, 0.0, 0.0), Vector3::zeros()];
    let robot = Robot::new(RobotSpec::point(Motion::T2, frame, platform)).unwrap();
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(&[0.2, 0.6], CableModel::Point, &mut data)
        .unwrap();
    assert!((data.lengths()[0] - 0.5).abs() < 1e-15); // (0,1) − (0.3,0.6) = (−0.3, 0.4)
    assert!((data.lengths()[1] - (0.64f64 + 0.36).sqrt()).abs() < 1e-15);
    assert!((data.directions()[0] - Vector3::new(-0.6, 0.8, 0.0)).norm() < 1e-15);
}

#[test]
fn hand_derived_rotated_platform() {
    // 1R2T: rotating by 90° moves b = (0.1, 0) to (0, 0.1).
    let frame = vec![
        Vector3::new(0.0, 1.0, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
    ];
    let platform = vec![Vector3::new(0.1, 0.0, 0.0), Vector3::zeros(), Vector3::zeros()];
    let robot = Robot::new(RobotSpec::point(Motion::R1T2, frame, platform)).unwrap();
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(&[0.0, 0.0, std::f64::consts::FRAC_PI_2], CableModel::Point, &mut data)
        .unwrap();
    assert!((data.lengths()[0] - 0.9).abs() < 1e-15);
    // Spatial 3R3T: φx = 90° maps b = (0, 0.1, 0) to (0, 0, 0.1).
    let frame = (0..6).map(|i| Vector3::new(i as f64, 0.0, 2.0)).collect::<Vec<_>>();
    let platform = (0..6).map(|_| Vector3::new(0.0, 0.1, 0.0)).collect::<Vec<_>>();
    let robot = Robot::new(RobotSpec::point(Motion::R3T3, frame, platform)).unwrap();
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(
            &[0.0, 0.0, 0.0, std::f64::consts::FRAC_PI_2, 0.0, 0.0],
            CableModel::Point,
            &mut data,
        )
        .unwrap();
    assert!((data.lengths()[0] - 1.9).abs() < 1e-15);
}

fn lengths(robot: &Robot, q: &[f64]) -> Vec<f64> {
    let mut data = robot.data();
    robot.inverse_kinematics_mut(q, CableModel::Point, &mut data).unwrap();
    data.lengths().to_vec()
}

#[test]
fn structure_matrix_is_minus_length_gradient() {
    let mut rng = Lcg(7);
    for motion in Motion::ALL {
        for extra in 0..3 {
            let n = motion.dof() + extra + usize::from(!motion.is_planar());
            let robot = random_robot(motion, n, &mut rng);
            let q = random_pose(motion, &mut rng);
            let mut data = robot.data();
            robot.structure_matrix_mut(&q, CableModel::Point, &mut data).unwrap();
            for (j, &index) in motion.coordinates().iter().enumerate() {
                // Rotation coordinates are Euler angles: A equals −∂l/∂q only where the angle is φz
                // alone (1R2T, 1R3T); 3R3T rotation rows are checked through the rate map below.
                if index >= 3 && motion == Motion::R3T3 {
                    continue;
                }
                let h = 1e-6;
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let (lp, lm) = (lengths(&robot, &qp), lengths(&robot, &qm));
                for i in 0..n {
                    let fd = -(lp[i] - lm[i]) / (2.0 * h);
                    assert!(
                        (data.structure()[(j, i)] - fd).abs() < 1e-8,
                        "{motion:?} row {j} cable {i}: {} vs {fd}",
                        data.structure()[(j, i)]
                    );
                }
            }
        }
    }
}

#[test]
fn three_rotation_moments_match_small_world_rotations() {
    // Moment rows of 3R3T: rotating the platform by a small world-axis angle δ about axis k
    // changes l_i by −A[3+k, i]·δ.
    let mut rng = Lcg(11);
    let robot = random_robot(Motion::R3T3, 8, &mut rng);
    let q = random_pose(Motion::R3T3, &mut rng);
    let mut data = robot.data();
    robot.structure_matrix_mut(&q, CableModel::Point, &mut data).unwrap();
    let pose = cdpr::Pose::from_coordinates(Motion::R3T3, &q).unwrap();
    for k in 0..3 {
        let h = 1e-6;
        let mut l = [vec![], vec![]];
        for (slot, sign) in l.iter_mut().zip([1.0, -1.0]) {
            let axis = nalgebra::Unit::new_normalize(Vector3::ith(k, 1.0));
            let rot = nalgebra::Rotation3::from_axis_angle(&axis, sign * h).into_inner() * pose.rotation;
            *slot = (0..8)
                .map(|i| (robot.frame_anchors()[i] - pose.position - rot * robot.platform_anchors()[i]).norm())
                .collect();
        }
        for (i, (plus, minus)) in l[0].iter().zip(&l[1]).enumerate() {
            let fd = -(plus - minus) / (2.0 * h);
            assert!((data.structure()[(3 + k, i)] - fd).abs() < 1e-8);
        }
    }
}

#[test]
fn forward_kinematics_inverts_inverse_kinematics() {
    let mut rng = Lcg(3);
    for motion in Motion::ALL {
        for trial in 0..20 {
            let n = motion.dof() + (trial % 3) + usize::from(!motion.is_planar());
            let robot = random_robot(motion, n, &mut rng);
            let q = random_pose(motion, &mut rng);
            let target = lengths(&robot, &q);
            // Guess off by up to 5 cm and 3° per coordinate.
            let guess: Vec<f64> = q.iter().map(|v| v + rng.uniform(-0.05, 0.05)).collect();
            let (out, report) = fk(&robot, &target, CableModel::Point, Some(&guess), &FkOptions::default());
            assert!(report.converged, "{motion:?} trial {trial}: {report:?}");
            assert!(report.residual < 1e-11, "{report:?}");
            // A square system (n = dof) may have another assembly mode near the guess; there the
            // identity is l(FK(l)) = l, asserted by the residual above.
            if n > motion.dof() {
                let err = out.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                assert!(err < 1e-9, "{motion:?} trial {trial}: pose error {err}");
            }
        }
    }
}

#[test]
fn forward_kinematics_without_guess_finds_the_pose() {
    let mut rng = Lcg(5);
    for motion in [Motion::T2, Motion::T3, Motion::R1T3] {
        let robot = random_robot(motion, motion.dof() + 2 + usize::from(!motion.is_planar()), &mut rng);
        let q = random_pose(motion, &mut rng);
        let target = lengths(&robot, &q);
        let (_, report) = fk(&robot, &target, CableModel::Point, None, &FkOptions::default());
        assert!(report.converged && report.residual < 1e-11, "{motion:?}: {report:?}");
    }
}

#[test]
fn unreachable_lengths_do_not_converge_silently() {
    // Two cables whose lengths cannot both be met: circles of radius 0.1 about points 1 m apart.
    let frame = vec![Vector3::new(-0.5, 0.0, 0.0), Vector3::new(0.5, 0.0, 0.0)];
    let platform = vec![Vector3::zeros(); 2];
    let robot = Robot::new(RobotSpec::point(Motion::T2, frame, platform)).unwrap();
    let (_, report) = fk(
        &robot,
        &[0.1, 0.1],
        CableModel::Point,
        Some(&[0.0, 0.1]),
        &FkOptions::default(),
    );
    assert!(!report.converged);
    assert!(report.residual > 0.5);
}

#[test]
fn actuator_angles_follow_equation_1() {
    let frame = vec![Vector3::new(0.0, 1.0, 0.0), Vector3::new(1.0, 1.0, 0.0)];
    let platform = vec![Vector3::zeros(); 2];
    let mut spec = RobotSpec::point(Motion::T2, frame, platform);
    spec.winch_radius = Some(0.02);
    let robot = Robot::new(spec).unwrap();
    let mut data = robot.data();
    let mut alpha = [0.0; 2];
    // Moving up by 0.1 directly below cable 0 shortens it by 0.1: α = 0.1 / 0.02 = 5 rad.
    robot
        .actuator_angles_mut(&[0.0, 0.6], &[0.0, 0.5], CableModel::Point, &mut data, &mut alpha)
        .unwrap();
    assert!((alpha[0] - 5.0).abs() < 1e-12);
    let expected = -((1.0f64 + 0.16).sqrt() - (1.0f64 + 0.25).sqrt()) / 0.02;
    assert!((alpha[1] - expected).abs() < 1e-12);
}
