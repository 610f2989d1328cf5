//! Per-pose functions neither allocate nor panic: a counting global allocator watches the
//! calls after the model and its `Data` are built.

#[path = "common/alloc.rs"]
mod alloc;
#[path = "common/cables.rs"]
mod cables;
mod common;

use alloc::allocations_in;
use cables::{cable_loop, with_cables, CABLE_MODELS};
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

/// The cable-mechanics calls and the control loop with elastic and sagging cables allocate
/// nothing per pose or step, for both models.
#[test]
fn cable_mechanics_and_the_cable_loop_do_not_allocate() {
    use cdpr::{CableWorkspace, EquilibriumOptions};
    use std::sync::Arc;
    let cases = [
        (
            with_cables(&presets::example_6dof(), 1e5, 0.0025),
            presets::EXAMPLE_6DOF_HOME.to_vec(),
        ),
        (
            with_cables(&presets::seed_spatial(Design::Reflective), 300.0, 1e-4),
            presets::SPATIAL_HOME.to_vec(),
        ),
        (
            with_cables(&presets::seed_planar(Design::Conventional), 150.0, 1e-4),
            presets::PLANAR_HOME.to_vec(),
        ),
    ];
    let mut steps = 0;
    for (robot, home) in cases {
        let robot = Arc::new(robot);
        let target: Vec<f64> = home
            .iter()
            .enumerate()
            .map(|(k, v)| v + 0.004 * (k as f64 + 1.0))
            .collect();
        for (kind, model) in CABLE_MODELS {
            let mut ws = CableWorkspace::new(&robot);
            robot
                .unstrained_lengths_mut(&target, kind, model, Method::Exact, None, &mut ws)
                .unwrap();
            let measured = ws.unstrained.clone();
            let (t, mut q, mut k) = (
                ws.tensions.clone(),
                vec![0.0; robot.dof()],
                vec![0.0; robot.dof().pow(2)],
            );
            let (mut lp, _) = cable_loop(&robot, model, kind, &home);
            let count = allocations_in(|| {
                robot
                    .unstrained_lengths_mut(&target, kind, model, Method::Exact, None, &mut ws)
                    .unwrap();
                let r = robot
                    .equilibrium_mut(
                        &measured,
                        kind,
                        model,
                        Some(&home),
                        None,
                        &EquilibriumOptions::default(),
                        &mut ws,
                        &mut q,
                    )
                    .unwrap();
                assert!(r.converged);
                robot
                    .stiffness_matrix_mut(&target, &t, kind, model, &mut ws, &mut k)
                    .unwrap();
                for _ in 0..3 {
                    let out = lp.step(&measured, &target, None, None, None).unwrap();
                    assert!(out.fk.converged && out.tension_report.feasible);
                    steps += 1;
                }
            });
            assert_eq!(
                count,
                0,
                "{} {kind:?} {model:?}: {count} allocations",
                robot.name().unwrap_or("")
            );
        }
    }
    assert_eq!(steps, 27);
}

/// A grid of 2·k² triangles over [-0.5, 0.5]² at height z, bumped so the search tree has depth.
fn grid_mesh(k: usize, z: f64) -> cdpr::interference::Mesh {
    let (vertices, triangles) = cdpr::shapes::bumpy_grid(k, 1.0, z, 0.01);
    cdpr::interference::Mesh::new(vertices, triangles).unwrap()
}

