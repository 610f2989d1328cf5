//! Random robots for the tests: the unit tests (`src/`) and the integration tests
//! (`tests/common`) include this file by path; the includer provides `Motion`, `Robot` and
//! `RobotSpec`.
#![allow(dead_code)]

use super::{Motion, Robot, RobotSpec};
use nalgebra::Vector3;

/// A robot of `motion` with `n` cables: frame anchors on a box/circle around the origin,
/// platform anchors on a small box, perturbed by draws `uniform(lo, hi)` in [lo, hi).
pub fn random_robot(motion: Motion, n: usize, uniform: &mut impl FnMut(f64, f64) -> f64) -> Robot {
    let mut frame = Vec::new();
    let mut platform = Vec::new();
    for i in 0..n {
        let angle = 2.0 * std::f64::consts::PI * (i as f64 + uniform(-0.2, 0.2)) / n as f64;
        // Platform angles differ from the frame's: similar polygons are an architecture singularity.
        let platform_angle = angle + uniform(0.3, 0.9);
        if motion.is_planar() {
            frame.push(Vector3::new(1.0 * angle.cos(), 1.0 * angle.sin(), 0.0));
            platform.push(Vector3::new(
                0.1 * platform_angle.cos(),
                0.1 * platform_angle.sin(),
                0.0,
            ));
        } else {
            let z = if i % 2 == 0 { 1.0 } else { -1.0 } * uniform(0.6, 1.0);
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
