//! The exact stiffness of elastic cables over swivel pulleys (`model="pulley"`).
//!
//! A small platform motion δx = [δp; δθ] moves a cable's exit points in three ways: rigidly with
//! the platform (the platform exit), by sliding along the cable where it leaves a pulley, and by
//! the turn of a swivel pulley about its axis. Sliding moves an exit point along u, which changes
//! neither u nor the moment (it is along the force). Planar (fixed) pulleys only slide, so the
//! rigid-exit gradient of `state.rs` is exact for them. A swivel turn δψ moves the exit point
//! t = a + r·(û + n) by A·m·δψ, with A = r·(1 + cos θ) = (t − a)·û and m = k × û the normal of the
//! pulley's plane. The swivel angles follow from keeping the cable in both planes, u·m_f = 0 and
//! u·m_p = 0; to first order (δm_f = −û_f·δψ_f, δm_p = δθ × m_p − û_p·δψ_p):
//!
//!   (A_f/L − u·û_f)·δψ_f − (A_p·s/L)·δψ_p = m_fᵀ·δt_p,rigid / L
//!   (A_f·s/L)·δψ_f − (A_p/L + u·û_p)·δψ_p = m_pᵀ·δt_p,rigid / L − (m_p × u)·δθ
//!
//! with s = m_f·m_p, L the free length and δt_p,rigid = δp + δθ × r = [I, −[r]×]·δx. The length
//! is stationary in the swivel angles (frictionless swivels balance), so δl = −[u; r × u]ᵀ·δx as
//! before; the force and moment gain
//!
//!   ΔF = (t/L)·(A_f·m_f·c_fᵀ − A_p·m_p·c_pᵀ),   ΔM = [r]×·ΔF − A_p·[f]×·m_p·c_pᵀ,
//!
//! where δψ = cᵀ·δx. The test `pulley_stiffness_matches_finite_differences` checks the sum
//! against central differences of the cable wrench.

use nalgebra::{Matrix2, Matrix3x6, Matrix6, RowVector6, Vector3};

use super::skew;
use crate::data::Data;
use crate::kinematics::pulley::swivel_radial;
use crate::model::{FramePulleys, PlatformPulleys, Robot};
use crate::pose::Pose;

/// [v; r × v]ᵀ: the row that maps δx to v·(δp + δθ × r).
fn rigid_row(v: &Vector3<f64>, r: &Vector3<f64>) -> RowVector6<f64> {
    let m = r.cross(v);
    RowVector6::new(v.x, v.y, v.z, m.x, m.y, m.z)
}

impl Robot {
    /// The swivel pulleys' part of cable i's stiffness (6 × 6, δW = −K·δx) for the pulley-model
    /// state in `data` with tension `t`; zero without swivel pulleys.
    pub(super) fn swivel_stiffness(&self, pose: &Pose, data: &Data, i: usize, t: f64) -> Matrix6<f64> {
        let Some(FramePulleys::Swivel { axis, .. }) = self.frame_pulleys() else {
            return Matrix6::zeros();
        };
        if !(t > 0.0) {
            return Matrix6::zeros();
        }
        let kf = axis[i] / axis[i].norm();
        let (tf, tp, u, len) = (
            data.frame_exits[i],
            data.platform_exits[i],
            data.directions[i],
            data.free_lengths[i],
        );
        let uf = swivel_radial(&kf, data.frame_swivel[i]);
        let mf = kf.cross(&uf);
        let af = (tf - self.frame_anchors()[i]).dot(&uf);
        let r = tp - pose.position;
        let b1 = rigid_row(&mf, &r) / len;
        let (cf, cp, ap, mp) = match self.platform_pulleys() {
            Some(PlatformPulleys::Swivel { axis: pa, .. }) => {
                let kp = pose.rotation * pa[i];
                let kp = kp / kp.norm();
                let up = swivel_radial(&kp, data.platform_swivel[i]);
                let mp = kp.cross(&up);
                let ap = (tp - self.platform_point(pose, i)).dot(&up);
                let s = mf.dot(&mp);
                let mut b2 = rigid_row(&mp, &r) / len;
                let mu = mp.cross(&u);
                for k in 0..3 {
                    b2[3 + k] -= mu[k];
                }
                let m = Matrix2::new(
                    af / len - u.dot(&uf),
                    -ap * s / len,
                    af * s / len,
                    -(ap / len + u.dot(&up)),
                );
                let Some(inv) = m.try_inverse() else {
                    return Matrix6::zeros();
                };
                let cf = b1 * inv[(0, 0)] + b2 * inv[(0, 1)];
                let cp = b1 * inv[(1, 0)] + b2 * inv[(1, 1)];
                (cf, cp, ap, mp)
            }
            _ => {
                let d = af / len - u.dot(&uf);
                if d == 0.0 {
                    return Matrix6::zeros();
                }
                (b1 / d, RowVector6::zeros(), 0.0, Vector3::zeros())
            }
        };
        let df: Matrix3x6<f64> = (mf * cf * af - mp * cp * ap) * (t / len);
        let dm: Matrix3x6<f64> = skew(&r) * df - skew(&(u * t)) * mp * cp * ap;
        let mut k = Matrix6::zeros();
        k.fixed_view_mut::<3, 6>(0, 0).copy_from(&(-df));
        k.fixed_view_mut::<3, 6>(3, 0).copy_from(&(-dm));
        k
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cables::{CableKind, CableWorkspace};
    use crate::kinematics::CableModel;
    use crate::presets::{self, Design};

    /// The swivel term is what the finite-difference test of `tests/pulley_cables.rs` sees: on
    /// the spatial presets it is far above that test's 1e-7 (the rigid-exit formula alone fails it),
    /// and on the planar ones (fixed pulleys) it is zero.
    #[test]
    fn the_swivel_term_matters_on_swivels_only() {
        for (design, planar, q) in [
            (Design::Conventional, false, vec![0.03, -0.02, 0.32, 0.2]),
            (Design::Reflective, false, vec![0.03, -0.02, 0.32, 0.2]),
            (Design::Reflective, true, vec![0.03, 0.27]),
        ] {
            let base = if planar {
                presets::seed_planar(design)
            } else {
                presets::seed_spatial(design)
            };
            let mut spec = base.spec().clone();
            spec.cables = Some(crate::Cables::uniform(base.n_cables(), 300.0, 0.0));
            let robot = Robot::new(spec).unwrap();
            let t: Vec<f64> = (0..robot.n_cables()).map(|i| 2.0 + 0.7 * i as f64).collect();
            let mut ws = CableWorkspace::new(&robot);
            let dof = robot.dof();
            let mut k = vec![0.0; dof * dof];
            robot
                .stiffness_matrix_mut(&q, &t, CableKind::Elastic, CableModel::Pulley, &mut ws, &mut k)
                .unwrap();
            let scale = k.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let swivel: Matrix6<f64> = ws.swivel.iter().sum();
            let idx = robot.motion().coordinates();
            let size = idx
                .iter()
                .flat_map(|&r| idx.iter().map(move |&c| swivel[(r, c)].abs()))
                .fold(0.0, f64::max)
                / scale;
            if planar {
                assert_eq!(size, 0.0);
            } else {
                assert!(size > 1e-5, "{design:?}: swivel term {size:e} of max |K|");
            }
        }
    }
}
