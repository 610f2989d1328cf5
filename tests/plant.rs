//! The plant against independent references: `Robot::simulate` (rigid cables), finite
//! differences (the cable-length rates), RK4's convergence order, equilibrium, sensors, and bad
//! input.

use std::sync::Arc;

use cdpr::plant::{Encoders, Plant, PlantSpec, TensionSensors};
use cdpr::presets::{self, Design};
use cdpr::signals::{Command, DriveMode};
use cdpr::winches::Winches;
use cdpr::{CableModel, Cables, Motion, Robot};
use nalgebra::Vector3;

fn with_cables(robot: &Robot, ea: f64, damping: f64) -> Arc<Robot> {
    let mut spec = robot.spec().clone();
    let mut cables = Cables::uniform(robot.n_cables(), ea, 0.0);
    cables.damping = vec![damping; robot.n_cables()];
    spec.cables = Some(cables);
    Arc::new(Robot::new(spec).unwrap())
}

/// The robots the tests run on, with the cable model of their plant.
fn robots() -> Vec<(Robot, CableModel)> {
    vec![
        (presets::seed_planar(Design::Reflective), CableModel::Pulley),
        (presets::seed_planar(Design::Conventional), CableModel::Point),
        (presets::seed_spatial(Design::Conventional), CableModel::Pulley),
        (presets::seed_spatial(Design::Reflective), CableModel::Pulley),
        (
            presets::seed_spatial_with(Design::Reflective, 0.02, Vector3::z(), Motion::R3T3).unwrap(),
            CableModel::Pulley,
        ),
        (presets::example_6dof(), CableModel::Point),
    ]
}

fn home(robot: &Robot) -> Vec<f64> {
    robot.home().unwrap().to_vec()
}

#[test]
fn the_rigid_plant_is_robot_simulate_with_the_same_tensions() {
    for (robot, model) in robots() {
        let robot = Arc::new(robot);
        let (dof, n) = (robot.dof(), robot.n_cables());
        let mut plant = Plant::new(Arc::clone(&robot), PlantSpec::rigid(model)).unwrap();
        let q0 = home(&robot);
        let v0: Vec<f64> = (0..dof).map(|i| 0.01 * (i as f64 + 1.0)).collect();
        plant.reset(&q0, Some(&v0), None).unwrap();
        let statics = plant.state().tensions.clone();
        let (dt, substeps) = (1e-3, 10);
        let (mut q, mut v) = (q0.clone(), v0.clone());
        let mut command = Command::new(DriveMode::Tension, n);
        let mut worst: f64 = 0.0;
        for k in 0..40 {
            for (i, (value, t)) in command.values.iter_mut().zip(&statics).enumerate() {
                *value = t * (1.0 + 0.05 * ((k * (i + 1)) as f64 * 0.7).sin());
            }
            plant.step(&command, dt).unwrap();
            let tensions: Vec<f64> = command
                .values
                .iter()
                .zip(robot.tension_max())
                .map(|(t, m)| t.clamp(0.0, *m))
                .collect();
            let rows = [tensions.clone(), tensions].concat();
            let (mut out_q, mut out_v) = (vec![0.0; 2 * dof], vec![0.0; 2 * dof]);
            robot
                .simulate(&q, &v, &[0.0, dt], &rows, model, None, substeps, &mut out_q, &mut out_v)
                .unwrap();
            q.copy_from_slice(&out_q[dof..]);
            v.copy_from_slice(&out_v[dof..]);
            for (p, r) in plant.state().pose.iter().zip(&q) {
                worst = worst.max((p - r).abs());
            }
        }
        assert!(worst <= 1e-12, "{:?}: {worst:e}", robot.name());
        assert!((plant.state().time - 0.04).abs() < 1e-12);
    }
}

#[test]
fn the_length_rates_are_the_derivatives_of_the_lengths() {
    for (robot, model) in robots() {
        let robot = Arc::new(robot);
        let dof = robot.dof();
        let mut plant = Plant::new(Arc::clone(&robot), PlantSpec::rigid(model)).unwrap();
        let mut q = home(&robot);
        for (i, value) in q.iter_mut().enumerate() {
            *value += 0.004 * (i as f64 - 1.5);
        }
        let v: Vec<f64> = (0..dof).map(|i| 0.2 * ((i * 7 % 5) as f64 - 2.0)).collect();
        plant.reset(&q, Some(&v), None).unwrap();
        let rates = plant.state().length_rates.clone();
        let mut data = robot.data();
        let eps = 1e-6;
        let lengths_at = |s: f64, data: &mut cdpr::Data| {
            let p: Vec<f64> = q.iter().zip(&v).map(|(a, b)| a + s * b).collect();
            robot.inverse_kinematics_mut(&p, model, data).unwrap();
            data.lengths().to_vec()
        };
        let plus = lengths_at(eps, &mut data);
        let minus = lengths_at(-eps, &mut data);
        for i in 0..robot.n_cables() {
            let fd = (plus[i] - minus[i]) / (2.0 * eps);
            assert!(
                (fd - rates[i]).abs() < 1e-7,
                "{:?} cable {i}: {fd} vs {}",
                robot.name(),
                rates[i]
            );
        }
    }
}

