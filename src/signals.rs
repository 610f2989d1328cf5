//! What flows between a controller and a machine (the simulated plant or real drives): the
//! measurement a controller reads, the reference it tracks and the command it writes, and the
//! [`Controller`] interface. Conventions, "Plant and closed loop".
//!
//! Every buffer is sized once, by the constructors; a control step only overwrites values, so it
//! allocates nothing.

use crate::error::{CdprError, Result};
use crate::names::named_enum;

named_enum! {
    /// The quantity that a drive takes as its command, per winch.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum DriveMode {
        /// Cable tensions (N): the rigid plant applies them directly.
        Tension => "tension",
        /// Motor torques (N·m); positive torque winds cable in.
        Torque => "torque",
        /// Winch angles (rad), followed by the drive's own PD servo with a feed-forward torque.
        Position => "position",
        /// Winch rates (rad/s), followed by the drive's own P loop with a feed-forward torque.
        Velocity => "velocity",
    }
}

impl DriveMode {
    /// The unit of a command in this mode.
    pub fn unit(self) -> &'static str {
        match self {
            DriveMode::Tension => "N",
            DriveMode::Torque => "N·m",
            DriveMode::Position => "rad",
            DriveMode::Velocity => "rad/s",
        }
    }
}

/// What the sensors read at one instant, per cable. `rates` and `tensions` hold values only when
/// their flag says so (an encoder-only machine has neither).
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// Time of the reading (s).
    pub time: f64,
    /// Winch angles α (rad), the conventions' sign: paying cable out lowers α.
    pub angles: Vec<f64>,
    /// Winch rates α̇ (rad/s), valid when `has_rates`.
    pub rates: Vec<f64>,
    /// Load-cell tensions (N), valid when `has_tensions`.
    pub tensions: Vec<f64>,
    pub has_rates: bool,
    pub has_tensions: bool,
}

impl Measurement {
    /// A zero reading for `n` cables, without rates or tensions.
    pub fn new(n: usize) -> Measurement {
        Measurement {
            time: 0.0,
            angles: vec![0.0; n],
            rates: vec![0.0; n],
            tensions: vec![0.0; n],
            has_rates: false,
            has_tensions: false,
        }
    }

    pub fn n_cables(&self) -> usize {
        self.angles.len()
    }

    /// Checks the sizes against `n` cables and that every valid value is finite.
    pub fn check(&self, n: usize) -> Result<()> {
        check_len("measurement.angles", &self.angles, n)?;
        check_len("measurement.rates", &self.rates, n)?;
        check_len("measurement.tensions", &self.tensions, n)?;
        check_finite("measurement.time", &[self.time])?;
        check_finite("measurement.angles", &self.angles)?;
        if self.has_rates {
            check_finite("measurement.rates", &self.rates)?;
        }
        if self.has_tensions {
            check_finite("measurement.tensions", &self.tensions)?;
        }
        Ok(())
    }
}

/// The state a controller tracks at one instant: pose coordinates, their time derivatives (as in
/// `Robot::simulate`) and, when `has_tensions`, the tensions planned with them.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    pub pose: Vec<f64>,
    pub velocity: Vec<f64>,
    pub acceleration: Vec<f64>,
    /// Planned tensions (N), valid when `has_tensions`.
    pub tensions: Vec<f64>,
    pub has_tensions: bool,
}

impl Reference {
    /// A reference at rest at `pose`, for `n` cables.
    pub fn at_rest(pose: &[f64], n: usize) -> Reference {
        Reference {
            pose: pose.to_vec(),
            velocity: vec![0.0; pose.len()],
            acceleration: vec![0.0; pose.len()],
            tensions: vec![0.0; n],
            has_tensions: false,
        }
    }

    pub fn dof(&self) -> usize {
        self.pose.len()
    }

    /// Checks the sizes against `dof` coordinates and `n` cables, and that every valid value is
    /// finite.
    pub fn check(&self, dof: usize, n: usize) -> Result<()> {
        check_len("reference.pose", &self.pose, dof)?;
        check_len("reference.velocity", &self.velocity, dof)?;
        check_len("reference.acceleration", &self.acceleration, dof)?;
        check_len("reference.tensions", &self.tensions, n)?;
        check_finite("reference.pose", &self.pose)?;
        check_finite("reference.velocity", &self.velocity)?;
        check_finite("reference.acceleration", &self.acceleration)?;
        if self.has_tensions {
            check_finite("reference.tensions", &self.tensions)?;
        }
        Ok(())
    }
}

