//! The closed loop with a test controller (feed-forward of the reference's inverse-dynamics
//! tensions): the loop equals the plant stepped by hand, the reference is interpolated
//! consistently, the zero-order hold's error falls with the control period, bad input is refused.

use std::sync::Arc;

use cdpr::closed_loop::{pose_error, simulate_loop, LoopOptions, ReferenceSamples};
use cdpr::plant::{Plant, PlantSpec};
use cdpr::presets::{self, Design};
use cdpr::signals::{Command, Controller, DriveMode, Measurement, Reference};
use cdpr::tensions::Method;
use cdpr::{CableModel, Data, Result, Robot};

/// Tensions of the reference's inverse dynamics, for a rigid tension-driven plant.
struct FeedForward {
    robot: Arc<Robot>,
    data: Data,
    wrench: Vec<f64>,
    bad_at: Option<usize>,
    steps: usize,
}

impl FeedForward {
    fn new(robot: &Arc<Robot>) -> FeedForward {
        FeedForward {
            robot: Arc::clone(robot),
            data: robot.data(),
            wrench: vec![0.0; robot.dof()],
            bad_at: None,
            steps: 0,
        }
    }
}

impl Controller for FeedForward {
    fn n_cables(&self) -> usize {
        self.robot.n_cables()
    }
    fn dof(&self) -> usize {
        self.robot.dof()
    }
    fn mode(&self) -> DriveMode {
        DriveMode::Tension
    }
    fn step(&mut self, _m: &Measurement, r: &Reference, _dt: f64, command: &mut Command) -> Result<()> {
        self.robot
            .required_wrench_mut(&r.pose, &r.velocity, &r.acceleration, None, &mut self.wrench)?;
        let report = self.robot.tensions_for_wrench_mut(
            &r.pose,
            CableModel::Point,
            &self.wrench,
            Method::Exact,
            &mut self.data,
            &mut command.values,
        )?;
        command.tensions.copy_from_slice(&command.values);
        command.feasible = report.feasible;
        command.fk_converged = true;
        if self.bad_at == Some(self.steps) {
            command.values[0] = f64::NAN;
        }
        self.steps += 1;
        Ok(())
    }
    fn reset(&mut self, _pose: &[f64]) -> Result<()> {
        self.steps = 0;
        Ok(())
    }
}

/// A smooth planar reference: x = 0.02·sin(2πt/T)·s(t), y = 0.30 + 0.01·(1 − cos), sampled at
/// `rate` with exact derivatives.
struct Samples {
    time: Vec<f64>,
    poses: Vec<f64>,
    velocities: Vec<f64>,
    accelerations: Vec<f64>,
}

fn polynomial_reference(rate: f64, duration: f64) -> Samples {
    // A cubic in time per coordinate: the quintic Hermite interpolation reproduces it exactly.
    let c = [[0.0, 0.02, -0.03, 0.01], [0.30, 0.0, 0.01, -0.004]];
    let count = (duration * rate).round() as usize + 1;
    let mut s = Samples {
        time: vec![],
        poses: vec![],
        velocities: vec![],
        accelerations: vec![],
    };
    for k in 0..count {
        let t = k as f64 / rate;
        s.time.push(t);
        for a in &c {
            s.poses.push(a[0] + a[1] * t + a[2] * t * t + a[3] * t * t * t);
            s.velocities.push(a[1] + 2.0 * a[2] * t + 3.0 * a[3] * t * t);
            s.accelerations.push(2.0 * a[2] + 6.0 * a[3] * t);
        }
    }
    s
}

fn view(s: &Samples) -> ReferenceSamples<'_> {
    ReferenceSamples {
        time: &s.time,
        poses: &s.poses,
        velocities: &s.velocities,
        accelerations: &s.accelerations,
    }
}

fn planar() -> (Arc<Robot>, Plant) {
    let robot = Arc::new(presets::seed_planar(Design::Conventional));
    let plant = Plant::new(Arc::clone(&robot), PlantSpec::rigid(CableModel::Point)).unwrap();
    (robot, plant)
}

