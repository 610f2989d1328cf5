//! Rigid-platform dynamics: the cable wrench a motion requires (inverse dynamics) and the
//! motion that cable tensions produce (forward dynamics and simulation).
//!
//! Newton–Euler at the centre of mass, with the wrench carried to the platform origin
//! (conventions, "Mass properties"). With c_w = R·c the centre of mass relative to the origin
//! (world axes), its acceleration is a = p̈ + ω̇ × c_w + ω × (ω × c_w), and the wrench (f, τ) at
//! the origin that the platform needs is f = m·(a − g), τ = I_w·ω̇ + ω × I_w·ω + c_w × m·(a − g),
//! with I_w = R·I·Rᵀ (I about the centre of mass), ω = E(φ)·φ̇ and ω̇ = E·φ̈ + Ė·φ̇
//! (E = [`angular_velocity_map`]). With c = 0: m·p̈ = f + m·g, I_w·ω̇ + ω × I_w·ω = τ.
//! Wrenches are in the motion's rows
//! (fx, fy, fz, τx, τy, τz) selected by [`Motion::coordinates`]. Where the motion blocks
//! components (2T, 3T, 1R3T), the mechanism supplies the blocked force and moment rows; they are
//! neither returned nor integrated. Where that mechanism is made of cables (the seed's spatial
//! robot: vertical parallelogram pairs), balancing τx, τy is the tension distribution's job,
//! with the full six-row structure matrix.

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use crate::data::Data;
use crate::error::{check_length, check_result, check_vector, CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::{Motion, Robot};
use crate::pose::{angular_velocity_map, expand_coordinates as expand, rotation_matrix};

/// |cos φy| below this makes E(φ) singular for the 3R3T forward dynamics.
const EULER_SINGULARITY_TOL: f64 = 1e-9;
/// 3R3T: the inertia's smallest eigenvalue must exceed this fraction of its largest.
const INERTIA_RTOL: f64 = 1e-12;

/// Outcome of [`Robot::simulate`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SimulationReport {
    /// RK4 steps taken: (N − 1)·substeps.
    pub steps: usize,
    /// Evaluations of the forward dynamics (4 per step).
    pub evaluations: usize,
}

/// Ė = dE/dt for Euler angles `angles` moving at `rates`, E = [`angular_velocity_map`].
pub fn angular_velocity_map_derivative(angles: &Vector3<f64>, rates: &Vector3<f64>) -> Matrix3<f64> {
    euler_map_derivative(&EulerTrig::new(angles), rates)
}

/// sin and cos of φy and φz, the angles that E(φ) and Ė depend on.
#[derive(Clone, Copy)]
struct EulerTrig {
    sy: f64,
    cy: f64,
    sz: f64,
    cz: f64,
}

impl EulerTrig {
    fn new(angles: &Vector3<f64>) -> EulerTrig {
        let (sy, cy) = angles.y.sin_cos();
        let (sz, cz) = angles.z.sin_cos();
        EulerTrig { sy, cy, sz, cz }
    }

    /// E(φ) of [`angular_velocity_map`]: columns Rz·Ry·x̂, Rz·ŷ, ẑ.
    fn map(&self) -> Matrix3<f64> {
        let EulerTrig { sy, cy, sz, cz } = *self;
        Matrix3::new(cz * cy, -sz, 0.0, sz * cy, cz, 0.0, -sy, 0.0, 1.0)
    }
}

/// Ė from the trigonometric values of the angles and their rates.
fn euler_map_derivative(trig: &EulerTrig, rates: &Vector3<f64>) -> Matrix3<f64> {
    let EulerTrig { sy, cy, sz, cz } = *trig;
    let (dy, dz) = (rates.y, rates.z);
    Matrix3::new(
        -sz * cy * dz - cz * sy * dy,
        -cz * dz,
        0.0,
        cz * cy * dz - sz * sy * dy,
        -sz * dz,
        0.0,
        -cy * dy,
        0.0,
        0.0,
    )
}

/// [c]×, the matrix of c × ·.
fn skew(c: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -c.z, c.y, c.z, 0.0, -c.x, -c.y, c.x, 0.0)
}

/// The terms of the platform's equations of motion at one state (see
/// [`Robot::acceleration_reduced`]).
#[derive(Clone, Copy)]
struct MassTerms {
    mass: f64,
    e: Matrix3<f64>,
    e_dot_rates: Vector3<f64>,
    inertia_world: Matrix3<f64>,
    com: Vector3<f64>,
    bias: (Vector3<f64>, Vector3<f64>),
}