/// What a controller writes for one control period, per cable.
#[derive(Clone, Debug, PartialEq)]
pub struct Command {
    pub mode: DriveMode,
    /// The command in the mode's unit ([`DriveMode::unit`]); always finite.
    pub values: Vec<f64>,
    /// Feed-forward motor torque (N·m) for position and velocity drives; 0 otherwise.
    pub feedforward: Vec<f64>,
    /// The cable tensions (N) that the controller intends with this command.
    pub tensions: Vec<f64>,
    /// The intended tensions are within [t_min, t_max] and produce the wrench asked for.
    pub feasible: bool,
    /// A limit (tension, torque, rate, output) changed what the control law asked for.
    pub saturated: bool,
    /// The pose estimate of this step comes from a converged FK.
    pub fk_converged: bool,
    /// The controller gave up tracking: it holds the winches at minimum tension.
    pub safe_stop: bool,
}

impl Command {
    /// A zero command in `mode` for `n` cables, with every flag false.
    pub fn new(mode: DriveMode, n: usize) -> Command {
        Command {
            mode,
            values: vec![0.0; n],
            feedforward: vec![0.0; n],
            tensions: vec![0.0; n],
            feasible: false,
            saturated: false,
            fk_converged: false,
            safe_stop: false,
        }
    }

    pub fn n_cables(&self) -> usize {
        self.values.len()
    }

    /// Checks the size against `n` cables and that every value is finite.
    pub fn check(&self, n: usize) -> Result<()> {
        check_len("command.values", &self.values, n)?;
        check_len("command.feedforward", &self.feedforward, n)?;
        check_len("command.tensions", &self.tensions, n)?;
        check_finite("command.values", &self.values)?;
        check_finite("command.feedforward", &self.feedforward)?;
        check_finite("command.tensions", &self.tensions)
    }
}

/// A stateful controller: what runs on the machine, once per control period.
///
/// `step` reads one measurement and the reference, and overwrites `command`. It never allocates,
/// never writes a non-finite value into `command`, and reports bad input (wrong sizes, NaN) as an
/// error without changing its state. `reset` forgets the history (integrators, warm starts, FK
/// miss counts) and seeds the pose estimate.
pub trait Controller: Send {
    fn n_cables(&self) -> usize;
    fn dof(&self) -> usize;
    /// The drive mode of the commands this controller writes.
    fn mode(&self) -> DriveMode;
    fn step(&mut self, measurement: &Measurement, reference: &Reference, dt: f64, command: &mut Command) -> Result<()>;
    fn reset(&mut self, pose: &[f64]) -> Result<()>;
    /// The pose estimate of the last step (dof), if the controller keeps one.
    fn estimate(&self) -> Option<&[f64]> {
        None
    }
}

fn check_len(argument: &'static str, values: &[f64], expected: usize) -> Result<()> {
    if values.len() != expected {
        return Err(CdprError::WrongLength {
            argument,
            expected,
            got: values.len(),
        });
    }
    Ok(())
}

fn check_finite(argument: &'static str, values: &[f64]) -> Result<()> {
    if values.iter().all(|v| v.is_finite()) {
        Ok(())
    } else {
        Err(CdprError::NonFinite { argument })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drive_mode_names_round_trip() {
        for mode in DriveMode::ALL {
            assert_eq!(DriveMode::from_name(mode.name()), Some(mode));
        }
        assert_eq!(DriveMode::from_name("current"), None);
    }

    #[test]
    fn checks_name_the_field() {
        let mut m = Measurement::new(3);
        assert!(m.check(3).is_ok());
        m.tensions[1] = f64::NAN;
        assert!(m.check(3).is_ok(), "tensions are not read without has_tensions");
        m.has_tensions = true;
        assert_eq!(
            m.check(3).unwrap_err().to_string(),
            "measurement.tensions: contains NaN or inf"
        );
        assert!(matches!(m.check(4), Err(CdprError::WrongLength { .. })));
        let r = Reference::at_rest(&[0.0, 0.3], 4);
        assert!(r.check(2, 4).is_ok());
        assert!(r.check(3, 4).is_err());
        let mut c = Command::new(DriveMode::Torque, 4);
        assert!(c.check(4).is_ok());
        c.values[0] = f64::INFINITY;
        assert!(c.check(4).is_err());
    }
}
