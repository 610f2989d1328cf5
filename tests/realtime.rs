//! Per-pose functions neither allocate nor panic: a counting global allocator watches the
//! calls after the model and its `Data` are built.

#[path = "common/alloc.rs"]
mod alloc;
mod common;

use alloc::allocations_in;
use cdpr::presets::{self, Design};
use cdpr::tensions::Method;
use cdpr::{CableModel, FkOptions, Motion, Robot};
use common::{random_pose, random_robot, Lcg};

#[test]
fn kinematics_and_statics_do_not_allocate() {
    let mut rng = Lcg(17);
    let mut robots: Vec<(Robot, Vec<f64>)> = Vec::new();
    for motion in Motion::ALL {
        let robot = random_robot(motion, motion.dof() + 2, &mut rng);
        let q = random_pose(motion, &mut rng);
        robots.push((robot, q));
    }
    for design in [Design::Conventional, Design::Reflective] {
        robots.push((presets::seed_planar(design), vec![0.05, 0.3]));
        robots.push((presets::seed_spatial(design), vec![0.05, -0.02, 0.3, 0.1]));
    }
    for (robot, q) in &robots {
        let mut data = robot.data();
        let mut pose = vec![0.0; robot.dof()];
        let mut angles = vec![0.0; robot.n_cables()];
        for model in [CableModel::Point, CableModel::Pulley] {
            robot.inverse_kinematics_mut(q, model, &mut data).unwrap();
            let lengths = data.lengths().to_vec();
            let guess: Vec<f64> = q.iter().map(|v| v + 0.01).collect();
            let count = allocations_in(|| {
                robot.inverse_kinematics_mut(q, model, &mut data).unwrap();
                robot.structure_matrix_mut(q, model, &mut data).unwrap();
                let report = robot
                    .forward_kinematics_mut(
                        &lengths,
                        model,
                        Some(&guess),
                        &FkOptions::default(),
                        &mut data,
                        &mut pose,
                    )
                    .unwrap();
                assert!(report.converged);
                robot
                    .forward_kinematics_mut(&lengths, model, None, &FkOptions::default(), &mut data, &mut pose)
                    .unwrap();
                // Error paths too: a NaN pose and a wrong length.
                assert!(robot
                    .inverse_kinematics_mut(&[f64::NAN; 6][..robot.dof()], model, &mut data)
                    .is_err());
                assert!(robot.inverse_kinematics_mut(&[0.0; 7], model, &mut data).is_err());
            });
            assert_eq!(count, 0, "{:?} {model:?}: {count} allocations", robot.motion());
            let wrench = {
                let mut w = vec![0.0; robot.dof()];
                robot.static_wrench(q, None, &mut w).unwrap();
                w
            };
            let mut tensions = vec![0.0; robot.n_cables()];
            let (zero, mut required) = (vec![0.0; robot.dof()], vec![0.0; robot.dof()]);
            let count = allocations_in(|| {
                for method in Method::ALL {
                    let _ = robot.tensions_for_wrench_mut(q, model, &wrench, method, &mut data, &mut tensions);
                }
                robot.wrench_feasible_mut(q, model, None, &mut data).unwrap();
                robot.required_wrench_mut(q, &zero, &zero, None, &mut required).unwrap();
            });
            assert_eq!(
                count,
                0,
                "{:?} {model:?}: statics made {count} allocations",
                robot.motion()
            );
            if robot.winch_radius().is_some() {
                let count = allocations_in(|| {
                    robot.actuator_angles_mut(q, q, model, &mut data, &mut angles).unwrap();
                });
                assert_eq!(count, 0);
            }
        }
    }
}

#[test]
fn garbage_poses_return_errors_not_panics() {
    let mut rng = Lcg(23);
    let specials = [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 0.0, 1e-300];
    let designs = [Design::Conventional, Design::Reflective];
    for robot in designs
        .iter()
        .flat_map(|&d| [presets::seed_planar(d), presets::seed_spatial(d)])
    {
        let mut data = robot.data();
        let mut out = vec![0.0; robot.dof()];
        for trial in 0..200 {
            let q: Vec<f64> = (0..robot.dof())
                .map(|_| {
                    if trial % 3 == 0 {
                        specials[(rng.next_f64() * 7.0) as usize % 7]
                    } else {
                        rng.uniform(-2.0, 2.0)
                    }
                })
                .collect();
            for model in [CableModel::Point, CableModel::Pulley] {
                let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let _ = robot.inverse_kinematics_mut(&q, model, &mut data);
                    let _ = robot.structure_matrix_mut(&q, model, &mut data);
                    let lengths: Vec<f64> = (0..robot.n_cables()).map(|i| q[i % q.len()].abs()).collect();
                    let _ = robot.forward_kinematics_mut(
                        &lengths,
                        model,
                        Some(&q),
                        &FkOptions::default(),
                        &mut data,
                        &mut out,
                    );
                }));
                assert!(result.is_ok(), "panic at {q:?} ({model:?})");
            }
        }
    }
}

/// A calibration's Levenberg–Marquardt iterations allocate nothing once the problem is set up.
#[test]
fn calibration_iterations_do_not_allocate() {
    use cdpr::calibration::{CalibrationOptions, Calibrator, Free};
    for (robot, model, centre, amplitude) in [
        (
            presets::example_6dof(),
            CableModel::Point,
            [0.0, 0.0, 1.6, 0.0, 0.0, 0.0],
            [2.5, 2.0, 0.6, 0.1, 0.1, 0.1],
        ),
        (
            presets::seed_spatial_with(Design::Reflective, 0.03, nalgebra::Vector3::z(), Motion::R3T3).unwrap(),
            CableModel::Pulley,
            [0.0, 0.0, 0.3, 0.0, 0.0, 0.0],
            [0.08, 0.08, 0.08, 0.05, 0.05, 0.3],
        ),
    ] {
        let mut data = robot.data();
        let mut readings = Vec::new();
        let mut known = Vec::new();
        for k in 0..30 {
            let t = k as f64;
            let mut q = centre;
            for (j, value) in q.iter_mut().enumerate() {
                *value += amplitude[j] * (1.7 * t + 0.9 * j as f64 * t.sqrt()).sin();
            }
            robot.inverse_kinematics_mut(&q, model, &mut data).unwrap();
            // Offsets plus a scatter, so that the start is no exact fit and the solver iterates.
            readings.extend(
                data.lengths()
                    .iter()
                    .enumerate()
                    .map(|(i, l)| l + 0.001 + 1e-4 * ((7 * k + i) as f64).sin()),
            );
            // Half the poses known, so the gauge is pinned; the rest unknown.
            known.extend(q.iter().map(|v| if k % 2 == 0 { *v } else { f64::NAN }));
        }
        let options = CalibrationOptions {
            model,
            free: Free {
                frame_anchors: true,
                offsets: true,
                ..Free::default()
            },
            ..CalibrationOptions::default()
        };
        let mut calibrator = Calibrator::new(&robot, &readings, Some(&known), None, options).unwrap();
        let mut report = None;
        let count = allocations_in(|| report = Some(calibrator.solve()));
        let report = report.unwrap();
        assert!(report.iterations >= 1 && report.converged, "{report:?}");
        assert_eq!(count, 0, "{:?}: {count} allocations in solve", robot.motion());
    }
}