fn split(full: &[f64; 6]) -> (Vector3<f64>, Vector3<f64>) {
    (
        Vector3::new(full[0], full[1], full[2]),
        Vector3::new(full[3], full[4], full[5]),
    )
}

impl Robot {
    /// Gravity acceleration: −gravity along y (planar) or z (spatial).
    pub fn gravity_vector(&self) -> Vector3<f64> {
        let mut g = Vector3::zeros();
        g[self.motion().vertical_axis()] = -self.gravity();
        g
    }

    /// Cable wrench (length dof, the motion's rows) that makes the platform follow (q, q̇, q̈):
    /// w = [m(a − g); I_w ω̇ + ω × I_w ω + c_w × m(a − g)] − F_ext, a = p̈ + ω̇ × c_w + ω × (ω × c_w)
    /// the acceleration of the centre of mass, c_w = R·c. `external` (length dof, motion rows,
    /// moments about the platform origin) acts on the platform. With q̇ = q̈ = 0 this is the static
    /// w = −F_g − F_ext, F_g = [m·g; c_w × m·g], so that A·t = w. Allocates nothing.
    pub fn required_wrench_mut(
        &self,
        q: &[f64],
        velocity: &[f64],
        acceleration: &[f64],
        external: Option<&[f64]>,
        out: &mut [f64],
    ) -> Result<()> {
        let motion = self.motion();
        let dof = motion.dof();
        check_vector("q", q, dof)?;
        check_vector("velocity", velocity, dof)?;
        check_vector("acceleration", acceleration, dof)?;
        if let Some(e) = external {
            check_vector("external", e, dof)?;
        }
        check_length("out", out, dof)?;

        let (_, angles) = split(&expand(motion, q));
        let (_, rates) = split(&expand(motion, velocity));
        let (linear_acc, angular_acc) = split(&expand(motion, acceleration));

        let rotation = rotation_matrix(&angles);
        let e = angular_velocity_map(&angles);
        let omega = e * rates;
        let omega_dot = e * angular_acc + angular_velocity_map_derivative(&angles, &rates) * rates;
        let com = rotation * self.centre_of_mass();
        let com_acc = linear_acc + omega_dot.cross(&com) + omega.cross(&omega.cross(&com));
        let force = (com_acc - self.gravity_vector()) * self.mass();
        let inertia_world = rotation * self.inertia() * rotation.transpose();
        let torque = inertia_world * omega_dot + omega.cross(&(inertia_world * omega)) + com.cross(&force);

        for (row, (&index, slot)) in motion.coordinates().iter().zip(out.iter_mut()).enumerate() {
            let inertial = if index < 3 { force[index] } else { torque[index - 3] };
            *slot = inertial - external.map_or(0.0, |e| e[row]);
        }
        check_result("wrench", out)
    }

    /// Rotational motions need an inertia that can be inverted in their rows.
    pub(crate) fn check_rotational_inertia(&self) -> Result<()> {
        let inertia = self.inertia();
        match self.motion() {
            Motion::T2 | Motion::T3 => Ok(()),
            // R = Rz(φ), so the world (R·I·Rᵀ)_zz is the platform I_zz.
            Motion::R1T2 | Motion::R1T3 => {
                if inertia[(2, 2)] > 0.0 {
                    Ok(())
                } else {
                    Err(CdprError::invalid(
                        "inertia",
                        format!(
                            "motion {} rotates about z but I_zz = {}",
                            self.motion().name(),
                            inertia[(2, 2)]
                        ),
                    ))
                }
            }
            Motion::R3T3 => {
                let eigenvalues = inertia.symmetric_eigenvalues();
                let (lo, hi) = (eigenvalues.min(), eigenvalues.max());
                if hi > 0.0 && lo > INERTIA_RTOL * hi {
                    Ok(())
                } else {
                    Err(CdprError::invalid(
                        "inertia",
                        format!("motion 3R3T needs a positive definite inertia, eigenvalues {lo}..{hi}"),
                    ))
                }
            }
        }
    }

