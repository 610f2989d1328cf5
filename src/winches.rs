//! The winches that drive the cables: drum radius, reflected rotor inertia, friction, the motor's
//! torque limit and the drive's own servo gains. Conventions, "Plant and closed loop":
//! J·α̈ = τ − r·T − b·α̇ − τc·tanh(α̇/ω), τ = clip(τ_cmd, −τmax, τmax); positive τ winds cable in.
//!
//! The plant simulates winches described here; controllers use the same description as their model
//! of the drives (which may differ from the plant's).

use crate::error::{CdprError, Result};

/// Per-cable winch parameters (every vector has one entry per cable).
#[derive(Clone, Debug, PartialEq)]
pub struct Winches {
    /// Drum radius r (m), > 0.
    pub radius: Vec<f64>,
    /// Reflected rotor inertia J (kg·m²), ≥ 0.
    pub inertia: Vec<f64>,
    /// Viscous friction b (N·m·s), ≥ 0.
    pub viscous: Vec<f64>,
    /// Coulomb friction τc (N·m), ≥ 0.
    pub coulomb: Vec<f64>,
    /// Smoothing speed ω of the Coulomb term (rad/s), > 0.
    pub coulomb_speed: Vec<f64>,
    /// Motor torque limit τmax (N·m), > 0, may be infinite.
    pub torque_limit: Vec<f64>,
    /// Position-servo proportional gain kp (N·m/rad), for position drives.
    pub kp: Option<Vec<f64>>,
    /// Position-servo damping gain kd (N·m·s/rad), for position drives.
    pub kd: Option<Vec<f64>>,
    /// Velocity-loop gain kv (N·m·s/rad), for velocity drives.
    pub kv: Option<Vec<f64>>,
}

/// Default smoothing speed of the Coulomb term, rad/s.
pub const DEFAULT_COULOMB_SPEED: f64 = 0.01;

impl Winches {
    /// Frictionless winches without a torque limit or servo gains.
    pub fn ideal(n: usize, radius: f64, inertia: f64) -> Winches {
        Winches {
            radius: vec![radius; n],
            inertia: vec![inertia; n],
            viscous: vec![0.0; n],
            coulomb: vec![0.0; n],
            coulomb_speed: vec![DEFAULT_COULOMB_SPEED; n],
            torque_limit: vec![f64::INFINITY; n],
            kp: None,
            kd: None,
            kv: None,
        }
    }

    pub fn n_cables(&self) -> usize {
        self.radius.len()
    }

    /// Checks every vector's length against `n` cables and every value's range.
    pub fn check(&self, n: usize) -> Result<()> {
        let positive = |v: f64| v.is_finite() && v > 0.0;
        let non_negative = |v: f64| v.is_finite() && v >= 0.0;
        check("winches.radius", &self.radius, n, positive, "must be finite and > 0")?;
        check(
            "winches.inertia",
            &self.inertia,
            n,
            non_negative,
            "must be finite and >= 0",
        )?;
        check(
            "winches.viscous",
            &self.viscous,
            n,
            non_negative,
            "must be finite and >= 0",
        )?;
        check(
            "winches.coulomb",
            &self.coulomb,
            n,
            non_negative,
            "must be finite and >= 0",
        )?;
        check(
            "winches.coulomb_speed",
            &self.coulomb_speed,
            n,
            positive,
            "must be finite and > 0",
        )?;
        check(
            "winches.torque_limit",
            &self.torque_limit,
            n,
            |v| v > 0.0,
            "must be > 0 (inf for none)",
        )?;
        for (name, gains) in [
            ("winches.kp", &self.kp),
            ("winches.kd", &self.kd),
            ("winches.kv", &self.kv),
        ] {
            if let Some(gains) = gains {
                check(name, gains, n, non_negative, "must be finite and >= 0")?;
            }
        }
        Ok(())
    }

    /// The motor torque after its limit: clip(τ_cmd, −τmax, τmax) for cable `i`.
    #[inline]
    pub fn limit_torque(&self, i: usize, torque: f64) -> f64 {
        torque.clamp(-self.torque_limit[i], self.torque_limit[i])
    }

    /// The friction torque b·α̇ + τc·tanh(α̇/ω) that opposes a winch turning at `rate`.
    #[inline]
    pub fn friction(&self, i: usize, rate: f64) -> f64 {
        self.viscous[i] * rate + self.coulomb[i] * (rate / self.coulomb_speed[i]).tanh()
    }
}

fn check(argument: &'static str, values: &[f64], n: usize, valid: impl Fn(f64) -> bool, reason: &str) -> Result<()> {
    if values.len() != n {
        return Err(CdprError::WrongLength {
            argument,
            expected: n,
            got: values.len(),
        });
    }
    match values.iter().position(|&v| !valid(v)) {
        Some(index) => Err(CdprError::InvalidEntry {
            argument,
            index,
            reason: format!("{reason}, got {}", values[index]),
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checks_ranges_and_lengths() {
        let mut w = Winches::ideal(4, 0.02, 1e-4);
        assert!(w.check(4).is_ok());
        assert!(w.check(3).is_err());
        w.radius[2] = 0.0;
        assert_eq!(
            w.check(4).unwrap_err().to_string(),
            "winches.radius[2]: must be finite and > 0, got 0"
        );
        w.radius[2] = 0.02;
        w.kp = Some(vec![1.0, 1.0, f64::NAN, 1.0]);
        assert!(w.check(4).is_err());
    }

    #[test]
    fn friction_and_limit() {
        let mut w = Winches::ideal(1, 0.02, 1e-4);
        w.viscous[0] = 0.5;
        w.coulomb[0] = 0.1;
        w.torque_limit[0] = 2.0;
        let rate = 0.3_f64;
        assert_eq!(w.friction(0, rate), 0.5 * rate + 0.1 * (rate / 0.01).tanh());
        assert_eq!(w.limit_torque(0, 5.0), 2.0);
        assert_eq!(w.limit_torque(0, -5.0), -2.0);
        assert_eq!(w.limit_torque(0, 1.5), 1.5);
    }
}
