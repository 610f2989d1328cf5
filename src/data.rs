//! Preallocated per-pose scratch (Pinocchio's `Data`): one per thread, reused across poses.

use std::sync::{Mutex, TryLockError};

use nalgebra::{DMatrix, Vector3};

use crate::error::{CdprError, Result};
use crate::model::Robot;
use crate::pose::Pose;
use crate::tensions::TensionWorkspace;

/// Results of the last inverse-kinematics call plus solver scratch. Built once per robot by
/// [`Robot::data`]; no per-pose function allocates.
///
/// The fields are read through getters. A `Data` is sized for one robot (its number of cables
/// n and its dof); every per-pose function checks the sizes and returns
/// [`CdprError::WrongLength`] (argument `"data"`) for a `Data` made for another robot.
#[derive(Clone, Debug)]
pub struct Data {
    pub(crate) n: usize,
    pub(crate) dof: usize,
    pub(crate) pose: Pose,
    pub(crate) lengths: Vec<f64>,
    pub(crate) free_lengths: Vec<f64>,
    pub(crate) frame_wrap: Vec<f64>,
    pub(crate) frame_swivel: Vec<f64>,
    pub(crate) platform_wrap: Vec<f64>,
    pub(crate) platform_swivel: Vec<f64>,
    pub(crate) directions: Vec<Vector3<f64>>,
    pub(crate) frame_exits: Vec<Vector3<f64>>,
    pub(crate) platform_exits: Vec<Vector3<f64>>,
    pub(crate) structure: DMatrix<f64>,
    pub(crate) tensions: Vec<f64>,
    pub(crate) tension_workspace: TensionWorkspace,
    pub(crate) fk_residual: Vec<f64>,
}

impl Robot {
    /// Per-pose scratch sized for this robot.
    pub fn data(&self) -> Data {
        Data::new(self)
    }
}

impl Data {
    /// Scratch sized for `robot` (what `robot.data()` returns).
    pub fn new(robot: &Robot) -> Data {
        let n = robot.n_cables();
        let dof = robot.dof();
        let zeros = vec![0.0; n];
        let points = vec![Vector3::zeros(); n];
        Data {
            n,
            dof,
            pose: Pose::from_full(&[0.0; 6]),
            lengths: zeros.clone(),
            free_lengths: zeros.clone(),
            frame_wrap: zeros.clone(),
            frame_swivel: zeros.clone(),
            platform_wrap: zeros.clone(),
            platform_swivel: zeros.clone(),
            directions: points.clone(),
            frame_exits: points.clone(),
            platform_exits: points,
            structure: DMatrix::zeros(dof, n),
            tensions: zeros.clone(),
            tension_workspace: TensionWorkspace::new(dof, n),
            fk_residual: zeros,
        }
    }

    /// Checks that this `Data` was made for a robot of `robot`'s size (n cables, dof).
    #[inline]
    pub(crate) fn check(&self, robot: &Robot) -> Result<()> {
        if self.n != robot.n_cables() {
            return Err(CdprError::WrongLength {
                argument: "data",
                expected: robot.n_cables(),
                got: self.n,
            });
        }
        if self.dof != robot.dof() {
            return Err(CdprError::WrongLength {
                argument: "data",
                expected: robot.dof(),
                got: self.dof,
            });
        }
        Ok(())
    }

    /// Number of cables this `Data` was made for.
    pub fn n_cables(&self) -> usize {
        self.n
    }
    /// Degrees of freedom this `Data` was made for.
    pub fn dof(&self) -> usize {
        self.dof
    }
    /// Pose of the last inverse-kinematics call.
    pub fn pose(&self) -> &Pose {
        &self.pose
    }
    /// Total cable lengths (point model: |a_i − e_i|).
    pub fn lengths(&self) -> &[f64] {
        &self.lengths
    }
    /// Straight segment lengths (equal to `lengths` in the point model).
    pub fn free_lengths(&self) -> &[f64] {
        &self.free_lengths
    }
    /// Wrap angles on the frame pulleys (0 in the point model).
    pub fn frame_wrap(&self) -> &[f64] {
        &self.frame_wrap
    }
    /// Swivel angles of the frame pulleys (0 in the point model).
    pub fn frame_swivel(&self) -> &[f64] {
        &self.frame_swivel
    }
    /// Wrap angles on the platform pulleys (0 without them).
    pub fn platform_wrap(&self) -> &[f64] {
        &self.platform_wrap
    }
    /// Swivel angles of the platform pulleys (0 without them).
    pub fn platform_swivel(&self) -> &[f64] {
        &self.platform_swivel
    }
    /// Unit vectors from the platform towards the frame, along the straight segment.
    pub fn directions(&self) -> &[Vector3<f64>] {
        &self.directions
    }
    /// Where each cable leaves the frame (a_i in the point model).
    pub fn frame_exits(&self) -> &[Vector3<f64>] {
        &self.frame_exits
    }
    /// Where each cable force acts on the platform, world frame.
    pub fn platform_exits(&self) -> &[Vector3<f64>] {
        &self.platform_exits
    }
    /// Structure matrix, dof × n, filled by `structure_matrix_mut` (and the functions that
    /// call it: tensions, wrench feasibility, forward dynamics).
    pub fn structure(&self) -> &DMatrix<f64> {
        &self.structure
    }
    /// Scratch for tensions: not a result. The functions that compute tensions write them to
    /// the caller's buffer; what this holds after a call is unspecified.
    pub fn tensions(&self) -> &[f64] {
        &self.tensions
    }
}

/// Runs `f` with the value behind `mutex`, for a shared scratch such as a robot's `Data`.
///
/// A lock poisoned by an earlier panic is recovered ([`std::sync::PoisonError::into_inner`])
/// and its poison cleared: the value is scratch, overwritten by every call, so it is never
/// replaced by a fresh one. Only when another thread holds the lock right now does `f` run on
/// a value of its own, from `make` (so concurrent calls never wait on one another).
pub fn with_scratch<T, R>(mutex: &Mutex<T>, make: impl FnOnce() -> T, f: impl FnOnce(&mut T) -> R) -> R {
    match mutex.try_lock() {
        Ok(mut value) => f(&mut value),
        Err(TryLockError::Poisoned(poisoned)) => {
            let mut value = poisoned.into_inner();
            mutex.clear_poison();
            f(&mut value)
        }
        Err(TryLockError::WouldBlock) => f(&mut make()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_poisoned_scratch_is_recovered_not_replaced() {
        let mutex = Mutex::new(vec![1.0]);
        let poisoner = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let mut guard = mutex.lock().unwrap();
            guard[0] = 2.0;
            panic!("poison the lock");
        }));
        assert!(poisoner.is_err());
        assert!(mutex.is_poisoned());
        let mut made = 0;
        let seen = with_scratch(
            &mutex,
            || {
                made += 1;
                vec![0.0]
            },
            |v| {
                v[0] += 1.0;
                v[0]
            },
        );
        assert_eq!(made, 0, "a poisoned lock must not fall back to a fresh value");
        assert_eq!(seen, 3.0);
        assert!(!mutex.is_poisoned());
        assert_eq!(*mutex.lock().unwrap(), vec![3.0]);
    }

    #[test]
    fn a_busy_scratch_gives_a_value_of_its_own() {
        let mutex = Mutex::new(vec![1.0]);
        let _held = mutex.lock().unwrap();
        let seen = with_scratch(&mutex, || vec![7.0], |v| v[0]);
        assert_eq!(seen, 7.0);
    }
}