    /// Forward dynamics: q̈ (length dof) under the cable tensions (length n, through the
    /// structure matrix of `model` at q), gravity and `external` (length dof, motion rows).
    /// Solves the equations of [`Robot::required_wrench_mut`] for q̈: the mass matrix couples
    /// translation and rotation when the centre of mass is off the origin (see the body). With
    /// c = 0: p̈ = f/m + g and, for rotations, I_w ω̇ + ω × I_w ω = τ. 3R3T: an error at the Euler
    /// singularity cos φy ≈ 0. Writes the kinematics of q into `data`; allocates nothing except
    /// the message of an invalid-argument error.
    #[allow(clippy::too_many_arguments)]
    pub fn forward_dynamics_mut(
        &self,
        q: &[f64],
        velocity: &[f64],
        tensions: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
        data: &mut Data,
        out: &mut [f64],
    ) -> Result<()> {
        let dof = self.dof();
        data.check(self)?;
        check_vector("q", q, dof)?;
        check_vector("velocity", velocity, dof)?;
        check_vector("tensions", tensions, self.n_cables())?;
        if let Some(e) = external {
            check_vector("external", e, dof)?;
        }
        check_length("out", out, dof)?;
        self.check_rotational_inertia()?;
        self.structure_matrix_mut(q, model, data)?;
        self.acceleration_from_structure(velocity, tensions, external, data, out)?;
        check_result("acceleration", out)
    }

    /// [`Robot::forward_dynamics_mut`] without the argument checks, the kinematics and
    /// structure matrix already in `data`.
    pub(crate) fn acceleration_from_structure(
        &self,
        velocity: &[f64],
        tensions: &[f64],
        external: Option<&[f64]>,
        data: &Data,
        out: &mut [f64],
    ) -> Result<()> {
        let motion = self.motion();
        let mut applied = [0.0; 6];
        let coordinates = motion.coordinates();
        for (row, &index) in coordinates.iter().enumerate() {
            // Row `row` of the column-major dof × n structure matrix.
            let cables: f64 = data.structure.as_slice()[row..]
                .iter()
                .step_by(coordinates.len())
                .zip(tensions)
                .map(|(a, t)| a * t)
                .sum();
            applied[index] = cables + external.map_or(0.0, |e| e[row]);
        }
        let (rates, angles, rotation) = (split(&expand(motion, velocity)).1, data.pose.angles, data.pose.rotation);
        let trig = EulerTrig::new(&angles);
        if motion == Motion::R3T3 && trig.cy.abs() < EULER_SINGULARITY_TOL {
            return Err(CdprError::invalid(
                "q",
                "3R3T pose at the Euler-angle singularity cos φy ≈ 0: E(φ) is not invertible",
            ));
        }
        let mass = self.mass();
        let e = trig.map();
        let e_dot_rates = euler_map_derivative(&trig, &rates) * rates;
        let omega = e * rates;
        let inertia_world = rotation * self.inertia() * rotation.transpose();
        let com = rotation * self.centre_of_mass();
        // k = m·(ω × (ω × c_w) − g); the bias h = [k; ω × I_w·ω + c_w × k] (see below).
        let k = (omega.cross(&omega.cross(&com)) - self.gravity_vector()) * mass;
        let bias = (k, omega.cross(&(inertia_world * omega)) + com.cross(&k));
        if motion == Motion::R3T3 {
            return self.acceleration_3r3t(&applied, bias, &trig, &rotation, &com, &e_dot_rates, out);
        }
        let terms = MassTerms {
            mass,
            e,
            e_dot_rates,
            inertia_world,
            com,
            bias,
        };
        self.acceleration_reduced(&applied, &terms, out)
    }

    /// The 3R3T solve of M·(p̈; ω̇) = W − h (M and h of [`Robot::acceleration_reduced`]) by its
    /// blocks: the force rows give p̈ = b_f/m + c_w × ω̇, and the moment rows then read
    /// c_w × b_f + I_w·ω̇ = b_τ, so ω̇ = R·I⁻¹·Rᵀ·(b_τ − c_w × b_f), with (b_f; b_τ) = W − h.
    /// Then φ̈ = E⁻¹·(ω̇ − Ė·φ̇), E⁻¹ in closed form (its determinant is cos φy).
    #[allow(clippy::too_many_arguments)]
    fn acceleration_3r3t(
        &self,
        applied: &[f64; 6],
        bias: (Vector3<f64>, Vector3<f64>),
        trig: &EulerTrig,
        rotation: &Matrix3<f64>,
        com: &Vector3<f64>,
        e_dot_rates: &Vector3<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        let (force, torque) = split(applied);
        let (b_force, b_torque) = (force - bias.0, torque - bias.1);
        let inverse = self
            .inertia()
            .try_inverse()
            .ok_or_else(|| CdprError::invalid("inertia", "the mass matrix is singular at this pose"))?;
        let omega_dot = rotation * (inverse * (rotation.transpose() * (b_torque - com.cross(&b_force))));
        let linear = b_force / self.mass() + com.cross(&omega_dot);
        let w = omega_dot - e_dot_rates;
        let EulerTrig { sy, cy, sz, cz } = *trig;
        let ax = (cz * w.x + sz * w.y) / cy;
        out[..6].copy_from_slice(&[linear.x, linear.y, linear.z, ax, cz * w.y - sz * w.x, w.z + sy * ax]);
        Ok(())
    }

