//! Feasible cable tensions without a generic QP solver.
//!
//! Given the structure matrix `A` (m × n, n ≥ m), the wrench `w` (m) and per-cable bounds, find
//! `t` with `A·t = w` and `t_min ≤ t ≤ t_max`. Every method works in the null space of `A`:
//! `t = t_p + N·λ` with `t_p = A⁺·w` (Exact: `r + A⁺(w − A·r)`, the solution nearest the
//! reference r) and `N` (n × d) an orthonormal null basis, both from a column-pivoted
//! Householder QR of `Aᵀ` written on the workspace (d = n − rank A). Exact builds `N` only when
//! `t_p` violates a bound.
//!
//! Real-time contract: after [`TensionWorkspace::new`], [`distribute`] allocates nothing on the
//! heap (except the message of a [`TensionError::DimensionMismatch`]), never panics on valid or
//! invalid input, and runs bounded loops.
//!
//! Whatever the method, the returned tensions always lie within `[t_min, t_max]`: a feasible
//! answer is clamped by at most the bound tolerance; an infeasible one is the method's candidate
//! clamped into the bounds, and `residual` says how far `A·t` is from `w`.
#![allow(clippy::needless_range_loop)]

use nalgebra::{Dyn, Matrix, RawStorage};

mod active_set;
mod closed_form;
mod householder;
mod polygon;
#[cfg(test)]
mod tests;

use self::active_set::{DualOutcome, DualWorkspace, NullSpaceBounds};
use self::householder::PivotedQr;
use self::polygon::{Built, PolygonWorkspace};
use crate::names::named_enum;
use crate::scratch::scratch;

/// A bound holds when violated by at most this times `1 + |bound|`: each bound has its own
/// tolerance, so a large (or infinite) `t_max` of one cable never loosens the others' bounds. A
/// clamp by that much moves `A·t` by far less than the equality tolerance.
const BOUND_RTOL: f64 = 1e-12;
/// `A·t = w` holds when `‖A·t − w‖₂ ≤ EQUALITY_RTOL · (1 + ‖w‖∞ + max|A_ij| · ‖t‖₁)`.
const EQUALITY_RTOL: f64 = 1e-10;
/// Singular directions of `A` below this fraction of its largest column norm are dropped.
const RANK_RTOL: f64 = 1e-11;
/// Cables whose null-basis row is shorter than this cannot be moved by the null space.
const NULL_ROW_TINY: f64 = 1e-12;

named_enum! {
    /// Tension distribution method.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
    pub enum Method {
        /// Minimum distance to a reference (minimum norm by default); exact, proves infeasibility.
        #[default]
        Exact => "exact",
        /// Pott et al. 2009: `t = t_m + A⁺(w − A·t_m)`, `t_m` the middle of the bounds.
        ClosedForm => "closed_form",
        /// Pott 2013: closed form, repeatedly fixing the worst violator at its bound.
        ImprovedClosedForm => "improved_closed_form",
        /// Gouttefarde et al. 2015: area centroid of the feasible polygon (n − m = 2 only).
        Centroid => "centroid",
    }
}

/// Outcome of one [`distribute`] call.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TensionReport {
    /// `A·t = w` and the bounds hold (within tolerance) for the returned tensions.
    pub feasible: bool,
    pub method: Method,
    /// Exact: active-set changes of the dual method (1 when d ≤ 2, 0 when `w ∉ range A`);
    /// ClosedForm: 1; ImprovedClosedForm: closed-form passes; Centroid: 1.
    pub iterations: usize,
    /// `‖A·t − w‖₂` of the returned tensions.
    pub residual: f64,
}

