//! Cable properties (conventions, "Cable mechanics"): what the robot model stores about its
//! cables. Kept below `model.rs`; the mechanics that use them live in `cables/`.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::error::{CdprError, Result};

/// Cable properties, one entry per cable: the axial stiffness EA (N; `inf` for inextensible)
/// and the linear mass ρ (kg/m). A robot without them has rigid, massless cables.
#[derive(Clone, Debug, PartialEq)]
pub struct Cables {
    pub axial_stiffness: Vec<f64>,
    pub linear_mass: Vec<f64>,
    /// Cable diameter (m, default 0): used by the interference checks only.
    pub diameter: Vec<f64>,
    /// Out-of-plane layer (m, default 0) of a planar robot's cable: the z at which its span
    /// runs, for the cable–cable check only (crossed cables of a planar robot pass each other
    /// in different layers). Must be 0 for a spatial robot.
    pub layer: Vec<f64>,
    /// Damping η of the elastic cable (N·s, default 0): T = (EA·ε·L0 + η·(l̇ − L̇0))/L0 in the plant.
    pub damping: Vec<f64>,
}

impl Cables {
    /// The same EA and ρ for all `n` cables.
    pub fn uniform(n: usize, axial_stiffness: f64, linear_mass: f64) -> Cables {
        Cables {
            axial_stiffness: vec![axial_stiffness; n],
            linear_mass: vec![linear_mass; n],
            diameter: vec![0.0; n],
            layer: vec![0.0; n],
            damping: vec![0.0; n],
        }
    }

    /// Checks the lengths and ranges; `planar`: the robot's motion is planar (a layer is
    /// allowed only there).
    pub(crate) fn validate(&self, n: usize, planar: bool) -> Result<()> {
        for (argument, values) in [
            ("cables.axial_stiffness", &self.axial_stiffness),
            ("cables.linear_mass", &self.linear_mass),
            ("cables.diameter", &self.diameter),
            ("cables.layer", &self.layer),
            ("cables.damping", &self.damping),
        ] {
            if values.len() != n {
                return Err(CdprError::WrongLength {
                    argument,
                    expected: n,
                    got: values.len(),
                });
            }
        }
        if let Some(i) = self.axial_stiffness.iter().position(|ea| !(*ea > 0.0)) {
            return Err(CdprError::entry(
                "cables.axial_stiffness",
                i,
                format!(
                    "must be > 0 (newtons; inf for an inextensible cable), got {}",
                    self.axial_stiffness[i]
                ),
            ));
        }
        if let Some(i) = self.diameter.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(CdprError::entry(
                "cables.diameter",
                i,
                format!("must be finite and ≥ 0 (m), got {}", self.diameter[i]),
            ));
        }
        if let Some(i) = self
            .layer
            .iter()
            .position(|z| !(z.is_finite() && (planar || *z == 0.0)))
        {
            let reason = if planar {
                format!("must be finite (m), got {}", self.layer[i])
            } else {
                format!(
                    "must be 0 for a spatial robot (a layer is a planar robot's out-of-plane offset), got {}",
                    self.layer[i]
                )
            };
            return Err(CdprError::entry("cables.layer", i, reason));
        }
        if let Some(i) = self.damping.iter().position(|d| !(d.is_finite() && *d >= 0.0)) {
            return Err(CdprError::entry(
                "cables.damping",
                i,
                format!("must be finite and ≥ 0 (N·s), got {}", self.damping[i]),
            ));
        }
        if let Some(i) = self.linear_mass.iter().position(|r| !(r.is_finite() && *r >= 0.0)) {
            return Err(CdprError::entry(
                "cables.linear_mass",
                i,
                format!("must be finite and ≥ 0 (kg/m), got {}", self.linear_mass[i]),
            ));
        }
        Ok(())
    }
}
