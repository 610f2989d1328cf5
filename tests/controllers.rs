//! Controllers in closed loop with the plant (rigid cables, tension drive, exact sensors unless
//! a test says otherwise), against independent references: the reference trajectory itself, a
//! hand-derived static deflection K⁻¹·F, the tension bounds, and the loop without anti-windup.

#![allow(clippy::needless_range_loop)]

use std::sync::Arc;

use cdpr::controllers::{
    project, AntiWindup, CommonOptions, ComputedTorque, Impedance, JointPid, JointPidOptions, ProjectionWorkspace,
};
use cdpr::plant::{Plant, PlantSpec};
use cdpr::presets::{self, EXAMPLE_6DOF_HOME};
use cdpr::signals::{Command, Controller, DriveMode, Measurement, Reference};
use cdpr::tensions::Method;
use cdpr::winches::Winches;
use cdpr::{CableModel, CdprError, Robot};

const DT: f64 = 1e-3;

/// A circle of radius `rho` in the horizontal plane through home, at `omega` rad/s, starting at
/// home; orientation fixed.
fn circle(rho: f64, omega: f64) -> impl Fn(f64) -> Reference {
    move |t: f64| {
        let (s, c) = (omega * t).sin_cos();
        let mut r = Reference::at_rest(&EXAMPLE_6DOF_HOME, 8);
        r.pose[0] += rho * (c - 1.0);
        r.pose[1] += rho * s;
        r.velocity[0] = -rho * omega * s;
        r.velocity[1] = rho * omega * c;
        r.acceleration[0] = -rho * omega * omega * c;
        r.acceleration[1] = -rho * omega * omega * s;
        r
    }
}

struct Run {
    position_error_max: f64,
    orientation_error_max: f64,
    commands: Vec<Command>,
    /// The plant's pose after each control period.
    poses: Vec<Vec<f64>>,
}

/// Runs `controller` against `plant` for `steps` control periods along `reference`, the plant
/// starting at the reference's first pose and velocity.
fn run(
    plant: &mut Plant,
    controller: &mut dyn Controller,
    reference: &dyn Fn(f64) -> Reference,
    steps: usize,
    external: Option<&[f64]>,
) -> Run {
    let r0 = reference(0.0);
    plant.reset(&r0.pose, Some(&r0.velocity), None).unwrap();
    plant.set_external(external).unwrap();
    controller.reset(&r0.pose).unwrap();
    let mut measurement = plant.new_measurement();
    let mut command = Command::new(controller.mode(), controller.n_cables());
    let (mut position_error_max, mut orientation_error_max) = (0.0_f64, 0.0_f64);
    let mut commands = Vec::with_capacity(steps);
    let mut poses = Vec::with_capacity(steps);
    for k in 0..steps {
        let t = k as f64 * DT;
        let r = reference(t);
        let q = &plant.state().pose;
        let e: f64 = (0..3).map(|i| (q[i] - r.pose[i]).powi(2)).sum::<f64>().sqrt();
        position_error_max = position_error_max.max(e);
        for i in 3..q.len() {
            orientation_error_max = orientation_error_max.max((q[i] - r.pose[i]).abs());
        }
        plant.measure(&mut measurement).unwrap();
        controller.step(&measurement, &r, DT, &mut command).unwrap();
        commands.push(command.clone());
        plant.step(&command, DT).unwrap();
        poses.push(plant.state().pose.clone());
    }
    Run {
        position_error_max,
        orientation_error_max,
        commands,
        poses,
    }
}

fn robot() -> Arc<Robot> {
    Arc::new(presets::example_6dof())
}

fn with_mass(robot: &Robot, factor: f64) -> Arc<Robot> {
    let mut spec = robot.spec().clone();
    spec.mass *= factor;
    spec.inertia *= factor;
    Arc::new(Robot::new(spec).unwrap())
}

fn rigid_plant(robot: &Arc<Robot>) -> Plant {
    Plant::new(Arc::clone(robot), PlantSpec::rigid(CableModel::Point)).unwrap()
}

