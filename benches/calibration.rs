//! Self-calibration of the 8-cable 6-DoF example (frame anchors and offsets free, every pose
//! unknown), K = 40 and K = 1000 simulated samples with 0.2 mm noise: the whole call (set-up,
//! FK starts, observability check, Levenberg–Marquardt) and the solve alone. The comparison
//! with SciPy is tests/bench/test_bench_calibration.py. Run: `cargo bench --bench calibration`.

use std::hint::black_box;

use cdpr::calibration::{CalibrationOptions, Calibrator};
use cdpr::presets;
use cdpr::{CableModel, Robot};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

struct Lcg(u64);
impl Lcg {
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

const GAUGE: [(usize, usize); 6] = [(0, 0), (0, 1), (0, 2), (2, 1), (2, 2), (4, 2)];

fn problem(k: usize) -> (Robot, Vec<f64>, CalibrationOptions) {
    let nominal = presets::example_6dof();
    let mut rng = Lcg(k as u64);
    let mut spec = nominal.spec().clone();
    for (i, anchor) in spec.frame_anchors.iter_mut().enumerate() {
        for a in 0..3 {
            if !GAUGE.contains(&(i, a)) {
                anchor[a] += 0.02 * (rng.uniform() - 0.5);
            }
        }
    }
    let truth = Robot::new(spec).unwrap();
    let offsets: Vec<f64> = (0..8).map(|_| 0.01 * (rng.uniform() - 0.5)).collect();
    let mut data = truth.data();
    let mut readings = Vec::new();
    for _ in 0..k {
        let q = [
            6.0 * (rng.uniform() - 0.5),
            5.0 * (rng.uniform() - 0.5),
            0.8 + 1.7 * rng.uniform(),
            0.3 * (rng.uniform() - 0.5),
            0.3 * (rng.uniform() - 0.5),
            0.3 * (rng.uniform() - 0.5),
        ];
        truth.inverse_kinematics_mut(&q, CableModel::Point, &mut data).unwrap();
        for (length, offset) in data.lengths().iter().zip(&offsets) {
            readings.push(length + offset + 2e-4 * rng.normal());
        }
    }
    let options = CalibrationOptions {
        fixed: GAUGE
            .iter()
            .map(|&(i, a)| format!("frame_anchors[{i}].{}", ["x", "y", "z"][a]))
            .collect(),
        ..CalibrationOptions::default()
    };
    (nominal, readings, options)
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("calibration_example_6dof");
    group.sample_size(10);
    for k in [40, 1000] {
        let (robot, readings, options) = problem(k);
        group.bench_function(format!("calibrate/K={k}"), |b| {
            b.iter(|| {
                let mut calibrator =
                    Calibrator::new(&robot, black_box(&readings), None, None, options.clone()).unwrap();
                let report = calibrator.solve();
                assert!(report.converged);
                report
            })
        });
        let start = Calibrator::new(&robot, &readings, None, None, options.clone()).unwrap();
        group.bench_function(format!("solve/K={k}"), |b| {
            b.iter_batched(|| start.clone(), |mut c| c.solve(), BatchSize::LargeInput)
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
