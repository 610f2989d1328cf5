//! Interference budgets: one pose of an 8-cable 6-DoF robot, cable–cable only (≤ 0.5 µs), and
//! with a 10⁴-triangle mesh obstacle (≤ 5 µs). Both time the full check (no early exit) with
//! the inverse kinematics included. Run: `cargo bench --bench interference`.
//!
//! Criterion times wall clock. On a shared machine the thread is off the CPU part of the time,
//! so each case also prints its on-CPU time per call (Linux `/proc/thread-self/schedstat`).

use std::hint::black_box;
use std::sync::Arc;

use cdpr::interference::{Detail, Interference, InterferenceData, Mesh, Obstacle, ShapeKind};
use cdpr::{CableModel, Data, Robot};
use criterion::{criterion_group, criterion_main, Criterion};
use nalgebra::Vector3;

/// A bumpy grid of 2·k² triangles over [-0.6, 0.6]² about height z.
fn grid_mesh(k: usize, z: f64) -> Mesh {
    let mut vertices = Vec::new();
    for i in 0..=k {
        for j in 0..=k {
            let (x, y) = (1.2 * (i as f64 / k as f64 - 0.5), 1.2 * (j as f64 / k as f64 - 0.5));
            vertices.push(Vector3::new(x, y, z + 0.01 * (7.0 * x).sin() * (5.0 * y).cos()));
        }
    }
    let at = |i: usize, j: usize| (i * (k + 1) + j) as u32;
    let mut triangles = Vec::new();
    for i in 0..k {
        for j in 0..k {
            triangles.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            triangles.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    Mesh::new(vertices, triangles).unwrap()
}

/// Nanoseconds this thread has spent on a CPU, if the kernel tells.
fn cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Wall and on-CPU time per call of `f` over `calls` calls, printed.
fn report(name: &str, calls: u32, mut f: impl FnMut()) {
    let (wall, cpu) = (std::time::Instant::now(), cpu_ns());
    for _ in 0..calls {
        f();
    }
    let wall = wall.elapsed().as_nanos() as f64 / calls as f64;
    match cpu.zip(cpu_ns()) {
        Some((a, b)) => println!(
            "{name}: {wall:.0} ns wall, {:.0} ns on CPU per call",
            (b - a) as f64 / calls as f64
        ),
        None => println!("{name}: {wall:.0} ns wall per call"),
    }
}

struct Case<'a> {
    robot: &'a Robot,
    q: Vec<f64>,
    checker: Interference,
}

impl Case<'_> {
    fn run(&self, data: &mut Data, scratch: &mut InterferenceData) {
        black_box(
            self.checker
                .check_mut(
                    self.robot,
                    black_box(&self.q),
                    CableModel::Point,
                    Detail::Clearance,
                    data,
                    scratch,
                )
                .unwrap(),
        );
    }
}

fn bench(c: &mut Criterion) {
    let robot = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/example_6dof.toml")).unwrap();
    assert_eq!(robot.n_cables(), 8);
    let q = robot.home().unwrap().to_vec();
    // The mesh just under the platform: close to the lower spans (the hard case).
    let mesh = Arc::new(grid_mesh(71, q[2] - 0.2));
    assert!(mesh.triangles().len() >= 10_000);
    let room = vec![Obstacle::new(ShapeKind::Mesh(mesh)).unwrap()];
    // Cable–cable first leaves a clearance of 0 at home (two spans touch), which bounds the
    // mesh searches; without the cable pairs the first search starts unbounded (the worst case).
    let cases = [
        ("cable_cable_8", Interference::new(&robot, vec![], 0.0).unwrap()),
        (
            "cable_cable_8_mesh_10k",
            Interference::new(&robot, room.clone(), 0.0).unwrap(),
        ),
        (
            "mesh_10k_only_8_spans",
            Interference::new(&robot, room, 0.0).unwrap().with_cable_pairs(false),
        ),
    ];
    let mut data = robot.data();
    let mut group = c.benchmark_group("interference");
    for (name, checker) in cases {
        let case = Case {
            robot: &robot,
            q: q.clone(),
            checker,
        };
        let mut scratch = case.checker.data();
        report(name, 200_000, || case.run(&mut data, &mut scratch));
        group.bench_function(name, |b| b.iter(|| case.run(&mut data, &mut scratch)));
        if name == "cable_cable_8" {
            // check_mut computes the point model's spans without the IK: put the IK in data.
            robot
                .inverse_kinematics_mut(&case.q, CableModel::Point, &mut data)
                .unwrap();
            let mut spans = || {
                black_box(
                    case.checker
                        .check_spans(black_box(&data), Detail::Clearance, &mut scratch)
                        .unwrap(),
                );
            };
            report("cable_cable_8_spans_only", 200_000, &mut spans);
            group.bench_function("cable_cable_8_spans_only", |b| b.iter(&mut spans));
        }
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