#[test]
fn computed_torque_tracks_a_circle_on_the_matched_plant() {
    let robot = robot();
    let mut plant = rigid_plant(&robot);
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[2500.0], &[100.0], &CommonOptions::default()).unwrap();
    let reference = circle(0.2, 1.0);
    let out = run(&mut plant, &mut ct, &reference, 4000, None);
    println!(
        "matched: position error max {:.3e} m, orientation {:.3e} rad",
        out.position_error_max, out.orientation_error_max
    );
    assert!(out.position_error_max <= 1e-6, "{}", out.position_error_max);
    assert!(out.orientation_error_max <= 1e-5, "{}", out.orientation_error_max);
    assert!(out
        .commands
        .iter()
        .all(|c| c.feasible && !c.saturated && c.fk_converged && !c.safe_stop));
}

#[test]
fn computed_torque_with_a_mass_error_is_bounded_and_improves_with_gains() {
    let model = robot();
    let truth = with_mass(&model, 1.1);
    let mut plant = rigid_plant(&truth);
    let reference = circle(0.2, 1.0);
    let mut errors = Vec::new();
    for (kp, kd) in [(100.0, 20.0), (400.0, 40.0), (1600.0, 80.0)] {
        let mut ct = ComputedTorque::new(Arc::clone(&model), &[kp], &[kd], &CommonOptions::default()).unwrap();
        let out = run(&mut plant, &mut ct, &reference, 4000, None);
        errors.push(out.position_error_max);
    }
    println!("10 % mass error: position error max {errors:?} m");
    // Bounded: the 10 % of the inertial and gravity wrench, m·(ρω² + g)/10 ≈ 30 N, over kp·m.
    let bound = |kp: f64| 0.1 * (0.2 + 9.81) / kp * 1.5;
    assert!(errors[0] <= bound(100.0), "{errors:?}");
    assert!(errors[1] < errors[0] && errors[2] < errors[1], "{errors:?}");
    assert!(errors[2] <= bound(1600.0), "{errors:?}");
}

#[test]
fn computed_torque_on_a_reference_too_fast_keeps_the_bounds_and_flags_the_steps() {
    let robot = robot();
    let mut plant = rigid_plant(&robot);
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[400.0], &[40.0], &CommonOptions::default()).unwrap();
    // 0.3 m at 40 rad/s: 480 m/s², 14 kN on the 30 kg platform, beyond what the cables give.
    let reference = circle(0.3, 40.0);
    let out = run(&mut plant, &mut ct, &reference, 500, None);
    let (t_min, t_max) = (robot.tension_min(), robot.tension_max());
    let flagged = out.commands.iter().filter(|c| !c.feasible).count();
    assert!(flagged > 10, "{flagged} infeasible steps");
    for c in &out.commands {
        for (i, &t) in c.tensions.iter().enumerate() {
            assert!(t >= t_min[i] && t <= t_max[i], "{t}");
        }
        assert_eq!(c.values, c.tensions);
        assert!(c.feasible || c.saturated, "an infeasible step is flagged saturated");
        assert!(!c.safe_stop);
    }
}