#[test]
fn interference_checks_do_not_allocate() {
    use cdpr::interference::{Detail, Interference, Obstacle, ShapeKind};
    use nalgebra::{Matrix3, Vector3};
    let seed = presets::seed_spatial(Design::Conventional);
    let mut spec = seed.spec().clone();
    spec.platform_body = Some(ShapeKind::Box {
        size: Vector3::new(0.09, 0.045, 0.06),
        centre: Vector3::zeros(),
        rotation: Matrix3::identity(),
    });
    let robot = Robot::new(spec).unwrap();
    let obstacles = vec![
        Obstacle::new(ShapeKind::Box {
            size: Vector3::new(2.0, 2.0, 0.1),
            centre: Vector3::new(0.0, 0.0, 0.0),
            rotation: Matrix3::identity(),
        })
        .unwrap(),
        Obstacle::new(ShapeKind::Sphere {
            radius: 0.05,
            centre: Vector3::new(0.0, 0.0, 0.8),
        })
        .unwrap(),
        Obstacle::new(ShapeKind::Cylinder {
            radius: 0.02,
            height: 1.0,
            centre: Vector3::new(-0.1, 0.0, 0.5),
            axis: Vector3::new(0.0, 0.0, 1.0),
        })
        .unwrap(),
        Obstacle::new(ShapeKind::Mesh(std::sync::Arc::new(grid_mesh(40, 0.2)))).unwrap(),
    ];
    let checker = Interference::new(&robot, obstacles, 0.002).unwrap();
    let mut data = robot.data();
    let mut scratch = checker.data();
    // Free poses and interfering ones (the body in the floor and the mesh, cables through both).
    let poses = [
        [0.0, 0.0, 0.3, 0.0],
        [0.05, -0.02, 0.21, 0.4],
        [0.0, 0.0, 0.02, 0.0],
        [0.0, 0.0, 0.75, 0.0],
    ];
    let mut outcomes = std::collections::HashSet::new();
    let mut mesh_contacts = std::collections::HashSet::new();
    for q in &poses {
        for model in [CableModel::Point, CableModel::Pulley] {
            for detail in [Detail::Full, Detail::Clearance, Detail::Free] {
                checker
                    .check_mut(&robot, q, model, detail, &mut data, &mut scratch)
                    .unwrap();
                let mut free = true;
                let count = allocations_in(|| {
                    free = checker
                        .check_mut(&robot, q, model, detail, &mut data, &mut scratch)
                        .unwrap()
                        .free;
                });
                assert_eq!(count, 0, "{q:?} {model:?} {detail:?}: {count} allocations");
                outcomes.insert(free);
                if detail == Detail::Full {
                    // Whether a cable touches the mesh (obstacle 3): its search ran to a leaf.
                    mesh_contacts.insert(scratch.obstacles.iter().any(|c| c[1] == 3));
                }
            }
        }
    }
    assert_eq!(outcomes.len(), 2, "both free and interfering poses");
    assert_eq!(mesh_contacts.len(), 2, "poses with and without a cable on the mesh");
    let path = [0.0, 0.0, 0.3, 0.0, 0.05, 0.0, 0.25, 0.2, 0.0, 0.0, 0.02, 0.0];
    checker.first_contact(&robot, &path, &mut data, &mut scratch).unwrap();
    let count = allocations_in(|| {
        let contact = checker.first_contact(&robot, &path, &mut data, &mut scratch).unwrap();
        assert!(contact.parameter.is_some());
    });
    assert_eq!(count, 0, "first_contact: {count} allocations");
    // The pulley model (the seed's swivel pulleys) and a path that stays free of the floor.
    let checker = Interference::new(&robot, vec![], 0.0).unwrap();
    let mut scratch = checker.data();
    let free_path = [0.0, 0.0, 0.3, 0.0, 0.05, 0.0, 0.25, 0.2, 0.0, 0.05, 0.35, -0.1];
    for path in [&path, &free_path] {
        for model in [CableModel::Point, CableModel::Pulley] {
            checker
                .first_contact_model(&robot, path, model, &mut data, &mut scratch)
                .unwrap();
            let count = allocations_in(|| {
                checker
                    .first_contact_model(&robot, path, model, &mut data, &mut scratch)
                    .unwrap();
            });
            assert_eq!(count, 0, "first_contact_model {model:?}: {count} allocations");
        }
    }
}

