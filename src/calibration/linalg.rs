//! Cholesky factorisations on preallocated storage through nalgebra's `Cholesky`: a dense
//! p × p one for the reduced system and a stack d × d one (d ≤ 6, in a [f64; 36]) for the pose
//! blocks.

use nalgebra::{Cholesky, DMatrix, DVectorViewMut, Matrix6, Vector6};

/// Relative pivot below which a matrix counts as not positive definite.
const PIVOT_FLOOR: f64 = 1e-14;

/// True when every pivot L_jj of the lower factor `l` (j < d) is finite, positive and
/// L_jj² > PIVOT_FLOOR · A_jj, with A_jj = Σ_k≤j L_jk² the diagonal entry it was taken from.
fn pivots_hold(l: impl Fn(usize, usize) -> f64, d: usize) -> bool {
    (0..d).all(|j| {
        let pivot = l(j, j);
        let original: f64 = (0..=j).map(|k| l(j, k) * l(j, k)).sum();
        pivot.is_finite() && pivot > 0.0 && pivot * pivot > PIVOT_FLOOR * original
    })
}

/// Lower Cholesky factor of `a` in place (the upper triangle is left alone). False when a
/// pivot is not positive (relative to its diagonal entry) or not finite.
pub(crate) fn cholesky(a: &mut DMatrix<f64>) -> bool {
    // Moving the buffer through nalgebra's factorisation and back keeps it allocation-free.
    let matrix = std::mem::replace(a, DMatrix::zeros(0, 0));
    *a = Cholesky::new_unchecked(matrix).unpack_dirty();
    pivots_hold(|i, j| a[(i, j)], a.nrows())
}

/// Solves (L Lᵀ) x = b in place, L from [`cholesky`].
pub(crate) fn cholesky_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    let mut x = DVectorViewMut::from_slice(b, l.nrows());
    l.solve_lower_triangular_unchecked_mut(&mut x);
    l.ad_solve_lower_triangular_unchecked_mut(&mut x);
}

/// Cholesky factor of the leading d × d block of `a` (row-major, stride 6), in place; the
/// buffer then holds the factor of the block padded with the identity, in nalgebra's layout,
/// for [`forward_substitute_small`] and [`cholesky_solve_small`].
pub(crate) fn cholesky_small(a: &mut [f64; 36], d: usize) -> bool {
    let padded = Matrix6::from_fn(|i, j| match (i < d && j < d, i == j) {
        (true, _) => a[i * 6 + j],
        (false, true) => 1.0,
        (false, false) => 0.0,
    });
    let l = Cholesky::new_unchecked(padded).unpack_dirty();
    a.copy_from_slice(l.as_slice());
    pivots_hold(|i, j| l[(i, j)], d)
}

/// Runs `solve` on the factor in `l` and the first d entries of `b` padded with zeros (the
/// identity padding keeps the padded entries zero).
fn solve_padded(l: &[f64; 36], d: usize, b: &mut [f64; 6], solve: impl Fn(&Matrix6<f64>, &mut Vector6<f64>)) {
    let l = Matrix6::from_column_slice(l);
    let mut x = Vector6::from_fn(|i, _| if i < d { b[i] } else { 0.0 });
    solve(&l, &mut x);
    b[..d].copy_from_slice(&x.as_slice()[..d]);
}

/// Solves L z = b in place (the forward half).
pub(crate) fn forward_substitute_small(l: &[f64; 36], d: usize, b: &mut [f64; 6]) {
    solve_padded(l, d, b, |l, x| l.solve_lower_triangular_unchecked_mut(x));
}

/// Solves (L Lᵀ) x = b in place.
pub(crate) fn cholesky_solve_small(l: &[f64; 36], d: usize, b: &mut [f64; 6]) {
    solve_padded(l, d, b, |l, x| {
        l.solve_lower_triangular_unchecked_mut(x);
        l.ad_solve_lower_triangular_unchecked_mut(x);
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_solves_a_positive_definite_system() {
        let m = DMatrix::from_row_slice(3, 3, &[4.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 2.0]);
        let x = [0.3, -1.2, 2.0];
        let b: Vec<f64> = (0..3).map(|i| (0..3).map(|j| m[(i, j)] * x[j]).sum()).collect();
        let mut l = m.clone();
        assert!(cholesky(&mut l));
        let mut y = b.clone();
        cholesky_solve(&l, &mut y);
        for i in 0..3 {
            assert!((y[i] - x[i]).abs() < 1e-14);
        }
        let mut small = [0.0; 36];
        for i in 0..3 {
            for j in 0..3 {
                small[i * 6 + j] = m[(i, j)];
            }
        }
        assert!(cholesky_small(&mut small, 3));
        let mut z = [b[0], b[1], b[2], 0.0, 0.0, 0.0];
        cholesky_solve_small(&small, 3, &mut z);
        for i in 0..3 {
            assert!((z[i] - x[i]).abs() < 1e-14);
        }
        let mut singular = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        assert!(!cholesky(&mut singular));
    }

    #[test]
    fn pose_blocks_that_are_not_positive_definite_are_refused() {
        // Leading 2 × 2 block [[1, 2], [2, 1]] is indefinite (eigenvalues 3 and −1).
        let mut indefinite = [0.0; 36];
        indefinite[0] = 1.0;
        indefinite[1] = 2.0;
        indefinite[6] = 2.0;
        indefinite[7] = 1.0;
        assert!(!cholesky_small(&mut indefinite, 2));
        let mut not_finite = [0.0; 36];
        not_finite[0] = f64::NAN;
        assert!(!cholesky_small(&mut not_finite, 1));
        let mut indefinite_dense = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 1.0]);
        assert!(!cholesky(&mut indefinite_dense));
    }
}