/// Why a tension distribution has no answer (invalid input, not infeasibility).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TensionError {
    #[error("dimension mismatch: {0}")]
    DimensionMismatch(String),
    /// Names the input holding a NaN or infinity.
    #[error("{0} contains NaN or infinity")]
    NonFinite(&'static str),
    #[error("cable {cable}: lower tension bound {t_min} exceeds upper bound {t_max}")]
    BoundsOrder { cable: usize, t_min: f64, t_max: f64 },
    #[error("{n} cables cannot balance a {m}-dimensional wrench (need n >= m)")]
    TooFewCables { m: usize, n: usize },
    #[error("the centroid method needs redundancy n - m = 2, got {redundancy}")]
    MethodNeedsRedundancy2 { redundancy: usize },
    /// An infinite upper bound is only supported by the exact method.
    #[error("t_max is infinite: the {method} method needs finite upper bounds (use method 'exact')")]
    InfiniteUpperBound { method: &'static str },
    /// Finite inputs so large that the computation overflows (e.g. a wrench of 1e300 N).
    #[error("the tensions are not finite: the wrench or the bounds are too large (it overflows)")]
    Overflow,
    /// Centroid only: `A` is rank deficient and `w ∈ range A`, so the feasible set is a polytope
    /// of dimension > 2.
    #[error("structure matrix is rank deficient: the centroid method needs a 2-D feasible set")]
    RankDeficient,
}

scratch! {
    /// Preallocated scratch for problems up to (m, n). Reusable across calls of any size ≤ that.
    #[derive(Clone, Debug)]
    pub struct TensionWorkspace;
    /// Scratch for problems up to m = `max_m` wrench rows and n = `max_n` cables.
    pub fn new(max_m, max_n);
    max_m: usize = max_m;
    max_n: usize = max_n;
    // Copy of A, m × n column-major.
    a: Vec<f64> = vec![0.0; max_m * max_n];
    qr: PivotedQr = PivotedQr::new(max_m, max_n);
    cols: Vec<usize> = vec![0; max_n];
    null_basis: Vec<f64> = vec![0.0; max_n * max_n];
    // `lo`, `hi`: the bounds relative to `t_p`, `t_min − t_p` and `t_max − t_p`.
    t_p, lo, hi, target, lam, sub: Vec<f64> = vec![0.0; max_n];
    rhs, w_rem: Vec<f64> = vec![0.0; max_m];
    dual: DualWorkspace = DualWorkspace::new(max_n);
    polygon: PolygonWorkspace = PolygonWorkspace::new(max_n);
    // Tests only: solve every Exact problem with d ≥ 1 by the dual active-set method.
    force_dual: bool = false;
}

impl TensionWorkspace {
    /// The largest wrench dimension m it holds scratch for.
    pub fn max_m(&self) -> usize {
        self.max_m
    }

    /// The largest cable count n it holds scratch for.
    pub fn max_n(&self) -> usize {
        self.max_n
    }
}

/// Computes cable tensions with `method` and writes them into `t_out` (length n).
///
/// `a` is m × n: a `DMatrix` or any dynamically sized nalgebra view (any strides).
/// `reference` (length n) is the point that Exact approaches (None: minimum-norm tensions);
/// the other methods ignore it.
///
/// When infeasible, `t_out` holds the method's candidate clamped into the bounds:
/// Exact — the solution of `A·t = w` nearest to the reference (`t_p + N·Nᵀ(ref − t_p)`);
/// ClosedForm and Centroid — the closed-form tensions; ImprovedClosedForm — its last pass
/// (fixed cables at their bounds). `residual` then tells how far `A·t` is from `w`.
#[allow(clippy::too_many_arguments)]
pub fn distribute<S: RawStorage<f64, Dyn, Dyn>>(
    a: &Matrix<f64, Dyn, Dyn, S>,
    w: &[f64],
    t_min: &[f64],
    t_max: &[f64],
    method: Method,
    reference: Option<&[f64]>,
    ws: &mut TensionWorkspace,
    t_out: &mut [f64],
) -> Result<TensionReport, TensionError> {
    let (m, n) = a.shape();
    let p = Problem { m, n, w, t_min, t_max };
    check_shapes(&p, reference, ws, t_out)?;
    // `Matrix::iter` runs in column-major order, the layout of `ws.a`.
    for (dst, src) in ws.a[..m * n].iter_mut().zip(a.iter()) {
        *dst = *src;
    }
    solve(&p, method, reference, ws, t_out)
}

fn check_shapes(
    p: &Problem<'_>,
    reference: Option<&[f64]>,
    ws: &TensionWorkspace,
    t_out: &[f64],
) -> Result<(), TensionError> {
    let (m, n) = (p.m, p.n);
    if n < m {
        return Err(TensionError::TooFewCables { m, n });
    }
    let lengths = [
        ("w", p.w.len(), m),
        ("t_min", p.t_min.len(), n),
        ("t_max", p.t_max.len(), n),
        ("t_out", t_out.len(), n),
        ("reference", reference.map_or(n, <[f64]>::len), n),
    ];
    for (name, got, expected) in lengths {
        if got != expected {
            return Err(TensionError::DimensionMismatch(format!(
                "{name} has length {got}, expected {expected} for A of {m} x {n}"
            )));
        }
    }
    if m > ws.max_m || n > ws.max_n {
        return Err(TensionError::DimensionMismatch(format!(
            "problem {m} x {n} exceeds the workspace ({} x {})",
            ws.max_m, ws.max_n
        )));
    }
    Ok(())
}

struct Problem<'a> {
    m: usize,
    n: usize,
    w: &'a [f64],
    t_min: &'a [f64],
    t_max: &'a [f64],
}