#[test]
fn the_projection_beats_clipping_and_is_optimal_along_feasible_directions() {
    // At the bounds-active pose, a wrench far outside the available set.
    let robot = robot();
    let q = presets::EXAMPLE_6DOF_BOUNDS_ACTIVE;
    let mut data = robot.data();
    robot.structure_matrix_mut(&q, CableModel::Point, &mut data).unwrap();
    let a = data.structure().clone();
    let w = [4000.0, -3000.0, -2000.0, 500.0, 300.0, -200.0];
    let weights = [1.0, 1.0, 1.0, 0.1, 0.1, 0.1];
    let (lo, hi) = (robot.tension_min().to_vec(), robot.tension_max().to_vec());
    let mut t = vec![100.0; 8];
    let mut ws = ProjectionWorkspace::new(6, 8);
    let report = project(a.as_slice(), 6, &w, &weights, &lo, &hi, &mut ws, &mut t);
    assert!(report.converged);
    let residual = |t: &[f64]| cdpr::controllers::projection::weighted_residual(a.as_slice(), 6, &w, &weights, t);
    // Clipped least-norm tensions are worse.
    let mut t_clip = vec![0.0; 8];
    let mut tws = cdpr::tensions::TensionWorkspace::new(6, 8);
    let _ = cdpr::tensions::distribute(&a, &w, &lo, &hi, Method::Exact, None, &mut tws, &mut t_clip);
    assert!(report.residual < residual(&t_clip));
    // No feasible perturbation lowers the objective.
    let mut rng = 1u64;
    for _ in 0..2000 {
        let mut p = t.clone();
        for v in p.iter_mut() {
            rng = rng.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            *v += ((rng >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 2.0;
        }
        for i in 0..8 {
            p[i] = p[i].clamp(lo[i], hi[i]);
        }
        assert!(residual(&p) >= report.residual - 1e-9 * report.residual);
    }
}

#[test]
fn impedance_deflects_by_the_requested_stiffness() {
    let robot = robot();
    let mut plant = rigid_plant(&robot);
    let home = EXAMPLE_6DOF_HOME;
    let force = [40.0, -25.0, 60.0, 5.0, -3.0, 4.0];
    // A full (symmetric, positive definite) stiffness, and damping for ζ ≈ 1.
    let stiffness = [
        4000.0, 300.0, 0.0, 0.0, 0.0, 100.0, //
        300.0, 3000.0, 200.0, 0.0, 0.0, 0.0, //
        0.0, 200.0, 5000.0, 0.0, 50.0, 0.0, //
        0.0, 0.0, 0.0, 800.0, 0.0, 0.0, //
        0.0, 0.0, 50.0, 0.0, 600.0, 0.0, //
        100.0, 0.0, 0.0, 0.0, 0.0, 700.0,
    ];
    let damping = [800.0, 800.0, 800.0, 60.0, 60.0, 60.0];
    let k = nalgebra::DMatrix::from_row_slice(6, 6, &stiffness);
    let expected = k
        .clone()
        .lu()
        .solve(&nalgebra::DVector::from_row_slice(&force))
        .unwrap();
    for pretension in [None, Some(vec![200.0]), Some(vec![800.0])] {
        let mut imp = Impedance::new(
            Arc::clone(&robot),
            &stiffness,
            &damping,
            pretension.as_deref(),
            &CommonOptions::default(),
        )
        .unwrap();
        let reference = |_t: f64| Reference::at_rest(&home, 8);
        let out = run(&mut plant, &mut imp, &reference, 6000, Some(&force));
        assert!(out.commands.last().unwrap().feasible);
        let q = &plant.state().pose;
        for i in 0..6 {
            let deflection = q[i] - home[i];
            assert!(
                (deflection - expected[i]).abs() <= 0.01 * expected[i].abs().max(1e-3 * expected.amax()),
                "pretension {pretension:?}, coordinate {i}: {deflection} vs {}",
                expected[i]
            );
        }
        let v: f64 = plant.state().velocity.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(v < 1e-6, "not settled: {v}");
    }
}

/// The step response of a JointPID on a reference step of `size` m in x: the overshoot beyond
/// the step, relative to it.
fn pid_overshoot(anti_windup: AntiWindup, size: f64) -> (f64, bool) {
    let robot = robot();
    let mut plant = rigid_plant(&robot);
    let pid_options = JointPidOptions {
        feedforward: true,
        anti_windup,
        output_limit: vec![60.0],
        rate_limit: vec![f64::INFINITY],
    };
    let mut pid = JointPid::new(
        Arc::clone(&robot),
        &[3000.0],
        &[1500.0],
        &[600.0],
        &CommonOptions::default(),
        &pid_options,
    )
    .unwrap();
    let home = EXAMPLE_6DOF_HOME;
    // Planned tensions with room on both sides: the static ones nearest 300 N per cable.
    let planned = |pose: &[f64]| {
        let mut data = robot.data();
        robot.structure_matrix_mut(pose, CableModel::Point, &mut data).unwrap();
        let mut w = vec![0.0; 6];
        robot.static_wrench(pose, None, &mut w).unwrap();
        let mut t = vec![0.0; 8];
        let mut ws = cdpr::tensions::TensionWorkspace::new(6, 8);
        let (lo, hi) = (robot.tension_min(), robot.tension_max());
        let report = cdpr::tensions::distribute(
            data.structure(),
            &w,
            lo,
            hi,
            Method::Exact,
            Some(&[300.0; 8]),
            &mut ws,
            &mut t,
        )
        .unwrap();
        assert!(report.feasible);
        t
    };
    let mut target = home;
    target[0] += size;
    let (t_home, t_target) = (planned(&home), planned(&target));
    let reference = move |t: f64| {
        let mut r = Reference::at_rest(if t > 0.0 { &target } else { &home }, 8);
        r.tensions = if t > 0.0 { t_target.clone() } else { t_home.clone() };
        r.has_tensions = true;
        r
    };
    let out = run(&mut plant, &mut pid, &reference, 8000, None);
    let x = plant.state().pose[0] - home[0];
    assert!((x - size).abs() < 1e-2 * size, "not settled: {x} vs {size}");
    let saturated = out.commands.iter().any(|c| c.saturated);
    let peak = out.poses.iter().map(|q| q[0] - home[0] - size).fold(0.0_f64, f64::max);
    (peak / size, saturated)
}

#[test]
fn joint_pid_anti_windup_bounds_the_overshoot_of_a_saturating_step() {
    let (linear, saturated) = pid_overshoot(AntiWindup::Clamp, 0.002);
    assert!(!saturated, "the small step must not saturate");
    let bound = linear + 0.02;
    let schemes = [
        AntiWindup::Clamp,
        AntiWindup::BackCalculation { tracking_time: None },
        AntiWindup::None,
    ];
    let overshoots: Vec<(f64, bool)> = schemes.iter().map(|&s| pid_overshoot(s, 0.2)).collect();
    println!("linear overshoot {linear:.4}; saturating step: {overshoots:?} (clamp, back-calculation, none)");
    for (scheme, &(overshoot, saturated)) in schemes.iter().zip(&overshoots).take(2) {
        assert!(saturated);
        assert!(overshoot <= bound, "{scheme:?}: {overshoot} > {bound}");
    }
    assert!(
        overshoots[2].0 > bound,
        "without anti-windup the bound must fail: {} <= {bound}",
        overshoots[2].0
    );
}

#[test]
fn fk_misses_hold_the_estimate_then_stop_safely() {
    let robot = robot();
    let options = CommonOptions {
        drive: DriveMode::Position,
        max_fk_misses: 3,
        ..CommonOptions::default()
    };
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[100.0], &[20.0], &options).unwrap();
    let home = EXAMPLE_6DOF_HOME;
    let reference = Reference::at_rest(&home, 8);
    let mut command = Command::new(DriveMode::Position, 8);
    let mut m = Measurement::new(8);
    ct.step(&m, &reference, DT, &mut command).unwrap();
    assert!(command.fk_converged && !command.safe_stop);
    // Lengths that no pose produces: one cable 3 m shorter than the others allow.
    m.angles = vec![0.0, 60.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    for k in 1..=3 {
        ct.step(&m, &reference, DT, &mut command).unwrap();
        assert!(!command.fk_converged, "step {k}");
        assert_eq!(ct.estimate(), &home[..], "the last converged estimate is held");
        assert_eq!(command.safe_stop, k == 3, "step {k}");
    }
    assert!(ct.stopped());
    assert_eq!(command.tensions, robot.tension_min());
    assert_eq!(
        command.values, m.angles,
        "position drives hold the winches where they are"
    );
    // Latched: a good measurement does not leave the stop; reset does.
    ct.step(&Measurement::new(8), &reference, DT, &mut command).unwrap();
    assert!(command.safe_stop);
    ct.reset(&home).unwrap();
    ct.step(&Measurement::new(8), &reference, DT, &mut command).unwrap();
    assert!(!command.safe_stop && command.fk_converged);
    assert!(command.values.iter().all(|v| v.is_finite()));
}

#[test]
fn torque_commands_respect_the_winch_limit() {
    let robot = robot();
    let mut winches = Winches::ideal(8, 0.05, 1e-3);
    winches.torque_limit = vec![5.0; 8];
    let options = CommonOptions {
        drive: DriveMode::Torque,
        winches: Some(winches),
        ..CommonOptions::default()
    };
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[100.0], &[20.0], &options).unwrap();
    let reference = Reference::at_rest(&EXAMPLE_6DOF_HOME, 8);
    let mut command = Command::new(DriveMode::Torque, 8);
    ct.step(&Measurement::new(8), &reference, DT, &mut command).unwrap();
    // The static tensions reach ~300 N: 15 N·m at r = 5 cm, beyond the 5 N·m limit.
    assert!(command.saturated);
    assert!(command.values.iter().all(|v| v.abs() <= 5.0));
    assert!(command.values.contains(&5.0));
    // Without a limit the torque is r·T (the reference is at rest: no inertia or friction term).
    let options = CommonOptions {
        drive: DriveMode::Torque,
        winches: Some(Winches::ideal(8, 0.05, 1e-3)),
        ..CommonOptions::default()
    };
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[100.0], &[20.0], &options).unwrap();
    ct.step(&Measurement::new(8), &reference, DT, &mut command).unwrap();
    for i in 0..8 {
        assert!((command.values[i] - 0.05 * command.tensions[i]).abs() < 1e-9);
    }
    assert!(!command.saturated && command.feasible);
}

