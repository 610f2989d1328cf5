//! The fused control-loop step on three robots: the seed's planar and spatial presets and a
//! hall-sized 6-DoF 8-cable robot. FK starts 1 mm away from the measured pose each step (the
//! hard case); `loop_step_tracking` runs the loop continuously along a circle at 1 kHz.
//! Run: `cargo bench --bench control`.

use std::hint::black_box;
use std::sync::Arc;

use cdpr::control::{ControlLoop, LoopSettings};
use cdpr::presets::{self, Design, EXAMPLE_6DOF_BOUNDS_ACTIVE};
use cdpr::tensions::Method;
use cdpr::{CableKind, CableModel, CableWorkspace, Cables, EquilibriumOptions, Robot};
use criterion::{criterion_group, criterion_main, Criterion};

fn bench_robot(c: &mut Criterion, name: &str, robot: Robot, target: &[f64]) {
    let robot = Arc::new(robot);
    let mut group = c.benchmark_group(format!("loop_step/{name}"));
    let models: &[CableModel] = if robot.has_pulleys() {
        &[CableModel::Point, CableModel::Pulley]
    } else {
        &[CableModel::Point]
    };
    for &model in models {
        let settings = LoopSettings {
            model,
            ..LoopSettings::default()
        };
        let start: Vec<f64> = target.iter().map(|v| v + 1e-3).collect();
        let mut lp = ControlLoop::new(Arc::clone(&robot), settings, &start, &start).unwrap();
        let mut data = robot.data();
        robot.inverse_kinematics_mut(target, model, &mut data).unwrap();
        let measured = data.lengths().to_vec();
        group.bench_function(model.name(), |b| {
            b.iter(|| {
                lp.reset(&start).unwrap();
                lp.step(black_box(&measured), black_box(target), None, None, None)
                    .unwrap()
                    .fk
                    .converged
            })
        });
    }
    group.finish();
}

/// The step with elastic (and sagging) cables: FK is the equilibrium of the measured unstrained
/// lengths, the commands are the unstrained lengths of the target. FK starts 1 mm away.
fn bench_cables(c: &mut Criterion, name: &str, robot: Robot, target: &[f64], kinds: &[CableKind]) {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), 1e5, 0.0025));
    let robot = Arc::new(Robot::new(spec).unwrap());
    let mut group = c.benchmark_group(format!("loop_step_cables/{name}"));
    let home = robot.home().unwrap().to_vec();
    for &kind in kinds {
        let start: Vec<f64> = target.iter().map(|v| v + 1e-3).collect();
        let mut lp = ControlLoop::new(Arc::clone(&robot), LoopSettings::default(), &start, &home)
            .unwrap()
            .with_cables(kind, &home, EquilibriumOptions::default())
            .unwrap();
        let mut ws = CableWorkspace::new(&robot);
        robot
            .unstrained_lengths_mut(target, kind, CableModel::Point, Method::Exact, None, &mut ws)
            .unwrap();
        let measured = ws.unstrained.clone();
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                lp.reset(&start).unwrap();
                let out = lp
                    .step(black_box(&measured), black_box(target), None, None, None)
                    .unwrap();
                assert!(out.fk.converged);
                out.fk.iterations
            })
        });
    }
    group.finish();
}

/// A closed circle of radius 0.2 m about `centre` in N = 2000 samples (at 1 kHz, 0.63 m/s).
fn circle(centre: &[f64]) -> Vec<Vec<f64>> {
    const SAMPLES: usize = 2000;
    (0..SAMPLES)
        .map(|k| {
            let phase = 2.0 * std::f64::consts::PI * k as f64 / SAMPLES as f64;
            let mut q = centre.to_vec();
            q[0] += 0.2 * phase.cos();
            q[1] += 0.2 * phase.sin();
            q
        })
        .collect()
}

/// The loop running continuously along [`circle`]: each step measures the lengths that hold the
/// platform at the sample's pose (rigid: its IK; elastic, sagging: its unstrained lengths) and
/// starts FK from the extrapolated last two estimates. Prints the mean FK iterations per step.
fn bench_tracking(c: &mut Criterion, name: &str, robot: Robot, centre: &[f64], kinds: &[CableKind]) {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), 1e5, 0.0025));
    let robot = Arc::new(Robot::new(spec).unwrap());
    let poses = circle(centre);
    let mut group = c.benchmark_group(format!("loop_step_tracking/{name}"));
    let home = robot.home().unwrap().to_vec();
    for &kind in kinds {
        let mut ws = CableWorkspace::new(&robot);
        let mut data = robot.data();
        let measured: Vec<Vec<f64>> = poses
            .iter()
            .map(|q| {
                if kind == CableKind::Rigid {
                    robot.inverse_kinematics_mut(q, CableModel::Point, &mut data).unwrap();
                    data.lengths().to_vec()
                } else {
                    robot
                        .unstrained_lengths_mut(q, kind, CableModel::Point, Method::Exact, None, &mut ws)
                        .unwrap();
                    ws.unstrained.clone()
                }
            })
            .collect();
        let mut lp = ControlLoop::new(Arc::clone(&robot), LoopSettings::default(), &poses[0], &home)
            .unwrap()
            .with_cables(kind, &home, EquilibriumOptions::default())
            .unwrap();
        // Two laps: the first settles the warm start, the second counts.
        let mut iterations = 0;
        for lap in 0..2 {
            for (m, q) in measured.iter().zip(&poses) {
                let out = lp.step(m, q, None, None, None).unwrap();
                assert!(out.fk.converged);
                if lap == 1 {
                    iterations += out.fk.iterations;
                }
            }
        }
        eprintln!(
            "loop_step_tracking/{name}/{}: {:.3} FK iterations per step",
            kind.name(),
            iterations as f64 / poses.len() as f64
        );
        let mut k = 0;
        group.bench_function(kind.name(), |b| {
            b.iter(|| {
                let out = lp
                    .step(black_box(&measured[k]), black_box(&poses[k]), None, None, None)
                    .unwrap();
                k = (k + 1) % poses.len();
                out.fk.iterations
            })
        });
    }
    group.finish();
}

fn control(c: &mut Criterion) {
    bench_tracking(
        c,
        "example_6dof",
        presets::example_6dof(),
        &[0.3, -0.2, 1.6, 0.02, -0.03, 0.05],
        &[CableKind::Rigid, CableKind::Elastic, CableKind::Sagging],
    );
    bench_cables(
        c,
        "example_6dof",
        presets::example_6dof(),
        &[0.3, -0.2, 1.6, 0.02, -0.03, 0.05],
        &[CableKind::Elastic, CableKind::Sagging],
    );
    bench_robot(
        c,
        "seed_planar",
        presets::seed_planar(Design::Reflective),
        &[0.03, 0.28],
    );
    bench_robot(
        c,
        "seed_spatial",
        presets::seed_spatial(Design::Conventional),
        &[0.03, -0.02, 0.31, 0.1],
    );
    bench_robot(
        c,
        "example_6dof",
        presets::example_6dof(),
        &[0.3, -0.2, 1.6, 0.02, -0.03, 0.05],
    );
    // The hard case: a tilted pose where cables 0 and 5 sit at t_min (the bounds are active).
    bench_robot(
        c,
        "example_6dof_bounds_active",
        presets::example_6dof(),
        &EXAMPLE_6DOF_BOUNDS_ACTIVE,
    );
}

criterion_group!(benches, control);
criterion_main!(benches);
