//! The fused control-loop step on three robots: the seed's planar and spatial presets and a
//! hall-sized 6-DoF 8-cable robot. FK starts 1 mm away from the measured pose each step.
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

fn control(c: &mut Criterion) {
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
