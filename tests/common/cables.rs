//! Shared set-up of the tests of the control loop with cable mechanics (tests/control.rs,
//! tests/realtime.rs). Include it with `#[path = "common/cables.rs"] mod cables;`.
#![allow(dead_code)]

use std::sync::Arc;

use cdpr::control::{ControlLoop, LoopSettings};
use cdpr::{CableKind, CableModel, Cables, EquilibriumOptions, Robot};

/// The robot with uniform cables: axial stiffness `ea` (N) and linear mass `rho` (kg/m).
pub fn with_cables(robot: &Robot, ea: f64, rho: f64) -> Robot {
    let mut spec = robot.spec().clone();
    spec.cables = Some(Cables::uniform(robot.n_cables(), ea, rho));
    Robot::new(spec).unwrap()
}

/// The cable mechanics and the models they run with: elastic cables with both models, sagging
/// cables with the point model (the only one they have).
pub const CABLE_MODELS: [(CableKind, CableModel); 3] = [
    (CableKind::Elastic, CableModel::Point),
    (CableKind::Elastic, CableModel::Pulley),
    (CableKind::Sagging, CableModel::Point),
];

/// The control loop of `robot` with `model` and `kind` cables, calibrated at `home` and started
/// there (default settings otherwise). Also the loop's settings.
pub fn cable_loop(robot: &Arc<Robot>, model: CableModel, kind: CableKind, home: &[f64]) -> (ControlLoop, LoopSettings) {
    let settings = LoopSettings {
        model,
        ..LoopSettings::default()
    };
    let lp = ControlLoop::new(Arc::clone(robot), settings, home, home)
        .unwrap()
        .with_cables(kind, home, EquilibriumOptions::default())
        .unwrap();
    (lp, settings)
}