    /// The general solve of every motion: in (p̈, ω̇), with c_w = R·c, C = [c_w]× and
    /// k = m·(ω × (ω × c_w) − g), the equations of `required_wrench_mut` read M·(p̈; ω̇) = W − h
    /// with
    ///   M = [m·1, −m·C; m·C, I_w − m·C²] (the inertia about the origin in the lower block),
    ///   h = [k; ω × I_w·ω + c_w × k].
    /// With ω̇ = E·φ̈ + Ė·φ̇ and J = diag(1, E): (M·J)·q̈ = W − h − M·(0; Ė·φ̇). The motion keeps
    /// its rows and its columns (the other coordinates do not move; the mechanism supplies
    /// the other rows), solved by LU.
    fn acceleration_reduced(&self, applied: &[f64; 6], terms: &MassTerms, out: &mut [f64]) -> Result<()> {
        let motion = self.motion();
        let MassTerms {
            mass,
            e,
            e_dot_rates,
            inertia_world,
            com,
            bias,
        } = *terms;
        let cross = skew(&com);
        let mut mass_matrix = Matrix6::zeros();
        mass_matrix
            .fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(Matrix3::identity() * mass));
        mass_matrix.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cross * mass));
        mass_matrix.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cross * mass));
        mass_matrix
            .fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(inertia_world - cross * cross * mass));
        let mut bias_vector = Vector6::zeros();
        bias_vector.fixed_rows_mut::<3>(0).copy_from(&bias.0);
        bias_vector.fixed_rows_mut::<3>(3).copy_from(&bias.1);
        let mut velocity_term = Vector6::zeros();
        velocity_term.fixed_rows_mut::<3>(3).copy_from(&e_dot_rates);
        let rhs = Vector6::from_column_slice(applied) - bias_vector - mass_matrix * velocity_term;
        let mut jacobian = Matrix6::identity();
        jacobian.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        let full = mass_matrix * jacobian;
        // The motion's block, padded with the identity to 6 × 6 (no allocation).
        let coordinates = motion.coordinates();
        let mut reduced = Matrix6::identity();
        let mut reduced_rhs = Vector6::zeros();
        for (r, &i) in coordinates.iter().enumerate() {
            for (c, &j) in coordinates.iter().enumerate() {
                reduced[(r, c)] = full[(i, j)];
            }
            reduced_rhs[r] = rhs[i];
        }
        let solution = reduced
            .lu()
            .solve(&reduced_rhs)
            .ok_or_else(|| CdprError::invalid("inertia", "the mass matrix is singular at this pose"))?;
        out[..coordinates.len()].copy_from_slice(&solution.as_slice()[..coordinates.len()]);
        Ok(())
    }

    /// Forward simulation of the platform under prescribed cable tensions.
    ///
    /// `time` holds N ≥ 1 strictly increasing sample times, `tensions` N×n tensions (row-major,
    /// one row per sample, all ≥ 0: cables only pull; the upper limits are not enforced),
    /// `external` a constant wrench (length dof, motion rows). Starting from (q0, v0) at
    /// `time[0]`, each interval `[time_k, time_k+1]` is integrated with `substeps` classic RK4 steps;
    /// the structure matrix of `model` is re-evaluated at every stage. Between samples the
    /// tensions are interpolated linearly (also at the RK4 midpoints): a piecewise-linear profile
    /// is the least a winch controller does between set-points. Its error is the trapezoid bias:
    /// on average h²/12·ẗ over each interval, so tensions sampled from a smooth t*(t) reproduce
    /// their motion to O(h²) in the sample spacing h (RK4 adds O((h/substeps)⁴), far below).
    /// Callers wanting O(h⁴) can pre-correct the samples by −(t_k+1 − 2t_k + t_k−1)/12.
    /// Writes q and q̇ at every sample into `out_q` and `out_v` (N×dof, row-major; row 0 is the
    /// initial state). Allocates one [`Data`] and one tension row at the start, nothing per step.
    /// On an error mid-run (e.g. a cable of zero length, the 3R3T Euler singularity) the rows
    /// after the failing interval are left untouched.
    #[allow(clippy::too_many_arguments)]
    pub fn simulate(
        &self,
        q0: &[f64],
        v0: &[f64],
        time: &[f64],
        tensions: &[f64],
        model: CableModel,
        external: Option<&[f64]>,
        substeps: usize,
        out_q: &mut [f64],
        out_v: &mut [f64],
    ) -> Result<SimulationReport> {
        let dof = self.dof();
        let n = self.n_cables();
        let samples = time.len();
        check_vector("q0", q0, dof)?;
        check_vector("v0", v0, dof)?;
        if samples == 0 {
            return Err(CdprError::invalid("time", "needs at least one sample"));
        }
        check_vector("time", time, samples)?;
        if let Some(k) = time.windows(2).position(|w| w[1] <= w[0]) {
            return Err(CdprError::invalid(
                "time",
                format!(
                    "must be strictly increasing: time[{}] = {} ≥ time[{}] = {}",
                    k,
                    time[k],
                    k + 1,
                    time[k + 1]
                ),
            ));
        }
        check_vector("tensions", tensions, samples * n)?;
        if let Some(k) = tensions.iter().position(|&t| t < 0.0) {
            return Err(CdprError::invalid(
                "tensions",
                format!(
                    "cables only pull: sample {}, cable {} has {}",
                    k / n,
                    k % n,
                    tensions[k]
                ),
            ));
        }
        if let Some(e) = external {
            check_vector("external", e, dof)?;
        }
        if substeps == 0 {
            return Err(CdprError::invalid("substeps", "must be at least 1"));
        }
        check_length("out_q", out_q, samples * dof)?;
        check_length("out_v", out_v, samples * dof)?;
        self.check_rotational_inertia()?;

        let mut data = self.data();
        let mut tension = vec![0.0; n];
        let (mut q, mut v) = ([0.0; 6], [0.0; 6]);
        q[..dof].copy_from_slice(q0);
        v[..dof].copy_from_slice(v0);
        out_q[..dof].copy_from_slice(q0);
        out_v[..dof].copy_from_slice(v0);

        // Stage derivatives (q̇, q̈) and the stage state.
        let (mut kq, mut kv) = ([[0.0; 6]; 4], [[0.0; 6]; 4]);
        let (mut qs, mut vs) = ([0.0; 6], [0.0; 6]);
        const STAGE_OFFSET: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
        const STAGE_WEIGHT: [f64; 4] = [1.0, 2.0, 2.0, 1.0];
        for k in 0..samples - 1 {
            let h = (time[k + 1] - time[k]) / substeps as f64;
            let (row_a, row_b) = (&tensions[k * n..(k + 1) * n], &tensions[(k + 1) * n..(k + 2) * n]);
            for step in 0..substeps {
                for stage in 0..4 {
                    if stage == 0 {
                        qs = q;
                        vs = v;
                    } else {
                        let c = STAGE_OFFSET[stage] * h;
                        for i in 0..dof {
                            qs[i] = q[i] + c * kq[stage - 1][i];
                            vs[i] = v[i] + c * kv[stage - 1][i];
                        }
                    }
                    // Fraction of the sample interval at this stage.
                    let alpha = (step as f64 + STAGE_OFFSET[stage]) / substeps as f64;
                    for ((t, &a), &b) in tension.iter_mut().zip(row_a).zip(row_b) {
                        *t = (1.0 - alpha) * a + alpha * b;
                    }
                    kq[stage][..dof].copy_from_slice(&vs[..dof]);
                    self.structure_matrix_mut(&qs[..dof], model, &mut data)?;
                    self.acceleration_from_structure(&vs[..dof], &tension, external, &data, &mut kv[stage][..dof])?;
                }
                for i in 0..dof {
                    let (mut dq, mut dv) = (0.0, 0.0);
                    for stage in 0..4 {
                        dq += STAGE_WEIGHT[stage] * kq[stage][i];
                        dv += STAGE_WEIGHT[stage] * kv[stage][i];
                    }
                    q[i] += h / 6.0 * dq;
                    v[i] += h / 6.0 * dv;
                }
            }
            out_q[(k + 1) * dof..(k + 2) * dof].copy_from_slice(&q[..dof]);
            out_v[(k + 1) * dof..(k + 2) * dof].copy_from_slice(&v[..dof]);
        }
        let steps = (samples - 1) * substeps;
        Ok(SimulationReport {
            steps,
            evaluations: 4 * steps,
        })
    }
}

#[cfg(test)]
mod tests;
