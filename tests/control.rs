//! The fused loop step agrees with the separate calls it fuses, flags instead of failing, and
//! allocates nothing after it is built.

#[path = "common/alloc.rs"]
mod alloc;
#[path = "common/cables.rs"]
mod cables;

use std::sync::Arc;

use alloc::allocations_in;
use cables::{cable_loop, with_cables, CABLE_MODELS};
use cdpr::control::{ControlLoop, LoopSettings};
use cdpr::presets::{self, Design};
use cdpr::tensions::Method;
use cdpr::{CableModel, FkOptions, Robot};

fn robots() -> Vec<(Robot, Vec<f64>, Vec<f64>)> {
    vec![
        (
            presets::seed_planar(Design::Reflective),
            presets::PLANAR_HOME.to_vec(),
            vec![0.02, 0.31],
        ),
        (
            presets::seed_spatial(Design::Conventional),
            presets::SPATIAL_HOME.to_vec(),
            vec![0.03, -0.02, 0.31, 0.1],
        ),
        (
            presets::example_6dof(),
            presets::EXAMPLE_6DOF_HOME.to_vec(),
            vec![0.3, -0.2, 1.6, 0.02, -0.03, 0.05],
        ),
    ]
}

#[test]
fn step_equals_the_separate_calls() {
    for (robot, home, target) in robots() {
        for model in [CableModel::Point, CableModel::Pulley] {
            let robot = Arc::new(robot.clone());
            let settings = LoopSettings {
                model,
                ..LoopSettings::default()
            };
            let mut lp = ControlLoop::new(Arc::clone(&robot), settings, &home, &home).unwrap();
            let mut data = robot.data();
            // The robot really is at `actual`; the controller wants `target`.
            let actual: Vec<f64> = target.iter().map(|v| v - 1e-3).collect();
            robot.inverse_kinematics_mut(&actual, model, &mut data).unwrap();
            let measured = data.lengths().to_vec();
            let out = lp.step(&measured, &target, None, None, None).unwrap().clone();
            assert!(out.fk.converged, "{:?} {model:?}: {:?}", robot.motion(), out.fk);
            for (a, b) in out.pose.iter().zip(&actual) {
                assert!(
                    (a - b).abs() < 1e-9,
                    "{:?}: {:?} vs {actual:?}",
                    robot.motion(),
                    out.pose
                );
            }
            // Tensions: the static wrench at the target, by the same method.
            let mut wrench = vec![0.0; robot.dof()];
            robot.static_wrench(&target, None, &mut wrench).unwrap();
            let mut t = vec![0.0; robot.n_cables()];
            let report = robot
                .tensions_for_wrench_mut(&target, model, &wrench, Method::Exact, &mut data, &mut t)
                .unwrap();
            assert_eq!(report.feasible, out.tension_report.feasible);
            assert_eq!(t, out.tensions);
            // Commanded lengths and angles at the target.
            robot.inverse_kinematics_mut(&target, model, &mut data).unwrap();
            assert_eq!(data.lengths(), out.lengths);
            let mut angles = vec![0.0; robot.n_cables()];
            robot
                .actuator_angles_mut(&target, &home, model, &mut data, &mut angles)
                .unwrap();
            for (a, b) in angles.iter().zip(&out.angles) {
                assert!((a - b).abs() < 1e-12);
            }
        }
    }
}

#[test]
fn dynamics_tensions_balance_the_inverse_dynamics() {
    let robot = Arc::new(presets::example_6dof());
    let home = presets::EXAMPLE_6DOF_HOME;
    let mut lp = ControlLoop::new(Arc::clone(&robot), LoopSettings::default(), &home, &home).unwrap();
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(&home, CableModel::Point, &mut data)
        .unwrap();
    let measured = data.lengths().to_vec();
    let (v, a) = ([0.1, 0.0, -0.2, 0.0, 0.05, 0.1], [0.5, -0.3, 1.0, 0.2, 0.0, -0.4]);
    let out = lp.step(&measured, &home, Some(&v), Some(&a), None).unwrap().clone();
    assert!(out.tension_report.feasible);
    let mut w = vec![0.0; 6];
    robot.required_wrench_mut(&home, &v, &a, None, &mut w).unwrap();
    robot.structure_matrix_mut(&home, CableModel::Point, &mut data).unwrap();
    let at = data.structure() * nalgebra::DVector::from_column_slice(&out.tensions);
    for k in 0..6 {
        assert!(
            (at[k] - w[k]).abs() < 1e-8 * (1.0 + w[k].abs()),
            "row {k}: {} vs {}",
            at[k],
            w[k]
        );
    }
}

#[test]
fn misses_are_flagged_and_keep_the_warm_start() {
    let robot = Arc::new(presets::seed_spatial(Design::Conventional));
    let home = presets::SPATIAL_HOME;
    let mut lp = ControlLoop::new(Arc::clone(&robot), LoopSettings::default(), &home, &home).unwrap();
    // Lengths that no pose produces: FK misses, the step still returns.
    let out = lp.step(&[0.05; 8], &home, None, None, None).unwrap().clone();
    assert!(!out.fk.converged);
    assert!(out.fk.residual > FkOptions::default().max_residual);
    assert_eq!(lp.estimate(), &home[..]);
    // Infeasible tensions: a huge external force.
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(&home, CableModel::Point, &mut data)
        .unwrap();
    let measured = data.lengths().to_vec();
    let out = lp
        .step(&measured, &home, None, None, Some(&[0.0, 0.0, -1e4, 0.0]))
        .unwrap()
        .clone();
    assert!(out.fk.converged);
    assert!(!out.tension_report.feasible);
    // Bad input is an error.
    assert!(lp.step(&measured[..7], &home, None, None, None).is_err());
    assert!(lp.step(&measured, &[f64::NAN; 4], None, None, None).is_err());
}

