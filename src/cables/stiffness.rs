//! Stiffness of the cables (δW = −K·δx, with the geometric term), gravity's stiffness, the
//! mass matrix and the natural frequencies.
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3};

use super::catenary::solve_catenary_ik;
use super::{skew, CableKind, CableWorkspace};
use crate::error::{check_length, check_vector, CdprError, Result};
use crate::kinematics::CableModel;
use crate::model::Robot;
use crate::model::STACK_CABLES;
use crate::pose::Pose;

impl Robot {
    /// The cables' stiffness (6 × 6) of the state in `ws`: δW = −K·δx, δx = [δp; δθ].
    pub(super) fn cable_stiffness6(&self, ws: &CableWorkspace) -> Matrix6<f64> {
        let mut k = Matrix6::zeros();
        for i in 0..self.n_cables() {
            add_cable_stiffness(&mut k, &ws.gradients[i], &ws.arms[i], &ws.forces[i]);
        }
        if ws.swivel_used {
            for s in &ws.swivel {
                k += s;
            }
        }
        k
    }

    /// Stiffness of gravity's moment when the centre of mass is off the origin: the wrench
    /// balance r = W_cables − w changes by −(K_cables − K_g)·δx, K_g = [0 0; 0 [m·g]×[R·c]×].
    pub(super) fn gravity_stiffness6(&self, pose: &Pose) -> Matrix6<f64> {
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
        let k = self.motion_block(&k6);
        for (row, out_row) in out.chunks_exact_mut(dof).enumerate() {
            for (col, o) in out_row.iter_mut().enumerate() {
                *o = k[(row, col)];
            }
        }
        Ok(())
    }

    /// The block of a 6 × 6 matrix in δx = [δp; δθ] on the motion's coordinates, top left,
    /// padded with the identity.
    fn motion_block(&self, full: &Matrix6<f64>) -> Matrix6<f64> {
        let idx = self.motion().coordinates();
        let mut block = Matrix6::identity();
        for (row, &ki) in idx.iter().enumerate() {
            for (col, &kj) in idx.iter().enumerate() {
                block[(row, col)] = full[(ki, kj)];
            }
        }
        block
    }

    pub(super) fn stiffness6_from_tensions(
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
        let mut l0 = [0.0; STACK_CABLES];
        if n > l0.len() {
            return Err(CdprError::invalid(
                "tensions",
                format!("{n} cables: at most STACK_CABLES = {STACK_CABLES} (the stack buffers of the stiffness)"),
            ));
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
        let k = self.motion_block(&k6);
        let k = (k + k.transpose()) * 0.5;
        let m = self.motion_block(&self.mass_matrix6(&pose));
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
}

/// Adds one cable's stiffness to `k`, from its force gradient `g` = ∂f/∂e, arm `arm` and force
/// `force`: δf = G·(δp − [r]×δθ) and δ(r × f) = [f]×[r]×δθ + [r]×δf give
/// K = −[G, −G[r]×; [r]×G, −[r]×G[r]× + [f]×[r]×].
fn add_cable_stiffness(k: &mut Matrix6<f64>, g: &Matrix3<f64>, arm: &Vector3<f64>, force: &Vector3<f64>) {
    let (r, f) = (skew(arm), skew(force));
    let rg = r * g;
    let mut view = k.fixed_view_mut::<3, 3>(0, 0);
    view -= g;
    let mut view = k.fixed_view_mut::<3, 3>(0, 3);
    view += g * r;
    let mut view = k.fixed_view_mut::<3, 3>(3, 0);
    view -= rg;
    let mut view = k.fixed_view_mut::<3, 3>(3, 3);
    view += rg * r - f * r;
}
