//! Interference budgets: one pose of an 8-cable 6-DoF robot, cable–cable only (≤ 0.5 µs), and
//! with a 10⁴-triangle mesh obstacle (≤ 5 µs). Every case times the full check (no early exit)
//! with the inverse kinematics included. Run: `cargo bench --bench interference`.
//!
//! The mesh cases: `cable_cable_8_mesh_10k` (two spans touch, the clearance 0 bounds every mesh
//! search), and, without the cable pairs (the first search starts unbounded),
//! `mesh_10k_only_8_spans` (the mesh 0.2 m under the platform, within 3 mm of the lower spans),
//! `mesh_10k_far_8_spans` (1.3 m under it, ~0.9 m from every span: the exact minimum still has
//! to be found) and `mesh_10k_crossing_8_spans` (0.25 m under it, the lower spans cross it).
//!
//! Criterion times wall clock. On a shared machine the thread is off the CPU part of the time,
//! so each case also prints its on-CPU time per call (Linux `/proc/thread-self/schedstat`).

use std::hint::black_box;
use std::sync::Arc;

use cdpr::interference::{Detail, Interference, InterferenceData, Mesh, Obstacle, ShapeKind};
use cdpr::{CableModel, Data, Robot};
use criterion::{criterion_group, criterion_main, Criterion};

/// A bumpy grid of 2·k² triangles over [-0.6, 0.6]² about height z.
fn grid_mesh(k: usize, z: f64) -> Mesh {
    let (vertices, triangles) = cdpr::shapes::bumpy_grid(k, 1.2, z, 0.01);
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
    let mesh_at = |drop: f64| vec![Obstacle::new(ShapeKind::Mesh(Arc::new(grid_mesh(71, q[2] - drop)))).unwrap()];
    let room = mesh_at(0.2);
    let ShapeKind::Mesh(mesh) = room[0].kind() else {
        unreachable!()
    };
    assert!(mesh.triangles().len() >= 10_000);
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
        (
            "mesh_10k_far_8_spans",
            Interference::new(&robot, mesh_at(1.3), 0.0)
                .unwrap()
                .with_cable_pairs(false),
        ),
        (
            "mesh_10k_crossing_8_spans",
            Interference::new(&robot, mesh_at(0.25), 0.001)
                .unwrap()
                .with_cable_pairs(false),
        ),
    ];
    // What each mesh case measures: the clearance at home.
    let mut data = robot.data();
    for (name, checker) in &cases[2..] {
        let mut scratch = checker.data();
        let s = checker
            .check_mut(&robot, &q, CableModel::Point, Detail::Full, &mut data, &mut scratch)
            .unwrap();
        let (low, high) = match *name {
            "mesh_10k_only_8_spans" => (0.0, 0.005),
            "mesh_10k_far_8_spans" => (0.8, 1.0),
            _ => (-0.0011, -0.0009),
        };
        assert!(
            s.clearance >= low && s.clearance <= high,
            "{name}: clearance {}",
            s.clearance
        );
        println!(
            "{name}: clearance {:.6} m, contacts {:?}",
            s.clearance, scratch.obstacles
        );
    }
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
