//! What a plant is made of: the cable model and mechanics, the winches, the drive mode, the
//! sensors, the delay and the integration rate.

use crate::cables::CableKind;
use crate::error::{CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::signals::DriveMode;
use crate::winches::Winches;

use super::sensors::{Encoders, TensionSensors};

/// The longest measurement delay, in control periods.
pub const MAX_DELAY: usize = 100_000;
/// Default plant rate (Hz).
pub const DEFAULT_PLANT_RATE: f64 = 10_000.0;

/// The description of a [`super::Plant`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlantSpec {
    /// The true cable geometry: point or pulley (wraps included).
    pub model: CableModel,
    /// Rigid (the commanded tensions act) or elastic (a pull-only spring–damper per cable).
    pub cable: CableKind,
    /// The winches: required for elastic cables; for rigid cables only their radii are read
    /// (for the angles), and the robot's winch radius serves without them.
    pub winches: Option<Winches>,
    /// What the command means: tension (rigid cables only), torque, position or velocity
    /// (elastic cables only).
    pub drive: DriveMode,
    /// Encoders; `None` reads the exact angles and rates.
    pub encoders: Option<Encoders>,
    /// Load cells; `None` reads no tensions.
    pub tension_sensors: Option<TensionSensors>,
    /// Measurement delay in control periods (calls of `measure`).
    pub delay: usize,
    /// Integration rate (Hz): the RK4 step is 1/plant_rate.
    pub plant_rate: f64,
    /// Seed of the sensor noise.
    pub seed: u64,
}

impl PlantSpec {
    /// A rigid-cable, tension-driven plant of `model` with exact sensors.
    pub fn rigid(model: CableModel) -> PlantSpec {
        PlantSpec {
            model,
            cable: CableKind::Rigid,
            winches: None,
            drive: DriveMode::Tension,
            encoders: None,
            tension_sensors: None,
            delay: 0,
            plant_rate: DEFAULT_PLANT_RATE,
            seed: 0,
        }
    }

    /// An elastic-cable plant of `model` with these winches and drive, exact sensors.
    pub fn elastic(model: CableModel, winches: Winches, drive: DriveMode) -> PlantSpec {
        PlantSpec {
            cable: CableKind::Elastic,
            winches: Some(winches),
            drive,
            ..PlantSpec::rigid(model)
        }
    }

    /// Checks the spec against the robot: what each cable model can carry out.
    pub(crate) fn check(&self, robot: &Robot) -> Result<()> {
        let n = robot.n_cables();
        check_rate(self.plant_rate)?;
        if self.delay > MAX_DELAY {
            return Err(CdprError::invalid(
                "delay",
                format!("at most {MAX_DELAY} control periods, got {}", self.delay),
            ));
        }
        if let Some(w) = &self.winches {
            w.check(n)?;
        }
        if let Some(e) = &self.encoders {
            e.check()?;
        }
        if let Some(t) = &self.tension_sensors {
            t.check()?;
        }
        robot.check_rotational_inertia()?;
        match self.cable {
            CableKind::Rigid => {
                if self.drive != DriveMode::Tension {
                    return Err(CdprError::invalid(
                        "drive",
                        format!(
                            "cable='rigid' applies the commanded tensions: its drive is 'tension', got '{}' (use cable='elastic' for winch drives)",
                            self.drive.name()
                        ),
                    ));
                }
                if self.winches.is_none() && robot.winch_radius().is_none() {
                    return Err(CdprError::invalid(
                        "winches",
                        "the plant's angles need drum radii: pass winches or give the robot a winch radius",
                    ));
                }
            }
            CableKind::Elastic => {
                let Some(w) = &self.winches else {
                    return Err(CdprError::invalid(
                        "winches",
                        "cable='elastic' needs winches (their radius and inertia carry the cables)",
                    ));
                };
                if let Some(i) = w.inertia.iter().position(|&j| !(j > 0.0)) {
                    return Err(CdprError::entry(
                        "winches.inertia",
                        i,
                        "cable='elastic' needs a reflected inertia > 0 (kg·m²)",
                    ));
                }
                if let Some(i) = (0..n).find(|&i| !robot.axial_stiffness(i).is_finite()) {
                    return Err(CdprError::entry(
                        "cables.axial_stiffness",
                        i,
                        "cable='elastic' needs a finite axial stiffness (give the robot cables=Cables(axial_stiffness=EA, ...))",
                    ));
                }
                match self.drive {
                    DriveMode::Tension => {
                        return Err(CdprError::invalid(
                            "drive",
                            "cable='elastic' is driven by its winches: drive 'torque', 'position' or 'velocity', not 'tension' (use cable='rigid' for tension commands)",
                        ))
                    }
                    DriveMode::Torque => {}
                    DriveMode::Position => {
                        if w.kp.is_none() || w.kd.is_none() {
                            return Err(CdprError::invalid(
                                "winches",
                                "drive='position' needs the drive's gains kp and kd",
                            ));
                        }
                    }
                    DriveMode::Velocity => {
                        if w.kv.is_none() {
                            return Err(CdprError::invalid("winches", "drive='velocity' needs the drive's gain kv"));
                        }
                    }
                }
            }
            CableKind::Sagging => {
                return Err(CdprError::invalid(
                    "cable",
                    "the plant's cables are 'rigid' or 'elastic', not 'sagging'",
                ))
            }
        }
        Ok(())
    }
}

pub(crate) fn check_rate(rate: f64) -> Result<()> {
    if rate.is_finite() && rate > 0.0 && rate <= 1e9 {
        Ok(())
    } else {
        Err(CdprError::invalid(
            "plant_rate",
            format!("must be finite, > 0 and at most 1e9 Hz, got {rate}"),
        ))
    }
}