#[test]
fn bad_input_is_an_error_naming_the_argument_and_changes_nothing() {
    let robot = robot();
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[100.0], &[20.0], &CommonOptions::default()).unwrap();
    let reference = Reference::at_rest(&EXAMPLE_6DOF_HOME, 8);
    let mut command = Command::new(DriveMode::Tension, 8);
    let mut m = Measurement::new(8);
    m.angles[2] = f64::NAN;
    let err = ct.step(&m, &reference, DT, &mut command).unwrap_err();
    assert_eq!(
        err,
        CdprError::NonFinite {
            argument: "measurement.angles"
        }
    );
    let err = ct.step(&Measurement::new(7), &reference, DT, &mut command).unwrap_err();
    assert!(matches!(
        err,
        CdprError::WrongLength {
            argument: "measurement.angles",
            ..
        }
    ));
    for dt in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let err = ct.step(&Measurement::new(8), &reference, dt, &mut command).unwrap_err();
        assert!(err.to_string().starts_with("dt:"), "{err}");
    }
    let mut r = reference.clone();
    r.velocity[0] = 1e308 * 10.0;
    let err = ct.step(&Measurement::new(8), &r, DT, &mut command).unwrap_err();
    assert!(err.to_string().starts_with("reference.velocity"), "{err}");
    assert_eq!(ct.fk_misses(), 0);
    assert!(
        ComputedTorque::new(Arc::clone(&robot), &[1.0, 2.0], &[1.0], &CommonOptions::default())
            .unwrap_err()
            .to_string()
            .starts_with("kp")
    );
    assert!(
        ComputedTorque::new(Arc::clone(&robot), &[1.0], &[f64::NAN], &CommonOptions::default())
            .unwrap_err()
            .to_string()
            .starts_with("kd[0]")
    );
    let options = CommonOptions {
        max_fk_misses: 0,
        ..CommonOptions::default()
    };
    assert!(ComputedTorque::new(Arc::clone(&robot), &[1.0], &[1.0], &options)
        .unwrap_err()
        .to_string()
        .starts_with("max_fk_misses"));
    let err = Impedance::new(Arc::clone(&robot), &[1.0; 5], &[1.0], None, &CommonOptions::default()).unwrap_err();
    assert!(err.to_string().starts_with("stiffness"), "{err}");
    let err = Impedance::new(
        Arc::clone(&robot),
        &[1.0],
        &[1.0],
        Some(&[1.0]),
        &CommonOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().starts_with("pretension[0]"), "{err}");
    let velocity = CommonOptions {
        drive: DriveMode::Velocity,
        ..CommonOptions::default()
    };
    let err = JointPid::new(
        Arc::clone(&robot),
        &[1.0],
        &[0.0],
        &[0.0],
        &velocity,
        &JointPidOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().starts_with("drive"), "{err}");
}