#[test]
fn the_loop_is_the_plant_stepped_by_hand() {
    let (robot, mut plant) = planar();
    let reference = polynomial_reference(1000.0, 0.5);
    let options = LoopOptions::default();
    let run = simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&reference), None, &options).unwrap();
    assert_eq!(run.samples, 501);
    assert_eq!(run.poses.len(), 501 * 2);

    let mut by_hand = Plant::new(Arc::clone(&robot), PlantSpec::rigid(CableModel::Point)).unwrap();
    by_hand.reset(&reference.poses[..2], Some(&reference.velocities[..2]), None).unwrap();
    let mut controller = FeedForward::new(&robot);
    let mut m = by_hand.new_measurement();
    let mut command = Command::new(DriveMode::Tension, 2);
    for k in 0..run.samples {
        let r = Reference {
            pose: reference.poses[2 * k..2 * k + 2].to_vec(),
            velocity: reference.velocities[2 * k..2 * k + 2].to_vec(),
            acceleration: reference.accelerations[2 * k..2 * k + 2].to_vec(),
            tensions: vec![0.0; 2],
            has_tensions: false,
        };
        by_hand.measure(&mut m).unwrap();
        controller.step(&m, &r, 1e-3, &mut command).unwrap();
        assert_eq!(&run.poses[2 * k..2 * k + 2], &by_hand.state().pose[..]);
        assert_eq!(&run.commands[2 * k..2 * k + 2], &command.values[..]);
        assert_eq!(&run.references[2 * k..2 * k + 2], &r.pose[..]);
        let (e, _) = pose_error(robot.motion(), &by_hand.state().pose, &r.pose);
        assert_eq!(run.position_error[k], e);
        assert!((run.time[k] - k as f64 * 1e-3).abs() < 1e-12);
        if k + 1 < run.samples {
            by_hand.step(&command, 1e-3).unwrap();
        }
    }
    let max = run.position_error.iter().cloned().fold(0.0, f64::max);
    assert_eq!(run.position_error_max(), max);
    assert!(run.estimates.iter().all(|e| e.is_nan()), "the test controller keeps no estimate");
    assert!(run.fk_missed.iter().all(|m| !m) && run.feasible.iter().all(|f| *f));
    assert!(run.tension_min() >= 0.0 && run.tension_max() <= robot.tension_max()[0]);
}

#[test]
fn a_reference_at_another_rate_is_interpolated_consistently() {
    let (robot, mut plant) = planar();
    let coarse = polynomial_reference(50.0, 0.4);
    let fine = polynomial_reference(1000.0, 0.4);
    let run = simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&coarse), None, &LoopOptions::default())
        .unwrap();
    assert_eq!(run.samples, 401);
    for (a, b) in run.references.iter().zip(&fine.poses) {
        assert!((a - b).abs() < 1e-14, "{a} {b}");
    }
    // The same commands as with the reference sampled at the control rate.
    let (_, mut other) = planar();
    let direct = simulate_loop(&mut other, &mut FeedForward::new(&robot), &view(&fine), None, &LoopOptions::default())
        .unwrap();
    for (a, b) in run.commands.iter().zip(&direct.commands) {
        assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{a} {b}");
    }
}

#[test]
fn the_hold_error_falls_with_the_control_period() {
    let (robot, _) = planar();
    let reference = polynomial_reference(1000.0, 0.5);
    let error_at = |rate: f64| {
        let (_, mut plant) = planar();
        let options = LoopOptions {
            control_rate: rate,
            ..LoopOptions::default()
        };
        simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&reference), None, &options)
            .unwrap()
            .position_error_max()
    };
    let (slow, fast) = (error_at(500.0), error_at(2000.0));
    assert!(slow > 0.0 && fast < slow / 2.5, "{slow:e} {fast:e}");
}

#[test]
fn bad_input_is_refused() {
    let (robot, mut plant) = planar();
    let reference = polynomial_reference(1000.0, 0.1);
    let options = LoopOptions::default();
    // A reference of another motion (1R3T rows for a 2T plant).
    let spatial = presets::seed_spatial(Design::Conventional);
    let wrong = ReferenceSamples {
        time: &reference.time,
        poses: &vec![0.0; reference.time.len() * spatial.dof()],
        velocities: &reference.velocities,
        accelerations: &reference.accelerations,
    };
    let text = simulate_loop(&mut plant, &mut FeedForward::new(&robot), &wrong, None, &options)
        .unwrap_err()
        .to_string();
    assert!(text.contains("reference.poses") && text.contains("motion"), "{text}");
    // A control rate that does not divide the plant rate.
    let odd = LoopOptions {
        control_rate: 3000.0,
        ..LoopOptions::default()
    };
    let text = simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&reference), None, &odd)
        .unwrap_err()
        .to_string();
    assert!(text.contains("divide"), "{text}");
    // A controller that writes NaN.
    let mut bad = FeedForward::new(&robot);
    bad.bad_at = Some(7);
    let text = simulate_loop(&mut plant, &mut bad, &view(&reference), None, &options)
        .unwrap_err()
        .to_string();
    assert!(text.contains("NaN"), "{text}");
    // A disturbance of the wrong size, or NaN.
    let text = simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&reference), Some(&[1.0; 3]), &options)
        .unwrap_err()
        .to_string();
    assert!(text.contains("disturbance"), "{text}");
    assert!(simulate_loop(
        &mut plant,
        &mut FeedForward::new(&robot),
        &view(&reference),
        Some(&[f64::NAN, 0.0]),
        &options
    )
    .is_err());
    // A non-increasing time axis.
    let mut backwards = polynomial_reference(1000.0, 0.1);
    backwards.time[3] = backwards.time[2];
    assert!(simulate_loop(&mut plant, &mut FeedForward::new(&robot), &view(&backwards), None, &options).is_err());
}