/// The tolerance of one bound: [`BOUND_RTOL`] relative to the bound (infinite for an infinite one).
pub(super) fn bound_tol(bound: f64) -> f64 {
    BOUND_RTOL * (1.0 + bound.abs())
}

impl Problem<'_> {
    /// `t_i` is below `t_min_i` by more than `scale` times its tolerance.
    fn below(&self, i: usize, t: f64, scale: f64) -> bool {
        t < self.t_min[i] - scale * bound_tol(self.t_min[i])
    }

    /// `t_i` is above `t_max_i` by more than `scale` times its tolerance.
    fn above(&self, i: usize, t: f64, scale: f64) -> bool {
        t > self.t_max[i] + scale * bound_tol(self.t_max[i])
    }
}

/// Validates the inputs (A already in `ws.a`) and solves, with a finite answer or
/// [`TensionError::Overflow`].
fn solve(
    p: &Problem<'_>,
    method: Method,
    reference: Option<&[f64]>,
    ws: &mut TensionWorkspace,
    t_out: &mut [f64],
) -> Result<TensionReport, TensionError> {
    let &Problem { m, n, w, t_min, t_max } = p;
    let finite = |x: &[f64]| x.iter().all(|v| v.is_finite());
    if !finite(&ws.a[..m * n]) {
        return Err(TensionError::NonFinite("A"));
    }
    let inputs = [("w", w), ("t_min", t_min)];
    for (name, x) in inputs {
        if !finite(x) {
            return Err(TensionError::NonFinite(name));
        }
    }
    if reference.is_some_and(|r| !finite(r)) {
        return Err(TensionError::NonFinite("reference"));
    }
    if t_max.iter().any(|v| v.is_nan() || *v == f64::NEG_INFINITY) {
        return Err(TensionError::NonFinite("t_max"));
    }
    // An infinite t_max (Exact only) is used as it is: no finite stand-in, so no tolerance or
    // polygon grows with it.
    if method != Method::Exact && t_max.iter().any(|v| v.is_infinite()) {
        return Err(TensionError::InfiniteUpperBound { method: method.name() });
    }
    for (cable, (&lo, &hi)) in t_min.iter().zip(t_max).enumerate() {
        if lo > hi {
            return Err(TensionError::BoundsOrder {
                cable,
                t_min: lo,
                t_max: hi,
            });
        }
    }
    if method == Method::Centroid && n - m != 2 {
        return Err(TensionError::MethodNeedsRedundancy2 { redundancy: n - m });
    }
    let (claimed, iterations) = match method {
        Method::Exact => exact(ws, p, reference, t_out),
        Method::ClosedForm => closed_form::closed_form(ws, p, t_out),
        Method::ImprovedClosedForm => closed_form::improved_closed_form(ws, p, t_out),
        Method::Centroid => centroid(ws, p, t_out)?,
    };
    let report = finish(ws, p, t_out, claimed, method, iterations);
    if !report.residual.is_finite() || t_out.iter().any(|t| !t.is_finite()) {
        return Err(TensionError::Overflow);
    }
    Ok(report)
}

/// Clamps `t` into the bounds and decides feasibility from the returned tensions themselves.
fn finish(
    ws: &TensionWorkspace,
    p: &Problem<'_>,
    t: &mut [f64],
    claimed: bool,
    method: Method,
    iterations: usize,
) -> TensionReport {
    let mut feasible = claimed;
    for i in 0..p.n {
        let (lo, hi) = (p.t_min[i], p.t_max[i]);
        if !t[i].is_finite() {
            t[i] = if hi.is_finite() { 0.5 * (lo + hi) } else { lo };
            feasible = false;
        }
        if p.below(i, t[i], 1.0) || p.above(i, t[i], 1.0) {
            feasible = false;
        }
        t[i] = t[i].clamp(lo, hi);
    }
    let residual = residual_norm(&ws.a, p.m, p.n, &t[..p.n], p.w);
    let feasible = feasible && residual <= equality_tol(&ws.a, p.m, p.n, &t[..p.n], p.w);
    TensionReport {
        feasible,
        method,
        iterations,
        residual,
    }
}

