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

use nalgebra::{DMatrix, Matrix2, Matrix3, Matrix6, Vector2, Vector3, Vector6};

use crate::data::Data;
use crate::error::{check_length, check_vector, CdprError, Result};
use crate::kinematics::forward::FkOptions;
use crate::kinematics::CableModel;
use crate::model::{Motion, Robot};
use crate::pose::{angular_velocity_map, wrap_pose_angles, Pose};
use crate::tensions::{distribute, Method, TensionWorkspace};

/// How the cables behave.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum CableKind {
    /// Inextensible and massless.
    Rigid,
    /// Straight, t = EA·(l − L0)/L0 when l > L0, else 0.
    Elastic,
    /// Irvine's elastic catenary in the cable's vertical plane (point model).
    Sagging,
}

impl CableKind {
    pub fn from_name(name: &str) -> Option<CableKind> {
        match name {
            "rigid" => Some(CableKind::Rigid),
            "elastic" => Some(CableKind::Elastic),
            "sagging" => Some(CableKind::Sagging),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            CableKind::Rigid => "rigid",
            CableKind::Elastic => "elastic",
            CableKind::Sagging => "sagging",
        }
    }
}

/// Cable properties, one entry per cable: the axial stiffness EA (N; `inf` for inextensible)
/// and the linear mass ρ (kg/m). A robot without them has rigid, massless cables.
#[derive(Clone, Debug, PartialEq)]
pub struct Cables {
    pub axial_stiffness: Vec<f64>,
    pub linear_mass: Vec<f64>,
    /// Cable diameter (m, default 0): used by the interference checks only.
    pub diameter: Vec<f64>,
}

impl Cables {
    /// The same EA and ρ for all `n` cables.
    pub fn uniform(n: usize, axial_stiffness: f64, linear_mass: f64) -> Cables {
        Cables {
            axial_stiffness: vec![axial_stiffness; n],
            linear_mass: vec![linear_mass; n],
            diameter: vec![0.0; n],
        }
    }

