//! Interference budgets: one pose of an 8-cable 6-DoF robot, cable–cable only (≤ 0.5 µs), and
//! with a 10⁴-triangle mesh obstacle (≤ 5 µs). Both time the full check (no early exit) with
//! the inverse kinematics included. Run: `cargo bench --bench interference`.

use std::hint::black_box;
use std::sync::Arc;

use cdpr::interference::{Detail, Interference, Mesh, Obstacle, ShapeKind};
use cdpr::{CableModel, Robot};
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

fn bench(c: &mut Criterion) {
    let robot = Robot::from_file(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/example_6dof.toml")).unwrap();
    assert_eq!(robot.n_cables(), 8);
    let q = robot.home().unwrap().to_vec();
    let mut data = robot.data();
    let mut group = c.benchmark_group("interference");
    let cables_only = Interference::new(&robot, vec![], 0.0).unwrap();
    let mut scratch = cables_only.data();
    group.bench_function("cable_cable_8", |b| {
        b.iter(|| {
            cables_only
                .check_mut(
                    &robot,
                    black_box(&q),
                    CableModel::Point,
                    Detail::Clearance,
                    &mut data,
                    &mut scratch,
                )
                .unwrap()
        })
    });
    robot.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
    group.bench_function("cable_cable_8_spans_only", |b| {
        b.iter(|| {
            cables_only
                .check_spans(black_box(&data), Detail::Clearance, &mut scratch)
                .unwrap()
        })
    });
    // The mesh just under the platform: close to the lower spans (the hard case).
    let z = q[2] - 0.2;
    let mesh = Arc::new(grid_mesh(71, z));
    assert!(mesh.triangles().len() >= 10_000);
    let with_mesh = Interference::new(&robot, vec![Obstacle::new(ShapeKind::Mesh(mesh)).unwrap()], 0.0).unwrap();
    let mut scratch = with_mesh.data();
    group.bench_function("cable_cable_8_mesh_10k", |b| {
        b.iter(|| {
            with_mesh
                .check_mut(
                    &robot,
                    black_box(&q),
                    CableModel::Point,
                    Detail::Clearance,
                    &mut data,
                    &mut scratch,
                )
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
