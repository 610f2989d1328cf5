//! Forward kinematics does not depend on the unit of length: a robot scaled by s (anchors,
//! pulley radii, centre of mass and home) solves FK∘IK = id to the same relative accuracy at
//! s = 1e-9, 1e-3, 1 and 1e6, and `converged` stays honest. The reference is the pose that
//! produced the lengths, and the scale relations L(s·robot) = s·L(robot) and l(s·q) = s·l(q).

use cdpr::presets::{self, Design};
use cdpr::{CableModel, FkOptions, FramePulleys, PlatformPulleys, Robot, RobotSpec};

const SCALES: [f64; 4] = [1e-9, 1e-3, 1.0, 1e6];

/// `robot` with every length multiplied by `s` (inertia by s², so that it stays a body's).
fn scaled(robot: &Robot, s: f64) -> Robot {
    let mut spec: RobotSpec = robot.spec().clone();
    spec.frame_anchors.iter_mut().for_each(|a| *a *= s);
    spec.platform_anchors.iter_mut().for_each(|b| *b *= s);
    spec.centre_of_mass *= s;
    spec.inertia *= s * s;
    if let Some(r) = spec.winch_radius.as_mut() {
        *r *= s;
    }
    match spec.frame_pulleys.as_mut() {
        Some(FramePulleys::Fixed { radius, .. } | FramePulleys::Swivel { radius, .. }) => {
            radius.iter_mut().for_each(|r| *r *= s)
        }
        None => {}
    }
    match spec.platform_pulleys.as_mut() {
        Some(PlatformPulleys::Fixed { radius, .. } | PlatformPulleys::Swivel { radius, .. }) => {
            radius.iter_mut().for_each(|r| *r *= s)
        }
        None => {}
    }
    let positions = robot.motion().position_dim();
    spec.home = Some(scaled_pose(robot, spec.home.as_ref().unwrap(), s));
    assert!(positions <= 3);
    Robot::new(spec).unwrap()
}

/// The pose `q` of `robot` with its positions multiplied by `s` (angles unchanged).
fn scaled_pose(robot: &Robot, q: &[f64], s: f64) -> Vec<f64> {
    let positions = robot.motion().position_dim();
    q.iter()
        .enumerate()
        .map(|(k, &v)| if k < positions { v * s } else { v })
        .collect()
}

fn lengths(robot: &Robot, q: &[f64], model: CableModel) -> Vec<f64> {
    let mut data = robot.data();
    robot.inverse_kinematics_mut(q, model, &mut data).unwrap();
    data.lengths().to_vec()
}

/// (robot, model, poses away from home) of every kind of geometry: point, swivel pulleys
/// with and without platform pulleys, fixed planar pulleys.
fn cases() -> Vec<(Robot, CableModel, Vec<Vec<f64>>)> {
    vec![
        (
            presets::example_6dof(),
            CableModel::Point,
            vec![
                presets::EXAMPLE_6DOF_BOUNDS_ACTIVE.to_vec(),
                vec![-1.2, 0.8, 1.1, 0.1, -0.05, 0.2],
            ],
        ),
        (
            presets::seed_spatial(Design::Conventional),
            CableModel::Pulley,
            vec![vec![0.05, -0.04, 0.32, 0.1], vec![-0.08, 0.02, 0.25, -0.15]],
        ),
        (
            presets::seed_spatial(Design::Reflective),
            CableModel::Pulley,
            vec![vec![0.03, 0.05, 0.28, 0.05]],
        ),
        (
            presets::seed_planar(Design::Conventional),
            CableModel::Pulley,
            vec![vec![0.05, 0.25], vec![-0.1, 0.35]],
        ),
    ]
}