/// A closed mesh is a solid: the checks cast rays through it (the span's crossings and the
/// parity ray) and still allocate nothing.
#[test]
fn closed_mesh_checks_do_not_allocate() {
    use cdpr::interference::{Detail, Interference, Mesh, Obstacle, ShapeKind};
    use nalgebra::Vector3;
    let robot = presets::seed_spatial(Design::Conventional);
    // A tetrahedron (faces outward) around cable 4's frame anchor (0.283, 0.283, 0.6): its
    // cross-section at z = 0.6 is x, y ≥ 0.25, x + y ≤ 0.6.
    let vertices = vec![
        Vector3::new(0.2, 0.2, 0.5),
        Vector3::new(0.4, 0.2, 0.5),
        Vector3::new(0.2, 0.4, 0.5),
        Vector3::new(0.3, 0.3, 0.7),
    ];
    let mesh = Mesh::new(vertices, vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).unwrap();
    assert!(mesh.is_closed());
    let obstacle = Obstacle::new(ShapeKind::Mesh(std::sync::Arc::new(mesh))).unwrap();
    let checker = Interference::new(&robot, vec![obstacle], 0.0).unwrap();
    let mut data = robot.data();
    let mut scratch = checker.data();
    for q in [[0.0, 0.0, 0.3, 0.0], [0.05, -0.02, 0.21, 0.4]] {
        for detail in [Detail::Full, Detail::Clearance, Detail::Free] {
            checker
                .check_mut(&robot, &q, CableModel::Point, detail, &mut data, &mut scratch)
                .unwrap();
            let mut free = true;
            let count = allocations_in(|| {
                free = checker
                    .check_mut(&robot, &q, CableModel::Point, detail, &mut data, &mut scratch)
                    .unwrap()
                    .free;
            });
            assert_eq!(count, 0, "{q:?} {detail:?}: {count} allocations");
            assert!(!free, "cable 4 starts inside the tetrahedron");
            if detail == Detail::Full {
                assert!(scratch.obstacles.contains(&[4, 0]), "{:?}", scratch.obstacles);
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

#[test]
fn the_static_error_of_the_error_map_does_not_allocate() {
    for design in [Design::Conventional, Design::Reflective] {
        for (robot, q_d) in [
            (presets::seed_planar(design), vec![0.05, 0.3]),
            (presets::seed_spatial(design), vec![0.05, -0.02, 0.3, 0.1]),
        ] {
            let (n, dof) = (robot.n_cables(), robot.dof());
            let home = robot.home().unwrap().to_vec();
            let mut data = robot.data();
            let (mut offset, mut target, mut q_a) = (vec![0.0; n], vec![0.0; n], vec![0.0; dof]);
            let options = FkOptions {
                max_residual: f64::INFINITY,
                ..FkOptions::default()
            };
            let mut results = Vec::with_capacity(2);
            let count = allocations_in(|| {
                for controller in [CableModel::Point, CableModel::Pulley] {
                    robot
                        .calibration_offset_mut(&home, controller, &mut data, &mut offset)
                        .unwrap();
                    let (error, report) = robot
                        .static_error_mut(&q_d, &offset, controller, &options, &mut data, &mut target, &mut q_a)
                        .unwrap();
                    results.push((controller, error, report.converged));
                }
                // Error paths: a NaN pose, wrong lengths.
                assert!(robot
                    .static_error_mut(
                        &[f64::NAN; 6][..dof],
                        &offset,
                        CableModel::Point,
                        &options,
                        &mut data,
                        &mut target,
                        &mut q_a
                    )
                    .is_err());
                assert!(robot
                    .static_error_mut(
                        &q_d,
                        &offset[..n - 1],
                        CableModel::Point,
                        &options,
                        &mut data,
                        &mut target,
                        &mut q_a
                    )
                    .is_err());
            });
            assert_eq!(count, 0, "{:?} {design:?}: {count} allocations", robot.motion());
            for (controller, error, converged) in results {
                assert!(converged, "{controller:?}");
                // A controller with the real model commands the real lengths: no error.
                if controller == CableModel::Pulley {
                    assert!(error < 1e-9, "{design:?} {error}");
                }
                // A point controller ignores the conventional design's pulleys: it errs (seed §4).
                if controller == CableModel::Point && design == Design::Conventional {
                    assert!(error > 1e-6, "{design:?}: the conventional design errs, got {error}");
                }
            }
        }
    }
}

#[test]
fn the_plant_step_and_measure_do_not_allocate() {
    use cdpr::plant::{Encoders, Plant, PlantSpec, TensionSensors};
    use cdpr::signals::{Command, DriveMode};
    use cdpr::winches::Winches;
    use std::sync::Arc;
    let spatial = presets::seed_spatial_with(Design::Reflective, 0.02, nalgebra::Vector3::z(), Motion::R3T3).unwrap();
    let rigid = Arc::new(spatial.clone());
    let elastic = Arc::new(with_cables(&spatial, 5e3, 0.0));
    let n = spatial.n_cables();
    let home = spatial.home().unwrap().to_vec();
    let mut winches = Winches::ideal(n, 0.03, 2e-5);
    winches.kp = Some(vec![5.0; n]);
    winches.kd = Some(vec![0.01; n]);
    winches.kv = Some(vec![0.05; n]);
    let mut plants = vec![Plant::new(rigid, PlantSpec::rigid(CableModel::Pulley)).unwrap()];
    for drive in [DriveMode::Torque, DriveMode::Position, DriveMode::Velocity] {
        let mut spec = PlantSpec::elastic(CableModel::Pulley, winches.clone(), drive);
        spec.encoders = Some(Encoders {
            counts_per_turn: 4096.0,
            noise: 1e-4,
        });
        spec.tension_sensors = Some(TensionSensors { noise: 0.01 });
        spec.delay = 3;
        plants.push(Plant::new(Arc::clone(&elastic), spec).unwrap());
    }
    for plant in &mut plants {
        plant.reset(&home, None, None).unwrap();
        let mut command = Command::new(plant.spec().drive, n);
        for i in 0..n {
            command.values[i] = match plant.spec().drive {
                DriveMode::Tension => plant.state().tensions[i],
                DriveMode::Torque => 0.03 * plant.state().tensions[i],
                DriveMode::Position => plant.state().angles[i],
                DriveMode::Velocity => 0.0,
            };
            command.feedforward[i] = 0.03 * plant.state().tensions[i];
        }
        let mut m = plant.new_measurement();
        let external = vec![0.1; plant.dof()];
        plant.step(&command, 1e-3).unwrap();
        let count = allocations_in(|| {
            plant.set_external(Some(&external)).unwrap();
            for _ in 0..5 {
                plant.step(&command, 1e-3).unwrap();
                plant.measure(&mut m).unwrap();
            }
            plant.set_external(None).unwrap();
        });
        assert_eq!(count, 0, "drive {}", plant.spec().drive.name());
    }
}

#[test]
fn controller_steps_do_not_allocate() {
    use cdpr::controllers::{AntiWindup, CommonOptions, ComputedTorque, Impedance, JointPid, JointPidOptions};
    use cdpr::signals::{Command, Controller, DriveMode, Measurement, Reference};
    use cdpr::winches::Winches;
    use std::sync::Arc;
    let robot = Arc::new(presets::example_6dof());
    let elastic = Arc::new(with_cables(&robot, 1e5, 0.0));
    let n = robot.n_cables();
    let home = robot.home().unwrap().to_vec();
    let mut winches = Winches::ideal(n, 0.05, 1e-3);
    winches.viscous = vec![0.01; n];
    winches.coulomb = vec![0.02; n];
    winches.torque_limit = vec![20.0; n];
    let mut controllers: Vec<Box<dyn Controller>> = Vec::new();
    for drive in DriveMode::ALL {
        for (cable, r) in [(cdpr::CableKind::Rigid, &robot), (cdpr::CableKind::Elastic, &elastic)] {
            let options = CommonOptions {
                drive,
                cable,
                winches: Some(winches.clone()),
                max_fk_misses: 2,
                ..CommonOptions::default()
            };
            controllers.push(Box::new(
                ComputedTorque::new(Arc::clone(r), &[400.0], &[40.0], &options).unwrap(),
            ));
            controllers.push(Box::new(
                Impedance::new(Arc::clone(r), &[3000.0], &[300.0], Some(&[200.0]), &options).unwrap(),
            ));
            if drive != DriveMode::Velocity {
                for anti_windup in [
                    AntiWindup::None,
                    AntiWindup::Clamp,
                    AntiWindup::BackCalculation { tracking_time: None },
                ] {
                    let pid = JointPidOptions {
                        anti_windup,
                        output_limit: vec![50.0],
                        rate_limit: vec![1e4],
                        ..JointPidOptions::default()
                    };
                    controllers.push(Box::new(
                        JointPid::new(Arc::clone(r), &[3000.0], &[1000.0], &[300.0], &options, &pid).unwrap(),
                    ));
                }
            }
        }
    }
    // A moving reference; a measurement 1 mm off; one that no pose explains (FK misses, then
    // the safe stop); a reference far too fast (the projection); bad input.
    let mut reference = Reference::at_rest(&home, n);
    reference.velocity[0] = 0.3;
    reference.acceleration[1] = 2.0;
    let mut fast = Reference::at_rest(&presets::EXAMPLE_6DOF_BOUNDS_ACTIVE, n);
    fast.acceleration[2] = -400.0;
    let mut near = Measurement::new(n);
    near.angles
        .iter_mut()
        .enumerate()
        .for_each(|(i, a)| *a = 0.02 * (i as f64 - 3.5));
    near.has_rates = true;
    // A cable wound in by 50 m: a negative length, which no pose (or equilibrium) explains.
    let mut lost = Measurement::new(n);
    lost.angles[1] = 1000.0;
    let mut nan = Measurement::new(n);
    nan.angles[0] = f64::NAN;
    for (k, c) in controllers.iter_mut().enumerate() {
        let mut command = Command::new(c.mode(), n);
        c.step(&near, &reference, 1e-3, &mut command).unwrap();
        let count = allocations_in(|| {
            for _ in 0..3 {
                c.step(&near, &reference, 1e-3, &mut command).unwrap();
                c.step(&near, &fast, 1e-3, &mut command).unwrap();
            }
            c.step(&lost, &reference, 1e-3, &mut command).unwrap();
            c.step(&lost, &reference, 1e-3, &mut command).unwrap();
            assert!(command.safe_stop, "controller {k}");
            c.step(&near, &reference, 1e-3, &mut command).unwrap();
            assert!(c.step(&nan, &reference, 1e-3, &mut command).is_err());
            c.reset(&home).unwrap();
            c.step(&near, &reference, 1e-3, &mut command).unwrap();
        });
        assert_eq!(count, 0, "{:?}", c.mode());
        assert!(command.values.iter().all(|v| v.is_finite()));
    }
}