fn elastic_plant(robot: &Arc<Robot>, model: CableModel, rate: f64) -> Plant {
    let mut spec = PlantSpec::elastic(model, Winches::ideal(robot.n_cables(), 0.03, 2e-5), DriveMode::Torque);
    spec.plant_rate = rate;
    Plant::new(Arc::clone(robot), spec).unwrap()
}

/// Winch torques that hold the reset state: τ = r·T.
fn holding_torques(plant: &Plant) -> Command {
    let mut command = Command::new(DriveMode::Torque, plant.n_cables());
    for i in 0..plant.n_cables() {
        command.values[i] = plant.radius()[i] * plant.state().tensions[i];
    }
    command
}

#[test]
fn an_elastic_plant_reset_at_rest_is_in_equilibrium() {
    for (robot, model) in robots() {
        let robot = with_cables(&robot, 2e4, 0.0);
        let mut plant = elastic_plant(&robot, model, 10_000.0);
        let q = home(&robot);
        plant.reset(&q, None, None).unwrap();
        let state = plant.state();
        let strain_tensions: Vec<f64> = (0..robot.n_cables())
            .map(|i| 2e4 * (state.lengths[i] - state.unstrained_lengths[i]) / state.unstrained_lengths[i])
            .collect();
        for (a, b) in strain_tensions.iter().zip(&state.tensions) {
            assert!((a - b).abs() < 1e-9 * (1.0 + b), "{a} {b}");
        }
        // The conventions' angle at reset: α = −(l − l_home)/r, 0 at home.
        assert!(state.angles.iter().all(|a| a.abs() < 1e-15));
        let command = holding_torques(&plant);
        for _ in 0..50 {
            plant.step(&command, 1e-3).unwrap();
        }
        let drift = plant
            .state()
            .pose
            .iter()
            .zip(&q)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(drift < 1e-9, "{:?}: drift {drift:e}", robot.name());
    }
}

/// A moving, taut run of the elastic plant: torques r·T_static·(1 + 0.1·sin) per 1 ms period.
fn moving_run(robot: &Arc<Robot>, model: CableModel, rate: f64) -> Vec<f64> {
    let mut plant = elastic_plant(robot, model, rate);
    plant.reset(&home(robot), None, None).unwrap();
    let base = holding_torques(&plant);
    let mut command = base.clone();
    for k in 0..100 {
        for i in 0..plant.n_cables() {
            command.values[i] = base.values[i] * (1.0 + 0.1 * (0.05 * k as f64 * (i + 1) as f64).sin());
        }
        plant.step(&command, 1e-3).unwrap();
        assert!(plant.state().slack.iter().all(|s| !s), "a cable went slack");
    }
    let state = plant.state();
    [state.pose.clone(), state.angles.clone()].concat()
}

#[test]
fn halving_the_plant_step_shrinks_the_error_sixteen_times() {
    let robot = with_cables(&presets::seed_spatial(Design::Reflective), 5e3, 0.5);
    let model = CableModel::Pulley;
    let reference = moving_run(&robot, model, 64_000.0);
    let coarse = moving_run(&robot, model, 4_000.0);
    let fine = moving_run(&robot, model, 8_000.0);
    let error = |x: &[f64]| x.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let (e1, e2) = (error(&coarse), error(&fine));
    let moved = reference[..4]
        .iter()
        .zip(home(&robot))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(moved > 1e-4, "the case must move: {moved}");
    let ratio = e1 / e2;
    eprintln!("RK4 at 4 kHz and 8 kHz against 64 kHz: {e1:.3e}, {e2:.3e}, ratio {ratio:.2}");
    assert!((12.0..20.0).contains(&ratio), "errors {e1:e} {e2:e}, ratio {ratio}");
}