/// `‖A·t − w‖₂`, A m × n column-major. Rows in blocks of 8, each summed over the columns in
/// order: the same sums as row by row, read down the columns.
fn residual_norm(a: &[f64], m: usize, n: usize, t: &[f64], w: &[f64]) -> f64 {
    const BLOCK: usize = 8;
    let (mut scale, mut sum) = (0.0_f64, 0.0_f64);
    for start in (0..m).step_by(BLOCK) {
        let rows = (m - start).min(BLOCK);
        let mut r = [0.0; BLOCK];
        for (ri, wi) in r[..rows].iter_mut().zip(&w[start..start + rows]) {
            *ri = -wi;
        }
        for (j, &tj) in t[..n].iter().enumerate() {
            let column = &a[j * m + start..j * m + start + rows];
            for (ri, aij) in r[..rows].iter_mut().zip(column) {
                *ri += aij * tj;
            }
        }
        for &v in &r[..rows] {
            // LAPACK's dnrm2 update: ‖r‖ = scale·√sum without overflow (entries of 1e200 give a
            // finite norm, not inf).
            let a = v.abs();
            if a > scale {
                sum = 1.0 + sum * (scale / a).powi(2);
                scale = a;
            } else if a > 0.0 {
                sum += (a / scale).powi(2);
            } else if a.is_nan() {
                return f64::NAN;
            }
        }
    }
    scale * sum.sqrt()
}

fn equality_tol(a: &[f64], m: usize, n: usize, t: &[f64], w: &[f64]) -> f64 {
    let a_max = a[..m * n].iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let w_max = w.iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let t_sum: f64 = t.iter().map(|v| v.abs()).sum();
    EQUALITY_RTOL * (1.0 + w_max + a_max * t_sum)
}

/// Null-space decomposition of the full problem: `t_p`, `N`, `lo`/`hi`. Returns
/// (d, w ∈ range A).
fn decompose(ws: &mut TensionWorkspace, p: &Problem<'_>) -> (usize, bool) {
    let (m, n) = (p.m, p.n);
    for (j, c) in ws.cols[..n].iter_mut().enumerate() {
        *c = j;
    }
    let rank = ws.qr.factor(&ws.a, m, &ws.cols[..n], RANK_RTOL);
    ws.qr.solve_min_norm(p.w, &mut ws.t_p[..n]);
    let d = ws.qr.null_basis(&mut ws.null_basis[..n * (n - rank)]);
    for i in 0..n {
        ws.lo[i] = p.t_min[i] - ws.t_p[i];
        ws.hi[i] = p.t_max[i] - ws.t_p[i];
    }
    let consistent = residual_norm(&ws.a, m, n, &ws.t_p[..n], p.w) <= equality_tol(&ws.a, m, n, &ws.t_p[..n], p.w);
    (d, consistent)
}

/// `ws.lam[..d] = Nᵀ(ws.target − t_p)`: the null coordinates of the solution of `A·t = w`
/// nearest to the target.
fn project_target(ws: &mut TensionWorkspace, n: usize, d: usize) {
    for k in 0..d {
        ws.lam[k] = (0..n)
            .map(|i| ws.null_basis[i + k * n] * (ws.target[i] - ws.t_p[i]))
            .sum();
    }
}

/// `t = t_p + N·λ`.
fn null_space_point(ws: &TensionWorkspace, n: usize, d: usize, lam: &[f64], t: &mut [f64]) {
    for i in 0..n {
        t[i] = ws.t_p[i] + (0..d).map(|k| ws.null_basis[i + k * n] * lam[k]).sum::<f64>();
    }
}

/// The constraints `lo_i ≤ n_iᵀλ ≤ hi_i` from the workspace fields, each to half its bound's
/// tolerance (the final check allows the whole).
fn null_space_bounds<'a>(
    null_basis: &'a [f64],
    lo: &'a [f64],
    hi: &'a [f64],
    p: &Problem<'a>,
    d: usize,
) -> NullSpaceBounds<'a> {
    let n = p.n;
    NullSpaceBounds {
        null_basis: &null_basis[..n * d],
        n,
        d,
        lo: &lo[..n],
        hi: &hi[..n],
        t_min: &p.t_min[..n],
        t_max: &p.t_max[..n],
        tol_scale: 0.5,
        row_tiny: NULL_ROW_TINY,
    }
}