    pub(crate) fn validate(&self, n: usize) -> Result<()> {
        for (argument, values) in [
            ("cables.axial_stiffness", &self.axial_stiffness),
            ("cables.linear_mass", &self.linear_mass),
            ("cables.diameter", &self.diameter),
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
}

impl Default for EquilibriumOptions {
    fn default() -> Self {
        EquilibriumOptions {
            max_iterations: 100,
            tolerance: 1e-10,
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
    warm: Vec<bool>,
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
            warm: vec![false; n],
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

// ---------------------------------------------------------------------------------------------
// Irvine's elastic catenary, in the cable's vertical plane

/// Closure tolerance of one catenary, metres per (1 + L0).
const CLOSURE_TOL: f64 = 1e-11;
const CATENARY_ITERATIONS: usize = 80;
const HALVINGS: usize = 40;

/// asinh(x)/x, accurate near 0.
fn asinhc(x: f64) -> f64 {
    if x.abs() < 1e-3 {
        let x2 = x * x;
        1.0 - x2 / 6.0 + 3.0 * x2 * x2 / 40.0
    } else {
        x.asinh() / x
    }
}

/// The end point (X, Z) of a cable of unstrained length `l0` whose frame end carries (fx, fz),
/// measured from the platform end, and its flexibility ∂(X, Z)/∂(fx, fz) at fixed L0.
/// `compliance` is 1/EA (0 for an inextensible cable); `w` the weight per length.
///
/// With a = fz/fx, b = (fz − w·L0)/fx and d = a − b = w·L0/fx (Irvine 1981, eq. 2.6–2.7 with the
/// origin at the lower end):
/// X = fx·L0/EA + (fx/w)·(asinh a − asinh b), Z = (fz·L0 − w·L0²/2)/EA + (fx/w)·(√(1+a²) − √(1+b²)).
/// The differences are written without cancellation, so w → 0 gives the straight cable.
pub fn catenary(fx: f64, fz: f64, l0: f64, compliance: f64, w: f64) -> (f64, f64, Matrix2<f64>) {
    let v0 = fz - w * l0;
    let (a, b, d) = (fz / fx, v0 / fx, w * l0 / fx);
    let (ra, rb) = ((1.0 + a * a).sqrt(), (1.0 + b * b).sqrt());
    let same_sign = a * b > 0.0;
    // (asinh a − asinh b)/d and (a/√(1+a²) − b/√(1+b²))/d.
    let (sx, gd) = if same_sign {
        let q = (a + b) / (a * rb + b * ra);
        (q * asinhc(d * q), (a + b) / ((a * rb + b * ra) * ra * rb))
    } else if d.abs() > 1e-8 {
        ((a.asinh() - b.asinh()) / d, (a / ra - b / rb) / d)
    } else {
        let m = 0.5 * (a + b);
        let s = 1.0 + m * m;
        (1.0 / s.sqrt(), 1.0 / (s * s.sqrt()))
    };
    let sz = (a + b) / (ra + rb);
    let x = fx * l0 * compliance + l0 * sx;
    let z = (fz * l0 - 0.5 * w * l0 * l0) * compliance + l0 * sz;
    let cross = -(l0 / fx) * (a + b) / ((ra + rb) * ra * rb);
    let flex = Matrix2::new(
        l0 * compliance + (l0 / fx) * (sx - gd),
        cross,
        cross,
        l0 * compliance + (l0 / fx) * gd,
    );
    (x, z, flex)
}

/// Initial (fx, fz) for a cable of unstrained length l0 spanning (x, z).
fn catenary_start(l0: f64, x: f64, z: f64, compliance: f64, w: f64) -> (f64, f64) {
    let chord = x.hypot(z);
    let mut best = (f64::NAN, f64::NAN, f64::INFINITY);
    let mut consider = |fx: f64, fz: f64| {
        if fx.is_finite() && fz.is_finite() && fx > 0.0 {
            let (cx, cz, _) = catenary(fx, fz, l0, compliance, w);
            let r = (cx - x).hypot(cz - z);
            if r < best.2 {
                best = (fx, fz, r);
            }
        }
    };
    if compliance > 0.0 && chord > l0 {
        let t = (chord - l0) / (l0 * compliance);
        consider(t * x / chord, t * z / chord + 0.5 * w * l0);
    }
    if w > 0.0 {
        let ratio = (l0 * l0 - z * z) / (x * x);
        let lambda = if ratio > 1.0 {
            (3.0 * (ratio - 1.0)).sqrt().max(1e-3)
        } else {
            0.2
        };
        consider(
            w * x / (2.0 * lambda),
            0.5 * w * (z * lambda.cosh() / lambda.sinh() + l0),
        );
        // A taut start along the chord, carrying half the weight at each end.
        consider(10.0 * w * l0, 10.0 * w * l0 * z / x.max(1e-12) + 0.5 * w * l0);
    }
    (best.0, best.1)
}

/// (fx, fz) of a cable of unstrained length `l0` spanning (x, z): damped Newton with the
/// analytic flexibility. Returns (fx, fz, converged). A massless cable no longer than its
/// chord is slack: (0, 0, true).
pub fn solve_catenary(l0: f64, x: f64, z: f64, compliance: f64, w: f64, start: Option<(f64, f64)>) -> (f64, f64, bool) {
    let chord = x.hypot(z);
    if w == 0.0 && chord <= l0 {
        return (0.0, 0.0, true);
    }
    let tol = CLOSURE_TOL * (1.0 + l0);
    let (mut fx, mut fz) = match start {
        Some((fx, fz)) if fx > 0.0 && fx.is_finite() && fz.is_finite() => (fx, fz),
        _ => catenary_start(l0, x, z, compliance, w),
    };
    if !(fx > 0.0) {
        return (fx, fz, false);
    }
    let (cx, cz, mut flex) = catenary(fx, fz, l0, compliance, w);
    let mut r = Vector2::new(cx - x, cz - z);
    for _ in 0..CATENARY_ITERATIONS {
        let norm = r.norm();
        if norm <= 0.01 * tol {
            break;
        }
        let Some(step) = flex.lu().solve(&(-r)) else { break };
        let mut alpha = 1.0;
        if fx + step.x <= 0.1 * fx {
            alpha = 0.9 * fx / -step.x;
        }
        let mut accepted = false;
        for _ in 0..HALVINGS {
            let (tx, tz) = (fx + alpha * step.x, fz + alpha * step.y);
            let (cx, cz, f) = catenary(tx, tz, l0, compliance, w);
            let trial = Vector2::new(cx - x, cz - z);
            if trial.norm() < norm {
                (fx, fz, flex, r) = (tx, tz, f, trial);
                accepted = true;
                break;
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (fx, fz, r.norm() <= tol)
}

/// Given the tension t at the platform end, the angle β of the force there (above the
/// horizontal) and the unstrained length L0 of a cable spanning (x, z): Newton on (β, L0).
/// Returns (fx, fz, L0, β, converged).
fn solve_catenary_ik(
    t: f64,
    x: f64,
    z: f64,
    compliance: f64,
    w: f64,
    start: Option<(f64, f64)>,
) -> (f64, f64, f64, f64, bool) {
    let direct = newton_catenary_ik(t, x, z, compliance, w, start);
    if direct.4 || w == 0.0 {
        return direct;
    }
    // Continuation in the weight from the straight cable, for heavy sag from a cold start.
    let mut state = None;
    let mut last = direct;
    for k in 1..=HOMOTOPY_STEPS {
        last = newton_catenary_ik(t, x, z, compliance, w * k as f64 / HOMOTOPY_STEPS as f64, state);
        if !last.4 {
            return (last.0, last.1, last.2, last.3, false);
        }
        state = Some((last.3, last.2));
    }
    last
}

const HOMOTOPY_STEPS: usize = 16;

fn newton_catenary_ik(
    t: f64,
    x: f64,
    z: f64,
    compliance: f64,
    w: f64,
    start: Option<(f64, f64)>,
) -> (f64, f64, f64, f64, bool) {
    let chord = x.hypot(z);
    let (mut beta, mut l0) = start.unwrap_or((z.atan2(x), chord / (1.0 + t * compliance)));
    let eval = |beta: f64, l0: f64| {
        let (fx, v0) = (t * beta.cos(), t * beta.sin());
        let fz = v0 + w * l0;
        let (cx, cz, flex) = catenary(fx, fz, l0, compliance, w);
        let ra = (1.0 + (fz / fx).powi(2)).sqrt();
        // Columns: ∂/∂β (fx' = −v0, v0' = fx) and ∂/∂L0 at fixed (fx, v0).
        let jac = Matrix2::new(
            -v0 * flex[(0, 0)] + fx * flex[(0, 1)],
            fx * compliance + 1.0 / ra,
            -v0 * flex[(1, 0)] + fx * flex[(1, 1)],
            fz * compliance + (fz / fx) / ra,
        );
        (Vector2::new(cx - x, cz - z), jac, fx, fz)
    };
    let tol = CLOSURE_TOL * (1.0 + chord);
    let limit = std::f64::consts::FRAC_PI_2 * 0.999;
    let (mut r, mut jac, mut fx, mut fz) = eval(beta, l0);
    for _ in 0..CATENARY_ITERATIONS {
        let norm = r.norm();
        if norm <= 0.01 * tol {
            break;
        }
        let Some(step) = jac.lu().solve(&(-r)) else { break };
        let mut alpha = 1.0;
        let mut accepted = false;
        for _ in 0..HALVINGS {
            let tb = (beta + alpha * step.x).clamp(-limit, limit);
            let tl = l0 + alpha * step.y;
            if tl > 0.0 {
                let trial = eval(tb, tl);
                if trial.0.norm() < norm {
                    (beta, l0) = (tb, tl);
                    (r, jac, fx, fz) = trial;
                    accepted = true;
                    break;
                }
            }
            alpha *= 0.5;
        }
        if !accepted {
            break;
        }
    }
    (fx, fz, l0, beta, r.norm() <= tol)
}

// ---------------------------------------------------------------------------------------------
// Robot functions

/// [r]×, the matrix of r × ·.
fn skew(r: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -r.z, r.y, r.z, 0.0, -r.x, -r.y, r.x, 0.0)
}

/// A cable counts as taut for the Jacobian when l ≥ L0·(1 − TAUT_RTOL), so that the Newton
/// step from a state with just-slack cables still sees their axial stiffness.
const TAUT_RTOL: f64 = 1e-6;
const EQUILIBRIUM_HALVINGS: usize = 40;
const FIXED_POINT_ITERATIONS: usize = 100;
const FIXED_POINT_TOL: f64 = 1e-14;

impl Robot {
    /// The robot's cable properties (None: rigid and massless).
    pub fn cables(&self) -> Option<&crate::cables::Cables> {
        self.spec().cables.as_ref()
    }
    /// EA of cable i (inf for rigid cables).
    pub fn axial_stiffness(&self, i: usize) -> f64 {
        self.cables().map_or(f64::INFINITY, |c| c.axial_stiffness[i])
    }
    /// ρ of cable i (0 for rigid cables).
    pub fn linear_mass(&self, i: usize) -> f64 {
        self.cables().map_or(0.0, |c| c.linear_mass[i])
    }
    fn weight_per_length(&self, i: usize) -> f64 {
        self.linear_mass(i) * self.gravity()
    }
    fn compliance(&self, i: usize) -> f64 {
        1.0 / self.axial_stiffness(i)
    }

    /// Checks that `kind` and `model` go together and that the cables have what `kind` needs;
    /// `equilibrium`: for the FK, which needs cables that stretch or sag.
    fn check_cable_kind(&self, kind: CableKind, model: CableModel, equilibrium: bool) -> Result<()> {
        match kind {
            CableKind::Rigid if equilibrium => Err(CdprError::invalid(
                "cable",
                "rigid cables have no equilibrium of their own: use forward_kinematics",
            )),
            CableKind::Rigid => Ok(()),
            CableKind::Elastic => {
                if let Some(i) = (0..self.n_cables()).find(|&i| !self.axial_stiffness(i).is_finite()) {
                    return Err(CdprError::entry(
                        "cables.axial_stiffness",
                        i,
                        "cable='elastic' needs a finite axial stiffness (give the robot cables=Cables(axial_stiffness=EA, ...))",
                    ));
                }
                Ok(())
            }
            CableKind::Sagging => {
                if model == CableModel::Pulley && self.has_pulleys() {
                    return Err(CdprError::invalid(
                        "model",
                        "cable='sagging' is for the point model only (model='point')",
                    ));
                }
                let w_up = self.gravity();
                if !(w_up > 0.0) {
                    return Err(CdprError::invalid("gravity", "cable='sagging' needs gravity > 0"));
                }
                if let Some(i) =
                    (0..self.n_cables()).find(|&i| !self.axial_stiffness(i).is_finite() && !(self.linear_mass(i) > 0.0))
                {
                    return Err(CdprError::entry(
                        "cables",
                        i,
                        "cable='sagging' needs a finite axial_stiffness or a linear_mass > 0",
                    ));
                }
                Ok(())
            }
        }
    }

    /// Horizontal unit vector from platform point e towards frame anchor a, the horizontal
    /// distance X and the rise Z. Planar robots: the plane itself is the cable's plane.
    fn cable_plane(
        &self,
        e: &Vector3<f64>,
        a: &Vector3<f64>,
        i: usize,
    ) -> Result<(Vector3<f64>, Vector3<f64>, f64, f64)> {
        let mut up = Vector3::zeros();
        up[self.motion().vertical_axis()] = 1.0;
        let d = a - e;
        let z = d.dot(&up);
        let horizontal = d - up * z;
        let x = horizontal.norm();
        if !(x > 1e-12 * (1.0 + z.abs())) {
            return Err(CdprError::entry(
                "pose",
                i,
                "cable='sagging': the cable is vertical, so its plane is undefined",
            ));
        }
        Ok((horizontal / x, up, x, z))
    }

    /// The cables' state at pose `q` with unstrained lengths `l0`: tensions, forces on the
    /// platform, and the per-cable force gradients ∂f/∂e, into `ws`. Sagging cables start from
    /// the workspace's previous (fx, fz). Returns whether every catenary converged.
    pub fn cable_state_mut(
        &self,
        q: &[f64],
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
    ) -> Result<bool> {
        check_vector("unstrained_lengths", l0, self.n_cables())?;
        if let Some(i) = l0.iter().position(|l| !(*l > 0.0)) {
            return Err(CdprError::entry(
                "unstrained_lengths",
                i,
                format!("must be > 0, got {}", l0[i]),
            ));
        }
        self.check_cable_kind(kind, model, true)?;
        let pose = Pose::from_coordinates(self.motion(), q)?;
        self.state_at(&pose, l0, kind, model, ws)
    }

    fn state_at(
        &self,
        pose: &Pose,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
    ) -> Result<bool> {
        let model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        self.inverse_kinematics_pose(pose, model, &mut ws.data)?;
        let mut all = true;
        for i in 0..self.n_cables() {
            let exit = ws.data.platform_exits[i];
            ws.arms[i] = exit - pose.position;
            match kind {
                CableKind::Rigid => unreachable!("checked"),
                CableKind::Elastic => {
                    let (l, u, free) = (ws.data.lengths[i], ws.data.directions[i], ws.data.free_lengths[i]);
                    let ea = self.axial_stiffness(i);
                    let t = if l > l0[i] { ea * (l - l0[i]) / l0[i] } else { 0.0 };
                    ws.tensions[i] = t;
                    ws.forces[i] = u * t;
                    let uu = u * u.transpose();
                    ws.gradients[i] = if l >= l0[i] * (1.0 - TAUT_RTOL) {
                        -uu * (ea / l0[i]) - (Matrix3::identity() - uu) * (t / free)
                    } else {
                        Matrix3::zeros()
                    };
                }
                CableKind::Sagging => {
                    let a = self.frame_anchors()[i];
                    let (h, up, x, z) = self.cable_plane(&exit, &a, i)?;
                    let (c, w) = (self.compliance(i), self.weight_per_length(i));
                    let start = ws.warm[i].then_some((ws.fx[i], ws.fz[i]));
                    let (fx, fz, ok) = solve_catenary(l0[i], x, z, c, w, start);
                    all &= ok;
                    ws.warm[i] = ok && fx > 0.0;
                    ws.fx[i] = fx;
                    ws.fz[i] = fz;
                    let f = h * fx + up * (fz - w * l0[i]);
                    ws.forces[i] = f;
                    ws.tensions[i] = f.norm();
                    ws.gradients[i] = if fx > 0.0 {
                        let (_, _, flex) = catenary(fx, fz, l0[i], c, w);
                        let k = flex.try_inverse().unwrap_or_else(Matrix2::zeros);
                        let basis = nalgebra::Matrix3x2::from_columns(&[h, up]);
                        let p = Matrix3::identity() - up * up.transpose() - h * h.transpose();
                        -basis * k * basis.transpose() - p * (fx / x)
                    } else {
                        Matrix3::zeros()
                    };
                }
            }
        }
        Ok(all)
    }

    /// Σ [f_i; r_i × f_i] of the state in `ws` (all six rows).
    fn cable_wrench6(&self, ws: &CableWorkspace) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for i in 0..self.n_cables() {
            let (f, r) = (ws.forces[i], ws.arms[i]);
            let m = r.cross(&f);
            w += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        }
        w
    }

    /// The cables' stiffness (6 × 6) of the state in `ws`: δW = −K·δx, δx = [δp; δθ].
    fn cable_stiffness6(&self, ws: &CableWorkspace) -> Matrix6<f64> {
        let mut k = Matrix6::zeros();
        for i in 0..self.n_cables() {
            let (g, r, f) = (ws.gradients[i], skew(&ws.arms[i]), skew(&ws.forces[i]));
            // δf = G·(δp − [r]×δθ); δ(r × f) = [f]×[r]×δθ + [r]×δf.
            let blocks = [g, -g * r, r * g, -r * g * r + f * r];
            for (b, (row, col)) in blocks.iter().zip([(0, 0), (0, 3), (3, 0), (3, 3)]) {
                let mut view = k.fixed_view_mut::<3, 3>(row, col);
                view -= b;
            }
        }
        k
    }

    /// Stiffness of gravity's moment when the centre of mass is off the origin: the wrench
    /// balance r = W_cables − w changes by −(K_cables − K_g)·δx, K_g = [0 0; 0 [m·g]×[R·c]×].
    fn gravity_stiffness6(&self, pose: &Pose) -> Matrix6<f64> {
        let mut k = Matrix6::zeros();
        let c = pose.rotation * self.centre_of_mass();
        let mg = self.gravity_vector() * self.mass();
        k.fixed_view_mut::<3, 3>(3, 3).copy_from(&(skew(&mg) * skew(&c)));
        k
    }

    /// The 6 × 6 mass matrix in δx = [δp; δθ] at `pose`: [m·I, −m[c]×; m[c]×, I_w − m[c]×²].
    pub fn mass_matrix6(&self, pose: &Pose) -> Matrix6<f64> {
        let c = skew(&(pose.rotation * self.centre_of_mass()));
        let m = self.mass();
        let iw = pose.rotation * self.inertia() * pose.rotation.transpose();
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&(Matrix3::identity() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-c * m));
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(c * m));
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(iw - c * c * m));
        out
    }

    /// The unstrained lengths L0 that hold pose `q` in static equilibrium (with the external
    /// wrench `external`, motion rows): tensions by `method` on the structure matrix of the
    /// directions in which the cables pull (chords; sagging: the tangents at the platform,
    /// found by a fixed point), then L0 per cable. Results in `ws.unstrained`, `ws.tensions`
    /// and `ws.forces`.
    pub fn unstrained_lengths_mut(
        &self,
        q: &[f64],
        kind: CableKind,
        model: CableModel,
        method: Method,
        external: Option<&[f64]>,
        ws: &mut CableWorkspace,
    ) -> Result<UnstrainedReport> {
        self.check_cable_kind(kind, model, false)?;
        let (n, dof) = (self.n_cables(), self.dof());
        let pose = Pose::from_coordinates(self.motion(), q)?;
        let mut wrench = [0.0; 6];
        let wrench = &mut wrench[..dof];
        self.static_wrench(q, external, wrench)?;
        let model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        self.inverse_kinematics_pose(&pose, model, &mut ws.data)?;
        self.fill_structure_matrix(&mut ws.data)?;
        for i in 0..n {
            ws.arms[i] = ws.data.platform_exits[i] - pose.position;
        }
        let mut report = distribute(
            &ws.data.structure,
            wrench,
            self.tension_min(),
            self.tension_max(),
            method,
            None,
            &mut ws.tension_ws,
            &mut ws.tensions,
        )?;
        if kind != CableKind::Sagging {
            for i in 0..n {
                let t = ws.tensions[i];
                ws.forces[i] = ws.data.directions[i] * t;
                ws.unstrained[i] = match kind {
                    CableKind::Elastic => ws.data.lengths[i] / (1.0 + t / self.axial_stiffness(i)),
                    _ => ws.data.lengths[i],
                };
            }
            return Ok(UnstrainedReport {
                feasible: report.feasible,
                iterations: report.iterations,
                residual: report.residual,
            });
        }
        // Sagging: directions → tensions → catenaries → directions, to a fixed point.
        for i in 0..n {
            ws.forces[i] = ws.data.directions[i];
            ws.warm[i] = false;
        }
        let mut iterations = 0;
        let mut catenaries_ok = true;
        let mut fixed = false;
        while iterations < FIXED_POINT_ITERATIONS {
            iterations += 1;
            let mut change = 0.0f64;
            catenaries_ok = true;
            for i in 0..n {
                let t = ws.tensions[i];
                if !(t > 0.0) {
                    return Err(CdprError::entry(
                        "tensions",
                        i,
                        "cable='sagging' needs a positive tension at the platform end (raise tension_limits[0])",
                    ));
                }
                let e = ws.data.platform_exits[i];
                let (h, up, x, z) = self.cable_plane(&e, &self.frame_anchors()[i], i)?;
                let (c, w) = (self.compliance(i), self.weight_per_length(i));
                let start = ws.warm[i].then_some((ws.beta[i], ws.unstrained[i]));
                let (fx, fz, l0, beta, ok) = solve_catenary_ik(t, x, z, c, w, start);
                catenaries_ok &= ok;
                ws.warm[i] = ok;
                ws.beta[i] = beta;
                ws.fx[i] = fx;
                ws.fz[i] = fz;
                ws.unstrained[i] = l0;
                let u = (h * fx + up * (fz - w * l0)) / t;
                change = change.max((u - ws.forces[i]).norm());
                ws.forces[i] = u;
            }
            if change <= FIXED_POINT_TOL && iterations > 1 {
                fixed = true;
                break;
            }
            for i in 0..n {
                let u = ws.forces[i];
                let m = ws.arms[i].cross(&u);
                let column = [u.x, u.y, u.z, m.x, m.y, m.z];
                for (row, &index) in self.motion().coordinates().iter().enumerate() {
                    ws.structure[(row, i)] = column[index];
                }
            }
            report = distribute(
                &ws.structure,
                wrench,
                self.tension_min(),
                self.tension_max(),
                method,
                None,
                &mut ws.tension_ws,
                &mut ws.tensions,
            )?;
        }
        for i in 0..n {
            ws.forces[i] *= ws.tensions[i];
        }
        for i in 0..n {
            ws.warm[i] = false; // beta/L0 are not an (fx, fz) warm start for the FK
        }
        let w6 = self.cable_wrench6(ws);
        let residual = self
            .motion()
            .coordinates()
            .iter()
            .zip(wrench.iter())
            .map(|(&k, &w)| (w6[k] - w).powi(2))
            .sum::<f64>()
            .sqrt();
        let scale = 1.0 + self.mass() * self.gravity().abs() + ws.tensions.iter().sum::<f64>();
        Ok(UnstrainedReport {
            feasible: report.feasible && catenaries_ok && fixed && residual <= 1e-10 * scale,
            iterations,
            residual,
        })
    }

    /// Wrench balance r = W_cables − w (motion rows) at `pose`; returns (‖r‖, catenaries ok).
    fn balance(
        &self,
        pose: &Pose,
        q: &[f64],
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        external: Option<&[f64]>,
        ws: &mut CableWorkspace,
        r: &mut [f64; 6],
    ) -> Result<(f64, bool)> {
        let ok = self.state_at(pose, l0, kind, model, ws)?;
        let dof = self.dof();
        let mut w = [0.0; 6];
        self.static_wrench(q, external, &mut w[..dof])?;
        let w6 = self.cable_wrench6(ws);
        let mut norm = 0.0;
        for (row, &k) in self.motion().coordinates().iter().enumerate() {
            r[row] = w6[k] - w[row];
            norm += r[row] * r[row];
        }
        Ok((norm.sqrt(), ok))
    }

    /// The pose where cables of unstrained lengths `l0` hold the platform (static equilibrium,
    /// with the external wrench `external`): damped Newton on the pose with the analytic
    /// stiffness as Jacobian, from `guess` or from the rigid FK of `l0`. Writes the pose to
    /// `q_out`; the tensions and forces stay in `ws`. Sagging cables: each step solves every
    /// catenary for its (fx, fz) (nested Newton, warm-started).
    pub fn equilibrium_mut(
        &self,
        l0: &[f64],
        kind: CableKind,
        model: CableModel,
        guess: Option<&[f64]>,
        external: Option<&[f64]>,
        options: &EquilibriumOptions,
        ws: &mut CableWorkspace,
        q_out: &mut [f64],
    ) -> Result<EquilibriumReport> {
        let (n, dof, motion) = (self.n_cables(), self.dof(), self.motion());
        check_vector("unstrained_lengths", l0, n)?;
        if let Some(i) = l0.iter().position(|l| !(*l > 0.0)) {
            return Err(CdprError::entry(
                "unstrained_lengths",
                i,
                format!("must be > 0, got {}", l0[i]),
            ));
        }
        check_length("q_out", q_out, dof)?;
        if let Some(e) = external {
            check_vector("wrench", e, dof)?;
        }
        if !(options.tolerance.is_finite() && options.tolerance > 0.0) {
            return Err(CdprError::invalid(
                "tol",
                format!("must be finite and > 0, got {}", options.tolerance),
            ));
        }
        self.check_cable_kind(kind, model, true)?;
        let rigid_model = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        let mut q = [0.0; 6];
        match guess {
            Some(g) => {
                check_vector("guess", g, dof)?;
                q[..dof].copy_from_slice(g);
            }
            None => {
                let fk = FkOptions {
                    max_residual: f64::INFINITY,
                    ..FkOptions::default()
                };
                self.forward_kinematics_mut(l0, rigid_model, None, &fk, &mut ws.data, &mut q[..dof])?;
                ws.reset_warm_start();
            }
        }
        let external_norm = external.map_or(0.0, |e| e.iter().map(|v| v * v).sum::<f64>().sqrt());
        let base_scale = 1.0 + self.mass() * self.gravity().abs() + external_norm;
        // Rounding floor: a pose known to ε·L moves a cable's force by ε·L·EA/L0 ≈ ε·EA.
        let floor = 64.0
            * f64::EPSILON
            * (0..n)
                .map(|i| self.axial_stiffness(i))
                .filter(|ea| ea.is_finite())
                .sum::<f64>();
        let tolerance = |ws: &CableWorkspace| {
            let sum = ws.tensions.iter().sum::<f64>();
            (options.tolerance * (base_scale + sum)).max(floor + 64.0 * f64::EPSILON * sum)
        };
        let step_limit = 0.2 * l0.iter().fold(f64::INFINITY, |m, &l| m.min(l));

        let mut r = [0.0; 6];
        let mut pose = Pose::from_coordinates(motion, &q[..dof])?;
        let mut start = self.balance(&pose, &q[..dof], l0, kind, model, external, ws, &mut r);
        // A guess where fewer than dof cables are taut gives no Newton step: start from the
        // rigid FK of L0 instead.
        let slack_start = match &start {
            Ok(_) => ws.gradients.iter().filter(|g| g.abs().max() > 0.0).count() < dof,
            Err(_) => true,
        };
        if guess.is_some() && slack_start {
            let fk = FkOptions {
                max_residual: f64::INFINITY,
                ..FkOptions::default()
            };
            self.forward_kinematics_mut(l0, rigid_model, None, &fk, &mut ws.data, &mut q[..dof])?;
            ws.reset_warm_start();
            pose = Pose::from_coordinates(motion, &q[..dof])?;
            start = self.balance(&pose, &q[..dof], l0, kind, model, external, ws, &mut r);
        }
        let (mut norm, mut ok) = start?;
        let mut iterations = 0;
        while iterations < options.max_iterations && !(ok && norm <= 1e-3 * tolerance(ws)) {
            iterations += 1;
            // Jacobian of r in q: −(K_cables − K_g)·T, T = ∂x/∂q.
            let k6 = self.cable_stiffness6(ws) - self.gravity_stiffness6(&pose);
            let mut t6 = Matrix6::identity();
            if motion == Motion::R3T3 {
                t6.fixed_view_mut::<3, 3>(3, 3)
                    .copy_from(&angular_velocity_map(&pose.angles));
            }
            let kt = k6 * t6;
            let idx = motion.coordinates();
            let mut a = Matrix6::identity();
            let mut rhs = Vector6::zeros();
            for (row, &ki) in idx.iter().enumerate() {
                for (col, &kj) in idx.iter().enumerate() {
                    a[(row, col)] = kt[(ki, kj)];
                }
                rhs[row] = r[row];
            }
            let step = match a.lu().solve(&rhs) {
                Some(s) if s.iter().all(|v| v.is_finite()) => s,
                _ => {
                    let scale = (0..dof).fold(0.0f64, |m, i| m.max(a[(i, i)].abs())).max(1e-300);
                    let mut reg = a;
                    for i in 0..dof {
                        reg[(i, i)] += 1e-8 * scale;
                    }
                    match reg.lu().solve(&rhs) {
                        Some(s) => s,
                        None => break,
                    }
                }
            };
            // δq with r + J·δq = 0, J = −K·T: δq = (K·T)⁻¹·r. Keep steps modest.
            let mut alpha = 1.0f64;
            let (mut position, mut angle) = (0.0f64, 0.0f64);
            for (row, &k) in idx.iter().enumerate() {
                if k < 3 {
                    position += step[row] * step[row];
                } else {
                    angle = angle.max(step[row].abs());
                }
            }
            alpha = alpha
                .min(step_limit / position.sqrt().max(1e-300))
                .min(0.5 / angle.max(1e-300));
            let mut accepted = false;
            let mut trial_q = [0.0; 6];
            for _ in 0..EQUILIBRIUM_HALVINGS {
                for j in 0..dof {
                    trial_q[j] = q[j] + alpha * step[j];
                }
                let trial_pose = Pose::from_coordinates(motion, &trial_q[..dof])?;
                let mut trial_r = [0.0; 6];
                match self.balance(
                    &trial_pose,
                    &trial_q[..dof],
                    l0,
                    kind,
                    model,
                    external,
                    ws,
                    &mut trial_r,
                ) {
                    Ok((trial_norm, trial_ok)) if trial_ok && (trial_norm < norm || !ok) => {
                        q = trial_q;
                        pose = trial_pose;
                        r = trial_r;
                        norm = trial_norm;
                        ok = trial_ok;
                        accepted = true;
                        break;
                    }
                    Ok(_)
                    | Err(
                        CdprError::ZeroLengthCable { .. } | CdprError::Pulley { .. } | CdprError::InvalidEntry { .. },
                    ) => {}
                    Err(e) => return Err(e),
                }
                alpha *= 0.5;
            }
            if !accepted {
                // Restore the state of the current pose (the trials overwrote it).
                let (n0, o0) = self.balance(&pose, &q[..dof], l0, kind, model, external, ws, &mut r)?;
                norm = n0;
                ok = o0;
                break;
            }
        }
        wrap_pose_angles(motion, &mut q[..dof]);
        let converged = ok && norm <= tolerance(ws);
        if !converged && guess.is_some() {
            // The guess led Newton into a stall (e.g. cables gone slack): once more from the
            // rigid FK of L0; keep whichever ends with the smaller residual.
            let mut cold = [0.0; 6];
            let again = self.equilibrium_mut(l0, kind, model, None, external, options, ws, &mut cold[..dof])?;
            if again.converged || again.residual < norm {
                q_out.copy_from_slice(&cold[..dof]);
                return Ok(EquilibriumReport {
                    iterations: iterations + again.iterations,
                    ..again
                });
            }
            let pose = Pose::from_coordinates(motion, &q[..dof])?;
            self.balance(&pose, &q[..dof], l0, kind, model, external, ws, &mut r)?;
        }
        q_out.copy_from_slice(&q[..dof]);
        Ok(EquilibriumReport {
            converged,
            iterations,
            residual: norm,
        })
    }

    /// The stiffness K (dof × dof, row-major into `out`) of the cables at pose `q` carrying the
    /// platform-end `tensions`: δW = −K·δx with δx = [δp; δθ] in the motion's coordinates,
    /// including the geometric term. The unstrained lengths are those that give `tensions`.
    pub fn stiffness_matrix_mut(
        &self,
        q: &[f64],
        tensions: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
        out: &mut [f64],
    ) -> Result<()> {
        let dof = self.dof();
        let k6 = self.stiffness6_from_tensions(q, tensions, kind, model, ws)?;
        check_length("out", out, dof * dof)?;
        let idx = self.motion().coordinates();
        for (row, &ki) in idx.iter().enumerate() {
            for (col, &kj) in idx.iter().enumerate() {
                out[row * dof + col] = k6[(ki, kj)];
            }
        }
        Ok(())
    }

    fn stiffness6_from_tensions(
        &self,
        q: &[f64],
        tensions: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
    ) -> Result<Matrix6<f64>> {
        let n = self.n_cables();
        check_vector("tensions", tensions, n)?;
        if let Some(i) = tensions.iter().position(|t| *t < 0.0) {
            return Err(CdprError::entry(
                "tensions",
                i,
                format!("must be ≥ 0, got {}", tensions[i]),
            ));
        }
        self.check_cable_kind(kind, model, true)?;
        let pose = Pose::from_coordinates(self.motion(), q)?;
        let mut l0 = [0.0; 64];
        if n > l0.len() {
            return Err(CdprError::invalid("tensions", "at most 64 cables"));
        }
        let point = if kind == CableKind::Sagging {
            CableModel::Point
        } else {
            model
        };
        self.inverse_kinematics_pose(&pose, point, &mut ws.data)?;
        for i in 0..n {
            l0[i] = match kind {
                CableKind::Sagging => {
                    if !(tensions[i] > 0.0) {
                        return Err(CdprError::entry("tensions", i, "cable='sagging' needs tensions > 0"));
                    }
                    let e = ws.data.platform_exits[i];
                    let (_, _, x, z) = self.cable_plane(&e, &self.frame_anchors()[i], i)?;
                    let (fx, fz, l0, _, ok) =
                        solve_catenary_ik(tensions[i], x, z, self.compliance(i), self.weight_per_length(i), None);
                    if !ok {
                        return Err(CdprError::entry(
                            "tensions",
                            i,
                            format!(
                                "no sagging cable carries the tension {} N over the span (X, Z) = ({x}, {z}) m",
                                tensions[i]
                            ),
                        ));
                    }
                    ws.fx[i] = fx;
                    ws.fz[i] = fz;
                    ws.warm[i] = true;
                    l0
                }
                _ => ws.data.lengths[i] / (1.0 + tensions[i] / self.axial_stiffness(i)),
            };
        }
        self.state_at(&pose, &l0[..n], kind, model, ws)?;
        Ok(self.cable_stiffness6(ws))
    }

    /// Natural frequencies (Hz, ascending, into `out` of length dof) of small motions about
    /// pose `q` with the cables carrying `tensions`: K v = ω² M v, with K the cables' stiffness
    /// plus gravity's (centre of mass off the origin), symmetrised, and M the mass matrix.
    /// An unstable mode (ω² < 0) gives NaN.
    pub fn natural_frequencies_mut(
        &self,
        q: &[f64],
        tensions: &[f64],
        kind: CableKind,
        model: CableModel,
        ws: &mut CableWorkspace,
        out: &mut [f64],
    ) -> Result<()> {
        let dof = self.dof();
        check_length("out", out, dof)?;
        let k6 = self.stiffness6_from_tensions(q, tensions, kind, model, ws)?;
        let pose = Pose::from_coordinates(self.motion(), q)?;
        let k6 = k6 - self.gravity_stiffness6(&pose);
        let m6 = self.mass_matrix6(&pose);
        let idx = self.motion().coordinates();
        let mut k = Matrix6::identity();
        let mut m = Matrix6::identity();
        for (row, &ki) in idx.iter().enumerate() {
            for (col, &kj) in idx.iter().enumerate() {
                k[(row, col)] = 0.5 * (k6[(ki, kj)] + k6[(kj, ki)]);
                m[(row, col)] = m6[(ki, kj)];
            }
        }
        let chol = m.cholesky().ok_or_else(|| {
            CdprError::invalid(
                "inertia",
                "the mass matrix is singular: give the platform an inertia for its rotations",
            )
        })?;
        let l_inv = chol.l().try_inverse().expect("a Cholesky factor is invertible");
        let c = l_inv * k * l_inv.transpose();
        let c = (c + c.transpose()) * 0.5;
        // Only the dof × dof block is the problem (the padding is the identity).
        let block = DMatrix::from_fn(dof, dof, |r, col| c[(r, col)]);
        let values = block.symmetric_eigenvalues();
        let mut lambdas = [0.0; 6];
        for (slot, v) in lambdas.iter_mut().zip(values.iter()) {
            *slot = *v;
        }
        let lambdas = &mut lambdas[..dof];
        lambdas.sort_by(|a, b| a.total_cmp(b));
        for (o, &l) in out.iter_mut().zip(lambdas.iter()) {
            *o = if l >= 0.0 {
                l.sqrt() / (2.0 * std::f64::consts::PI)
            } else {
                f64::NAN
            };
        }
        Ok(())
    }

    /// The cable wrench Σ [f_i; r_i × f_i] (motion rows, into `out`) of the state in `ws`.
    pub fn cable_wrench_of(&self, ws: &CableWorkspace, out: &mut [f64]) -> Result<()> {
        check_length("out", out, self.dof())?;
        let w6 = self.cable_wrench6(ws);
        for (slot, &k) in out.iter_mut().zip(self.motion().coordinates()) {
            *slot = w6[k];
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flexibility_matches_finite_differences() {
        for &(fx, fz, l0, c, w) in &[
            (50.0, 30.0, 5.0, 1e-5, 2.0),
            (3.0, -1.0, 2.0, 1e-3, 1.5),
            (100.0, 400.0, 7.0, 0.0, 1.0),
            (10.0, 1e-6, 1.0, 1e-4, 1e-9),
        ] {
            let (_, _, flex) = catenary(fx, fz, l0, c, w);
            let h = 1e-6 * (fx.abs() + fz.abs());
            let (xp, zp, _) = catenary(fx + h, fz, l0, c, w);
            let (xm, zm, _) = catenary(fx - h, fz, l0, c, w);
            let (xq, zq, _) = catenary(fx, fz + h, l0, c, w);
            let (xn, zn, _) = catenary(fx, fz - h, l0, c, w);
            let fd = Matrix2::new(
                (xp - xm) / (2.0 * h),
                (xq - xn) / (2.0 * h),
                (zp - zm) / (2.0 * h),
                (zq - zn) / (2.0 * h),
            );
            assert!((fd - flex).abs().max() <= 1e-6 * flex.abs().max(), "{fd} vs {flex}");
        }
    }

    #[test]
    fn solve_catenary_closes_the_span() {
        let (l0, x, z, c, w) = (10.2, 8.0, 6.0, 1e-6, 3.0);
        let (fx, fz, ok) = solve_catenary(l0, x, z, c, w, None);
        assert!(ok);
        let (cx, cz, _) = catenary(fx, fz, l0, c, w);
        assert!((cx - x).abs() < 1e-10 && (cz - z).abs() < 1e-10);
    }
}