#[test]
fn a_plant_step_beyond_the_stable_limit_is_refused() {
    let robot = with_cables(&presets::seed_spatial(Design::Reflective), 1e7, 0.0);
    let mut plant = elastic_plant(&robot, CableModel::Pulley, 10_000.0);
    let err = plant.reset(&home(&robot), None, None).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("largest stable RK4 step"), "{text}");
    // At the stable limit the motion stays bounded.
    let mut probe = elastic_plant(&robot, CableModel::Pulley, 1e7);
    probe.reset(&home(&robot), None, None).unwrap();
    let limit = probe.stable_step();
    eprintln!("largest stable RK4 step: {limit:.3e} s");
    assert!(limit > 1e-6 && limit < 1e-4, "{limit}");
    let rate = 1.0001 / limit;
    let mut at = elastic_plant(&robot, CableModel::Pulley, rate);
    let velocity = [1e-3, 0.0, 0.0, 0.0];
    at.reset(&home(&robot), Some(&velocity), None).unwrap();
    let command = holding_torques(&at);
    for _ in 0..20 {
        at.step(&command, 100.0 / rate).unwrap();
    }
    let excursion = (at.state().pose[0] - home(&robot)[0]).abs();
    assert!(excursion < 1e-3, "{excursion}");
}

#[test]
fn sensors_quantise_add_seeded_noise_and_delay() {
    let robot = with_cables(&presets::seed_planar(Design::Conventional), 2e4, 0.0);
    let make = |seed: u64, noise: f64, delay: usize| {
        let mut spec = PlantSpec::elastic(CableModel::Point, Winches::ideal(2, 0.03, 2e-5), DriveMode::Torque);
        spec.encoders = Some(Encoders {
            counts_per_turn: 4096.0,
            noise,
        });
        spec.tension_sensors = Some(TensionSensors { noise });
        spec.delay = delay;
        spec.seed = seed;
        let mut plant = Plant::new(Arc::clone(&robot), spec).unwrap();
        plant.reset(&[0.01, 0.32], None, None).unwrap();
        plant
    };
    let quantum = std::f64::consts::TAU / 4096.0;
    let mut exact = make(1, 0.0, 0);
    let mut m = exact.new_measurement();
    exact.measure(&mut m).unwrap();
    assert!(!m.has_rates && m.has_tensions);
    for i in 0..2 {
        let alpha = exact.state().angles[i];
        assert_eq!(m.angles[i], (alpha / quantum).round() * quantum);
        assert!((m.angles[i] - alpha).abs() <= 0.5 * quantum);
        assert_eq!(m.tensions[i], exact.state().tensions[i]);
    }
    // Seeded: the same seed reads the same, another seed does not.
    let read = |plant: &mut Plant| {
        let mut m = plant.new_measurement();
        plant.measure(&mut m).unwrap();
        m
    };
    let (a, b, c) = (
        read(&mut make(5, 0.01, 0)),
        read(&mut make(5, 0.01, 0)),
        read(&mut make(6, 0.01, 0)),
    );
    assert_eq!(a, b);
    assert_ne!(a.tensions, c.tensions);
    // A delay of 2 periods returns the reading of two measures earlier.
    let mut delayed = make(1, 0.0, 2);
    let command = Command::new(DriveMode::Torque, 2);
    let mut times = Vec::new();
    for _ in 0..4 {
        let m = read(&mut delayed);
        times.push(m.time);
        delayed.step(&command, 1e-3).unwrap();
    }
    let expected = [0.0, 0.0, 0.0, 1e-3];
    for (t, e) in times.iter().zip(expected) {
        assert!((t - e).abs() < 1e-15, "{times:?}");
    }
}

#[test]
fn cables_paid_out_go_slack_and_are_counted() {
    let robot = with_cables(&presets::seed_planar(Design::Conventional), 2e4, 0.0);
    let mut plant = elastic_plant(&robot, CableModel::Point, 10_000.0);
    plant.reset(&home(&robot), None, None).unwrap();
    assert_eq!(plant.slack_events(), 0);
    // Torques that pay cable out faster than the platform can fall.
    let mut command = Command::new(DriveMode::Torque, 2);
    command.values = vec![-0.5, -0.5];
    plant.step(&command, 5e-3).unwrap();
    assert!(plant.state().slack.iter().all(|&s| s), "{:?}", plant.state().tensions);
    assert!(plant.state().tensions.iter().all(|&t| t == 0.0));
    assert_eq!(plant.slack_events(), 2);
    assert!(plant.slack_in_last_step().iter().all(|&s| s));
}

