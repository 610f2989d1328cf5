//! Irvine's elastic catenary in the cable's vertical plane: the closure of one cable, its
//! flexibility, and the per-cable solves (state at given L0; L0 at given tension).
// `!(x > 0.0)` is meant: it rejects NaN too.
#![allow(
    clippy::needless_range_loop,
    clippy::too_many_arguments,
    clippy::neg_cmp_op_on_partial_ord
)]

use nalgebra::{Matrix2, Vector2};

/// Closure tolerance of one catenary, metres per (1 + L0).
pub(super) const CLOSURE_TOL: f64 = 1e-11;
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

/// A residual r, its Jacobian and what else the evaluation gives.
type Evaluation<X> = (Vector2<f64>, Matrix2<f64>, X);

/// Damped Newton on two unknowns from `u` with its evaluation `at`: the step δ = −J⁻¹·r from
/// the length `first(u, δ)`, halved (at most [`HALVINGS`] times) until `trial(u, δ, α)` gives
/// a point (None: not admissible) of smaller ‖r‖. Stops once ‖r‖ ≤ 0.01·`tol`, at a singular J,
/// when no trial is accepted, or after [`CATENARY_ITERATIONS`]; returns the last point taken.
fn damped_newton2<X>(
    mut u: Vector2<f64>,
    mut at: Evaluation<X>,
    tol: f64,
    first: impl Fn(&Vector2<f64>, &Vector2<f64>) -> f64,
    trial: impl Fn(&Vector2<f64>, &Vector2<f64>, f64) -> Option<(Vector2<f64>, Evaluation<X>)>,
) -> (Vector2<f64>, Evaluation<X>) {
    for _ in 0..CATENARY_ITERATIONS {
        let norm = at.0.norm();
        if norm <= 0.01 * tol {
            break;
        }
        let Some(step) = at.1.lu().solve(&(-at.0)) else { break };
        let mut alpha = first(&u, &step);
        let mut accepted = false;
        for _ in 0..HALVINGS {
            if let Some((trial_u, trial_at)) = trial(&u, &step, alpha) {
                if trial_at.0.norm() < norm {
                    (u, at) = (trial_u, trial_at);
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
    (u, at)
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
    let (fx, fz) = match start {
        Some((fx, fz)) if fx > 0.0 && fx.is_finite() && fz.is_finite() => (fx, fz),
        _ => catenary_start(l0, x, z, compliance, w),
    };
    if !(fx > 0.0) {
        return (fx, fz, false);
    }
    let eval = |u: Vector2<f64>| {
        let (cx, cz, flex) = catenary(u.x, u.y, l0, compliance, w);
        (Vector2::new(cx - x, cz - z), flex, ())
    };
    let start = Vector2::new(fx, fz);
    // The first step keeps at least a tenth of fx.
    let first = |u: &Vector2<f64>, step: &Vector2<f64>| {
        if u.x + step.x <= 0.1 * u.x {
            0.9 * u.x / -step.x
        } else {
            1.0
        }
    };
    let (u, (r, _, ())) = damped_newton2(start, eval(start), tol, first, |u, step, alpha| {
        let trial = Vector2::new(u.x + alpha * step.x, u.y + alpha * step.y);
        Some((trial, eval(trial)))
    });
    (u.x, u.y, r.norm() <= tol)
}

/// Given the tension t at the platform end, the angle β of the force there (above the
/// horizontal) and the unstrained length L0 of a cable spanning (x, z): Newton on (β, L0).
/// Returns (fx, fz, L0, β, converged).
pub(super) fn solve_catenary_ik(
    t: f64,
    x: f64,
    z: f64,
    compliance: f64,
    w: f64,
    start: Option<(f64, f64)>,
) -> (f64, f64, f64, f64, bool) {
    let span = TensionedSpan { t, x, z, compliance };
    let direct = newton_catenary_ik(&span, w, start);
    if direct.4 || w == 0.0 {
        return direct;
    }
    // Continuation in the weight from the straight cable, for heavy sag from a cold start.
    let mut state = None;
    let mut last = direct;
    for k in 1..=HOMOTOPY_STEPS {
        last = newton_catenary_ik(&span, w * k as f64 / HOMOTOPY_STEPS as f64, state);
        if !last.4 {
            return (last.0, last.1, last.2, last.3, false);
        }
        state = Some((last.3, last.2));
    }
    last
}

const HOMOTOPY_STEPS: usize = 16;

/// A cable of `compliance` spanning (x, z) with the tension t at the platform end.
struct TensionedSpan {
    t: f64,
    x: f64,
    z: f64,
    compliance: f64,
}

/// [`solve_catenary_ik`] for the weight per length `w`, without the continuation.
fn newton_catenary_ik(span: &TensionedSpan, w: f64, start: Option<(f64, f64)>) -> (f64, f64, f64, f64, bool) {
    let TensionedSpan { t, x, z, compliance } = *span;
    let chord = x.hypot(z);
    let (beta, l0) = start.unwrap_or((z.atan2(x), chord / (1.0 + t * compliance)));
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
        (Vector2::new(cx - x, cz - z), jac, (fx, fz))
    };
    let tol = CLOSURE_TOL * (1.0 + chord);
    let limit = std::f64::consts::FRAC_PI_2 * 0.999;
    let start = Vector2::new(beta, l0);
    let (u, (r, _, (fx, fz))) = damped_newton2(
        start,
        eval(beta, l0),
        tol,
        |_, _| 1.0,
        |u, step, alpha| {
            let tb = (u.x + alpha * step.x).clamp(-limit, limit);
            let tl = u.y + alpha * step.y;
            (tl > 0.0).then(|| (Vector2::new(tb, tl), eval(tb, tl)))
        },
    );
    (fx, fz, u.y, u.x, r.norm() <= tol)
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
