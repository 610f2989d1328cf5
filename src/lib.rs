//! cdpr: kinematics, statics and dynamics of cable-driven parallel robots, for the point
//! model and for the real geometry over frame and platform ("reflective") pulleys.
//!
//! The model/data split follows Pinocchio: a validated, immutable [`Robot`] and a
//! preallocated [`Data`] per thread. Per-pose functions (`*_mut`) write into `Data` and
//! never allocate.
//!
//! # Layers
//!
//! A module uses only modules of strictly lower layers (and itself); `tests/layers.rs` checks
//! this table against every `crate::` reference outside the bindings (`src/python/`).
//!
//! ```text
//! 11 closed_loop
//! 10 description, controllers
//! 9  interference, control, study, plant, plan
//! 8  statics, dynamics, workspace, calibration, cables
//! 7  kinematics
//! 6  data
//! 5  pose, presets
//! 4  model
//! 3  shapes, cable_properties, signals, winches
//! 2  error
//! 1  tensions, trajectory
//! 0  names, scratch, splitmix (the seeded generator of the tests and of calibration's random starts)
//! ```

pub mod cable_properties;
pub mod cables;
pub mod calibration;
pub mod closed_loop;
pub mod control;
pub mod controllers;
pub mod data;
pub mod description;
pub mod dynamics;
pub mod error;
pub mod interference;
pub mod kinematics;
pub mod model;
mod names;
pub mod plan;
pub mod plant;
pub mod pose;
pub mod presets;
mod scratch;
pub mod shapes;
pub mod signals;
pub mod statics;
pub mod study;
pub mod tensions;
pub mod trajectory;
pub mod winches;
pub mod workspace;

#[cfg(feature = "python")]
mod python;

/// The seeded generator of calibration's random starts and of the tests and benches.
mod splitmix;

pub use cables::{CableKind, CableWorkspace, Cables, EquilibriumOptions, EquilibriumReport, UnstrainedReport};
pub use data::Data;
pub use description::RobotFile;
pub use error::{CdprError, ErrorKind, Result};
pub use kinematics::forward::{FkOptions, FkReport};
pub use kinematics::CableModel;
pub use model::{FramePulleys, Motion, PlatformPulleys, Robot, RobotSpec, Sense, MAX_CABLES, STACK_CABLES};
pub use pose::Pose;