#[test]
fn bad_input_gets_clear_errors_and_leaves_the_state() {
    let rigid_robot = Arc::new(presets::seed_planar(Design::Reflective));
    let robot = with_cables(&rigid_robot, 2e4, 0.0);
    // Drive modes the cable model cannot carry out.
    let mut spec = PlantSpec::rigid(CableModel::Pulley);
    spec.drive = DriveMode::Torque;
    let text = Plant::new(Arc::clone(&rigid_robot), spec).unwrap_err().to_string();
    assert!(text.contains("drive") && text.contains("tension"), "{text}");
    let spec = PlantSpec::elastic(CableModel::Pulley, Winches::ideal(2, 0.03, 2e-5), DriveMode::Tension);
    assert!(Plant::new(Arc::clone(&robot), spec)
        .unwrap_err()
        .to_string()
        .contains("winches"));
    let spec = PlantSpec::elastic(CableModel::Pulley, Winches::ideal(2, 0.03, 2e-5), DriveMode::Position);
    assert!(Plant::new(Arc::clone(&robot), spec)
        .unwrap_err()
        .to_string()
        .contains("kp"));
    let spec = PlantSpec::elastic(CableModel::Pulley, Winches::ideal(2, 0.03, 2e-5), DriveMode::Torque);
    assert!(Plant::new(Arc::clone(&rigid_robot), spec)
        .unwrap_err()
        .to_string()
        .contains("axial_stiffness"));

    let mut plant = elastic_plant(&robot, CableModel::Pulley, 10_000.0);
    let command = Command::new(DriveMode::Torque, 2);
    assert!(plant.step(&command, 1e-3).unwrap_err().to_string().contains("reset"));
    assert!(plant.reset(&[f64::NAN, 0.3], None, None).is_err());
    plant.reset(&home(&robot), None, None).unwrap();
    let before = plant.state().clone();
    let mut nan = holding_torques(&plant);
    nan.values[1] = f64::NAN;
    assert!(plant.step(&nan, 1e-3).unwrap_err().to_string().contains("NaN"));
    let tension = Command::new(DriveMode::Tension, 2);
    assert!(plant.step(&tension, 1e-3).unwrap_err().to_string().contains("drive"));
    for dt in [1.5e-4, 0.0, -1e-3, f64::NAN, f64::INFINITY, 1e300] {
        let text = plant.step(&command, dt).unwrap_err().to_string();
        assert!(text.contains("whole number"), "{dt}: {text}");
    }
    assert!(plant.step(&Command::new(DriveMode::Torque, 3), 1e-3).is_err());
    assert_eq!(plant.state(), &before);
}

#[test]
fn position_and_velocity_drives_apply_their_servo_laws() {
    let robot = with_cables(&presets::seed_planar(Design::Reflective), 2e4, 0.2);
    for drive in [DriveMode::Position, DriveMode::Velocity] {
        let mut winches = Winches::ideal(2, 0.03, 2e-5);
        winches.kp = Some(vec![3.0, 4.0]);
        winches.kd = Some(vec![0.02, 0.03]);
        winches.kv = Some(vec![0.05, 0.06]);
        winches.torque_limit = vec![0.2, 0.2];
        let spec = PlantSpec::elastic(CableModel::Pulley, winches.clone(), drive);
        let mut plant = Plant::new(Arc::clone(&robot), spec).unwrap();
        let q = home(&robot);
        plant.reset(&q, Some(&[0.01, -0.02]), None).unwrap();
        let (alpha, rate) = (plant.state().angles.clone(), plant.state().rates.clone());
        let mut command = Command::new(drive, 2);
        command.values = vec![alpha[0] + 0.01, -0.3];
        command.feedforward = vec![0.01, -0.02];
        for i in 0..2 {
            let expected = match drive {
                DriveMode::Position => {
                    winches.kp.as_ref().unwrap()[i] * (command.values[i] - alpha[i])
                        - winches.kd.as_ref().unwrap()[i] * rate[i]
                        + command.feedforward[i]
                }
                _ => winches.kv.as_ref().unwrap()[i] * (command.values[i] - rate[i]) + command.feedforward[i],
            };
            assert_eq!(
                plant.drive_torque(&command, i),
                expected.clamp(-0.2, 0.2),
                "{drive:?} {i}"
            );
        }
        // Held at the reset state by the feed-forward r·T and the commanded angle (or zero rate).
        plant.reset(&q, None, None).unwrap();
        let mut hold = Command::new(drive, 2);
        for i in 0..2 {
            hold.values[i] = if drive == DriveMode::Position {
                plant.state().angles[i]
            } else {
                0.0
            };
            hold.feedforward[i] = 0.03 * plant.state().tensions[i];
        }
        for _ in 0..20 {
            plant.step(&hold, 1e-3).unwrap();
        }
        let drift = (0..2).map(|i| (plant.state().pose[i] - q[i]).abs()).fold(0.0, f64::max);
        assert!(drift < 1e-9, "{drive:?}: {drift:e}");
    }
}
