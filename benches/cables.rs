//! Cable mechanics budgets: elastic and sagging unstrained lengths against the rigid tension
//! call, and the warm elastic equilibrium. Run: `cargo bench --bench cables`.

use std::hint::black_box;

use cdpr::presets::{self, Design};
use cdpr::tensions::Method;
use cdpr::{CableKind, CableModel, CableWorkspace, Cables, EquilibriumOptions, Robot};
use criterion::{criterion_group, criterion_main, Criterion};

fn with_cables(robot: &Robot, ea: f64, rho: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), ea, rho));
    Robot::new(spec).unwrap()
}

fn bench(c: &mut Criterion, name: &str, robot: &Robot, q: &[f64]) {
    let mut group = c.benchmark_group(name);
    let mut data = robot.data();
    let mut wrench = vec![0.0; robot.dof()];
    let mut t = vec![0.0; robot.n_cables()];
    group.bench_function("rigid_tensions", |b| {
        b.iter(|| {
            robot.static_wrench(black_box(q), None, &mut wrench).unwrap();
            robot
                .tensions_for_wrench_mut(q, CableModel::Point, &wrench, Method::Exact, &mut data, &mut t)
                .unwrap()
        })
    });
    let mut ws = CableWorkspace::new(robot);
    for kind in [CableKind::Elastic, CableKind::Sagging] {
        group.bench_function(format!("unstrained_lengths/{}", kind.name()), |b| {
            b.iter(|| {
                robot
                    .unstrained_lengths_mut(black_box(q), kind, CableModel::Point, Method::Exact, None, &mut ws)
                    .unwrap()
            })
        });
    }
    let mut out = vec![0.0; robot.dof()];
    // Warm: the guess is the previous control period's pose, 1 mm away.
    let mut guess = q.to_vec();
    guess[0] += 1e-3;
    let options = EquilibriumOptions::default();
    // Sagging: the joint Newton on the pose and the catenaries (warm).
    for kind in [CableKind::Elastic, CableKind::Sagging] {
        robot
            .unstrained_lengths_mut(q, kind, CableModel::Point, Method::Exact, None, &mut ws)
            .unwrap();
        let l0 = ws.unstrained.clone();
        group.bench_function(format!("equilibrium/{}/warm", kind.name()), |b| {
            b.iter(|| {
                let r = robot
                    .equilibrium_mut(
                        black_box(&l0),
                        kind,
                        CableModel::Point,
                        Some(&guess),
                        None,
                        &options,
                        &mut ws,
                        &mut out,
                    )
                    .unwrap();
                assert!(r.converged);
                r.iterations
            })
        });
    }
    group.finish();
}

/// Sagging equilibrium along a circle of 1001 samples (radius 75 mm) on the seed's spatial
/// robot (EA = 1 kN, 0.01 kg/m), each sample from the previous poses extrapolated, with the
/// unstrained lengths that hold it: the joint Newton against the nested form, per trajectory.
fn bench_sagging_track(c: &mut Criterion) {
    let base = presets::seed_spatial(Design::Reflective);
    let robot = with_cables(&base, 1e3, 0.01);
    let home = robot.home().unwrap().to_vec();
    let dof = robot.dof();
    let samples = 1001;
    let poses: Vec<Vec<f64>> = (0..samples)
        .map(|k| {
            let phase = 2.0 * std::f64::consts::PI * k as f64 / (samples - 1) as f64;
            let mut q = home.clone();
            q[0] += 0.075 * phase.cos();
            q[1] += 0.075 * phase.sin();
            q
        })
        .collect();
    let mut ws = CableWorkspace::new(&robot);
    let l0: Vec<Vec<f64>> = poses
        .iter()
        .map(|q| {
            robot
                .unstrained_lengths_mut(q, CableKind::Sagging, CableModel::Point, Method::Exact, None, &mut ws)
                .unwrap();
            ws.unstrained.clone()
        })
        .collect();
    let options = EquilibriumOptions::default();
    let mut group = c.benchmark_group("seed_spatial/sagging_track");
    for joint in [false, true] {
        let mut actual = vec![vec![0.0; dof]; samples];
        group.bench_function(if joint { "joint" } else { "nested" }, |b| {
            b.iter(|| {
                ws.reset_warm_start();
                let mut iterations = 0;
                for k in 0..samples {
                    let mut guess = [0.0; 6];
                    for j in 0..dof {
                        guess[j] = match k {
                            0 => poses[0][j],
                            1 => actual[0][j],
                            _ => 2.0 * actual[k - 1][j] - actual[k - 2][j],
                        };
                    }
                    let out = &mut actual[k];
                    let report = if joint {
                        robot.equilibrium_joint_mut(&l0[k], Some(&guess[..dof]), None, &options, &mut ws, out)
                    } else {
                        let (kind, model, guess) = (CableKind::Sagging, CableModel::Point, Some(&guess[..dof]));
                        robot.equilibrium_nested_mut(&l0[k], kind, model, guess, None, &options, &mut ws, out)
                    }
                    .unwrap();
                    assert!(report.converged);
                    iterations += report.iterations;
                }
                iterations
            })
        });
    }
    group.finish();
}

fn cables(c: &mut Criterion) {
    bench_sagging_track(c);
    let hall = with_cables(&presets::example_6dof(), 1e5, 0.0025);
    bench(c, "example_6dof", &hall, &[0.5, -0.3, 1.8, 0.02, -0.01, 0.05]);
    let seed = with_cables(&presets::seed_spatial(Design::Reflective), 300.0, 1e-4);
    bench(c, "seed_spatial", &seed, &[0.02, -0.01, 0.31, 0.05]);
}

criterion_group!(benches, cables);
criterion_main!(benches);