#[test]
fn extrapolation_tracks_a_moving_platform() {
    let robot = Arc::new(presets::example_6dof());
    let home = presets::EXAMPLE_6DOF_HOME;
    let mut data = robot.data();
    for extrapolate in [false, true] {
        let settings = LoopSettings {
            extrapolate,
            ..LoopSettings::default()
        };
        let mut lp = ControlLoop::new(Arc::clone(&robot), settings, &home, &home).unwrap();
        let mut iterations = 0;
        for k in 0..200 {
            let s = k as f64 * 1e-3; // 1 m/s at 1 kHz
            let q = [s, 0.5 * s, 1.5, 0.0, 0.0, 0.2 * s];
            robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
            let measured = data.lengths().to_vec();
            let out = lp.step(&measured, &q, None, None, None).unwrap();
            assert!(out.fk.converged);
            for (a, b) in out.pose.iter().zip(&q) {
                assert!((a - b).abs() < 1e-9);
            }
            iterations += out.fk.iterations;
        }
        // The extrapolated start is far closer, so FK needs fewer iterations.
        if extrapolate {
            assert!(iterations < 200 * 3, "{iterations}");
        }
    }
}

#[test]
fn a_step_allocates_nothing() {
    for (robot, home, target) in robots() {
        for model in [CableModel::Point, CableModel::Pulley] {
            for method in [Method::Exact, Method::ClosedForm] {
                let robot = Arc::new(robot.clone());
                let settings = LoopSettings {
                    model,
                    method,
                    ..LoopSettings::default()
                };
                let mut lp = ControlLoop::new(Arc::clone(&robot), settings, &home, &home).unwrap();
                let mut data = robot.data();
                robot.inverse_kinematics_mut(&target, model, &mut data).unwrap();
                let measured = data.lengths().to_vec();
                let rates = vec![0.01; robot.dof()];
                lp.step(&measured, &target, None, None, None).unwrap();
                let count = allocations_in(|| {
                    for _ in 0..10 {
                        lp.step(&measured, &target, None, None, None).unwrap();
                        lp.step(&measured, &target, Some(&rates), Some(&rates), Some(&rates))
                            .unwrap();
                        let _ = lp.step(&[0.0; 8][..robot.n_cables()], &target, None, None, None);
                    }
                    lp.reset(&home).unwrap();
                });
                assert_eq!(
                    count,
                    0,
                    "{:?} {model:?} {method:?}: {count} allocations",
                    robot.motion()
                );
            }
        }
    }
}

/// With elastic or sagging cables the loop's FK is the equilibrium of the measured unstrained
/// lengths and its commands are `unstrained_lengths(target)`: measuring the unstrained lengths
/// that hold a pose gives that pose back, and commanding it gives those lengths.
#[test]
fn the_cable_loop_is_the_equilibrium_and_the_unstrained_lengths() {
    use cdpr::{CableKind, CableWorkspace, EquilibriumOptions};
    let cases = [
        (
            with_cables(&presets::example_6dof(), 1e5, 0.0025),
            presets::EXAMPLE_6DOF_HOME.to_vec(),
            vec![0.3, -0.2, 1.6, 0.02, -0.03, 0.05],
        ),
        (
            with_cables(&presets::seed_spatial(Design::Reflective), 60.0, 1e-4),
            presets::SPATIAL_HOME.to_vec(),
            vec![0.03, -0.02, 0.31, 0.1],
        ),
        (
            with_cables(&presets::seed_planar(Design::Reflective), 20.0, 1e-4),
            presets::PLANAR_HOME.to_vec(),
            vec![0.02, 0.31],
        ),
    ];
    for (robot, home, q) in cases {
        let robot = Arc::new(robot);
        for (kind, model) in CABLE_MODELS {
            let mut ws = CableWorkspace::new(&robot);
            robot
                .unstrained_lengths_mut(&q, kind, model, Method::Exact, None, &mut ws)
                .unwrap();
            let (l0, t) = (ws.unstrained.clone(), ws.tensions.clone());
            robot
                .unstrained_lengths_mut(&home, kind, model, Method::Exact, None, &mut ws)
                .unwrap();
            let l0_home = ws.unstrained.clone();
            let (mut lp, settings) = cable_loop(&robot, model, kind, &home);
            assert_eq!(lp.cable_kind(), kind);
            let out = lp.step(&l0, &q, None, None, None).unwrap().clone();
            let name = format!("{} {kind:?} {model:?}", robot.name().unwrap_or(""));
            assert!(out.fk.converged && out.tension_report.feasible, "{name}");
            for (a, b) in out.pose.iter().zip(&q) {
                assert!((a - b).abs() < 1e-9, "{name}: pose {:?} vs {q:?}", out.pose);
            }
            for i in 0..robot.n_cables() {
                assert!((out.lengths[i] - l0[i]).abs() < 1e-12, "{name}: L0 {i}");
                assert!((out.tensions[i] - t[i]).abs() < 1e-9 * (1.0 + t[i]), "{name}: t {i}");
                if let Some(r) = robot.winch_radius() {
                    assert!(
                        (out.angles[i] + (l0[i] - l0_home[i]) / r).abs() < 1e-12,
                        "{name}: angle {i}"
                    );
                }
            }
            // Rigid cables are accepted and reported as such.
            let rigid = ControlLoop::new(Arc::clone(&robot), settings, &home, &home)
                .unwrap()
                .with_cables(CableKind::Rigid, &home, EquilibriumOptions::default())
                .unwrap();
            assert_eq!(rigid.cable_kind(), CableKind::Rigid);
        }
    }
}