#[test]
fn length_scale_scales_with_the_robot() {
    for (robot, _, _) in cases() {
        let one = robot.length_scale();
        assert!(one > 0.0);
        for s in SCALES {
            let l = scaled(&robot, s).length_scale();
            assert!((l - s * one).abs() <= 1e-14 * s * one, "{s}: {l} against {}", s * one);
        }
    }
    // example_6dof: the 12 × 9 × 3.5 m frame's diagonal.
    let l = presets::example_6dof().length_scale();
    assert!((l - (144.0f64 + 81.0 + 12.25).sqrt()).abs() < 1e-12, "{l}");
}

#[test]
fn fk_of_ik_is_the_pose_at_every_scale() {
    for (robot, model, poses) in cases() {
        let name = robot.name().unwrap().to_string();
        for s in SCALES {
            let big = scaled(&robot, s);
            let size = big.length_scale();
            for q in &poses {
                let truth = scaled_pose(&robot, q, s);
                let target = lengths(&big, &truth, model);
                // The lengths scale exactly as the robot does.
                for (l, l1) in target.iter().zip(lengths(&robot, q, model)) {
                    assert!(
                        (l - s * l1).abs() <= 1e-12 * s * l1,
                        "{name} {s}: {l} against {}",
                        s * l1
                    );
                }
                for guess in [None, Some(big.home().unwrap().to_vec())] {
                    let options = FkOptions::default();
                    let mut data = big.data();
                    let mut found = vec![0.0; big.dof()];
                    let report = big
                        .forward_kinematics_mut(&target, model, guess.as_deref(), &options, &mut data, &mut found)
                        .unwrap();
                    let case = format!("{name} s={s} q={q:?} guess={}: {report:?} {found:?}", guess.is_some());
                    assert!(report.converged, "{case}");
                    assert!(report.residual <= 1e-10 * size, "{case}");
                    let positions = big.motion().position_dim();
                    for k in 0..big.dof() {
                        let error = (found[k] - truth[k]).abs();
                        let bound = if k < positions { 1e-8 * size } else { 1e-8 };
                        assert!(error <= bound, "{case}: coordinate {k} off by {error}");
                    }
                }
            }
        }
    }
}

#[test]
fn lengths_that_no_pose_produces_are_not_converged_at_any_scale() {
    // One cable 5 % longer than the pose's: no pose of a robot with more cables than degrees
    // of freedom produces these lengths, and the least-squares fit misses them by a fixed
    // fraction of the robot's size at every scale.
    for (robot, model, poses) in cases() {
        if robot.n_cables() <= robot.dof() {
            continue;
        }
        let name = robot.name().unwrap().to_string();
        let mut fractions = Vec::new();
        for s in SCALES {
            let big = scaled(&robot, s);
            let options = big.fk_options();
            assert!(options.max_residual <= 1e-3 * big.length_scale().min(1.0) * (1.0 + 1e-15));
            let mut target = lengths(&big, &scaled_pose(&robot, &poses[0], s), model);
            target[0] *= 1.05;
            let mut data = big.data();
            let mut found = vec![0.0; big.dof()];
            let report = big
                .forward_kinematics_mut(&target, model, big.home(), &options, &mut data, &mut found)
                .unwrap();
            let case = format!("{name} s={s}: {report:?}");
            assert!(report.residual > options.max_residual, "{case}");
            assert!(!report.converged, "{case}");
            fractions.push(report.residual / big.length_scale());
        }
        // The same miss, relative to the size, at every scale.
        for f in &fractions {
            assert!((f - fractions[2]).abs() <= 1e-6 * fractions[2], "{name}: {fractions:?}");
        }
    }
}

#[test]
fn the_default_max_residual_is_a_millimetre_from_a_metre_up() {
    let robot = presets::example_6dof();
    assert_eq!(robot.fk_options().max_residual, FkOptions::default().max_residual);
    assert_eq!(FkOptions::default().max_residual, 1e-3);
    let small = scaled(&robot, 1e-3);
    let expected = 1e-3 * small.length_scale();
    assert!((small.fk_options().max_residual - expected).abs() <= 1e-15 * expected);
}
