//! Controllers that run on the machine, once per control period: each reads a
//! [`Measurement`](crate::signals::Measurement) (winch angles, optionally rates and tensions)
//! and a [`Reference`](crate::signals::Reference), and writes a
//! [`Command`](crate::signals::Command) in its drive mode (conventions, "Plant and closed loop").
//!
//! Every controller estimates the pose from the measured angles with the control loop's
//! warm-started FK ([`crate::control::ControlLoop::estimate_pose`]): lengths
//! l = l_home − r·α with its own robot and drum radii (elastic cables: the unstrained lengths
//! the winches paid out, and the equilibrium FK). The safety layer ([`base`]) is shared: an FK
//! miss holds the last converged estimate and flags `fk_converged = false`; `max_fk_misses`
//! misses in a row latch the safe stop (minimum tensions, winches held) until `reset`; a
//! command with a non-finite value becomes the safe stop; torques are clipped to the winch
//! model's torque limit (flagged `saturated`). Steps allocate nothing.

/// The `Controller` methods that every controller answers from its shared core: sizes, the
/// drive mode and the pose estimate.
macro_rules! core_accessors {
    () => {
        fn n_cables(&self) -> usize {
            self.core.n()
        }
        fn dof(&self) -> usize {
            self.core.dof()
        }
        fn mode(&self) -> DriveMode {
            self.core.mode
        }
        fn estimate(&self) -> Option<&[f64]> {
            Some(self.estimate())
        }
    };
}

/// The inherent accessors of the shared core's estimate and safety state, and the robot.
macro_rules! estimate_accessors {
    () => {
        /// The pose estimate of the last step.
        pub fn estimate(&self) -> &[f64] {
            &self.core.pose
        }
        /// The velocity estimate of the last step.
        pub fn velocity(&self) -> &[f64] {
            &self.core.velocity
        }
        /// FK misses in a row.
        pub fn fk_misses(&self) -> usize {
            self.core.misses
        }
        /// The safe stop is latched (until `reset`).
        pub fn stopped(&self) -> bool {
            self.core.stopped
        }
        pub fn robot(&self) -> &Arc<Robot> {
            &self.core.robot
        }
    };
}

/// `step` and `reset` of a task-space controller whose `law(reference, command)` writes the
/// command and returns false when it cannot (then the core's safe stop takes over).
macro_rules! task_space_step {
    () => {
        fn step(
            &mut self,
            measurement: &Measurement,
            reference: &Reference,
            dt: f64,
            command: &mut Command,
        ) -> Result<()> {
            if self.core.begin(measurement, reference, dt, command)?.is_none() {
                return Ok(());
            }
            if !self.law(reference, command) {
                self.core.safe_stop(measurement, command);
                return Ok(());
            }
            self.core.guard(measurement, command);
            Ok(())
        }
        fn reset(&mut self, pose: &[f64]) -> Result<()> {
            self.core.reset(pose)
        }
    };
}

pub mod base;
pub mod computed_torque;
pub mod impedance;
pub mod joint_pid;
pub mod projection;

pub use base::{CommonOptions, DEFAULT_MAX_FK_MISSES};
pub use computed_torque::ComputedTorque;
pub use impedance::Impedance;
pub use joint_pid::{AntiWindup, JointPid, JointPidOptions};
pub use projection::{project, wrench_weights, ProjectionReport, ProjectionWorkspace};