/// Cables the null space cannot move must already be within bounds at `t_p`.
fn immovable_cables_ok(ws: &TensionWorkspace, p: &Problem<'_>, d: usize) -> bool {
    let bounds = null_space_bounds(&ws.null_basis, &ws.lo, &ws.hi, p, d);
    (0..p.n).all(|i| {
        bounds.row_norm(i) > NULL_ROW_TINY
            || (bounds.lo[i] <= bound_tol(p.t_min[i]) && bounds.hi[i] >= -bound_tol(p.t_max[i]))
    })
}

/// Radius of a ball about the origin of λ-space holding the feasible set (‖N·λ‖ = ‖λ‖).
fn feasible_radius(ws: &TensionWorkspace, n: usize) -> f64 {
    (0..n)
        .map(|i| ws.lo[i].abs().max(ws.hi[i].abs()).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Exact method. The solution of `A·t = w` nearest to the reference r is
/// `t_r = r + A⁺(w − A·r)` (least squares when `w ∉ range A`); it is found from the QR factors
/// alone. When it satisfies the bounds it minimises `‖t − r‖` over the whole feasible set (it
/// already does over the larger affine set), and the null basis is never built. Otherwise `t_r`
/// is the particular solution: `r − t_r ∈ range Aᵀ ⟂ null A`, so for `t = t_r + N·λ`,
/// `‖t − r‖² = ‖r − t_r‖² + ‖λ‖²` and the problem becomes the projection of λ = 0 onto the
/// feasible set in λ-space.
fn exact(ws: &mut TensionWorkspace, p: &Problem<'_>, reference: Option<&[f64]>, t_out: &mut [f64]) -> (bool, usize) {
    let (m, n) = (p.m, p.n);
    for (j, c) in ws.cols[..n].iter_mut().enumerate() {
        *c = j;
    }
    let rank = ws.qr.factor(&ws.a, m, &ws.cols[..n], RANK_RTOL);
    let d = n - rank;
    match reference {
        None => ws.qr.solve_min_norm(p.w, &mut ws.t_p[..n]),
        Some(r) => {
            for i in 0..m {
                ws.rhs[i] = p.w[i] - (0..n).map(|j| ws.a[i + j * m] * r[j]).sum::<f64>();
            }
            ws.qr.solve_min_norm(&ws.rhs[..m], &mut ws.t_p[..n]);
            for (t, &r) in ws.t_p[..n].iter_mut().zip(r) {
                *t += r;
            }
        }
    }
    // Unless a solver below succeeds: the solution of A·t = w nearest to the reference.
    t_out[..n].copy_from_slice(&ws.t_p[..n]);
    if residual_norm(&ws.a, m, n, &t_out[..n], p.w) > equality_tol(&ws.a, m, n, &t_out[..n], p.w) {
        return (false, 0);
    }
    // Iterations as the general path reports them: the dual method makes no change when its
    // start point is feasible; the closed forms for d ≤ 2 count one step.
    let by_dual = d >= 3 || (ws.force_dual && d >= 1);
    // Half the tolerance, as the dual method's own optimality test.
    if within_tol(t_out, p, 0.5) {
        return (true, if by_dual { 0 } else { 1 });
    }
    if d == 0 {
        return (within_bounds(t_out, p), 1);
    }
    ws.qr.null_basis(&mut ws.null_basis[..n * d]);
    for i in 0..n {
        ws.lo[i] = p.t_min[i] - ws.t_p[i];
        ws.hi[i] = p.t_max[i] - ws.t_p[i];
    }
    if !immovable_cables_ok(ws, p, d) {
        return (false, 1);
    }
    ws.lam[..d].fill(0.0);
    // The polygon needs a bounded feasible set: with an infinite t_max the dual method solves d = 2.
    let bounded = p.t_max.iter().all(|v| v.is_finite());
    match d {
        1 if !by_dual => exact_interval(ws, p, t_out),
        2 if !by_dual && bounded => exact_polygon(ws, p, t_out),
        _ => exact_dual(ws, p, d, t_out),
    }
}

fn within_bounds(t: &[f64], p: &Problem<'_>) -> bool {
    within_tol(t, p, 1.0)
}

/// Every bound holds to `scale` times its tolerance.
fn within_tol(t: &[f64], p: &Problem<'_>, scale: f64) -> bool {
    (0..p.n).all(|i| !p.below(i, t[i], scale) && !p.above(i, t[i], scale))
}

/// d = 1: the feasible λ form an interval; clamp λ* into it.
fn exact_interval(ws: &mut TensionWorkspace, p: &Problem<'_>, t_out: &mut [f64]) -> (bool, usize) {
    let n = p.n;
    let (mut lower, mut upper) = (f64::NEG_INFINITY, f64::INFINITY);
    for i in 0..n {
        let coefficient = ws.null_basis[i];
        if coefficient.abs() <= NULL_ROW_TINY {
            continue;
        }
        let (a, b) = (ws.lo[i] / coefficient, ws.hi[i] / coefficient);
        lower = lower.max(a.min(b));
        upper = upper.min(a.max(b));
    }
    let lam = if lower <= upper {
        ws.lam[0].clamp(lower, upper)
    } else if lower.is_finite() && upper.is_finite() {
        // Empty by rounding at most: the final bound check decides.
        0.5 * (lower + upper)
    } else {
        ws.lam[0]
    };
    let saved = ws.lam[0];
    ws.lam[0] = lam;
    null_space_point(ws, n, 1, &ws.lam, t_out);
    if within_bounds(t_out, p) {
        return (true, 1);
    }
    ws.lam[0] = saved;
    null_space_point(ws, n, 1, &ws.lam, t_out);
    (false, 1)
}

/// d = 2: exact projection of λ* onto the feasible polygon.
fn exact_polygon(ws: &mut TensionWorkspace, p: &Problem<'_>, t_out: &mut [f64]) -> (bool, usize) {
    let n = p.n;
    let target = [ws.lam[0], ws.lam[1]];
    let radius = feasible_radius(ws, n);
    let bounds = null_space_bounds(&ws.null_basis, &ws.lo, &ws.hi, p, 2);
    if ws.polygon.build(&bounds, radius) == Built::NonEmpty {
        let lam = ws.polygon.nearest_boundary_point(target);
        null_space_point(ws, n, 2, &lam, t_out);
        if within_bounds(t_out, p) {
            return (true, 1);
        }
    }
    // The clipped polygon rounds to about `radius · ε`, which a wide bound makes larger than a
    // narrow bound's tolerance: the dual method, which needs no radius, decides.
    ws.lam[..2].copy_from_slice(&target);
    null_space_point(ws, n, 2, &target, t_out);
    exact_dual(ws, p, 2, t_out)
}

/// Any d: the dual active-set method from λ* = `ws.lam` (zero for Exact). `t_out` holds the
/// unconstrained solution on entry and keeps it when the method fails.
fn exact_dual(ws: &mut TensionWorkspace, p: &Problem<'_>, d: usize, t_out: &mut [f64]) -> (bool, usize) {
    let n = p.n;
    let bounds = null_space_bounds(&ws.null_basis, &ws.lo, &ws.hi, p, d);
    let max_iterations = 10 * (2 * n) + 50;
    let (outcome, iterations) = ws.dual.solve(&bounds, &mut ws.lam[..d], max_iterations);
    let optimal = matches!(outcome, DualOutcome::Optimal);
    if optimal {
        null_space_point(ws, n, d, &ws.lam, t_out);
    }
    (optimal, iterations)
}

fn centroid(ws: &mut TensionWorkspace, p: &Problem<'_>, t_out: &mut [f64]) -> Result<(bool, usize), TensionError> {
    let n = p.n;
    let (d, consistent) = decompose(ws, p);
    for i in 0..n {
        ws.target[i] = 0.5 * (p.t_min[i] + p.t_max[i]);
    }
    project_target(ws, n, d);
    // Unless the polygon is non-empty: the closed-form tensions.
    null_space_point(ws, n, d, &ws.lam, t_out);
    if !consistent {
        return Ok((false, 0));
    }
    if d != 2 {
        return Err(TensionError::RankDeficient);
    }
    if !immovable_cables_ok(ws, p, d) {
        return Ok((false, 1));
    }
    let radius = feasible_radius(ws, n);
    let bounds = null_space_bounds(&ws.null_basis, &ws.lo, &ws.hi, p, 2);
    if ws.polygon.build(&bounds, radius) != Built::NonEmpty {
        return Ok((false, 1));
    }
    let lam = ws.polygon.centroid();
    null_space_point(ws, n, 2, &lam, t_out);
    Ok((true, 1))
}
