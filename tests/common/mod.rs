//! Shared test fixtures: simple random robots of every motion pattern.
#![allow(dead_code)]

use cdpr::{CableModel, FkOptions, FkReport, Motion, Robot, RobotSpec};

/// Small deterministic generator (tests only).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next_f64(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64) / ((1u64 << 53) as f64)
    }
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
}

/// FK of `target` lengths with a fresh `Data`: the pose and the report (panics on an error).
pub fn fk(
    robot: &Robot,
    target: &[f64],
    model: CableModel,
    guess: Option<&[f64]>,
    options: &FkOptions,
) -> (Vec<f64>, FkReport) {
    let mut data = robot.data();
    let mut out = vec![0.0; robot.dof()];
    let report = robot
        .forward_kinematics_mut(target, model, guess, options, &mut data, &mut out)
        .unwrap();
    (out, report)
}

/// The random robots of the unit and the integration tests (one file, included by path).
mod robots;

/// [`robots::random_robot`] drawing from the generator.
pub fn random_robot(motion: Motion, n: usize, rng: &mut Lcg) -> Robot {
    robots::random_robot(motion, n, &mut |lo, hi| rng.uniform(lo, hi))
}

/// A random pose near the origin (positions within ±0.2, angles within ±0.3 rad).
pub fn random_pose(motion: Motion, rng: &mut Lcg) -> Vec<f64> {
    motion
        .coordinates()
        .iter()
        .map(|&index| {
            if index < 3 {
                rng.uniform(-0.2, 0.2)
            } else {
                rng.uniform(-0.3, 0.3)
            }
        })
        .collect()
}
