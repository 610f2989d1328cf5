//! Time-optimal planning: 1000 grid points on the 6-DoF, 8-cable example through its
//! bounds-active pose, exact tension projection and cable speed limits (the hard case), and the
//! verified sampling at 1 kHz. Run: `cargo bench --bench plan`.

use std::hint::black_box;

use cdpr::plan::{plan, PlanOptions, SplinePath};
use cdpr::presets;
use cdpr::tensions::Method;
use cdpr::Motion;
use criterion::{criterion_group, criterion_main, Criterion};

/// Home → the bounds-active pose → a third pose: the tension bounds bind along the path.
pub fn hard_path() -> SplinePath {
    let home = presets::EXAMPLE_6DOF_HOME;
    let active = presets::EXAMPLE_6DOF_BOUNDS_ACTIVE;
    let third = [0.2, -0.3, 1.6, -0.1, 0.1, 0.2];
    let waypoints: Vec<f64> = home.iter().chain(&active).chain(&third).copied().collect();
    SplinePath::new(Motion::R3T3, &waypoints).unwrap()
}

fn bench(c: &mut Criterion) {
    let robot = presets::example_6dof();
    let options = PlanOptions {
        grid: 1000,
        cable_speed_limits: Some(vec![0.8; 8]),
        ..PlanOptions::default()
    };
    let path = hard_path();
    let p = plan(&robot, path.clone(), &options).unwrap();
    let mut group = c.benchmark_group("plan");
    group.bench_function("6dof_8cables_grid1000_cable_speed", |b| {
        b.iter(|| plan(&robot, black_box(path.clone()), &options).unwrap())
    });
    group.bench_function("sample_1khz_verified", |b| {
        b.iter(|| p.sample(&robot, black_box(1000.0), Method::Exact).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
