//! Shared test fixtures: simple random robots of every motion pattern.
#![allow(dead_code)]

use cdpr::{CableModel, FkOptions, FkReport, Motion, Robot, RobotSpec};
use nalgebra::Vector3;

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

/// A robot of `motion` with `n` cables: frame anchors on a box/circle around the origin,
/// platform anchors on a small box, perturbed by the generator.
pub fn random_robot(motion: Motion, n: usize, rng: &mut Lcg) -> Robot {
    let mut frame = Vec::new();
    let mut platform = Vec::new();
    for i in 0..n {
        let angle = 2.0 * std::f64::consts::PI * (i as f64 + rng.uniform(-0.2, 0.2)) / n as f64;
        // Platform angles differ from the frame's: similar polygons are an architecture singularity.
        let platform_angle = angle + rng.uniform(0.3, 0.9);
        if motion.is_planar() {
            frame.push(Vector3::new(1.0 * angle.cos(), 1.0 * angle.sin(), 0.0));
            platform.push(Vector3::new(
                0.1 * platform_angle.cos(),
                0.1 * platform_angle.sin(),
                0.0,
            ));
        } else {
            let z = if i % 2 == 0 { 1.0 } else { -1.0 } * rng.uniform(0.6, 1.0);
            frame.push(Vector3::new(1.0 * angle.cos(), 1.0 * angle.sin(), z));
            platform.push(Vector3::new(
                0.1 * platform_angle.cos(),
                0.1 * platform_angle.sin(),
                0.05 * z.signum(),
            ));
        }
    }
    let mut spec = RobotSpec::point(motion, frame, platform);
    // A small inertia, so that forward dynamics is defined for the rotational motions.
    spec.inertia = nalgebra::Matrix3::identity() * 1e-3;
    Robot::new(spec).expect("valid robot")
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
