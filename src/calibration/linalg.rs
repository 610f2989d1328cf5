//! In-place Cholesky factorisations (no allocation): a dense p × p one for the reduced system
//! and a stack d × d one (d ≤ 6, row-major in a [f64; 36]) for the pose blocks.
//! Hand-written: nalgebra 0.35's triangular solves on slice-backed or strided views (needed to
//! stay allocation-free) returned wrong solutions and corrupted the heap here; with these,
//! `calibrate` in benches/calibration.rs takes 10.3 ms at K = 40 and 165 ms at K = 1000.

use nalgebra::DMatrix;

/// Relative pivot below which a matrix counts as not positive definite.
const PIVOT_FLOOR: f64 = 1e-14;

/// Lower Cholesky factor of `a` in place (the upper triangle is left alone). False when a
/// pivot is not positive (relative to its diagonal entry) or not finite.
pub(crate) fn cholesky(a: &mut DMatrix<f64>) -> bool {
    let p = a.nrows();
    for j in 0..p {
        let original = a[(j, j)];
        let mut diagonal = original;
        for k in 0..j {
            diagonal -= a[(j, k)] * a[(j, k)];
        }
        if !(diagonal.is_finite() && diagonal > PIVOT_FLOOR * original.abs() && diagonal > 0.0) {
            return false;
        }
        let pivot = diagonal.sqrt();
        a[(j, j)] = pivot;
        for i in j + 1..p {
            let mut value = a[(i, j)];
            for k in 0..j {
                value -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = value / pivot;
        }
    }
    true
}

/// Solves (L Lᵀ) x = b in place, L from [`cholesky`].
pub(crate) fn cholesky_solve(l: &DMatrix<f64>, b: &mut [f64]) {
    let p = l.nrows();
    for i in 0..p {
        let mut value = b[i];
        for k in 0..i {
            value -= l[(i, k)] * b[k];
        }
        b[i] = value / l[(i, i)];
    }
    for i in (0..p).rev() {
        let mut value = b[i];
        for k in i + 1..p {
            value -= l[(k, i)] * b[k];
        }
        b[i] = value / l[(i, i)];
    }
}

/// Lower Cholesky factor of the leading d × d block of `a` (row-major, stride 6), in place.
pub(crate) fn cholesky_small(a: &mut [f64; 36], d: usize) -> bool {
    for j in 0..d {
        let original = a[j * 6 + j];
        let mut diagonal = original;
        for k in 0..j {
            diagonal -= a[j * 6 + k] * a[j * 6 + k];
        }
        if !(diagonal.is_finite() && diagonal > PIVOT_FLOOR * original.abs() && diagonal > 0.0) {
            return false;
        }
        let pivot = diagonal.sqrt();
        a[j * 6 + j] = pivot;
        for i in j + 1..d {
            let mut value = a[i * 6 + j];
            for k in 0..j {
                value -= a[i * 6 + k] * a[j * 6 + k];
            }
            a[i * 6 + j] = value / pivot;
        }
    }
    true
}

/// Solves L z = b in place (the forward half).
pub(crate) fn forward_substitute_small(l: &[f64; 36], d: usize, b: &mut [f64; 6]) {
    for i in 0..d {
        let mut value = b[i];
        for k in 0..i {
            value -= l[i * 6 + k] * b[k];
        }
        b[i] = value / l[i * 6 + i];
    }
}

/// Solves (L Lᵀ) x = b in place.
pub(crate) fn cholesky_solve_small(l: &[f64; 36], d: usize, b: &mut [f64; 6]) {
    forward_substitute_small(l, d, b);
    for i in (0..d).rev() {
        let mut value = b[i];
        for k in i + 1..d {
            value -= l[k * 6 + i] * b[k];
        }
        b[i] = value / l[i * 6 + i];
    }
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
}
