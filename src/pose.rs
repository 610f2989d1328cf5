//! Pose vectors: (x, y, z, φx, φy, φz) with R = Rz(φz)·Ry(φy)·Rx(φx).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::error::{check_vector, Result};
use crate::model::Motion;

/// A pose expanded to full 6-D form, with its rotation matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub position: Vector3<f64>,
    /// (φx, φy, φz).
    pub angles: Vector3<f64>,
    pub rotation: Matrix3<f64>,
}

/// R = Rz(φz)·Ry(φy)·Rx(φx).
pub fn rotation_matrix(angles: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::from_euler_angles(angles.x, angles.y, angles.z).into_inner()
}

/// Maps Euler-angle rates (φ̇x, φ̇y, φ̇z) to the world angular velocity ω.
pub fn angular_velocity_map(angles: &Vector3<f64>) -> Matrix3<f64> {
    let (sy, cy) = angles.y.sin_cos();
    let (sz, cz) = angles.z.sin_cos();
    // Columns: Rz·Ry·x̂, Rz·ŷ, ẑ.
    Matrix3::new(cz * cy, -sz, 0.0, sz * cy, cz, 0.0, -sy, 0.0, 1.0)
}

/// Wraps an angle to (−π, π]. Angles already in that interval come back unchanged (bit for
/// bit); others up to 1e3 rad are reduced by a multiple of 2π; larger ones go to the angle of
/// the same (sin, cos) (reducing by the inexact floating-point 2π would change the rotation:
/// −1e300 rad would become another angle). Non-finite input gives NaN or itself.
pub fn wrap_angle(angle: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    if angle > -PI && angle <= PI {
        return angle;
    }
    if angle.abs() > 1e3 {
        // sin and cos reduce their argument exactly.
        let a = angle.sin().atan2(angle.cos());
        return if a == -PI { PI } else { a };
    }
    let reduced = angle.rem_euclid(TAU);
    if reduced > PI {
        reduced - TAU
    } else {
        reduced
    }
}

/// |cos φy| below which a 3R3T pose counts as near the Euler-angle singularity |φy| = π/2
/// (within about 1 mrad of it): there φx and φz turn about nearly the same axis, so FK can
/// trade one for the other and the angle rates are ill-conditioned (condition number > 10³).
pub const EULER_WARNING_COS: f64 = 1e-3;

/// Whether pose vector `q` of `motion` is near the 3R3T Euler singularity (see
/// [`EULER_WARNING_COS`]). Always false for the other motions, whose only angle is φz.
pub fn near_euler_singularity(motion: Motion, q: &[f64]) -> bool {
    motion == Motion::R3T3 && q.len() == 6 && q[4].cos().abs() < EULER_WARNING_COS
}

/// Wraps the angle coordinates (φ of 1R2T and 1R3T, φx φy φz of 3R3T) of a motion's pose
/// vector `q` to (−π, π], in place; positions are left alone.
pub fn wrap_pose_angles(motion: Motion, q: &mut [f64]) {
    for (value, &index) in q.iter_mut().zip(motion.coordinates()) {
        if index >= 3 {
            *value = wrap_angle(*value);
        }
    }
}

/// Spreads a motion's coordinates (or wrench rows) into the full (x, y, z, φx, φy, φz) order;
/// missing entries are zero, extra ones ignored.
pub fn expand_coordinates(motion: Motion, values: &[f64]) -> [f64; 6] {
    let mut full = [0.0; 6];
    for (&index, &value) in motion.coordinates().iter().zip(values) {
        full[index] = value;
    }
    full
}

impl Pose {
    /// Expands a motion's pose vector; checks its length and that it is finite.
    pub fn from_coordinates(motion: Motion, q: &[f64]) -> Result<Pose> {
        check_vector("pose", q, motion.dof())?;
        Ok(Pose::from_full(&expand_coordinates(motion, q)))
    }

    /// The pose of the six coordinates (x, y, z, φx, φy, φz).
    pub fn from_full(full: &[f64; 6]) -> Pose {
        let angles = Vector3::new(full[3], full[4], full[5]);
        Pose {
            position: Vector3::new(full[0], full[1], full[2]),
            angles,
            rotation: rotation_matrix(&angles),
        }
    }

