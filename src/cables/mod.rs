//! Cable mechanics (conventions, "Cable mechanics"): elastic straight cables and sagging cables
//! (Irvine's elastic catenary), the unstrained lengths that hold a pose in equilibrium (IK), the
//! pose where given unstrained lengths hold the platform (equilibrium FK) and the stiffness
//! matrix. The derivations are in `docs/cables.md`.
//!
//! Every per-pose function works on a [`CableWorkspace`] made once per robot and allocates
//! nothing; every iteration is bounded and reports whether it converged.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

mod catenary;
mod equilibrium;
mod joint;
mod state;
mod stiffness;
mod swivel;
mod unstrained;

use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix6, Vector2, Vector3};

use crate::data::Data;
use crate::model::Robot;
use crate::tensions::TensionWorkspace;

pub use crate::cable_properties::Cables;
use crate::names::named_enum;
pub use catenary::{catenary, solve_catenary};

named_enum! {
    /// How the cables behave.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
    pub enum CableKind {
        /// Inextensible and massless.
        Rigid => "rigid",
        /// Straight, t = EA·(l − L0)/L0 when l > L0, else 0.
        Elastic => "elastic",
        /// Irvine's elastic catenary in the cable's vertical plane (point model).
        Sagging => "sagging",
    }
}

/// Outcome of [`Robot::unstrained_lengths_mut`]; the values are in the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UnstrainedReport {
    /// The tension method's tensions are feasible, and (sagging) every catenary and the
    /// direction fixed point converged with the wrench balance within tolerance.
    pub feasible: bool,
    /// Tension-method iterations (elastic, rigid) or fixed-point iterations (sagging).
    pub iterations: usize,
    /// ‖Σ cable wrench − w‖₂ at the pose, newtons (and N·m), with w = −F_g − F_ext.
    pub residual: f64,
}

/// Settings of [`Robot::equilibrium_mut`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumOptions {
    /// Bound on the Newton iterations. Default 100.
    pub max_iterations: usize,
    /// Converged when ‖r‖₂ ≤ max(`tolerance`·(1 + m·|g| + ‖F_ext‖₂ + Σ t_i), 64ε·(Σ EA_i + Σ t_i)),
    /// r the wrench balance in the motion's rows (N and N·m); the second term is the rounding
    /// floor of very stiff cables. Default 1e-10.
    pub tolerance: f64,
    /// Once the residual meets the tolerance, take one more Newton step (it stops earlier at
    /// 1e-3 of the tolerance). Default true; the control loop stops at the tolerance.
    pub polish: bool,
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            max_iterations: 100,
            tolerance: 1e-10,
            polish: true,
        }
    }
}

/// Outcome of [`Robot::equilibrium_mut`]; the pose goes to the caller's buffer, the tensions
/// and forces stay in the workspace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquilibriumReport {
    /// The residual met the tolerance (checked on the returned pose) and every catenary
    /// converged.
    pub converged: bool,
    pub iterations: usize,
    /// ‖r‖₂ of the wrench balance at the returned pose (N and N·m).
    pub residual: f64,
}

/// Per-pose scratch of the cable-mechanics functions: sized once for a robot.
#[derive(Clone, Debug)]
pub struct CableWorkspace {
    /// Kinematics scratch (the model's lengths, directions and exit points).
    pub data: Data,
    /// Unstrained lengths L0 (IK output; the FK's input copy).
    pub unstrained: Vec<f64>,
    /// Tension at the platform end of each cable.
    pub tensions: Vec<f64>,
    /// Force of each cable on the platform, world frame.
    pub forces: Vec<Vector3<f64>>,
    /// Sagging cables: the force (fx, fz) at the frame end.
    pub fx: Vec<f64>,
    pub fz: Vec<f64>,
    arms: Vec<Vector3<f64>>,
    gradients: Vec<Matrix3<f64>>,
    /// Pulley model: the swivel pulleys' part of each cable's stiffness (6 × 6).
    swivel: Vec<Matrix6<f64>>,
    /// `swivel` holds the state's swivel stiffness (elastic cables, pulley model).
    swivel_used: bool,
    /// Cables of the state with a nonzero force gradient (taut).
    taut: usize,
    warm: Vec<bool>,
    /// Joint sagging equilibrium: each catenary's span error S_i, F_i⁻¹ and horizontal h_i.
    span: Vec<Vector2<f64>>,
    span_stiffness: Vec<Matrix2<f64>>,
    horizontal: Vec<Vector3<f64>>,
    span_force: Vec<f64>,
    beta: Vec<f64>,
    structure: DMatrix<f64>,
    tension_ws: TensionWorkspace,
}

impl CableWorkspace {
    pub fn new(robot: &Robot) -> CableWorkspace {
        let n = robot.n_cables();
        CableWorkspace {
            data: robot.data(),
            unstrained: vec![0.0; n],
            tensions: vec![0.0; n],
            forces: vec![Vector3::zeros(); n],
            fx: vec![0.0; n],
            fz: vec![0.0; n],
            arms: vec![Vector3::zeros(); n],
            gradients: vec![Matrix3::zeros(); n],
            swivel: vec![Matrix6::zeros(); n],
            swivel_used: false,
            taut: 0,
            warm: vec![false; n],
            span: vec![Vector2::zeros(); n],
            span_stiffness: vec![Matrix2::zeros(); n],
            horizontal: vec![Vector3::zeros(); n],
            span_force: vec![0.0; n],
            beta: vec![0.0; n],
            structure: DMatrix::zeros(robot.dof(), n),
            tension_ws: TensionWorkspace::new(robot.dof(), n),
        }
    }

    /// Forgets the sagging cables' previous (fx, fz), the warm start of their next solve.
    pub fn reset_warm_start(&mut self) {
        self.warm.iter_mut().for_each(|w| *w = false);
    }
}

/// [r]×, the matrix of r × ·.
pub(crate) fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// A cable counts as taut for the Jacobian when l ≥ L0·(1 − TAUT_RTOL), so that the Newton
/// step from a state with just-slack cables still sees their axial stiffness.
pub(super) const TAUT_RTOL: f64 = 1e-6;
pub(super) const EQUILIBRIUM_HALVINGS: usize = 40;
pub(super) const FIXED_POINT_ITERATIONS: usize = 100;
pub(super) const FIXED_POINT_TOL: f64 = 1e-14;
