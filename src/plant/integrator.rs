//! Classic RK4 at the plant step, and the largest step at which it stays stable on stiff cables.

/// |h·λ| below which RK4 is stable for an eigenvalue λ on the imaginary axis or the negative real
/// axis (there the boundary is at 2√2 ≈ 2.83 and 2.785).
pub const RK4_UNDAMPED_LIMIT: f64 = 2.78;
/// |h·λ| below which RK4 is stable for every λ in the left half-plane (the boundary comes
/// closest to the origin, at ≈ 2.62, about 120° from the positive real axis).
pub const RK4_DAMPED_LIMIT: f64 = 2.6;

/// Stage offsets and weights of classic RK4.
pub const STAGE_OFFSET: [f64; 4] = [0.0, 0.5, 0.5, 1.0];
pub const STAGE_WEIGHT: [f64; 4] = [1.0, 2.0, 2.0, 1.0];

/// Preallocated stage buffers for a state of `len` values.
#[derive(Clone, Debug)]
pub struct Rk4 {
    /// Stage derivatives k1..k4.
    pub k: [Vec<f64>; 4],
    /// The stage state y + c·h·k.
    pub stage: Vec<f64>,
    /// The state at the start of a `Plant::step`, restored when the step fails.
    pub backup: Vec<f64>,
}

impl Rk4 {
    pub fn new(len: usize) -> Rk4 {
        Rk4 {
            k: [vec![0.0; len], vec![0.0; len], vec![0.0; len], vec![0.0; len]],
            stage: vec![0.0; len],
            backup: vec![0.0; len],
        }
    }

    /// y ← y + h/6·(k1 + 2k2 + 2k3 + k4).
    pub fn advance(&self, y: &mut [f64], h: f64) {
        for (i, yi) in y.iter_mut().enumerate() {
            let sum: f64 = (0..4).map(|s| STAGE_WEIGHT[s] * self.k[s][i]).sum();
            *yi += h / 6.0 * sum;
        }
    }
}

/// A bound on the largest |λ| of a mechanical system λ²·M + λ·D + K with D, K symmetric positive
/// semidefinite: for an eigenvector x, λ² + d·λ + k = 0 with d = x*Dx/x*Mx ≤ ρ_D and
/// k = x*Kx/x*Mx ≤ ρ_K, so |λ| ≤ ρ_D/2 + √(ρ_D²/4 + ρ_K).
pub fn eigenvalue_bound(rho_stiffness: f64, rho_damping: f64) -> f64 {
    0.5 * rho_damping + (0.25 * rho_damping * rho_damping + rho_stiffness).sqrt()
}

/// The largest stable RK4 step for eigenvalues bounded by `bound` (1/s), damped or not.
pub fn largest_stable_step(bound: f64, damped: bool) -> f64 {
    let limit = if damped { RK4_DAMPED_LIMIT } else { RK4_UNDAMPED_LIMIT };
    if bound > 0.0 {
        limit / bound
    } else {
        f64::INFINITY
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |R(z)| of RK4's stability polynomial at z = x + iy.
    fn amplification(x: f64, y: f64) -> f64 {
        // R(z) = 1 + z + z²/2 + z³/6 + z⁴/24, by Horner in complex arithmetic.
        let coefficients = [1.0 / 24.0, 1.0 / 6.0, 0.5, 1.0, 1.0];
        let (mut re, mut im) = (0.0, 0.0);
        for c in coefficients {
            let (r, i) = (re * x - im * y + c, re * y + im * x);
            re = r;
            im = i;
        }
        (re * re + im * im).sqrt()
    }

    #[test]
    fn the_limits_are_inside_rk4s_stability_region() {
        assert!(amplification(0.0, RK4_UNDAMPED_LIMIT) <= 1.0);
        assert!(amplification(-RK4_UNDAMPED_LIMIT, 0.0) <= 1.0);
        assert!(amplification(0.0, 2.9) > 1.0);
        for k in 0..=1000 {
            let angle = std::f64::consts::FRAC_PI_2 * (1.0 + k as f64 / 1000.0);
            let (s, c) = angle.sin_cos();
            assert!(
                amplification(RK4_DAMPED_LIMIT * c, RK4_DAMPED_LIMIT * s) <= 1.0,
                "angle {angle}"
            );
        }
    }

    #[test]
    fn the_bound_is_the_oscillators_frequency() {
        // λ² + 2ζω·λ + ω² = 0: |λ| = ω when ζ < 1, and the bound holds.
        let (omega, zeta) = (100.0_f64, 0.3);
        assert!(eigenvalue_bound(omega * omega, 0.0) == omega);
        assert!(eigenvalue_bound(omega * omega, 2.0 * zeta * omega) >= omega);
        // Overdamped: the fast root is ζω + ω√(ζ² − 1).
        let zeta = 3.0;
        let fast = zeta * omega + omega * (zeta * zeta - 1.0_f64).sqrt();
        let bound = eigenvalue_bound(omega * omega, 2.0 * zeta * omega);
        assert!(bound >= fast && bound < 1.1 * fast, "{bound} {fast}");
    }
}