    /// The six coordinates (x, y, z, φx, φy, φz).
    pub fn full(&self) -> [f64; 6] {
        [
            self.position.x,
            self.position.y,
            self.position.z,
            self.angles.x,
            self.angles.y,
            self.angles.z,
        ]
    }

    /// Writes the motion's coordinates of this pose into `q` (length dof).
    pub fn write_coordinates(&self, motion: Motion, q: &mut [f64]) {
        let full = self.full();
        for (slot, &index) in q.iter_mut().zip(motion.coordinates()) {
            *slot = full[index];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_angle_lands_in_the_half_open_interval() {
        use std::f64::consts::{PI, TAU};
        assert_eq!(wrap_angle(PI), PI);
        assert_eq!(wrap_angle(-PI), PI);
        assert_eq!(wrap_angle(-0.3), -0.3);
        assert_eq!(wrap_angle(0.0), 0.0);
        assert_eq!(wrap_angle(3.5), 3.5 - TAU);
        assert_eq!(wrap_angle(-3.5), TAU - 3.5);
        assert!((wrap_angle(3.0 * PI).abs() - PI).abs() < 1e-14);
        assert!((wrap_angle(7.0 + 4.0 * TAU) - (7.0 - TAU)).abs() < 1e-13);
        assert!((wrap_angle(-100.0) - (-100.0 + 16.0 * TAU)).abs() < 1e-12);
        for k in -50..50 {
            let a = 0.37 * k as f64;
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            let turns = (a - w) / TAU;
            assert!((turns - turns.round()).abs() < 1e-12, "{a} -> {w}");
            assert!((w.sin() - a.sin()).abs() < 1e-12 && (w.cos() - a.cos()).abs() < 1e-12);
        }
        // Huge angles keep their rotation (rem_euclid by TAU would not: k·(2π − TAU) rad off).
        for a in [1e4, -1e14, 1e150, -1e300, f64::MAX, -f64::MAX] {
            let w = wrap_angle(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(
                (w.sin() - a.sin()).abs() < 1e-15 && (w.cos() - a.cos()).abs() < 1e-15,
                "{a} -> {w}"
            );
        }
        assert!(wrap_angle(f64::NAN).is_nan());
        assert!(wrap_angle(f64::INFINITY).is_nan());
    }

    #[test]
    fn wrap_pose_angles_leaves_positions() {
        let mut q = [4.0, -4.0, 3.5, 3.5];
        wrap_pose_angles(Motion::R1T3, &mut q);
        assert_eq!(q, [4.0, -4.0, 3.5, 3.5 - std::f64::consts::TAU]);
        let mut q = [4.0, 5.0, 6.0, 4.0, -4.0, 0.5];
        wrap_pose_angles(Motion::R3T3, &mut q);
        let t = std::f64::consts::TAU;
        assert_eq!(q, [4.0, 5.0, 6.0, 4.0 - t, t - 4.0, 0.5]);
    }

    #[test]
    fn rotation_is_rz_ry_rx() {
        let a = Vector3::new(0.3, -0.7, 1.1);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), a.x);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), a.y);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), a.z);
        let expected = (rz * ry * rx).into_inner();
        assert!((rotation_matrix(&a) - expected).norm() < 1e-14);
    }

    #[test]
    fn angular_velocity_map_matches_finite_differences() {
        let a = Vector3::new(0.3, -0.7, 1.1);
        let rate = Vector3::new(0.2, -0.5, 0.9);
        let h = 1e-6;
        let r = rotation_matrix(&a);
        let dr = (rotation_matrix(&(a + rate * h)) - rotation_matrix(&(a - rate * h))) / (2.0 * h);
        let omega_hat = dr * r.transpose();
        let omega = Vector3::new(omega_hat[(2, 1)], omega_hat[(0, 2)], omega_hat[(1, 0)]);
        assert!((angular_velocity_map(&a) * rate - omega).norm() < 1e-9);
    }
}
