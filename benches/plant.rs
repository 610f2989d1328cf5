//! The plant step (one RK4 step = 4 evaluations of the dynamics) on the seed's spatial robot with
//! all six coordinates, reflective pulleys and elastic cables (8 cables, 6 DoF, pulley model),
//! and a 10 s closed loop at 1 kHz control and 10 kHz plant with a holding-torque controller.
//! Run: `cargo bench --bench plant -- --warm-up-time 1 --measurement-time 2`.

use std::hint::black_box;
use std::sync::Arc;

use cdpr::closed_loop::{simulate_loop, LoopOptions, ReferenceSamples};
use cdpr::plant::{Plant, PlantSpec};
use cdpr::presets::{self, Design};
use cdpr::signals::{Command, Controller, DriveMode, Measurement, Reference};
use cdpr::winches::Winches;
use cdpr::{CableModel, Cables, Motion, Result, Robot};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

fn robot() -> Arc<Robot> {
    let base = presets::seed_spatial_with(Design::Reflective, 0.02, Vector3::z(), Motion::R3T3).unwrap();
    let mut spec = base.spec().clone();
    spec.cables = Some(Cables::uniform(8, 5e3, 0.0));
    Arc::new(Robot::new(spec).unwrap())
}

fn elastic(robot: &Arc<Robot>) -> Plant {
    let spec = PlantSpec::elastic(CableModel::Pulley, Winches::ideal(8, 0.03, 2e-5), DriveMode::Torque);
    let mut plant = Plant::new(Arc::clone(robot), spec).unwrap();
    plant.reset(robot.home().unwrap(), None, None).unwrap();
    plant
}

/// Constant torques r·T of the reset's static tensions.
struct Hold(Vec<f64>);

impl Controller for Hold {
    fn n_cables(&self) -> usize {
        self.0.len()
    }
    fn dof(&self) -> usize {
        6
    }
    fn mode(&self) -> DriveMode {
        DriveMode::Torque
    }
    fn step(&mut self, _: &Measurement, _: &Reference, _: f64, command: &mut Command) -> Result<()> {
        command.values.copy_from_slice(&self.0);
        Ok(())
    }
    fn reset(&mut self, _: &[f64]) -> Result<()> {
        Ok(())
    }
}

fn bench(c: &mut Criterion) {
    let robot = robot();
    let mut plant = elastic(&robot);
    let mut command = Command::new(DriveMode::Torque, 8);
    for i in 0..8 {
        command.values[i] = 0.03 * plant.state().tensions[i];
    }
    let h = plant.plant_step();
    c.bench_function("plant_step/elastic_pulley_8_cables_6dof", |b| {
        b.iter(|| plant.step(black_box(&command), h).unwrap())
    });
    sub_steps(c, &robot, plant.state().pose.clone());

    let home = robot.home().unwrap().to_vec();
    let samples = 10_001;
    let time: Vec<f64> = (0..samples).map(|k| k as f64 * 1e-3).collect();
    let poses: Vec<f64> = (0..samples).flat_map(|_| home.clone()).collect();
    let zeros = vec![0.0; samples * 6];
    let reference = ReferenceSamples {
        time: &time,
        poses: &poses,
        velocities: &zeros,
        accelerations: &zeros,
    };
    let mut hold = Hold(command.values.clone());
    let mut group = c.benchmark_group("simulate_loop");
    group.sample_size(10);
    group.bench_function("10s_1kHz_10kHz_elastic_pulley_8_cables", |b| {
        b.iter(|| {
            simulate_loop(&mut plant, &mut hold, &reference, None, &LoopOptions::default())
                .unwrap()
                .position_error_max()
        })
    });
    group.finish();
}

/// The parts of one evaluation of the dynamics, at a pose the plant reached: the pulley
/// geometry (inverse kinematics, then the structure matrix) and the forward dynamics after it.
fn sub_steps(c: &mut Criterion, robot: &Robot, pose: Vec<f64>) {
    let mut data = robot.data();
    let mut group = c.benchmark_group("plant_evaluation");
    for model in [CableModel::Point, CableModel::Pulley] {
        group.bench_function(format!("inverse_kinematics_{}", model.name()), |b| {
            b.iter(|| {
                robot
                    .inverse_kinematics_mut(black_box(&pose), model, &mut data)
                    .unwrap()
            })
        });
        group.bench_function(format!("structure_matrix_{}", model.name()), |b| {
            b.iter(|| robot.structure_matrix_mut(black_box(&pose), model, &mut data).unwrap())
        });
    }
    let (velocity, tensions, mut out) = (vec![0.0; 6], vec![10.0; 8], vec![0.0; 6]);
    group.bench_function("forward_dynamics_pulley", |b| {
        b.iter(|| {
            robot
                .forward_dynamics_mut(
                    black_box(&pose),
                    &velocity,
                    &tensions,
                    CableModel::Pulley,
                    None,
                    &mut data,
                    &mut out,
                )
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
