//! One controller step on the 6-DoF, 8-cable example robot, the hard case: at a pose where the
//! exact distribution's tension bounds are active, FK starting 1 mm away from the measured pose
//! (the estimate is reset there before each step), exact sensors (angles and rates). Also the
//! projection path (a wrench outside the available set), JointPID and Impedance.
//! Run: `cargo bench --bench controllers -- --warm-up-time 1 --measurement-time 2`.

#![allow(clippy::needless_range_loop)]

use std::hint::black_box;
use std::sync::Arc;

use cdpr::controllers::{CommonOptions, ComputedTorque, Impedance, JointPid, JointPidOptions};
use cdpr::presets::{self, EXAMPLE_6DOF_BOUNDS_ACTIVE};
use cdpr::signals::{Command, Controller, DriveMode, Measurement, Reference};
use cdpr::CableModel;
use criterion::{criterion_group, criterion_main, Criterion};

/// The measurement of an exact sensor at `pose` (rates zero).
fn measurement_at(robot: &cdpr::Robot, pose: &[f64]) -> Measurement {
    let n = robot.n_cables();
    let mut data = robot.data();
    robot
        .inverse_kinematics_mut(robot.home().unwrap(), CableModel::Point, &mut data)
        .unwrap();
    let home = data.lengths().to_vec();
    robot
        .inverse_kinematics_mut(pose, CableModel::Point, &mut data)
        .unwrap();
    let r = robot.winch_radius().unwrap();
    let mut m = Measurement::new(n);
    for i in 0..n {
        m.angles[i] = -(data.lengths()[i] - home[i]) / r;
    }
    m.has_rates = true;
    m
}

fn bench_step(c: &mut Criterion, name: &str, controller: &mut dyn Controller, reference: &Reference) {
    let robot = presets::example_6dof();
    let q = EXAMPLE_6DOF_BOUNDS_ACTIVE;
    let start: Vec<f64> = q.iter().map(|v| v + 1e-3).collect();
    let m = measurement_at(&robot, &q);
    let mut command = Command::new(controller.mode(), robot.n_cables());
    c.bench_function(name, |b| {
        b.iter(|| {
            controller.reset(&start).unwrap();
            controller
                .step(black_box(&m), black_box(reference), 1e-3, &mut command)
                .unwrap();
            assert!(command.fk_converged);
            command.feasible
        })
    });
}

fn controllers(c: &mut Criterion) {
    let robot = Arc::new(presets::example_6dof());
    let q = EXAMPLE_6DOF_BOUNDS_ACTIVE;
    let at_rest = Reference::at_rest(&q, 8);
    let mut fast = at_rest.clone();
    fast.acceleration[2] = -400.0;
    let options = CommonOptions::default();
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[400.0], &[40.0], &options).unwrap();
    bench_step(c, "controller_step/computed_torque", &mut ct, &at_rest);
    bench_step(c, "controller_step/computed_torque_projection", &mut ct, &fast);
    let torque = CommonOptions {
        drive: DriveMode::Torque,
        winches: Some(cdpr::winches::Winches::ideal(8, 0.05, 1e-3)),
        ..CommonOptions::default()
    };
    let mut ct = ComputedTorque::new(Arc::clone(&robot), &[400.0], &[40.0], &torque).unwrap();
    bench_step(c, "controller_step/computed_torque_torque_drive", &mut ct, &at_rest);
    let mut pid = JointPid::new(
        Arc::clone(&robot),
        &[3000.0],
        &[1000.0],
        &[300.0],
        &torque,
        &JointPidOptions::default(),
    )
    .unwrap();
    bench_step(c, "controller_step/joint_pid", &mut pid, &at_rest);
    let mut imp = Impedance::new(Arc::clone(&robot), &[3000.0], &[300.0], Some(&[200.0]), &options).unwrap();
    bench_step(c, "controller_step/impedance", &mut imp, &at_rest);
}

criterion_group!(benches, controllers);
criterion_main!(benches);
