//! Per-pose budgets of tensions and dynamics on the presets, the exact tension method on its
//! own and with the structure matrix, random problems of several sizes, and one batch of the
//! wrench-feasible workspace. Run: `cargo bench --bench statics`.

use std::hint::black_box;

use cdpr::presets::{self, Design};
use cdpr::tensions::{distribute, Method, TensionWorkspace};
use cdpr::{CableModel, Robot};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::DMatrix;

fn bench_robot(c: &mut Criterion, name: &str, robot: &Robot, q: &[f64]) {
    let mut data = robot.data();
    let mut group = c.benchmark_group(name);
    let mut wrench = vec![0.0; robot.dof()];
    robot.static_wrench(q, None, &mut wrench).unwrap();
    let mut tensions = vec![0.0; robot.n_cables()];
    let methods: &[Method] = if robot.n_cables() == robot.dof() + 2 {
        &Method::ALL
    } else {
        &[Method::Exact, Method::ClosedForm, Method::ImprovedClosedForm]
    };
    for &method in methods {
        group.bench_function(format!("tensions/{}/pulley", method.name()), |b| {
            b.iter(|| {
                robot
                    .tensions_for_wrench_mut(
                        black_box(q),
                        CableModel::Pulley,
                        &wrench,
                        method,
                        &mut data,
                        &mut tensions,
                    )
                    .unwrap()
            })
        });
    }
    let (velocity, acceleration) = (vec![0.01; robot.dof()], vec![0.1; robot.dof()]);
    let mut required = vec![0.0; robot.dof()];
    group.bench_function("required_wrench", |b| {
        b.iter(|| {
            robot
                .required_wrench_mut(black_box(q), &velocity, &acceleration, None, &mut required)
                .unwrap()
        })
    });
    group.finish();
}

/// The exact method in a control loop: `distribute` alone on the structure matrix at `q`, and
/// `tensions_for_wrench_mut` (structure matrix included), static gravity wrench.
fn bench_exact(c: &mut Criterion, name: &str, robot: &Robot, q: &[f64], models: &[CableModel]) {
    let mut data = robot.data();
    let mut group = c.benchmark_group(name);
    let mut wrench = vec![0.0; robot.dof()];
    robot.static_wrench(q, None, &mut wrench).unwrap();
    let mut tensions = vec![0.0; robot.n_cables()];
    let mut ws = TensionWorkspace::new(robot.dof(), robot.n_cables());
    for &model in models {
        robot.structure_matrix_mut(q, model, &mut data).unwrap();
        let a = data.structure().clone();
        group.bench_function(format!("exact/distribute/{}", model.name()), |b| {
            b.iter(|| {
                distribute(
                    black_box(&a),
                    black_box(&wrench),
                    robot.tension_min(),
                    robot.tension_max(),
                    Method::Exact,
                    None,
                    &mut ws,
                    &mut tensions,
                )
                .unwrap()
            })
        });
        group.bench_function(format!("exact/tensions_for_wrench/{}", model.name()), |b| {
            b.iter(|| {
                robot
                    .tensions_for_wrench_mut(black_box(q), model, &wrench, Method::Exact, &mut data, &mut tensions)
                    .unwrap()
            })
        });
    }
    group.finish();
}

#[path = "../src/splitmix.rs"]
mod splitmix;

use splitmix::SplitMix64 as Rng;

struct Case {
    a: DMatrix<f64>,
    w: Vec<f64>,
    t_min: Vec<f64>,
    t_max: Vec<f64>,
}

/// Random A in [−1, 1], bounds with widths in [0.5, 5] (5 % fixed cables), and a wrench made
/// by tensions inside the bounds: every problem is feasible.
fn random_feasible_case(rng: &mut Rng, m: usize, n: usize) -> Case {
    let a = DMatrix::from_fn(m, n, |_, _| rng.uniform(-1.0, 1.0));
    let t_min: Vec<f64> = (0..n).map(|_| rng.uniform(0.0, 1.0)).collect();
    let t_max: Vec<f64> = t_min
        .iter()
        .map(|&lo| {
            if rng.uniform(0.0, 1.0) < 0.05 {
                lo
            } else {
                lo + rng.uniform(0.5, 5.0)
            }
        })
        .collect();
    let t0: Vec<f64> = (0..n)
        .map(|i| t_min[i] + rng.uniform(0.0, 1.0) * (t_max[i] - t_min[i]))
        .collect();
    let w = (&a * nalgebra::DVector::from_vec(t0)).as_slice().to_vec();
    Case { a, w, t_min, t_max }
}

/// Every method on 100 random feasible problems per size, one problem per iteration in turn.
fn random_problems(c: &mut Criterion) {
    let mut rng = Rng(20);
    let mut group = c.benchmark_group("random");
    for &(m, n) in &[(2, 4), (4, 8), (6, 8), (6, 12)] {
        let cases: Vec<Case> = (0..100).map(|_| random_feasible_case(&mut rng, m, n)).collect();
        let mut ws = TensionWorkspace::new(m, n);
        let mut t = vec![0.0; n];
        for method in Method::ALL {
            if method == Method::Centroid && n - m != 2 {
                continue;
            }
            let mut k = 0;
            group.bench_function(format!("{m}x{n}/{}", method.name()), |b| {
                b.iter(|| {
                    k = (k + 1) % cases.len();
                    let case = &cases[k];
                    let _ = distribute(
                        black_box(&case.a),
                        &case.w,
                        &case.t_min,
                        &case.t_max,
                        method,
                        None,
                        &mut ws,
                        &mut t,
                    );
                })
            });
        }
    }
    group.finish();
}

fn workspace_batch(c: &mut Criterion) {
    let robot = presets::seed_spatial(Design::Reflective);
    let poses: Vec<f64> = (0..10_000)
        .flat_map(|k| {
            let (i, j) = ((k % 100) as f64, (k / 100) as f64);
            [-0.25 + 0.005 * i, -0.25 + 0.005 * j, 0.3, 0.0]
        })
        .collect();
    c.bench_function("spatial_reflective/wrench_feasible_batch_10k/point", |b| {
        b.iter(|| {
            robot
                .wrench_feasible_batch(black_box(&poses), CableModel::Point, None)
                .unwrap()
        })
    });
}

fn statics(c: &mut Criterion) {
    bench_exact(
        c,
        "example_6dof",
        &presets::example_6dof(),
        &[0.0, 0.0, 1.5, 0.0, 0.0, 0.0],
        &[CableModel::Point],
    );
    // The hard case: a tilted pose where the least-norm tensions break t_min (two cables end there).
    bench_exact(
        c,
        "example_6dof_bounds_active",
        &presets::example_6dof(),
        &presets::EXAMPLE_6DOF_BOUNDS_ACTIVE,
        &[CableModel::Point],
    );
    bench_exact(
        c,
        "spatial_conventional",
        &presets::seed_spatial(Design::Conventional),
        &[0.03, -0.02, 0.31, 0.1],
        &[CableModel::Point, CableModel::Pulley],
    );
    bench_robot(
        c,
        "planar_reflective",
        &presets::seed_planar(Design::Reflective),
        &[0.03, 0.28],
    );
    bench_robot(
        c,
        "spatial_reflective",
        &presets::seed_spatial(Design::Reflective),
        &[0.03, -0.02, 0.31, 0.1],
    );
    random_problems(c);
    workspace_batch(c);
}

criterion_group!(benches, statics);
criterion_main!(benches);
